"""One kitting cycle: the station (raw data layer), the controller (abstract data layer), the
palm camera's feature extractor and the upper system's erroneous poses, in one ``Diagram``.

The upper system gives the pick pose (the part's pose on the conveyor) and the place pose (the
part's seat in the fixture's guide) with errors; the controller never sees the truth. The cycle
ends when the task's last phase ends (release done), fails or times out; the part is then left to
settle and scored against its true seat (``scoring.py``).

Faults (issue 5, ``config/faults.py``): the scenario's ``faults`` and the spec's. Scene faults
change the true world only (the given poses come from the world without them); signal faults
insert a ``fault_injector`` between the controller and the station (without faults the diagram
is exactly as before). A failed trial's ``failure_reason`` names the detection and the phase
(``goal_judgement.describe_failure``), e.g. "part lost in phase lift_large_cup (vacuum lost)".
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.common.value import Value
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource, VectorLogSink

from drake_kitting.config.faults import SCENE_FAULTS, FaultSpec, validate_faults
from drake_kitting.config.params import HandlingRules, ParamsOverlay
from drake_kitting.config.part import (
    SUCTION_METHODS,
    PartSpec,
    bounding_box,
    grasp_pose_in_part,
    load_part,
    pinched_face_bottom,
)
from drake_kitting.config.phases import (
    Task,
    corner_slide,
    load_phase_library,
    load_task,
    task_library_path,
)
from drake_kitting.config.scenario import PartPlacement, Scenario, load_scenario, pose6
from drake_kitting.controller.diagram import (
    RAW_INPUTS,
    RAW_OUTPUTS,
    build_controller,
    connect_depth,
    connect_to_station,
)
from drake_kitting.controller.goal_judgement import describe_failure
from drake_kitting.controller.handling import (
    LOW_PLACE_DESCENT,
    LOW_PLACE_TASK,
    RISEN_SLIDE_AFTER,
    RISEN_SLIDE_RISE,
    RULES,
    UPRIGHT_DESCENT,
    corner_push_scale,
    hold_acceleration,
    lift_brake_scale,
    pinch_3_place_task,
    pinch_across_seat_y,
    squeeze_scale,
    upright_pads,
)
from drake_kitting.controller.parameters import DONE, FAILED, REASON_NAMES, RUNNING
from drake_kitting.kitting.mark_view import MarkView, mark_view, with_mark_view
from drake_kitting.kitting.part_family import pinch_contact_flex
from drake_kitting.kitting.scoring import (
    ANGLE_TOLERANCE_DEG,
    POSITION_TOLERANCE_MM,
    perturb,
    placement_error,
    round_about_z,
    true_seat_pose,
)
from drake_kitting.kitting.teach import feature_spec, optical_centre, teach_feature
from drake_kitting.paths import task_file
from drake_kitting.robot import hand_geometry as hg
from drake_kitting.station.build import make_station
from drake_kitting.station.camera import camera_info
from drake_kitting.station.faults import FaultInjector, apply_scene_faults
from drake_kitting.station.fixture import guide_wall_height
from drake_kitting.station.vision import (
    CAMERA_FEATURES_SIZE,
    CameraFeatureExtractor,
    FeatureSpec,
    wrap_half_pi,
)

#: Signals logged for the plots (controller outputs), and the logging period [s].
LOGGED = ("delta_x", "f_hnd", "f_fng", "delta_f_fng", "v_arm_norm", "qdot_act_norm", "phase_id")
LOG_PERIOD = 0.004
#: After the task ends the part is left this long to settle before it is scored [s].
SETTLE_TIME = 0.3


def task_path(grasp_method: str) -> Path:
    """The shared task file of a grasp method: ``phases/tasks/<grasp_method>.yaml``."""
    return task_file(grasp_method)


def part_task_path(part: PartSpec) -> Path:
    """The task file that kits ``part``: its ``task``, else its grasp method's (for a 3-finger
    pinch, the place rule's choice from its pinched faces and the guide's walls)."""
    if part.task:
        return task_path(part.task)
    if part.grasp_method == "pinch_3":
        return task_path(pinch_3_place_task(pinched_face_bottom(part), guide_wall_height()))
    return task_path(part.grasp_method)


def pinch_3_contact_flex(part: PartSpec, task: Task, rules: HandlingRules = RULES) -> float | None:
    """The fingers' flex [rad] where a 3-finger pinch's pads, pushed in by ``task``'s squeeze
    times the part's (the squeeze rule's), meet faces ``grasp_width`` apart; None without one."""
    if part.grasp_method != "pinch_3" or not part.grasp_width:
        return None
    return pinch_contact_flex("pinch_3", part.grasp_width * 1e3, grip_scale(task, part, rules))


@dataclass
class TrialSpec:
    """What one trial is: the part, the errors of the given poses, the seed, the world."""

    part: str = "resin_case_10cm"
    seed: int = 0
    #: Given minus true pose errors: [x, y, z mm, roll, pitch, yaw deg].
    pick_error: list[float] = field(default_factory=lambda: [0.0] * 6)
    place_error: list[float] = field(default_factory=lambda: [0.0] * 6)
    #: The true world (default ``scenarios/default.yaml`` with the part put on the belt).
    scenario: Scenario | None = None
    #: Task file (default: the part's grasp method's task).
    task: str | None = None
    #: Simulated time limit of the whole cycle [s] (each phase also has its own timeout).
    time_limit: float = 10.0
    #: Build the palm camera (False: no renderer; vision phases then see "no feature").
    camera: bool = True
    #: Injected faults, besides the scenario's (``config/faults.py``).
    faults: list[FaultSpec] = field(default_factory=list)
    #: Give the place pose touched up by the part's taught place residual (False: as the
    #: upper system believes it; the place teach itself, ``kitting/teach_place.py``).
    place_touch_up: bool = True
    #: New values for some phases' parameters (``config/params.py``; e.g. ``tune``'s output),
    #: applied to the task before the handling rules.
    params: ParamsOverlay | None = None


@dataclass
class TrialRecord:
    """A trial's result: the JSON record of issue 4."""

    part: str
    grasp_method: str
    trial: int
    seed: int
    success: bool
    failure_reason: str | None
    cycle_time_s: float | None
    place_error_mm: float | None
    place_angle_error_deg: float | None
    phases: list[dict]
    #: The phase the task failed in, and when [s] (None: it did not fail).
    failure_phase: str | None = None
    failure_time_s: float | None = None
    #: The injected faults: their fields and ``triggered_at_s`` (None: never triggered).
    faults: list[dict] = field(default_factory=list)
    wall_time_s: float = 0.0

    def as_json(self) -> dict:
        d = dataclasses.asdict(self)
        d.pop("wall_time_s")
        return d


