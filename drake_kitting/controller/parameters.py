"""The phase parameters as the blocks use them, precomputed once per phase (not per tick).

:class:`PhaseParameters` is what the ``phase_parameters`` port carries: a :class:`~.phases.Phase`
turned into NumPy arrays and Drake objects, with every per-phase matrix, mask and code computed
when the extractor is built, so the 1 ms tick does no parsing, no lookups by name and no
allocation for them. :class:`ControllerConfig` holds the constants that are not per phase (the
paper's k_p, k_hnd, the control period, the raw-layer converters' settings).

Conventions: 6-vectors are ``[linear; angular]`` in the world frame (see ``phases.py``); finger
vectors follow ``hand_geometry.finger_joint_names()`` (per finger: spread, flex); cup vectors
follow ``hand_geometry.cup_names()``.
"""

import enum
import math
from dataclasses import dataclass, field, replace

import numpy as np
from pydrake.math import RigidTransform

from drake_kitting.config.loading import num, vec
from drake_kitting.config.phases import CAMERA_FEATURES, Phase, Task
from drake_kitting.config.pose import pose6
from drake_kitting.robot import hand_geometry as hg

# Goal judgement's status codes (``status`` port, entry 0).
RUNNING, DONE, FAILED = 0, 1, 2
# Failure reasons (``status`` port, entry 1); the goal judgement's docstring says when each is
# given. The phase it happened in is the goal judgement's ``phase_id`` (kept at the failed phase).
REASON_NONE, REASON_TIMEOUT, REASON_VACUUM_LOST, REASON_NO_CAMERA_FEATURE = 0, 1, 2, 3
REASON_NO_SEAL, REASON_BELOW_TARGET, REASON_ABOVE_TARGET = 4, 5, 6
#: Finger i (0-based) short of its target: REASON_FINGER_STUCK + i; no grip force on finger i:
#: REASON_NO_GRIP + i.
REASON_FINGER_STUCK, REASON_NO_GRIP = 7, 10
STATUS_NAMES = {RUNNING: "running", DONE: "done", FAILED: "failed"}
REASON_NAMES = {
    REASON_NONE: "none",
    REASON_TIMEOUT: "timeout",
    REASON_VACUUM_LOST: "vacuum_lost",
    REASON_NO_CAMERA_FEATURE: "no_camera_feature",
    REASON_NO_SEAL: "no_seal",
    REASON_BELOW_TARGET: "below_target",
    REASON_ABOVE_TARGET: "above_target",
    **{REASON_FINGER_STUCK + i: f"finger_{i + 1}_stuck" for i in range(hg.NUM_FINGERS)},
    **{REASON_NO_GRIP + i: f"finger_{i + 1}_no_grip" for i in range(hg.NUM_FINGERS)},
}


class Reference(enum.IntEnum):
    """What ΔX of eq. (5) aims at: the phase's ``reference``, the member named by it upper-cased
    (``phases.REFERENCES``). An ``int`` so that the tick compares it at an int's cost."""

    NONE = 0
    PICK = 1
    PLACE = 2
    CURRENT = 3
    MARK = 4
    PLACE_BY_MARK = 5
    PICK_VIEW = 6
    PICK_BY_VIEW = 7


class RdFrame(enum.IntEnum):
    """The axes r_d is given in: the phase's ``r_d_frame`` upper-cased (``phases.R_D_FRAMES``);
    WORLD is 0, so ``if p.r_d_frame`` asks whether r_d needs turning."""

    WORLD = 0
    TARGET = 1
    PICK = 2
    PLACE = 3


class ToolPoint(enum.IntEnum):
    """Where the tool point is: the phase's ``tool_point`` upper-cased (``phases.TOOL_POINTS``),
    CUP for any of ``hand_geometry.cup_names()`` (which cup: ``tool_finger``, ``tool_cup``)."""

    PALM = 0
    CUP = 1
    PINCH_CENTRE = 2
    CAMERA = 3


class Finish(enum.IntEnum):
    """The goal judgement's finishing rule: the phase's ``finish`` upper-cased
    (``phases.FINISH_RULES``)."""

    BOTH = 0
    ARM = 1
    HAND = 2
    EITHER = 3


