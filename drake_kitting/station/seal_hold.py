"""A sealed cup holds its part at position level: the lip's elastic hold (raw data layer).

A held part's pose relative to its cup must not depend on the plant's step. With friction
alone it does: SAP's friction acts on velocities, and a free part's pose is integrated
differently from the cup's (a floating body's first-order update against the arm's joint-space
one), so a part at rest in a sealed cup slides at about 1.4 µm per mm the cup travels at a 1 ms
step, twice that at 2 ms, with a lip shear force of 1 mN (docs/design_notes.md, sessions 13 and
14). A real sealed lip holds its part elastically: it shears a little under load and slips when
the load exceeds what the seal's friction holds.

This module models that hold. Per cup and part, six SAP distance constraints
(``MultibodyPlant.AddDistanceConstraint``) tie three points of the cup (the lip's centre and
points :data:`LINK` out along the lip's x and y) to where the part was at the moment the hold
began, each through two links of length :data:`LINK` along the lip's x and y: a shear and
torsion hold. Along the cup's axis only the contact and the pad's compliance act, as without
the hold. The links are inactive until a hold begins; each is a spring of stiffness
``SuctionConfig.hold_stiffness`` and damping ``hold_stiffness · hold_damping_time``, in
parallel with the lip's contact friction; or, with ``hold_replaces_friction``, in its place:
while a cup holds, its contact is frictionless and the links are the lip's shear, up to the
slip below (:meth:`SealHoldApplier._sync_friction`; an option, not the default).

**Decision** (every step, from the suction system's own state, never the controller's):

* *hold* when cup k's valve is open, its seal factor is 1 and its vacuum has reached
  :data:`HOLD_PRESSURE` of the supply's: the links are set to the present poses (zero
  stretch) and activated;
* *slip* when the lip's **net** shear on the part — the links' pull plus the contact's own
  friction, across the cup's axis — exceeds what the seal's friction holds, ``hold_friction ·
  μ · N`` (μ the lip's and the part's static friction, combined by Drake's rule; N the
  contact's normal force, which carries the vacuum's pull): the links are set to the present
  poses again. The net shear, because the two fight while the links undo the drift (the links
  stretch until their pull matches the friction, about 2 N on the small cup and 7.6 N on the
  large, and the net stays near zero), but add up under a real load (a guide push), so the lip
  slips at a real seal's strength. (A threshold on the links' pull alone had to be 3 P·A to
  hold at all, and then held guide-pushed parts too hard: docs/design_notes.md, session 14.)
  With the contact frictionless while held, the net shear is the links' pull;
* *free* when the valve shuts, the seal opens (factor < 1) or the vacuum falls below the
  threshold: the links are deactivated and contact friction alone acts, as before the hold.

A pad with its valve shut holds too, in a **2-pad pinch** only: when exactly two such pads
press one part (each with at least ``GRIP_FREE_FORCE``), facing each other on one line, each
holds once it presses with ``GRIP_HOLD_FORCE`` and is freed below ``GRIP_FREE_FORCE`` or when
the pair is no longer one (a third pad pressing), its links as stiff as a seal's, its slip as a
seal's with the squeeze as N. With three pressing pads (the 3-finger pinch) no pad
holds: their links fought over the fingers' relative motion (``GRIP_OPPOSED_DEG``).

On by default since session 15 (``hold_stiffness`` 0 turns it off:
``scenarios/friction_only.yaml``, the world before it). A deviation: the paper's world has no
simulator, and this is our model of a suction pad's lip, not the paper's. Drake gives no system
a way to change the plant's constraints (they are parameters of its context, drake issue
#20571), so
:class:`SealHoldApplier` runs from the Simulator's monitor between steps, as the idle-joint
locks do (``idle_lock.py``).
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import ProximityProperties, RoleAssign
from pydrake.multibody.plant import (
    CalcContactFrictionFromSurfaceProperties,
    CoulombFriction,
    DistanceConstraintParams,
)
from pydrake.multibody.tree import BodyIndex

from drake_kitting.config.scenario import SuctionConfig
from drake_kitting.robot import hand_geometry as hg

#: Length of each link [m]: the anchor sits this far from its lip point along a lip axis.
LINK = 0.01
#: The hold begins once the cup's vacuum reaches this fraction of the supply's.
HOLD_PRESSURE = 0.9
#: A pad pressed on a part with its valve shut (a pinch) holds it once the contact's normal
#: force reaches this [N], and lets go below :data:`GRIP_FREE_FORCE` (the fingers opening).
GRIP_HOLD_FORCE = 0.5
GRIP_FREE_FORCE = 0.2
#: A pad counts as possibly pressing (its contacts are read) from this push-in [m].
GRIP_PUSH = 1e-4
#: Only a 2-pad pinch holds: exactly two pads press the part (each with at least
#: :data:`GRIP_FREE_FORCE`), facing each other (their axes within this angle of opposite; the
#: fingers' flex tilts them, 28° on a 54 mm part, 62° for a 3-finger pinch's fingers 1 and 3)
#: on one line (their lip centres within :data:`GRIP_OFFSET` of each other across their mean
#: axis). With three pressing pads (the 3-finger pinch) the pads' links fought over the fingers'
#: relative motion (docs/design_notes.md, "Tried, not kept: a grip hold"): no links at all; the
#: line keeps two of a 3-finger pinch's pads (finger 3 and 1 or 2, 26 mm apart across) from
#: holding while the third closes or opens.
GRIP_OPPOSED_DEG = 45.0
GRIP_OFFSET = 0.010
#: A link's stiffness [N/m] before the applier has set it (negligible: 1 µN at 1 m).
IDLE_STIFFNESS = 1e-6
#: Links per cup and part: three lip points, two links each, along the lip's x and y (the
#: shear); along the cup's axis the contact and the pad's compliance act, as without the hold
#: (a link there took the pad's few µm of push-in as stretch).
LINKS_PER_HOLD = 6


def _combined_mu_props(plant, inspector, cup, body: int) -> float:
    """The lip's static μ on the part: the smallest of Drake's combinations of the two bodies'
    collision geometries' friction (``CalcContactFrictionFromSurfaceProperties``)."""

    def frictions(b):
        return [
            inspector.GetProximityProperties(g).GetPropertyOrDefault(
                "material", "coulomb_friction", CoulombFriction(1.0, 1.0)
            )
            for g in plant.GetCollisionGeometriesForBody(b)
        ]

    part = plant.get_body(BodyIndex(body))
    return min(
        CalcContactFrictionFromSurfaceProperties(x, y).static_friction()
        for x in frictions(cup)
        for y in frictions(part)
    )


