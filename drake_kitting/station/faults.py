"""Faults injected into the world (issue 5): the raw layer's half of ``config/faults.py``.

Scene faults change the true world before it is built (:func:`apply_scene_faults`); signal
faults pass through a :class:`FaultInjector` between the controller and the station. The fault
kinds, their fields and their checks are in ``drake_kitting/config/faults.py``.
"""

import math

import numpy as np
from pydrake.common.value import Value
from pydrake.math import RigidTransform
from pydrake.systems.framework import EventStatus, LeafSystem
from pydrake.systems.sensors import ImageRgba8U

from drake_kitting.config.faults import (
    BLOCKED_GUIDE_OBSTACLE,
    PART_MISSING_OFFSET,
    SCENE_FAULTS,
    FaultSpec,
)
from drake_kitting.config.part import load_part
from drake_kitting.config.scenario import PartPlacement, pose6
from drake_kitting.robot import hand_geometry as hg
from drake_kitting.station.vision import CAMERA_FEATURES_SIZE

_EPS_T = 1e-9


def apply_scene_faults(scenario, faults, seat_pose):
    """The true world with the scene faults in it (a new scenario; ``scenario`` is unchanged).

    The trial's part is ``scenario.parts[0]``. ``seat_pose(scenario, part_spec)``:
    the true seat of a part in world (``kitting.scoring.true_seat_pose``: a ``blocked_guide``
    obstacle sits in the seat the kitting aims at)."""
    parts = list(scenario.parts)
    X_WS = pose6(scenario.pick_surface_pose)
    for f in faults:
        if f.kind == "part_missing":
            offset = np.asarray(f.offset if f.offset is not None else PART_MISSING_OFFSET)
            pose = list(parts[0].pose)
            pose[0:3] = (np.asarray(pose[0:3]) + offset).tolist()
            parts[0] = PartPlacement(part=parts[0].part, pose=pose)
        elif f.kind == "blocked_guide":
            kitted = load_part(parts[0].part)
            g = np.asarray(kitted.grasp_point, dtype=float)
            offset = np.asarray(f.offset if f.offset is not None else (0.0, 0.0, 0.0))
            X_WO = seat_pose(scenario, kitted).multiply(_translation((g[0], g[1], 0.0) + offset))
            obstacle = f.part or BLOCKED_GUIDE_OBSTACLE
            X_SO = X_WS.inverse() @ X_WO
            rpy = X_SO.rotation().ToRollPitchYaw().vector()
            pose = [*X_SO.translation().tolist(), *np.degrees(rpy).tolist()]
            parts.append(PartPlacement(part=obstacle, pose=pose))
    return scenario.replace(parts=parts)


def _translation(p):
    return RigidTransform(np.asarray(p, dtype=float))


