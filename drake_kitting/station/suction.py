"""Suction force model for the hand's six cups (raw data layer).

Drake has no suction model (drake issue #13977); this follows the approach of Drake's suction
gripper example (RobotLocomotion/drake PR #19491): a force of pressure × effective area between
the cup and the object, full when sealed and ramping to zero across a capture band of gap.

Per cup k, every step:

* **Gap, judged from the rim.** ``RIM_POINTS`` points on the lip circle are queried against the
  proximity geometry of the free bodies (the parts) with
  ``QueryObject.ComputeSignedDistanceToPoint``.
  The rim gap ``g`` is the *largest* rim distance to the body nearest the lip centre, so a tilted
  (peeling) part opens the seal on one side first.
* **Seal factor** ``s(g) = clamp((g_capture - g) / (g_capture - g_seal), 0, 1)``: 1 when every rim
  point is within ``seal_gap``, 0 beyond ``capture_gap`` — a cup farther than its capture band
  exerts no force.
* **Pressure** (discrete state, kPa of vacuum) follows its target ``P_vac · s(g)`` (valve open) or
  0 (valve closed) as a first-order lag: ``tau_build`` while rising, ``tau_vent`` while falling. A
  leaking seal therefore loses vacuum at the venting rate.
* **Force** ``F = P · A_eff`` along the cup axis, pulling the object towards the lip (and the cup
  towards the object), applied as a pair of ``ExternallyAppliedSpatialForce`` at the lip centre and
  at the nearest point on the object. What the seal holds is bounded by ``P_vac · A_eff``: a larger
  pull opens the gap (pull detachment), a larger moment tilts the object and opens one side of the
  rim (peel detachment); either way the pressure collapses and the object is let go.

Only cups whose valve is open or whose pressure has not yet vented are queried, so an idle hand
costs almost nothing per step.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import Value
from pydrake.geometry import QueryObject
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_kitting.config.scenario import SuctionConfig
from drake_kitting.robot import hand_geometry as hg

RIM_POINTS = 6
#: Pressures below this [kPa] count as vented (the cup is skipped).
_P_EPS = 1e-3
#: Seal factors and object indices of an idle hand (every cup released).
_IDLE = np.concatenate([np.zeros(hg.NUM_CUPS), -np.ones(hg.NUM_CUPS)])
_ZERO3 = np.zeros(3)


class SuctionCups(LeafSystem):
    """Six suction cups: valve commands in, spatial force pairs and vacuum readings out.

    Input ports: ``suction_command`` (6; > 0.5 opens cup k's valve), ``body_poses`` (the plant's),
    ``query_object`` (the SceneGraph's). Output ports: ``spatial_forces`` (list of
    ExternallyAppliedSpatialForce, to the plant), ``suction_pressure`` (6, measured vacuum, kPa),
    ``suction_seal`` (6, seal factor s(g) in [0, 1]; ground truth for tests and scoring).
    """

    def __init__(self, plant, config: SuctionConfig, part_bodies, time_step: float):
        super().__init__()
        self._config = config
        self._dt = time_step
        hand = plant.GetModelInstanceByName("hand")
        self._lip_frames = [plant.GetFrameByName(f"{name}_lip", hand) for name in hg.cup_names()]
        self._cup_body_index = [f.body().index() for f in self._lip_frames]
        self._X_BL = [f.GetFixedPoseInBodyFrame() for f in self._lip_frames]
        self._radius = np.array([hg.CUP_RADIUS[k % 2] for k in range(hg.NUM_CUPS)])
        self._area = config.area_ratio * math.pi * self._radius**2  # m²
        # Rim sample points in the lip frame (at 95 % of the radius, on the lip plane).
        ang = np.linspace(0.0, 2 * math.pi, RIM_POINTS, endpoint=False)
        self._rim_L = [
            np.vstack([0.95 * r * np.cos(ang), 0.95 * r * np.sin(ang), np.zeros(RIM_POINTS)])
            for r in self._radius
        ]
        # The geometries that can be sucked: every proximity geometry of a part body.
        self._part_bodies = list(part_bodies)
        # Plain ints for the body indices: comparing pydrake BodyIndex objects costs ~1 µs a time,
        # and the rim test below compares every query result, every step.
        self._geometry_to_body = {}
        self._body_geometries = {}
        for body in self._part_bodies:
            gids = set(plant.GetCollisionGeometriesForBody(body))
            self._body_geometries[int(body.index())] = gids
            for gid in gids:
                self._geometry_to_body[gid] = int(body.index())

        # Per-step first-order lag factors of the pressure.
        self._a_build = 1.0 - math.exp(-time_step / config.tau_build)
        self._a_vent = 1.0 - math.exp(-time_step / config.tau_vent)
        self._command = self.DeclareVectorInputPort("suction_command", hg.NUM_CUPS)
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", plant.get_body_poses_output_port().Allocate()
        )
        self._query = self.DeclareAbstractInputPort("query_object", Value[QueryObject]())
        # Poses are read from the query object by frame id (the plant's body frames in
        # SceneGraph): one pose costs ~1 µs, where the ``body_poses`` list converts every body
        # of the plant to Python (~15 µs) each time it is read. ``body_poses`` stays connected
        # (and declared) for compatibility; it is not read on the per-step path.
        self._cup_frame = [
            plant.GetBodyFrameIdOrThrow(BodyIndex(int(b))) for b in self._cup_body_index
        ]
        self._frame_of_body = {
            int(b.index()): plant.GetBodyFrameIdOrThrow(b.index()) for b in self._part_bodies
        }
        # One reusable force pair per cup (the output copies them): on the cup, then on the object.
        self._force_pair = []
        for k in range(hg.NUM_CUPS):
            on_cup = ExternallyAppliedSpatialForce()
            on_cup.body_index = BodyIndex(int(self._cup_body_index[k]))
            self._force_pair.append((on_cup, ExternallyAppliedSpatialForce()))
        # State per cup: [pressure kPa, seal factor, object body index (-1: none), p_ON (3)],
        # where p_ON is the object's point nearest the lip, in the object's body frame.
        n = hg.NUM_CUPS
        self._state = self.DeclareDiscreteState(
            np.concatenate([np.zeros(2 * n), -np.ones(n), np.zeros(3 * n)])
        )
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: Value[list[ExternallyAppliedSpatialForce]]([]),
            self._calc_forces,
            prerequisites_of_calc={
                self.xd_ticket(),
                self.input_port_ticket(self._query.get_index()),
            },
        )
        self.DeclareVectorOutputPort("suction_pressure", n, self._calc_pressure, {self.xd_ticket()})
        self.DeclareVectorOutputPort(
            "suction_seal",
            n,
            lambda c, o: o.SetFromVector(c.get_discrete_state_vector().value()[n : 2 * n]),
            {self.xd_ticket()},
        )

    # --- geometry --------------------------------------------------------------------------
    def _contact(self, query, k, X_WB_cup):
        """For cup k: (rim gap g, object body index, lip point in W, object witness in W)."""
        X_WL = X_WB_cup @ self._X_BL[k]
        band = self._config.capture_gap
        p_WLo = X_WL.translation()
        to_body = self._geometry_to_body
        nearest = None
        for d in query.ComputeSignedDistanceToPoint(p_WLo, band + self._radius[k]):
            if d.id_G in to_body and (nearest is None or d.distance < nearest.distance):
                nearest = d
        if nearest is None:
            return math.inf, None, p_WLo, None
        body = to_body[nearest.id_G]
        geometries = self._body_geometries[body]
        rim_W = X_WL.multiply(self._rim_L[k]).T.copy()  # one point per row
        gap = -math.inf
        for p_WR in rim_W:
            d_min = math.inf  # nothing of the body within the band: the seal is open there
            for d in query.ComputeSignedDistanceToPoint(p_WR, band):
                if d.id_G in geometries and d.distance < d_min:
                    d_min = d.distance
            if d_min > gap:
                gap = d_min
                if gap == math.inf:
                    break
        return gap, body, p_WLo, p_WLo - nearest.distance * nearest.grad_W

    def _seal_factor(self, gap: float) -> float:
        c = self._config
        return min(1.0, max(0.0, (c.capture_gap - gap) / (c.capture_gap - c.seal_gap)))

    # --- dynamics --------------------------------------------------------------------------
    def _update(self, context, discrete_state):
        c, n = self._config, hg.NUM_CUPS
        xd = context.get_discrete_state_vector().value()
        command = self._command.Eval(context)
        # Idle hand (every valve shut, every cup vented and released): the state would be
        # rewritten with the values it has, and Drake pre-fills ``discrete_state`` with them.
        if not any(command > 0.5) and not any(xd[:n] != 0.0) and not any(xd[n : 3 * n] != _IDLE):
            return
        x = xd.copy()
        pressure, seal, body, p_ON = x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[3 * n :]
        query = None
        a_build, a_vent = self._a_build, self._a_vent
        for k in range(n):
            on = command[k] > 0.5
            if not on and pressure[k] < _P_EPS:
                pressure[k], seal[k], body[k] = 0.0, 0.0, -1.0
                continue
            if query is None:
                query = self._query.Eval(context)
            gap, b, _, p_WN = self._contact(query, k, query.GetPoseInWorld(self._cup_frame[k]))
            seal[k] = self._seal_factor(gap)
            if b is None or seal[k] <= 0.0:
                body[k] = -1.0
            else:
                body[k] = float(b)
                X_WO = query.GetPoseInWorld(self._frame_of_body[b])
                p_ON[3 * k : 3 * k + 3] = X_WO.inverse().multiply(p_WN)
            target = c.vacuum_kpa * seal[k] if on else 0.0
            alpha = a_build if target > pressure[k] else a_vent
            pressure[k] += alpha * (target - pressure[k])
        discrete_state.get_mutable_vector().SetFromVector(x)

    def _calc_forces(self, context, output):
        """F = P · A_eff along the cup axis, as a pair on the cup lip and the object."""
        n = hg.NUM_CUPS
        x = context.get_discrete_state_vector().value()
        forces = []
        active = [k for k in range(n) if x[k] > _P_EPS and x[2 * n + k] >= 0.0]
        if active:
            query = self._query.Eval(context)
            for k in active:
                X_WB = query.GetPoseInWorld(self._cup_frame[k])
                X_WL = X_WB @ self._X_BL[k]
                f_W = (x[k] * 1e3 * self._area[k]) * X_WL.rotation().col(2)
                b = int(x[2 * n + k])
                X_WO = query.GetPoseInWorld(self._frame_of_body[b])
                p_WN = X_WO.multiply(x[3 * n + 3 * k : 3 * n + 3 * k + 3])
                on_cup, on_object = self._force_pair[k]
                # On the cup at its lip centre; on the object at its point p_ON nearest the lip
                # (state, in the object's body frame), both given in the body frames.
                on_cup.p_BoBq_B = X_WB.inverse().multiply(X_WL.translation())
                on_cup.F_Bq_W = SpatialForce(_ZERO3, f_W)
                on_object.body_index = BodyIndex(b)
                on_object.p_BoBq_B = X_WO.inverse().multiply(p_WN)
                on_object.F_Bq_W = SpatialForce(_ZERO3, -f_W)
                forces += (on_cup, on_object)
        output.set_value(forces)

    def _calc_pressure(self, context, output: BasicVector):
        p = context.get_discrete_state_vector().value()[: hg.NUM_CUPS]
        q = self._config.sensor_quantum_kpa
        output.SetFromVector(np.round(p / q) * q if q > 0 else p)