def _lip_points(radius: float) -> list[np.ndarray]:
    """The held points in the lip frame: its centre, and :data:`LINK` out along x and along y
    (at least the lip's radius: the hold's torsion, 2 k r², must beat the lip's friction
    torque, or a part turns by its ratio; at the small lip's 3 mm that was about 1°)."""
    r = max(radius, LINK)
    return [np.zeros(3), np.array([r, 0.0, 0.0]), np.array([0.0, r, 0.0])]


def add_seal_constraints(plant, hand, part_bodies, config: SuctionConfig) -> dict:
    """Add every cup's hold links to every part, before ``Finalize``; returns
    ``{(cup k, part body index): [constraint ids]}`` (inactive once :class:`SealHoldApplier`
    has run at initialisation)."""
    constraints = {}
    for k, name in enumerate(hg.cup_names()):
        cup = plant.GetBodyByName(name, hand)
        for body in part_bodies:
            ids = []
            for i in range(LINKS_PER_HOLD):
                e = np.zeros(3)
                e[i % 2] = LINK
                # Harmless until set: a simulator that never runs the applier (not attached,
                # ``Station.attach``) gets links of negligible stiffness.
                ids.append(
                    plant.AddDistanceConstraint(
                        cup, e, body, np.zeros(3), LINK, IDLE_STIFFNESS, 0.0
                    )
                )
            constraints[(k, int(body.index()))] = ids
    return constraints