class FaultInjector(LeafSystem):
    """The signal faults between controller and station (module docstring).

    Input ports: ``phase_id`` (1, the controller's), ``suction_command_in`` (6),
    ``finger_position_command_in`` (6), ``finger_position`` (6, the station's encoders); with
    ``camera_image_size``: ``camera_image_in`` (ImageRgba8U); with ``camera_features``:
    ``camera_features_in`` (4).
    Output ports: ``suction_command``, ``finger_position_command``, and ``camera_image`` /
    ``camera_features`` where their inputs exist: the inputs, changed by the faults triggered.

    Discrete state, per fault k: [trigger time (-1 until triggered), the stuck finger's two joint
    angles at the trigger]. A periodic update at ``period`` (and one at initialisation) triggers
    faults; it reports "did nothing" on the other ticks. The outputs depend on the state and on
    their own input only (no feedthrough from the encoders: no algebraic loop).
    """

    def __init__(
        self,
        faults,
        phase_names,
        period: float = 0.001,
        camera_image_size=None,
        camera_features: bool = False,
    ):
        super().__init__()
        self._faults = [f for f in faults if f.kind not in SCENE_FAULTS]
        names = list(phase_names)
        self._phase_index = [
            names.index(f.on_phase) if f.on_phase is not None else -1 for f in self._faults
        ]
        self._at = [(f.at or 0.0) if f.on_phase is None else math.inf for f in self._faults]
        n = len(self._faults)
        self._phase = self.DeclareVectorInputPort("phase_id", 1)
        s_in = self.DeclareVectorInputPort("suction_command_in", hg.NUM_CUPS)
        q_in = self.DeclareVectorInputPort("finger_position_command_in", 2 * hg.NUM_FINGERS)
        self._q_meas = self.DeclareVectorInputPort("finger_position", 2 * hg.NUM_FINGERS)
        initial = np.zeros(3 * n)
        initial[0:n] = -1.0
        index = self.DeclareDiscreteState(initial)
        self._s = int(index)
        state = self.discrete_state_ticket(index)
        self._n = n

        cups = hg.cup_names()
        self._vacuum = [
            (k, [cups.index(c) for c in f.cups] if f.cups else list(range(hg.NUM_CUPS)))
            for k, f in enumerate(self._faults)
            if f.kind == "vacuum_loss"
        ]
        self._stuck = [
            (k, 2 * (f.finger - 1)) for k, f in enumerate(self._faults) if f.kind == "stuck_finger"
        ]
        self._blackout = [k for k, f in enumerate(self._faults) if f.kind == "camera_blackout"]
        self._no_feature = [k for k, f in enumerate(self._faults) if f.kind == "no_feature"]

        def vector_out(name, port, calc):
            def out(context, output):
                calc(context, port.Eval(context).copy(), output)

            self.DeclareVectorOutputPort(
                name, port.size(), out, {state, self.input_port_ticket(port.get_index())}
            )

        vector_out("suction_command", s_in, self._calc_suction)
        vector_out("finger_position_command", q_in, self._calc_fingers)
        self._image_in = None
        if camera_image_size is not None:
            w, h = camera_image_size
            self._black = ImageRgba8U(w, h)
            self._black.mutable_data[:, :, 3] = 255
            self._image_in = self.DeclareAbstractInputPort(
                "camera_image_in", Value(ImageRgba8U(w, h))
            )
            self.DeclareAbstractOutputPort(
                "camera_image",
                lambda: Value(ImageRgba8U(w, h)),
                self._calc_image,
                {state, self.input_port_ticket(self._image_in.get_index())},
            )
        if camera_features:
            f_in = self.DeclareVectorInputPort("camera_features_in", CAMERA_FEATURES_SIZE)
            vector_out("camera_features", f_in, self._calc_features)

        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    @property
    def faults(self) -> list[FaultSpec]:
        """The signal faults, in the order of the state's records."""
        return list(self._faults)

    def trigger_times(self, context) -> list[float | None]:
        """When each signal fault was triggered [s] (None: not yet)."""
        x = context.get_discrete_state(self._s).get_value()
        return [float(x[k]) if x[k] >= 0.0 else None for k in range(self._n)]

    def _update(self, context, discrete_state):
        x = context.get_discrete_state(self._s).get_value()
        t = context.get_time()
        phase = None
        new = None
        for k in range(self._n):
            if x[k] >= 0.0:
                continue
            if self._phase_index[k] >= 0:
                if phase is None:
                    phase = int(round(self._phase.Eval(context)[0]))
                fire = phase == self._phase_index[k]
            else:
                fire = t + _EPS_T >= self._at[k]
            if fire:
                new = x.copy() if new is None else new
                new[k] = t
                for kk, j in self._stuck:
                    if kk == k:
                        q = self._q_meas.Eval(context)
                        new[self._n + 2 * k : self._n + 2 * k + 2] = q[j : j + 2]
        if new is None:
            return EventStatus.DidNothing()
        discrete_state.set_value(self._s, new)
        return EventStatus.Succeeded()

    def _calc_suction(self, context, u, output):
        x = context.get_discrete_state(self._s).get_value()
        for k, cups in self._vacuum:
            if x[k] >= 0.0:
                u[cups] = 0.0
        output.SetFromVector(u)

    def _calc_fingers(self, context, u, output):
        x = context.get_discrete_state(self._s).get_value()
        for k, j in self._stuck:
            if x[k] >= 0.0:
                u[j : j + 2] = x[self._n + 2 * k : self._n + 2 * k + 2]
        output.SetFromVector(u)

    def _calc_features(self, context, u, output):
        x = context.get_discrete_state(self._s).get_value()
        if any(x[k] >= 0.0 for k in self._no_feature):
            u[:] = 0.0
        output.SetFromVector(u)

    def _calc_image(self, context, output):
        x = context.get_discrete_state(self._s).get_value()
        if any(x[k] >= 0.0 for k in self._blackout):
            output.set_value(self._black)
        else:
            output.set_value(self._image_in.Eval(context))