@dataclass
class Trial:
    """A built trial: diagram, simulator and handles, before or after running."""

    spec: TrialSpec
    part: PartSpec
    scenario: Scenario
    station: object
    controller: object
    diagram: object
    simulator: Simulator
    logs: dict
    given_pick: RigidTransform
    given_place: RigidTransform
    #: The signal faults' injector (None without signal faults), and every fault of the trial.
    injector: object = None
    faults: list = field(default_factory=list)

    @property
    def context(self):
        return self.simulator.get_context()

    def log(self, name):
        return self.logs[name].FindLog(self.context)


def _scenario_for(spec: TrialSpec, part: PartSpec) -> Scenario:
    s = spec.scenario or load_scenario()
    placement = s.parts[0] if s.parts and s.parts[0].part == spec.part else PartPlacement()
    placement = PartPlacement(part=spec.part, pose=list(placement.pose))
    return s.replace(parts=[placement], seed=spec.seed)


def _true_mark_pose(station) -> RigidTransform:
    """The place fixture's ``guide_mark`` frame in world (truth; used to derive the given one)."""
    plant = station.plant
    frame = plant.GetFrameByName("guide_mark", plant.GetModelInstanceByName("place_fixture"))
    return plant.CalcRelativeTransform(plant.CreateDefaultContext(), plant.world_frame(), frame)


def _mark_bar(station) -> tuple[float, float, float]:
    """The guide mark's bar, read from the fixture model (``guide_mark_visual`` in
    ``models/scene/place_fixture.sdf``): its turn about the mark frame's vertical [rad] and its
    length and width [m]."""
    plant = station.plant
    frame = plant.GetFrameByName("guide_mark", plant.GetModelInstanceByName("place_fixture"))
    inspector = station.scene_graph.model_inspector()
    for geometry in plant.GetVisualGeometriesForBody(frame.body()):
        if inspector.GetName(geometry).endswith("guide_mark_visual"):
            # Both posed in the body frame (a body's geometry is registered to it).
            X_MV = frame.GetFixedPoseInBodyFrame().inverse() @ inspector.GetPoseInFrame(geometry)
            R = X_MV.rotation().matrix()
            box = inspector.GetShape(geometry)
            return math.atan2(R[1, 0], R[0, 0]), box.width(), box.depth()
    raise RuntimeError("the place fixture's guide_mark body has no guide_mark_visual")