@dataclass
class ControllerConfig:
    """Controller constants that are not per phase (loadable from YAML with ``from_data``)."""

    #: Control period [s]: every block's periodic update (the paper: 1 ms target).
    control_period: float = num(0.001, positive=True, max=0.01)
    #: eq. (6)'s k_p: pad push-in → force [N/m]. Nominal; scale errors are tolerated (§2.2.1).
    k_p: float = num(hg.PUSH_STIFFNESS, positive=True)
    #: Our extension of eq. (6): cup tilt → tangential force [N/rad]. The paper's f_hnd uses the
    #: push-in only (0 here gives eq. (6) exactly); a held part pushed sideways against a guide
    #: tilts the lip-centred cups (push-in does not change), and place-by-guide-contact needs to
    #: feel that. Nominal: tilt stiffness / a 12 mm lever; the true lever is the part's.
    k_tilt: float = num(hg.TILT_STIFFNESS / 0.012, nonnegative=True)
    #: eq. (7)'s k_hnd: pad push-in → force [N/m].
    k_hnd: float = num(hg.PUSH_STIFFNESS, positive=True)
    #: A cup reads "sealed" at or above this vacuum [kPa] (the station reads ~60 when sealed).
    vacuum_threshold_kpa: float = num(30.0, positive=True)
    #: |v_arm| = sqrt(|v_T|² + (rotation_radius·|ω|)²) [m]: how much turning counts as motion.
    rotation_radius: float = num(0.05, nonnegative=True)
    #: Damped least squares of x_cmd → joint rates (``controller/converters.py``): the damping
    #: λ² = dls_damping² (1 − w/w₀)² applies while the manipulability w = |det J| of the 6x6
    #: tool-point Jacobian is below w₀ = ``dls_manipulability`` (UR5e: w ≈ 0.06 at the home pose,
    #: 0.005 with wrist 2 at 0.08 rad or the elbow at 0.3 rad from straight); above it, J⁻¹ exactly.
    dls_damping: float = num(0.02, positive=True)
    dls_manipulability: float = num(0.005, positive=True)
    #: Arm joint speed limits [rad/s]; a command beyond them is scaled down as a whole.
    arm_velocity_limit: list[float] = vec(6, [math.pi] * 6, positive=True)
    #: Finger joint limits [rad] (per finger: spread, flex) for q_cmd and the finger targets.
    finger_lower: list[float] = vec(6, [hg.SPREAD_LIMITS[0], hg.FLEX_LIMITS[0]] * hg.NUM_FINGERS)
    finger_upper: list[float] = vec(6, [hg.SPREAD_LIMITS[1], hg.FLEX_LIMITS[1]] * hg.NUM_FINGERS)


def _mask(cups: list[str]) -> np.ndarray:
    names = hg.cup_names()
    m = np.zeros(hg.NUM_CUPS, dtype=bool)
    for c in cups:
        m[names.index(c)] = True
    return m


def _index(cups: list[str]) -> tuple[int, ...]:
    return tuple(int(i) for i in np.flatnonzero(_mask(cups)))


def _rows(K: np.ndarray) -> tuple[tuple, tuple]:
    """K's nonzero entries: (rows with one, as (i, j, K_ij); the others, as (i, ((j, K_ij),
    ...))), rows of zeros left out."""
    single, rows = [], []
    for i in range(K.shape[0]):
        terms = tuple((j, float(K[i, j])) for j in range(K.shape[1]) if K[i, j] != 0.0)
        if len(terms) == 1:
            single.append((i, *terms[0]))
        elif terms:
            rows.append((i, terms))
    return tuple(single), tuple(rows)


