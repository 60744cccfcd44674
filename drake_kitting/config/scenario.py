"""The station scenario: typed dataclasses loaded from YAML (the ``examples/hardware_sim`` pattern).

A scenario says what the world *truly* is — where the pick surface and the place fixture really
are (tilts included), which parts lie where — and how the raw-layer devices behave (suction, pad
sensors, camera, drivers). The controller never sees it; scoring does.

Poses are written ``[x, y, z, roll, pitch, yaw]`` in metres and degrees.
"""

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drake_kitting.config.faults import FaultSpec
from drake_kitting.config.loading import from_data, load_yaml_dataclass, num, vec
from drake_kitting.config.pose import pose6 as pose6  # re-exported: kitting reads it from here
from drake_kitting.paths import SCENARIOS_DIR

#: Home: palm 250 mm above the table between the pick and place areas, approach axis down.
UR5E_HOME = [2.872, -1.458, 2.008, -2.121, -1.571, -1.841]


@dataclass
class PartPlacement:
    """One part lying on the pick surface."""

    #: A part name from ``models/parts/`` or the path of a part file.
    part: str = "resin_case_10cm"
    #: Pose of the part frame in the pick-surface frame, [x, y, z, roll, pitch, yaw] (m, deg).
    pose: list[float] = vec(6)


@dataclass
class ArmConfig:
    """The arm driver: integrates joint-rate commands into PD targets within the limits."""

    initial_position: list[float] = vec(6, UR5E_HOME)
    #: Joint speed limits [rad/s] (UR5e: 180 °/s on every joint).
    velocity_limit: list[float] = vec(6, [np.pi] * 6, positive=True)
    #: Joint acceleration limits [rad/s²].
    acceleration_limit: list[float] = vec(6, [40.0] * 6, positive=True)


@dataclass
class HandConfig:
    """The hand driver: finger joint targets, rate-limited."""

    #: Per finger (spread, flex) [rad]; default: 120° layout, fingers straight down.
    initial_position: list[float] = vec(6)
    #: Finger joint speed limit [rad/s].
    velocity_limit: float = num(6.0, positive=True)


@dataclass
class SuctionConfig:
    """Suction cups: an ejector and valve per cup (after drake PR #19491's suction example)."""

    #: Vacuum level when sealed [kPa below atmosphere].
    vacuum_kpa: float = num(60.0, positive=True)
    #: First-order time constants of pressure build-up and venting [s].
    tau_build: float = num(0.030, positive=True)
    tau_vent: float = num(0.015, positive=True)
    #: Rim gap [m] at or below which a rim point counts as sealed.
    seal_gap: float = num(0.0005, positive=True)
    #: Rim gap [m] beyond which the cup exerts no force (the capture band).
    capture_gap: float = num(0.004, positive=True)
    #: Effective area / lip area (the lip's own width and the bellows reduce it).
    area_ratio: float = num(0.8, positive=True, max=1.0)
    #: Pressure sensor quantum [kPa].
    sensor_quantum_kpa: float = num(0.1, nonnegative=True)
    #: The sealed lip's hold (``station/seal_hold.py``): each of its six shear links' stiffness
    #: [N/m] (0: no hold, contact friction alone, ``scenarios/friction_only.yaml``),
    #: their damping as stiffness times this [s], and the lip's net shear at which it slips, as
    #: a multiple of μ N (μ the lip's and the part's friction, N the contact's normal force).
    hold_stiffness: float = num(10000.0, nonnegative=True)
    hold_damping_time: float = num(0.01, nonnegative=True)
    hold_friction: float = num(1.0, positive=True)
    #: While a cup holds, its lip's contact has no friction and the links alone are the lip's
    #: shear (true); or links and contact friction in parallel (false), where the two fight
    #: and the friction sits at its limit. Measured in session 16, not the default: held-out
    #: large-suction parts 17/30 against 18/30, placement errors larger (docs/design_notes.md).
    hold_replaces_friction: bool = False


@dataclass
class PadSensorConfig:
    """Capacitive pad deformation sensors: three readings per cup, imperfect on purpose."""

    #: Per cup scale factors of the push-in and tilt readings (1 = exact).
    push_scale: list[float] = vec(6, [1.0] * 6, positive=True)
    tilt_scale: list[float] = vec(6, [1.0] * 6, positive=True)
    #: White noise standard deviations [m], [rad].
    push_noise: float = num(2e-6, nonnegative=True)
    tilt_noise: float = num(2e-4, nonnegative=True)
    #: Quantisation steps [m], [rad] (0 = none).
    push_quantum: float = num(1e-6, nonnegative=True)
    tilt_quantum: float = num(1e-4, nonnegative=True)
    #: Latency [s], a whole number of sensor periods.
    latency: float = num(0.002, nonnegative=True)
    #: Sample period [s].
    period: float = num(0.001, positive=True)


