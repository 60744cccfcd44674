"""How cost grows (issue 6): wall time of the station's scripted 4 s pick against the camera's
frame rate and resolution (camera enabled throughout), and Monte Carlo wall time against trials
and workers. ``python -m drake_kitting.bench.growth --out growth.png [--json FILE]``."""

from __future__ import annotations

import argparse
import dataclasses
import json
import time


def _pick_wall(rate_hz: float, width: int, height: int) -> tuple[float, int]:
    from drake_kitting.bench.station import DURATION, scripted_pick
    from drake_kitting.config.scenario import load_scenario

    s = load_scenario()
    s = s.replace(camera=dataclasses.replace(s.camera, rate_hz=rate_hz, width=width, height=height))
    rig = scripted_pick(camera=True, scenario=s)
    t0 = time.perf_counter()
    rig.advance(DURATION)
    return time.perf_counter() - t0, int(rig.port("camera_frame_count")[0])


def _mc_wall(trials: int, workers: int) -> float:
    from drake_kitting.kitting.montecarlo import run_montecarlo

    t0 = time.perf_counter()
    run_montecarlo(["resin_case_10cm"], trials=trials, seed=1, workers=workers)
    return time.perf_counter() - t0


def measure() -> dict:
    out: dict = {"rate": [], "resolution": [], "montecarlo": []}
    for rate in (50.0, 100.0, 250.0, 500.0):
        wall, frames = _pick_wall(rate, 320, 240)
        out["rate"].append({"rate_hz": rate, "wall_s": wall, "frames": frames})
    for w, h in ((160, 120), (320, 240), (640, 480)):
        wall, frames = _pick_wall(60.0, w, h)
        out["resolution"].append({"width": w, "height": h, "wall_s": wall, "frames": frames})
    for trials, workers in ((1, 1), (2, 1), (4, 1), (2, 2), (4, 2)):
        out["montecarlo"].append(
            {"trials": trials, "workers": workers, "wall_s": _mc_wall(trials, workers)}
        )
    return out


def plot(r: dict, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(13, 3.6))
    ax[0].plot([e["rate_hz"] for e in r["rate"]], [e["wall_s"] for e in r["rate"]], "o-")
    ax[0].set_xlabel("camera rate [Hz] (320×240)")
    ax[0].set_ylabel("wall time of a 4 s pick [s]")
    px = [e["width"] * e["height"] / 1e3 for e in r["resolution"]]
    ax[1].plot(px, [e["wall_s"] for e in r["resolution"]], "o-")
    ax[1].set_xlabel("resolution [kpixel] (60 Hz)")
    for workers in (1, 2):
        pts = [e for e in r["montecarlo"] if e["workers"] == workers]
        ax[2].plot(
            [e["trials"] for e in pts],
            [e["wall_s"] for e in pts],
            "o-",
            label=f"{workers} worker(s)",
        )
    ax[2].set_xlabel("Monte Carlo trials")
    ax[2].set_ylabel("wall time [s]")
    ax[2].legend()
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def table(r: dict) -> str:
    lines = ["| camera rate [Hz] | frames | wall time of the 4 s pick [s] |", "|---|---|---|"]
    lines += [f"| {e['rate_hz']:.0f} | {e['frames']} | {e['wall_s']:.1f} |" for e in r["rate"]]
    lines += ["", "| resolution | frames | wall time [s] |", "|---|---|---|"]
    lines += [
        f"| {e['width']}×{e['height']} | {e['frames']} | {e['wall_s']:.1f} |"
        for e in r["resolution"]
    ]
    lines += ["", "| Monte Carlo trials | workers | wall time [s] |", "|---|---|---|"]
    lines += [f"| {e['trials']} | {e['workers']} | {e['wall_s']:.1f} |" for e in r["montecarlo"]]
    return "\n".join(lines)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="growth.png")
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    result = measure()
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=2)
    plot(result, a.out)
    print(table(result))