def _mark_bar_yaw(station) -> float:
    """The guide mark's bar turn about the mark frame's vertical [rad] (:func:`_mark_bar`)."""
    return _mark_bar(station)[0]


def _first_phase(task, reference: str):
    """The task's first phase with this ``reference``, or None."""
    return next((phase for _, phase in task.phases if phase.reference == reference), None)


def _mark_view_yaw(task, part: PartSpec) -> float:
    """The camera's turn about the mark's vertical in the task's mark phases [rad]: the part's
    grasp yaw (``mark_grasp_yaw``) plus the offset's yaw (its rpy is Rz(yaw) Ry(pitch) Rx(roll),
    so with no pitch the yaw is a turn about the mark's vertical, after turning over by roll)."""
    phase = _first_phase(task, "mark")
    if phase is None:
        return 0.0
    base = math.radians(part.grasp_yaw_deg) if phase.mark_grasp_yaw else 0.0
    return base + math.radians(phase.offset[5])


#: The guide mark is the image's darkest thing (a black bar on a white patch; the pads and
#: fingers are grey): a pixel is the mark's at or below this luma (0..255).
MARK_LUMA_TOLERANCE = 60.0
#: The mark is the dark blob whose major axis lies within this of the bar's expected angle
#: [rad] (0.2: 11°; the given place yaw error of Experiment 2 is 1.5°).
MARK_YAW_WINDOW = 0.2
#: The mark's pixel area is looked for within these factors of its area as seen from the task's
#: mark view (a dark pad or finger in the image is larger, a speck smaller).
MARK_AREA_FACTORS = (0.5, 2.0)
#: The fixture's top is fitted to the pixels within this of the mark's depth [m]
#: (``FeatureSpec.plane_gate_m``): the given heights' error (±3 mm) would not move it out.
MARK_PLANE_GATE = 0.004


def _mark_area_px(task, camera, area: float) -> tuple[float, float]:
    """[min, max] pixel area of the guide mark seen from the task's ``mark`` phase (its offset's
    stand-off) by the (true) camera; the default range [20, 5000] if the task has none.
    Measured: the 2-finger pinch looks at the mark from 130 mm with its dark cups in view; the
    largest dark blob within [20, 5000] px was a cup (du +23 px, yaw -90°), not the bar (about
    210 px, 55 px left of the centre)."""
    phase = _first_phase(task, "mark")
    if phase is None:
        return 20.0, 5000.0
    height = float(np.linalg.norm(phase.offset[0:3]))
    area = area * (camera_info(camera).focal_x() / height) ** 2
    return MARK_AREA_FACTORS[0] * area, MARK_AREA_FACTORS[1] * area


def _pick_view_height(task) -> float | None:
    """The camera's stand-off in the task's first ``pick_view`` phase [m], or None."""
    phase = _first_phase(task, "pick_view")
    return None if phase is None else float(np.linalg.norm(phase.offset[0:3]))


def _pick_view_yaw(task) -> float:
    """The camera's turn about its optical axis in the task's first ``pick_view`` phase (its
    offset's yaw) [rad], or 0."""
    phase = _first_phase(task, "pick_view")
    return 0.0 if phase is None else math.radians(phase.offset[5])


def place_touch_up(part: PartSpec) -> RigidTransform:
    """X_SS': the seat frame's touch-up by the part's taught place residual R (``place_residual``,
    ``place_residual_yaw_deg``): R⁻¹, so that a part that lands at S' ∘ R is at S."""
    x, y = (float(v) for v in part.place_residual)
    R = RotationMatrix.MakeZRotation(math.radians(part.place_residual_yaw_deg))
    return RigidTransform(R, [x, y, 0.0]).inverse()


def grip_scale(task, part: PartSpec, rules: HandlingRules = RULES) -> float:
    """The multiple of the task's squeeze that kits ``part``: its file's ``grip_scale`` if it
    gives one (a user's override), else the squeeze rule from its mass and friction."""
    if part.grip_scale is not None:
        return part.grip_scale
    torsion = pad_torsion(part) if part.grasp_method == "pinch_2" else None
    return squeeze_scale(task, part.mass, part.contact.mu_dynamic, rules, torsion)