@dataclass
class CameraConfig:
    """The palm RgbdSensor. It renders only while something enables it, at ``rate_hz``.

    ``fov_y_deg`` is the nominal (calibrated) camera's vertical field of view: the phases' K_cam
    derive from its focal length (:meth:`nominal_focal_px`). ``focal_scale`` is the true focal
    length / the nominal one, a calibration error (Monte Carlo's draw): the camera renders, and
    everything measured in its images is converted, with :meth:`true_fov_y_deg`.
    """

    width: int = 320
    height: int = 240
    fov_y_deg: float = num(75.0, positive=True, max=170.0)
    rate_hz: float = num(60.0, positive=True)
    near: float = num(0.005, positive=True)
    far: float = num(2.0, positive=True)
    #: True focal length / nominal: a calibration error (Monte Carlo's draw); 1: none.
    focal_scale: float = num(1.0, positive=True)

    def true_fov_y_deg(self) -> float:
        """The true camera's vertical field of view [deg]: the nominal one with its focal length
        times ``focal_scale``, fov_y = 2 atan(tan(fov_y / 2) / focal_scale)."""
        if self.focal_scale == 1.0:
            return self.fov_y_deg
        half = math.radians(self.fov_y_deg) / 2.0
        return math.degrees(2.0 * math.atan(math.tan(half) / self.focal_scale))

    def nominal_focal_px(self) -> float:
        """The nominal camera's focal length [px], (height / 2) / tan(fov_y / 2): that of Drake's
        ``CameraInfo(width, height, fov_y)`` (square pixels: focal_x = focal_y)."""
        return (self.height / 2) / math.tan(math.radians(self.fov_y_deg) / 2)


@dataclass
class Scenario:
    """Everything the station needs to build one world."""

    #: Discrete plant step [s] (SAP).
    time_step: float = num(0.001, positive=True, max=0.01)
    discrete_contact_approximation: str = field(
        default="sap", metadata={"choices": ("sap", "lagged", "similar", "tamsi")}
    )
    #: The plant's output ports sampled at each step (Drake's default; its update is then an
    #: unrestricted one, done before every other system's, which so read the state after the
    #: step) or live (False: no sample of the contact results is recorded each step, and every
    #: system reads the state before the step, one plant step later; the pad sensors' FIFO is
    #: shortened by that step so that their readings' latency stays what it was, ``build.py``).
    sampled_output_ports: bool = True
    #: Lock the hand's idle joints in the plant's context (``station/idle_lock.py``): the pad
    #: joints of every cup that touches nothing and the finger joints the driver is not moving.
    lock_idle_joints: bool = False
    #: True pose of the pick surface (conveyor top) frame in world.
    pick_surface_pose: list[float] = vec(6, [0.50, -0.25, 0.0, 0.0, 0.0, 0.0])
    #: True pose of the place fixture's seat corner in world (tilts included).
    fixture_pose: list[float] = vec(6, [0.45, 0.20, 0.0, 0.0, 0.0, 0.0])
    #: What the upper system believes of the two (None: the true poses). The given pick and place
    #: poses are its beliefs plus a trial's errors: a world truly tilted while the cell's data
    #: say flat (the paper's §4.2, ``scenarios/paper_tilted.yaml``).
    given_pick_surface_pose: list[float] | None = field(default=None, metadata={"shape": (6,)})
    given_fixture_pose: list[float] | None = field(default=None, metadata={"shape": (6,)})
    parts: list[PartPlacement] = field(default_factory=lambda: [PartPlacement()])
    arm: ArmConfig = field(default_factory=ArmConfig)
    hand: HandConfig = field(default_factory=HandConfig)
    suction: SuctionConfig = field(default_factory=SuctionConfig)
    pad_sensor: PadSensorConfig = field(default_factory=PadSensorConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    #: Seed of every random draw of the station (sensor noise).
    seed: int = 0
    #: Injected faults (``config/faults.py``; issue 5). Default: none.
    faults: list[FaultSpec] = field(default_factory=list)

    def believed(self) -> "Scenario":
        """The world as the upper system believes it: the given poses in place of the true."""
        return dataclasses.replace(
            self,
            pick_surface_pose=list(self.given_pick_surface_pose or self.pick_surface_pose),
            fixture_pose=list(self.given_fixture_pose or self.fixture_pose),
            given_pick_surface_pose=None,
            given_fixture_pose=None,
        )

    def replace(self, **changes) -> "Scenario":
        return dataclasses.replace(self, **changes)


def _validate(s: Scenario, file) -> Scenario:
    from drake_kitting.config.part import load_part
    from drake_kitting.errors import InputError

    if s.camera.width <= 0 or s.camera.height <= 0:
        raise InputError(file, "camera.width", "image size must be positive")
    if s.camera.far <= s.camera.near:
        raise InputError(file, "camera.far", "must be greater than camera.near")
    if s.suction.capture_gap <= s.suction.seal_gap:
        raise InputError(file, "suction.capture_gap", "must be greater than suction.seal_gap")
    ticks = s.pad_sensor.latency / s.pad_sensor.period
    if abs(ticks - round(ticks)) > 1e-6:
        raise InputError(file, "pad_sensor.latency", "must be a whole number of periods")
    for k, p in enumerate(s.parts):
        try:
            load_part(p.part)
        except InputError as e:
            if e.file == "<input>":
                raise InputError(file, f"parts[{k}].part", e.message) from None
            raise
    return s


def load_scenario(path: str | Path | None = None) -> Scenario:
    """Load a scenario YAML file (default: ``scenarios/default.yaml``), validated."""
    path = Path(path) if path is not None else SCENARIOS_DIR / "default.yaml"
    return _validate(load_yaml_dataclass(path, Scenario), path)


def scenario_from_dict(data: dict, file: str = "<scenario>") -> Scenario:
    """Build a validated scenario from a plain dict (as if it had been read from YAML)."""
    return _validate(from_data(data, Scenario, file), file)
