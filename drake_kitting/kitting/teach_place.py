"""Teaching a part's place: where a cycle without errors leaves it in its seat.

A part placed by the camera on the guide's mark (not pushed into the guide's corner) lands where
the cup put it, plus what the part does on the way: the 1 cm part hangs tilted off its small pad
(its suction spot is 10 mm from its centre of mass) and pivots flat as it lands. Those effects
repeat from cycle to cycle, so they leave a repeatable residual in the seat. As a cell's place
position is touched up once per part type, a user may *teach* it: run one cycle with no pose or
sensor errors and no touch-up, and measure where the part came to rest in its seat frame. The
part file keeps the result (``place_residual``, ``place_residual_yaw_deg``, optional user
overrides), and the upper system gives the place pose shifted by the opposite
(``trial.place_touch_up``). Our addition: the paper's guide contact absorbs such residuals; its
1 cm part was placed within 1.0 mm. No shipped part needs it: with the sealed lip's hold
(``station/seal_hold.py``) the 1 cm part's residual is 0.37 mm and Experiment 2 places it within
0.36 mm untaught (with friction alone it was 0.56 mm and the teach was kept).

Run ``python -m drake_kitting.kitting.teach_place PART`` to print the lines for the part file.
"""

from __future__ import annotations

import argparse
import math
import sys

from pydrake.math import RollPitchYaw

from drake_kitting.errors import InputError
from drake_kitting.kitting.scoring import true_seat_pose
from drake_kitting.kitting.trial import TrialSpec, run_trial


def teach_place(part: str) -> tuple[list[float], float]:
    """([x, y] m, yaw deg): where an error-free cycle without touch-up leaves ``part`` in its
    seat frame. Raises ``RuntimeError`` if that cycle does not finish."""
    record, trial = run_trial(TrialSpec(part=part, place_touch_up=False))
    if record.cycle_time_s is None or record.failure_phase is not None:
        raise RuntimeError(f"the place teach of {part} did not finish: {record.failure_reason}")
    X_WS = true_seat_pose(trial.scenario, trial.part)
    X_SP = X_WS.inverse() @ trial.station.part_pose(trial.simulator.get_context())
    x, y, _ = X_SP.translation()
    yaw = math.degrees(RollPitchYaw(X_SP.rotation()).yaw_angle())
    return [float(x), float(y)], float(yaw)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("part")
    args = parser.parse_args(argv)
    try:
        (x, y), yaw = teach_place(args.part)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except RuntimeError as e:  # the cycle did not finish: nothing to teach
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"place_residual: [{x:.6f}, {y:.6f}]")
    print(f"place_residual_yaw_deg: {yaw:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