def pad_torsion(part: PartSpec) -> tuple[float, float, float]:
    """(d_h, d_v, r_p) [m] of a part held by two facing pads (the squeeze rule's torsion term,
    ``controller/handling.py``): its centre of mass along the pinched faces and below the
    grasp point, and the pads' patch radius, the pad's own or less where the grasp point lies
    nearer a face's top or bottom edge."""
    r = np.asarray(part.com, dtype=float) - np.asarray(part.grasp_point, dtype=float)
    yaw = math.radians(part.grasp_yaw_deg)
    d_h = float(-math.sin(yaw) * r[0] + math.cos(yaw) * r[1])  # along y_G, the faces' length
    top = float(bounding_box(part)[1][2])
    bottom = pinched_face_bottom(part)
    z = float(part.grasp_point[2])
    r_p = min(hg.CUP_RADIUS[0], top - z, z - (bottom if bottom is not None else 0.0))
    return d_h, float(-r[2]), max(r_p, 0.0)


def round_footprint(part: PartSpec) -> bool:
    """Whether the part's collision geometry is one upright cylinder (its footprint a disc):
    the corner-push rule's datum (``controller/handling.py``)."""
    solid = [g for g in part.geometry if g.collision]
    if len(solid) != 1 or solid[0].shape != "cylinder":
        return False
    roll, pitch = solid[0].pose[3:5]
    return abs(roll) < 1e-9 and abs(pitch) < 1e-9


def rule_phases(task: Task) -> tuple[str, ...]:
    """The library phases that the handling rules may insert into ``task`` (for some part):
    the risen-slide rule's, into a task with a suction slide into the guide's corner; the
    upright-descent rule's, into the low 3-finger place (``controller/handling.py``)."""
    names: tuple[str, ...] = ()
    if any(corner_slide(p) for _, p in task.phases):
        names += (RISEN_SLIDE_RISE, *RISEN_SLIDE_AFTER)
    if task.name == LOW_PLACE_TASK:
        names += (UPRIGHT_DESCENT,)
    return names


def tip_ratio(part: PartSpec) -> float:
    """μ_s h_p / a: how readily the part tips over a bottom edge when pushed at its grasp point
    along the floor (``controller/handling.py``, the risen-slide rule): μ_s its static friction,
    h_p the grasp point's height over its bottom, a its centre of mass's distance to the nearer
    of its -x and -y bottom edges (the guide's walls are -x and -y of the seat)."""
    lo, _ = bounding_box(part)
    a = min(part.com[0] - lo[0], part.com[1] - lo[1])
    return float(part.contact.mu_static * (part.grasp_point[2] - lo[2]) / max(a, 1e-6))


def risen_slide_for(part: PartSpec, rules: HandlingRules = RULES) -> bool:
    """Whether the risen-slide rule applies to a suction part: a round footprint, or a tipping
    ratio (:func:`tip_ratio`) of at least ``rules.risen_tip_ratio``."""
    return round_footprint(part) or tip_ratio(part) >= rules.risen_tip_ratio


def hold_acceleration_for(part: PartSpec, rules: HandlingRules = RULES) -> float:
    """The acceleration rule (``controller/handling.py``) for a suction part: its centre of mass
    below the lip and off the cup's axis, from its file's grasp point and mass properties."""
    com = np.asarray(part.com, dtype=float)
    g = np.asarray(part.grasp_point, dtype=float)
    cup = 0 if part.grasp_method == "large_suction" else 1
    below = float(g[2] - com[2])
    offset = float(np.hypot(*(g[0:2] - com[0:2])))
    return hold_acceleration(part.mass, below, offset, part.contact.mu_dynamic, cup, rules)


def corner_push_scales_for(
    part: PartSpec, task: Task, rules: HandlingRules = RULES
) -> tuple[float, float]:
    """The push rule (``controller/handling.py``) for a large-suction part, per axis of the
    task's corner slide (x, y): its centre of mass's distance to its face on that axis's wall,
    pushed at its grasp point's height into the guide's walls (the part seated: its frame is the
    seat's), against the library's push on that axis (F_ref on the firm axis, F_ref times the
    ratio of the stops on the other), no axis's gain then above S_PUSH times the firm axis's.
    (1, 1) for a task without a corner slide, a part of
    another grasp method (the small cup's slide is tuned on its own part, the rule is not
    measured on it) or a round part (the corner-push rule pushes it along the corner's
    diagonal; stiffer on one axis, the push turns onto the other wall: seed 15000's 32 g
    cylinder stalled 2.6 mm short)."""
    stops = task.corner_push_stops()
    if stops is None or part.grasp_method != "large_suction" or round_footprint(part):
        return 1.0, 1.0
    stop, signs, gains = stops
    firm = task.corner_push_axis()[0]
    lo, hi = bounding_box(part)
    push_height = float(part.grasp_point[2])
    scales = []
    for i in (0, 1):
        com = float(part.com[i])
        lever = com - float(lo[i]) if signs[i] < 0.0 else float(hi[i]) - com
        reference = rules.push_tip_force * stop[i] / stop[firm]
        s = corner_push_scale(part.mass, lever, push_height, guide_wall_height(), rules, reference)
        # No axis's gain above the firm axis's largest (S_PUSH bounds the loop's gain).
        scales.append(min(s, rules.push_max_scale * gains[firm] / gains[i]) if gains[i] else s)
    return scales[0], scales[1]