@dataclass(eq=False)
class PhaseParameters:
    """One phase's parameters, ready for the tick. Built by :meth:`from_phase`; read-only."""

    index: int
    name: str
    #: Unique per (phase index, hold): blocks detect phase entry by a change of key.
    key: int
    #: The "hold still" parameters that follow the end of a task (done or failed).
    hold: bool
    r_d: np.ndarray
    q_d: np.ndarray
    q_d_current: bool
    #: The frame r_d is given in: its rotation is latched at phase entry.
    r_d_frame: RdFrame
    #: f_hnd is reported relative to its value at phase entry.
    f_hnd_tare: bool
    #: The tare is the phase before's (phases.py, ``f_hnd_tare_carry``).
    f_hnd_tare_carry: bool
    #: f_hnd includes the cups' tilt term (phases.py, ``f_hnd_tilt``).
    f_hnd_tilt: bool
    #: f_hnd z is the larger of the tared readings with and without the tilt term
    #: (phases.py, ``f_hnd_z_larger``).
    f_hnd_z_larger: bool
    eps_arm: float
    eps_hnd: float
    K_fh: np.ndarray
    K_xa: np.ndarray
    is_hv: float
    k_fd: np.ndarray
    k_ff: np.ndarray
    i_VFB: float
    K_cam: np.ndarray
    f_fng_ref: np.ndarray
    reference: Reference
    #: X_RT* = the phase's offset: the target tool frame T* in the reference frame R (or, with
    #: offset_in_part, the offset applied in the given part frame before the grasp frame).
    X_RT: RigidTransform
    X_mark_offset: RigidTransform
    #: The view phase's offset (pick_by_view).
    X_view_offset: RigidTransform
    offset_in_part: bool
    tool_kind: ToolPoint
    tool_finger: int
    tool_cup: int
    #: Weights of the large-cup lips averaged into the pinch centre (sum 1).
    pinch_weights: np.ndarray
    suction: np.ndarray
    camera_enable: np.ndarray
    require_vacuum: np.ndarray
    hold_vacuum: np.ndarray
    v_max: float
    w_max: float
    a_max: float
    d_max: float
    qdot_max: float
    #: K, the largest linear gain of K_xa, in phases that hold a part by suction (their d_max is
    #: the acceleration rule's bound on the held part): the braking limit blends into K |Δx|
    #: and never brakes harder than d_max (``arm_command_generator.braking_speed``). 0 elsewhere:
    #: the plain √(2 d_max |Δx|), whose d_max the library tuned as the tail's shape.
    brake_gain: float
    min_duration: float
    settle_time: float
    timeout: float
    finish: Finish
    #: offset_frame: world (the offset's translation along the world axes).
    offset_in_world: bool = False
    #: The mark's frame is turned by the part's grasp yaw (reference mark, place_by_mark).
    mark_grasp_yaw: bool = False
    #: The target is levelled: its approach axis turned onto the vertical (phases.py, ``level``).
    level: bool = False
    #: The given pose levelled before the grasp point is placed on it (phases.py).
    level_given: bool = False
    #: The target's height from the camera's plane of the fixture (phases.py).
    height_from_camera: bool = False
    #: The fingers (0-based) on each side of the part: eq. (4)'s force integrand regulates the
    #: squeeze and the shares within a side (phases.py, ``grip_sides``); () = per finger.
    grip_sides: tuple = ()
    # Which terms are active (skip work for zero terms).
    use_fh: bool = True
    use_xa: bool = True
    use_hv: bool = True
    use_hand_integrals: bool = True
    use_vacuum: bool = True
    # Plain-float copies for the tick (Python arithmetic on 3-6 floats beats NumPy's overhead).
    pinch_weights_list: tuple = (1 / 3, 1 / 3, 1 / 3)
    q_d_list: list = field(default_factory=lambda: [0.0] * 6)
    k_fd_list: list = field(default_factory=lambda: [0.0] * 6)
    k_ff_list: list = field(default_factory=lambda: [0.0] * 6)
    f_fng_ref_list: list = field(default_factory=lambda: [0.0] * 3)
    r_d_list: list = field(default_factory=lambda: [0.0] * 6)
    #: The nonzero entries of K_fh / K_xa (eq. (1)'s products on plain floats, zero gains
    #: skipped): rows with one nonzero entry as ((i, j, K_ij), ...) (``*_terms``), the other
    #: rows as ((i, ((j, K_ij), ...)), ...) (``*_rows``).
    K_fh_terms: tuple = ()
    K_fh_rows: tuple = ()
    K_xa_terms: tuple = ()
    K_xa_rows: tuple = ()
    #: Cup indices of require_vacuum / hold_vacuum.
    require_vacuum_index: tuple = ()
    hold_vacuum_index: tuple = ()

    @classmethod
    def from_phase(cls, index: int, name: str, phase: Phase) -> "PhaseParameters":
        K_fh = np.array(phase.K_fh, dtype=float)
        K_xa = np.array(phase.K_xa, dtype=float)
        k_fd = np.array(phase.k_fd, dtype=float)
        k_ff = np.array(phase.k_ff, dtype=float)
        tool_finger = tool_cup = -1
        if phase.tool_point in hg.cup_names():
            tool_point = ToolPoint.CUP
            k = hg.cup_names().index(phase.tool_point)
            tool_finger, tool_cup = divmod(k, hg.CUPS_PER_FINGER)
        else:
            tool_point = ToolPoint[phase.tool_point.upper()]
        weights = np.asarray(phase.pinch_weights, dtype=float)
        weights = weights / weights.sum()
        return cls(
            index=index,
            name=name,
            key=index + 1,
            hold=False,
            r_d=np.array(phase.r_d, dtype=float),
            q_d=np.array(phase.q_d if phase.q_d is not None else [0.0] * 6, dtype=float),
            q_d_current=phase.q_d is None,
            r_d_frame=RdFrame[phase.r_d_frame.upper()],
            f_hnd_tare=bool(phase.f_hnd_tare),
            f_hnd_tare_carry=bool(phase.f_hnd_tare and phase.f_hnd_tare_carry),
            f_hnd_tilt=bool(phase.f_hnd_tilt),
            f_hnd_z_larger=bool(phase.f_hnd_z_larger and phase.f_hnd_tare and phase.f_hnd_tilt),
            eps_arm=float(phase.eps_arm),
            eps_hnd=float(phase.eps_hnd),
            K_fh=K_fh,
            K_xa=K_xa,
            is_hv=float(phase.is_hv),
            k_fd=k_fd,
            k_ff=k_ff,
            i_VFB=float(phase.i_VFB),
            K_cam=np.array(phase.K_cam, dtype=float),
            f_fng_ref=np.array(phase.f_fng_ref, dtype=float),
            reference=Reference[phase.reference.upper()],
            X_RT=pose6(phase.offset),
            X_mark_offset=pose6(phase.mark_offset),
            X_view_offset=pose6(phase.view_offset),
            mark_grasp_yaw=bool(phase.mark_grasp_yaw),
            level=bool(phase.level),
            level_given=bool(phase.level_given),
            height_from_camera=bool(phase.height_from_camera),
            grip_sides=tuple(tuple(f - 1 for f in side) for side in phase.grip_sides if side),
            offset_in_part=phase.offset_frame == "part",
            offset_in_world=phase.offset_frame == "world",
            tool_kind=tool_point,
            tool_finger=tool_finger,
            tool_cup=tool_cup,
            pinch_weights=weights,
            suction=_mask(phase.suction).astype(float),
            # 0: camera off; else which feature to look for (the extractor's specs[k - 1]).
            camera_enable=np.array(
                [float(phase.i_VFB) * (1 + CAMERA_FEATURES.index(phase.camera_feature))]
            ),
            require_vacuum=_mask(phase.require_vacuum),
            hold_vacuum=_mask(phase.hold_vacuum),
            v_max=float(phase.v_max),
            w_max=float(phase.w_max),
            a_max=float(phase.a_max),
            d_max=float(phase.d_max),
            qdot_max=float(phase.qdot_max),
            brake_gain=float(np.max(np.abs(np.diag(K_xa)[0:3]))) if phase.hold_vacuum else 0.0,
            min_duration=float(phase.min_duration),
            settle_time=float(phase.settle_time),
            timeout=float(phase.timeout),
            finish=Finish[phase.finish.upper()],
            use_fh=bool(np.any(K_fh)),
            use_xa=bool(np.any(K_xa)) and (phase.reference != "none" or phase.i_VFB == 1),
            use_hv=phase.is_hv == 1,
            use_hand_integrals=bool(np.any(k_fd) or np.any(k_ff)),
            use_vacuum=bool(phase.require_vacuum or phase.hold_vacuum),
            pinch_weights_list=tuple(weights.tolist()),
            q_d_list=[float(v) for v in phase.q_d] if phase.q_d is not None else [0.0] * 6,
            k_fd_list=k_fd.tolist(),
            k_ff_list=k_ff.tolist(),
            f_fng_ref_list=[float(v) for v in phase.f_fng_ref],
            r_d_list=[float(v) for v in phase.r_d],
            K_fh_terms=_rows(K_fh)[0],
            K_fh_rows=_rows(K_fh)[1],
            K_xa_terms=_rows(K_xa)[0],
            K_xa_rows=_rows(K_xa)[1],
            require_vacuum_index=_index(phase.require_vacuum),
            hold_vacuum_index=_index(phase.hold_vacuum),
        )

    def make_hold(self, num_phases: int) -> "PhaseParameters":
        """What the controller does once the task has ended after this phase (done or failed):
        the arm stops (x_cmd = 0), the fingers keep their last command (no integrals), the
        valves stay as they were (a held part is not dropped), the camera is off."""
        zero6, zero66 = np.zeros(6), np.zeros((6, 6))
        return replace(
            self,
            key=num_phases + 1 + self.index,
            hold=True,
            r_d=zero6,
            K_fh=zero66,
            K_xa=zero66,
            is_hv=0.0,
            k_fd=zero6,
            k_ff=zero6,
            i_VFB=0.0,
            camera_enable=np.zeros(1),
            reference=Reference.NONE,
            q_d_current=True,
            r_d_frame=RdFrame.WORLD,
            f_hnd_tare=False,
            f_hnd_tare_carry=False,
            f_hnd_z_larger=False,
            use_fh=False,
            use_xa=False,
            use_hv=False,
            use_hand_integrals=False,
            use_vacuum=False,
            k_fd_list=[0.0] * 6,
            k_ff_list=[0.0] * 6,
            r_d_list=[0.0] * 6,
            K_fh_terms=(),
            K_fh_rows=(),
            K_xa_terms=(),
            K_xa_rows=(),
        )


def task_parameters(task: Task) -> tuple[list[PhaseParameters], list[PhaseParameters]]:
    """The running and the hold parameters of every phase of ``task``, in order."""
    n = len(task.phases)
    running = [PhaseParameters.from_phase(k, name, ph) for k, (name, ph) in enumerate(task.phases)]
    return running, [p.make_hold(n) for p in running]