class SealHoldApplier:
    """Applies the lip hold between steps (see the module docstring); call it with the root
    context after every step (``Station.attach``). ``holds``: cup k → the part body it holds."""

    def __init__(self, plant, hand, suction, constraints: dict, config: SuctionConfig, scene_graph):
        """``scene_graph``: the plant's SceneGraph (the lip's and the parts' friction, and the
        held cups' frictionless contact, ``SuctionConfig.hold_replaces_friction``)."""
        self._plant = plant
        self._scene_graph = scene_graph
        inspector = scene_graph.model_inspector()
        self._suction = suction
        self._constraints = constraints
        self._config = config
        self._all = [cid for ids in constraints.values() for cid in ids]
        names = hg.cup_names()
        self._cups = [plant.GetBodyByName(nm, hand) for nm in names]
        self._X_CL = [
            plant.GetFrameByName(f"{nm}_lip", hand).GetFixedPoseInBodyFrame() for nm in names
        ]
        radius = [hg.CUP_RADIUS[k % hg.CUPS_PER_FINGER] for k in range(hg.NUM_CUPS)]
        # The held lip points and each link's anchor, in the cup's body frame.
        self._p_CQ = []
        self._p_CA = []
        for k in range(hg.NUM_CUPS):
            X = self._X_CL[k]
            points = [X.multiply(p) for p in _lip_points(radius[k])]
            self._p_CQ.append(points)
            anchors = []
            for i in range(LINKS_PER_HOLD):
                e = np.zeros(3)
                e[i % 2] = LINK
                anchors.append(X.multiply(_lip_points(radius[k])[i // 2] + e))
            self._p_CA.append(anchors)
        self.holds: dict[int, int] = {}
        #: Where each held point sits on its part (part body frame), per held cup.
        self._p_OQ: dict[int, list[np.ndarray]] = {}
        self._started = False
        self.slips = 0
        self._mu = {}
        self._inspector = inspector
        #: Each cup's push joint (a shut pad is read for a pinch only once pushed in) and the
        #: parts' body indices.
        self._push = [plant.GetJointByName(f"{nm}_push", hand) for nm in names]
        self._part_indices = {int(b) for _, b in constraints}
        #: Body index of each cup's and part's collision geometry (the contact results name
        #: geometries; looked up once, not per contact per step).
        self._body_of_geometry = {
            g: body.index()
            for body in [*self._cups, *(plant.get_body(BodyIndex(b)) for _, b in constraints)]
            for g in plant.GetCollisionGeometriesForBody(body)
        }
        #: Each cup's collision geometries with their model proximity properties, and the cups
        #: whose lip is frictionless in the context now (those that hold).
        geometries = [plant.GetCollisionGeometriesForBody(c) for c in self._cups]
        self._cup_geometries = [
            [(g, inspector.GetProximityProperties(g)) for g in gs] for gs in geometries
        ]
        self._frictionless: set[int] = set()

    def reset_on_initialize(self) -> None:
        """Its next call (the Simulator's at initialisation) first frees every link."""
        self._started = False

    def state(self) -> tuple:
        """What it holds: ((cup k, part body, held points on the part), ...), hashable; a
        replay re-applies it with :meth:`apply_state` (``bench/plant.py``)."""
        return tuple(
            (k, b, tuple(tuple(float(v) for v in p) for p in self._p_OQ[k]))
            for k, b in sorted(self.holds.items())
        )

    def apply_state(self, root_context, state: tuple) -> None:
        """Set the links to ``state`` (:meth:`state`), e.g. a recorded run's."""
        if not self._started:
            self.reset(root_context)
        if state == self.state():
            return
        pc = self._plant.GetMyMutableContextFromRoot(root_context)
        for k in list(self.holds):
            self._free(pc, k)
        for k, body, points in state:
            self._set(pc, k, body, [np.array(p) for p in points])
        self._sync_friction(root_context)

    def reset(self, root_context) -> None:
        """Every link inactive, nothing held."""
        pc = self._plant.GetMyMutableContextFromRoot(root_context)
        for cid in self._all:
            self._plant.SetConstraintActiveStatus(pc, cid, False)
        self.holds.clear()
        self._p_OQ.clear()
        self._started = True
        if self._config.hold_replaces_friction:
            self._frictionless = set(range(hg.NUM_CUPS))  # restore every cup's friction
            self._sync_friction(root_context)

    def _sync_friction(self, root_context) -> None:
        """A holding cup's lip contact frictionless, every other cup's as modelled
        (``SuctionConfig.hold_replaces_friction``).

        With friction in parallel the two fight and the friction sits at its limit (the module
        docstring; docs/design_notes.md, session 16); without it the links alone hold, up to
        the slip's μ N. The friction is the geometry's proximity property in the SceneGraph
        context (``AssignRole(..., kReplace)``, 2 ms a change), so while it holds the cup has
        no friction against anything: its lip touches only the part it holds."""
        want = set(self.holds) if self._config.hold_replaces_friction else set()
        if want == self._frictionless:
            return
        sg = self._scene_graph
        sgc = sg.GetMyMutableContextFromRoot(root_context)
        source = self._plant.get_source_id()
        for k in want ^ self._frictionless:
            for g, model in self._cup_geometries[k]:
                props = ProximityProperties(model)
                if k in want:
                    props.UpdateProperty("material", "coulomb_friction", CoulombFriction(0.0, 0.0))
                sg.AssignRole(sgc, source, g, props, RoleAssign.kReplace)
        self._frictionless = want

    def _anchor(self, pc, k: int, body: int) -> None:
        """Cup k's links to ``body`` set to the present poses (zero stretch) and active."""
        plant = self._plant
        part = plant.get_body(BodyIndex(body))
        X_WC = plant.EvalBodyPoseInWorld(pc, self._cups[k])
        X_OW = plant.EvalBodyPoseInWorld(pc, part).inverse()
        X_OC = X_OW @ X_WC
        self._set(pc, k, body, [X_OC.multiply(p) for p in self._p_CQ[k]])

    def _set(self, pc, k: int, body: int, p_OQ: list) -> None:
        """Cup k's links to ``body`` active, its lip points tied to ``p_OQ`` (part frame)."""
        plant = self._plant
        cup_index, part_index = self._cups[k].index(), BodyIndex(body)
        k_link = self._config.hold_stiffness
        d_link = k_link * self._config.hold_damping_time
        for i, cid in enumerate(self._constraints[(k, body)]):
            params = DistanceConstraintParams(
                cup_index, self._p_CA[k][i], part_index, p_OQ[i // 2], LINK, k_link, d_link
            )
            plant.SetDistanceConstraintParams(pc, cid, params)
            plant.SetConstraintActiveStatus(pc, cid, True)
        self.holds[k] = body
        self._p_OQ[k] = p_OQ

    def _free(self, pc, k: int) -> None:
        for cid in self._constraints[(k, self.holds.pop(k))]:
            self._plant.SetConstraintActiveStatus(pc, cid, False)
        del self._p_OQ[k]

    def _net_shear_exceeds(self, pc, k: int, body: int) -> bool:
        """Whether the lip's net shear on the part (the links' pull plus the contact's friction
        across the cup's axis) exceeds the seal's friction, hold_friction · μ · N (N the contact's
        normal force on the part, which carries the vacuum's pull)."""
        plant = self._plant
        X_WC = plant.EvalBodyPoseInWorld(pc, self._cups[k])
        X_WO = plant.EvalBodyPoseInWorld(pc, plant.get_body(BodyIndex(body)))
        R_LW = (X_WC @ self._X_CL[k]).rotation().inverse()
        k_link = self._config.hold_stiffness
        f = np.zeros(3)
        for p_O, p_C in zip(self._p_OQ[k], self._p_CQ[k], strict=True):
            e = R_LW.multiply(X_WO.multiply(p_O) - X_WC.multiply(p_C))
            f[:2] -= k_link * e[:2]  # on the part, towards the lip point
        results = plant.get_contact_results_output_port().Eval(pc)
        cup_index, part_index = self._cups[k].index(), BodyIndex(body)
        body_of = self._body_of_geometry
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            a, b = body_of.get(surface.id_M()), body_of.get(surface.id_N())
            if {a, b} != {cup_index, part_index}:
                continue
            f_A = info.F_Ac_W().translational()  # on body A, the body of id_M
            f += R_LW.multiply(f_A if a == part_index else -f_A)
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            a, b = info.bodyA_index(), info.bodyB_index()
            if {a, b} != {cup_index, part_index}:
                continue
            f_B = info.contact_force()  # on body B
            f += R_LW.multiply(f_B if b == part_index else -f_B)
        normal = abs(f[2])
        return (
            float(np.hypot(f[0], f[1])) > self._config.hold_friction * self._mu_of(k, body) * normal
        )

    def _pad_normals(self, pc, cups) -> dict:
        """{cup k: (part body, normal force [N])}: for each of ``cups``, the part it presses on
        hardest and the contact's force along the cup's axis (a pinch's squeeze)."""
        plant = self._plant
        results = plant.get_contact_results_output_port().Eval(pc)
        body_of = self._body_of_geometry
        cup_of = {self._cups[k].index(): k for k in cups}
        parts = self._part_indices
        forces: dict = {}
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            a, b = body_of.get(surface.id_M()), body_of.get(surface.id_N())
            if a in cup_of and b is not None and int(b) in parts:
                k, body, f = cup_of[a], int(b), info.F_Ac_W().translational()
            elif b in cup_of and a is not None and int(a) in parts:
                k, body, f = cup_of[b], int(a), info.F_Ac_W().translational()
            else:
                continue
            z = (plant.EvalBodyPoseInWorld(pc, self._cups[k]) @ self._X_CL[k]).rotation().col(2)
            key = (k, body)
            forces[key] = forces.get(key, 0.0) + abs(float(np.dot(f, z)))
        best: dict = {}
        for (k, body), n in forces.items():
            if n > best.get(k, (None, -1.0))[1]:
                best[k] = (body, n)
        return best

    def _two_pad_pinch(self, pc, normals: dict) -> dict:
        """The entries of ``normals`` (:meth:`_pad_normals`) of pads in a 2-pad pinch: per part,
        the pads pressing it with at least :data:`GRIP_FREE_FORCE`, kept if exactly two, facing
        each other on one line (:data:`GRIP_OPPOSED_DEG`, :data:`GRIP_OFFSET`); none else."""
        by_part: dict = {}
        for k, (body, normal) in normals.items():
            if normal >= GRIP_FREE_FORCE:
                by_part.setdefault(body, []).append(k)
        kept = {}
        for pads in by_part.values():
            if len(pads) != 2:
                continue
            (za, pa), (zb, pb) = (self._lip_axis(pc, k) for k in pads)
            # Across their mean axis: the flexed fingers tilt the two axes alike.
            u = (za - zb) / max(float(np.linalg.norm(za - zb)), 1e-9)
            d = pb - pa
            across = d - float(np.dot(d, u)) * u
            if (
                float(np.dot(za, zb)) <= -np.cos(np.radians(GRIP_OPPOSED_DEG))
                and float(np.linalg.norm(across)) <= GRIP_OFFSET
            ):
                kept.update({k: normals[k] for k in pads})
        return kept

    def _lip_axis(self, pc, k: int):
        """(cup k's lip axis z, its lip centre), in the world."""
        X = self._plant.EvalBodyPoseInWorld(pc, self._cups[k]) @ self._X_CL[k]
        return X.rotation().col(2), X.translation()

    def _pushed(self, pc, k: int) -> bool:
        return self._push[k].GetOnePosition(pc) >= GRIP_PUSH

    def _mu_of(self, k: int, body: int) -> float:
        key = (k, body)
        if key not in self._mu:
            self._mu[key] = _combined_mu_props(self._plant, self._inspector, self._cups[k], body)
        return self._mu[key]

    def __call__(self, root_context) -> None:
        if not self._started:
            self.reset(root_context)
        n, c = hg.NUM_CUPS, self._config
        sc = self._suction.GetMyContextFromRoot(root_context)
        x = sc.get_discrete_state_vector().value()
        command = self._suction.GetInputPort("suction_command").Eval(sc)
        pc = None
        # Pads whose valve is shut: a 2-pad pinch may hold with them.
        grip = {}
        shut = [k for k in range(n) if command[k] <= 0.5]
        if shut:
            plant_context = self._plant.GetMyContextFromRoot(root_context)
            if any(k in self.holds or self._pushed(plant_context, k) for k in shut):
                pc = self._plant.GetMyMutableContextFromRoot(root_context)
                grip = self._two_pad_pinch(pc, self._pad_normals(pc, shut))
        for k in range(n):
            if command[k] > 0.5:
                body = int(x[2 * n + k])
                want = body >= 0 and x[n + k] >= 1.0 and x[k] >= HOLD_PRESSURE * c.vacuum_kpa
            else:
                body, normal = grip.get(k, (-1, 0.0))
                limit = GRIP_FREE_FORCE if self.holds.get(k) == body else GRIP_HOLD_FORCE
                want = body >= 0 and normal >= limit
            held = self.holds.get(k)
            if held is None and not want:
                continue
            if pc is None:
                pc = self._plant.GetMyMutableContextFromRoot(root_context)
            if held is not None and (not want or held != body):
                self._free(pc, k)
                held = None
            if not want:
                continue
            if held is None:
                self._anchor(pc, k, body)
                continue
            if self._net_shear_exceeds(pc, k, body):
                self._anchor(pc, k, body)
                self.slips += 1
        if pc is not None:
            self._sync_friction(root_context)