def upright_descent_for(part: PartSpec, task: Task, rules: HandlingRules = RULES) -> Task:
    """The upright-descent rule (``controller/handling.py``) for a 3-finger part placed low:
    ``task`` with its descent swapped for its library's upright one where the pads, pushed in
    by the task's squeeze times the part's, meet the faces more upright than at φ_ref."""
    if not upright_pads(pinch_3_contact_flex(part, task, rules), rules):
        return task
    library = load_phase_library(task_library_path(task.file))
    return task.with_phase_swapped(LOW_PLACE_DESCENT, UPRIGHT_DESCENT, library)


def lift_brake_scale_for(part: PartSpec, task: Task, rules: HandlingRules = RULES) -> float:
    """The lift-brake rule (``controller/handling.py``) for a 3-finger part placed low: from the
    fingers' flex where their pads, pushed in by the task's squeeze times the part's (the squeeze
    rule's), meet faces ``grasp_width`` apart; 1 for a part of another grasp method."""
    flex = pinch_3_contact_flex(part, task, rules)
    return 1.0 if flex is None else lift_brake_scale(flex, rules)


@dataclass
class TrialInputs:
    """A trial's inputs, loaded and checked once (:func:`resolve`): what :func:`build_trial`
    builds from, with nothing left to read or check."""

    spec: TrialSpec
    part: PartSpec
    #: The part's task, its holding phases adapted by the handling rules (``handling.py``).
    task: Task
    #: The world as the upper system believes it: the given poses come from it.
    scenario: Scenario
    #: The true world: ``scenario`` with the scene faults in it.
    truth: Scenario
    #: Every fault of the trial (the scenario's, then the spec's), checked against the task.
    faults: list[FaultSpec]


def resolve(
    spec: TrialSpec,
    part: PartSpec | None = None,
    task: Task | None = None,
    scenario_file: str = "<scenario>",
    faults_source: tuple[str, str] = ("<trial spec>", "faults"),
) -> TrialInputs:
    """Load and check everything a trial needs, before anything is built or simulated: the part
    (or ``part``, already loaded), its task (or ``task``), the world and the faults (each
    ``on_phase`` against the task). Every problem is an InputError naming the file and the
    field; ``scenario_file`` and ``faults_source`` (file, field) name where the scenario's and
    the spec's faults came from."""
    part = part or load_part(spec.part)
    rules = RULES if spec.params is None else spec.params.rules
    task = task or load_task(spec.task or part_task_path(part))
    if part.grasp_method == "pinch_3" and task.name == LOW_PLACE_TASK:
        # The upright-descent rule, which picks a phase: before the overlay, so that an
        # overlay's values for the swapped-in phase apply to it (handling.py).
        task = upright_descent_for(part, task, rules)
    risen = part.grasp_method in SUCTION_METHODS and risen_slide_for(part, rules)
    if risen:
        # The risen-slide rule's phases: before the overlay, so that its values for them apply
        # (handling.py); the slides are risen after it, on the overlay's values.
        library = load_phase_library(task_library_path(task.file))
        task = task.with_risen_slide_phases(RISEN_SLIDE_RISE, RISEN_SLIDE_AFTER, library)
    scenario = _scenario_for(spec, part)
    if spec.params is not None:
        task = spec.params.apply(task)
    if part.grasp_method == "pinch_3" and task.name == LOW_PLACE_TASK:
        # The lift-brake rule, from the flex at the task's squeeze times the part's: before the
        # squeeze is scaled into the task (handling.py).
        task = task.with_lift_brake_scale(lift_brake_scale_for(part, task, rules))
    # Eq. (5)'s metres per pixel from the nominal camera (a calibration error, the camera's
    # focal_scale, is the truth's: the controller does not know it).
    task = task.with_view_pixel_scale(scenario.camera.nominal_focal_px())
    task = task.with_grip_scale(grip_scale(task, part, rules))
    if part.grasp_method in SUCTION_METHODS:
        task = task.with_hold_acceleration(hold_acceleration_for(part, rules))
        if risen:  # the risen-slide rule (handling.py)
            task = task.with_slides_risen(RISEN_SLIDE_RISE)
        if round_footprint(part):  # the corner-push rule's diagonal (handling.py)
            task = task.with_diagonal_corner_push()
        task = task.with_corner_push_scales(corner_push_scales_for(part, task, rules))
    if part.grasp_method == "pinch_3" and pinch_across_seat_y(part.grasp_yaw_deg):
        task = task.with_pinch_axis_along_y()
    names = task.phase_names
    faults = validate_faults(scenario.faults, scenario_file, "faults", names) + validate_faults(
        spec.faults, *faults_source, names
    )
    truth = scenario
    if any(f.kind in SCENE_FAULTS for f in faults):
        truth = apply_scene_faults(scenario, faults, true_seat_pose)
    return TrialInputs(spec, part, task, scenario, truth, faults)


def build_trial(spec: TrialSpec | TrialInputs, meshcat=None) -> Trial:
    """Build the diagram of one trial from its inputs (a TrialSpec is resolved first, so every
    input file is checked before anything is simulated)."""
    inputs = spec if isinstance(spec, TrialInputs) else resolve(spec)
    spec, part = inputs.spec, inputs.part
    station = make_station(inputs.truth, meshcat=meshcat, camera=spec.camera)
    builder = DiagramBuilder()
    builder.AddSystem(station.diagram)
    bar = _mark_bar(station)
    task, shift = inputs.task, MarkView()
    if spec.camera:
        task, shift = _see_mark_past_part(inputs, bar)
    controller = build_controller(builder, task, initial_finger_position=None)
    injector = _add_fault_injector(builder, inputs, controller)
    X_PF = grasp_pose_in_part(part)
    if spec.camera:
        X_PF = _add_camera_features(
            builder, inputs, task, station, controller, injector, bar, shift
        )
    else:
        _connect(builder, controller, station.diagram, None, injector)
        blind = builder.AddSystem(ConstantVectorSource(np.zeros(CAMERA_FEATURES_SIZE)))
        blind.set_name("no_camera")
        builder.Connect(blind.get_output_port(), controller.diagram.GetInputPort("camera_features"))
    given_pick, given_place = _add_upper_system(builder, inputs, station, controller, X_PF)
    logs = _add_logs(builder, controller)
    diagram = builder.Build()
    diagram.set_name("kitting_cell")
    simulator = Simulator(diagram)
    station.attach(simulator)
    return Trial(
        spec,
        part,
        inputs.truth,
        station,
        controller,
        diagram,
        simulator,
        logs,
        given_pick,
        given_place,
        injector,
        inputs.faults,
    )


def _see_mark_past_part(inputs: TrialInputs, bar) -> tuple[Task, MarkView]:
    """The task with its mark view moved where the held part does not hide the mark
    (``mark_view.py``), and the shift."""
    camera = inputs.scenario.camera
    _, length, width = bar
    focal = camera_info(camera).focal_x()
    size = (camera.width, camera.height)
    shift = mark_view(inputs.task, inputs.part, focal, size, 0.5 * math.hypot(length, width))
    return with_mark_view(inputs.task, shift), shift


def _add_fault_injector(builder, inputs: TrialInputs, controller):
    """The signal faults' injector between controller and station (None without signal
    faults: the diagram is then exactly as without faults)."""
    signal_faults = [f for f in inputs.faults if f.kind not in SCENE_FAULTS]
    if not signal_faults:
        return None
    camera, spec = inputs.scenario.camera, inputs.spec
    kinds = {f.kind for f in signal_faults}
    size = (camera.width, camera.height)
    injector = builder.AddSystem(
        FaultInjector(
            signal_faults,
            inputs.task.phase_names,
            controller.config.control_period,
            camera_image_size=size if spec.camera and "camera_blackout" in kinds else None,
            camera_features=spec.camera and "no_feature" in kinds,
        )
    )
    injector.set_name("fault_injector")
    return injector


def _add_camera_features(builder, inputs, task, station, controller, injector, bar, shift):
    """The palm camera's feature extractor (the guide mark and the part's taught feature),
    wired; returns X_PF, the part's taught feature frame (``kitting/teach.py``)."""
    part, camera = inputs.part, inputs.scenario.camera
    bar_yaw, bar_length, bar_width = bar
    # The part's taught feature, at the height of the task's view phase.
    X_PF = grasp_pose_in_part(part)
    part_feature = feature_spec(part)
    view = _pick_view_height(task)
    if view is not None:
        taught = teach_feature(part, camera, height=view, view_yaw=_pick_view_yaw(task))
        X_PF = taught.X_PF
        part_feature.reference_yaw = taught.yaw
    centre = list(optical_centre(camera))
    focal = camera_info(camera).focal_x()
    # The guide mark: a black bar turned by β from the mark frame's x (the fixture's model).
    # Seen by a camera turned by ψ about the mark's vertical and looking down (R_M Rz(ψ) Rx(π)),
    # the bar lies at image angle ψ − β: ψ = the grasp yaw where the task's mark phases view it
    # turned (``mark_grasp_yaw``) plus the phase offset's yaw.
    mark_lo, mark_hi = _mark_area_px(task, camera, bar_length * bar_width)
    mark = FeatureSpec(
        kind="dark_blob",
        tolerance=MARK_LUMA_TOLERANCE,
        min_area_px=mark_lo,
        max_area_px=mark_hi,
        reference_px=centre,
        # Beside the held part's silhouette where it would hide the mark (mark_view.py), in
        # the mark's own size as seen (focal length and depth errors cancel).
        reference_shift_px=[shift.du, shift.dv] if shift.depth else [],
        reference_size_px=math.sqrt(bar_length * bar_width) * focal / shift.depth
        if shift.depth
        else 0.0,
        reference_yaw=wrap_half_pi(_mark_view_yaw(task, part) - bar_yaw),
        # The bar, not another dark blob of its size (a hollow part's shadowed inside): seen
        # within the given pose's yaw error and the view's, far inside this.
        max_yaw_error=MARK_YAW_WINDOW,
        # The fixture's top around the mark, for phases with height_from_camera: the held part
        # and the fingers are 15+ mm nearer, the guide's walls 6 mm up.
        plane_gate_m=MARK_PLANE_GATE,
    )
    part_feature.reference_px = centre
    # Selected by camera_enable: 1 the guide mark, 2 the part (phases.CAMERA_FEATURES).
    features = builder.AddSystem(
        CameraFeatureExtractor(
            [mark, part_feature],
            rate_hz=camera.rate_hz,
            focal_px=camera.nominal_focal_px(),
            centre_px=optical_centre(camera),
        )
    )
    features.set_name("camera_feature_extractor")
    _connect(builder, controller, station.diagram, features, injector)
    return X_PF


def _add_upper_system(builder, inputs: TrialInputs, station, controller, X_PF):
    """The upper system's given poses, wired to the controller: its beliefs of the world
    (``Scenario.believed``) with the trial's errors; returns the given pick and place poses."""
    spec, part, scenario = inputs.spec, inputs.part, inputs.scenario.believed()
    X_true_part = pose6(scenario.pick_surface_pose) @ pose6(scenario.parts[0].pose)
    given_pick = perturb(X_true_part, spec.pick_error)
    nominal_seat = true_seat_pose(scenario, part)
    given_place = perturb(nominal_seat, spec.place_error)
    # The mark is fixture data: given with the same error as the place pose (it is the same
    # fixture, believed at the same wrong pose).
    X_SM = true_seat_pose(inputs.scenario, part).inverse() @ _true_mark_pose(station)
    given_mark = given_place @ X_SM
    # The part's place teach (kitting/teach_place.py): the place pose shifted by the opposite of
    # where an error-free cycle leaves the part; the mark stays where the fixture data put it.
    X_place = given_place @ place_touch_up(part) if spec.place_touch_up else given_place
    c = controller.diagram
    for name, value in (
        ("pick_pose", given_pick),
        ("place_pose", X_place),
        ("grasp_point", grasp_pose_in_part(part)),
        ("mark_pose", given_mark),
        ("feature_point", X_PF),
    ):
        src = builder.AddSystem(ConstantValueSource(Value(value)))
        src.set_name(f"upper_system_{name}")
        builder.Connect(src.get_output_port(), c.GetInputPort(name))
    return given_pick, given_place


def _add_logs(builder, controller) -> dict:
    """A VectorLogSink per logged controller output (the plots')."""
    logs = {}
    c = controller.diagram
    for name in LOGGED:
        port = c.GetOutputPort(name)
        sink = builder.AddSystem(VectorLogSink(port.size(), LOG_PERIOD))
        sink.set_name(f"log_{name}")
        builder.Connect(port, sink.get_input_port())
        logs[name] = sink
    return logs


def _connect(builder, controller, station, features, injector) -> None:
    """``connect_to_station``, with the fault injector (if any) between controller and station
    (suction and finger commands), camera and feature extractor (image), extractor and
    controller (features)."""
    if injector is None:
        connect_to_station(builder, controller, station, features)
        return
    c = controller.diagram
    for name in RAW_INPUTS:
        builder.Connect(station.GetOutputPort(name), c.GetInputPort(name))
    builder.Connect(c.GetOutputPort("phase_id"), injector.GetInputPort("phase_id"))
    builder.Connect(
        station.GetOutputPort("finger_position"), injector.GetInputPort("finger_position")
    )

    def through(source, name, sink):
        """source → (injector ``name``_in → ``name``, if it has one) → sink."""
        if injector.HasInputPort(f"{name}_in"):
            builder.Connect(source, injector.GetInputPort(f"{name}_in"))
            source = injector.GetOutputPort(name)
        builder.Connect(source, sink)

    for name in RAW_OUTPUTS:
        if station.HasInputPort(name):
            through(c.GetOutputPort(name), name, station.GetInputPort(name))
    if features is not None:
        through(
            features.GetOutputPort("camera_features"),
            "camera_features",
            c.GetInputPort("camera_features"),
        )
        builder.Connect(c.GetOutputPort("camera_enable"), features.GetInputPort("enable"))
        if station.HasOutputPort("camera_image"):
            through(
                station.GetOutputPort("camera_image"),
                "camera_image",
                features.GetInputPort("color_image"),
            )
            connect_depth(builder, controller, station, features)


def run_trial(spec: TrialSpec, trial_index: int = 0, meshcat=None, trial: Trial | None = None):
    """Run one kitting cycle; returns ``(TrialRecord, Trial)``."""
    trial = trial or build_trial(spec, meshcat=meshcat)
    sim = trial.simulator
    ctx = sim.get_mutable_context()
    c = trial.controller
    sim.Initialize()
    t0 = time.perf_counter()
    status = RUNNING
    reason = "none"
    failure_phase = None
    step = 0.05
    while ctx.get_time() < spec.time_limit:
        sim.AdvanceTo(ctx.get_time() + step)
        st = np.asarray(c.output("status", ctx))
        status = int(st[0])
        if status != RUNNING:
            k = int(c.output("phase_id", ctx)[0])
            if status == FAILED:
                failure_phase = c.task.phase_names[k]
                params = c.phase_parameter_extractor.parameters(k)
                reason = describe_failure(int(st[1]), params)
            else:
                reason = REASON_NAMES.get(int(st[1]), str(int(st[1])))
            break
    end_time = float(c.output("task_end_time", ctx)[0])
    if status == RUNNING:
        failure_phase = c.task.phase_names[int(c.output("phase_id", ctx)[0])]
        status, reason = FAILED, f"time limit reached in phase {failure_phase}"
    triggered = [0.0 if f.kind in SCENE_FAULTS else None for f in trial.faults]
    if trial.injector is not None:
        times = iter(trial.injector.trigger_times(trial.injector.GetMyContextFromRoot(ctx)))
        triggered = [t if t is not None else next(times) for t in triggered]
    sim.AdvanceTo(ctx.get_time() + SETTLE_TIME)
    wall = time.perf_counter() - t0

    X_WP = trial.station.part_pose(ctx)
    X_WS = true_seat_pose(trial.scenario, trial.part)
    err_mm, err_deg = placement_error(X_WP, X_WS, round_about_z(trial.part))
    phases = c.phase_log(ctx)
    seated = err_mm <= POSITION_TOLERANCE_MM and err_deg <= ANGLE_TOLERANCE_DEG
    success = status == DONE and seated
    failure = None
    if status != DONE:
        failure = reason
    elif not seated:
        failure = f"not seated ({err_mm:.2f} mm, {err_deg:.2f} deg)"
    start = phases[0]["t_start"] if phases else 0.0
    record = TrialRecord(
        part=trial.part.name,
        grasp_method=trial.part.grasp_method,
        trial=trial_index,
        seed=spec.seed,
        success=bool(success),
        failure_reason=failure,
        cycle_time_s=(end_time - start) if end_time >= 0 else None,
        place_error_mm=err_mm,
        place_angle_error_deg=err_deg,
        phases=phases,
        failure_phase=failure_phase if status == FAILED else None,
        failure_time_s=(end_time if end_time >= 0 else float(ctx.get_time()))
        if status == FAILED
        else None,
        faults=[
            {**f.as_json(), "triggered_at_s": t}
            for f, t in zip(trial.faults, triggered, strict=True)
        ],
        wall_time_s=wall,
    )
    return record, trial
