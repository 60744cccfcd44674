"""System-level checks of the station (issue 2): measured physics, not mocks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator

from drake_kitting.bench.rig import DOWN, SUCTION_FINGERS, build_rig
from drake_kitting.config.part import load_part
from drake_kitting.config.scenario import (
    PartPlacement,
    load_scenario,
    pose6,
    scenario_from_dict,
)
from drake_kitting.errors import InputError
from drake_kitting.robot import hand_geometry as hg
from drake_kitting.station.build import fix_default_inputs, make_station
from drake_kitting.station.idle_lock import DECISION_PERIOD

F3_LARGE = hg.cup_names().index("finger_3_cup_large")
F3_SMALL = hg.cup_names().index("finger_3_cup_small")


def _valve(k):
    v = np.zeros(6)
    v[k] = 1.0
    return v


def _scenario(part="resin_case_10cm", **changes):
    s = load_scenario()
    s = s.replace(parts=[PartPlacement(part=part, pose=[0.0] * 6)], **changes)
    return s


def _grasp_world(s, part):
    spec = load_part(part)
    return pose6(s.pick_surface_pose).multiply(np.asarray(spec.grasp_point)), spec


def _monitor(rig, frame):
    """Record (t, part position, lip position, part rotation) at every step."""
    log = []

    def record(context):
        X = rig.part_pose()
        log.append(
            (
                context.get_time(),
                X.translation().copy(),
                rig.frame_pose(frame).translation().copy(),
                X.rotation().matrix().copy(),
            )
        )

    rig.station.attach(rig.simulator, lambda c: (record(c), None)[1])
    return log


def test_large_cup_lifts_holds_1g_and_releases_the_case():
    s = _scenario("resin_case_10cm")
    grasp, _ = _grasp_world(s, "resin_case_10cm")
    lift, side = 0.10, 0.10
    # Lateral move: one rest-to-rest cubic of 0.10 m in T s; peak acceleration 6 d / T² ≈ 1 g.
    T = math.sqrt(6 * side / 9.81)
    times = [0.0, 0.4, 0.7, 1.2, 1.4, 1.4 + T, 2.3]
    up = grasp + [0, 0, lift]
    positions = [
        grasp + [0, 0, 0.008],
        grasp - [0, 0, 0.002],
        grasp - [0, 0, 0.002],
        up,
        up,
        up + [0, side, 0],
        up + [0, side, 0],
    ]
    t_off = 2.0
    frame = "finger_3_cup_large_lip"
    rig = build_rig(
        s,
        frame,
        times,
        positions,
        suction=((0.0, np.zeros(6)), (0.35, _valve(F3_LARGE)), (t_off, np.zeros(6))),
    )
    log = _monitor(rig, frame)
    z0 = rig.part_pose().translation()[2]
    rig.advance(1.35)
    assert rig.part_pose().translation()[2] - z0 > lift - 0.01, "the cup did not lift the case"
    p_held = [rec for rec in log if abs(rec[0] - 1.35) < 1e-6][0]
    offset_held = p_held[1] - p_held[2]
    rig.advance(t_off)
    # Through the lateral move the case stays on the cup.
    during = [rec for rec in log if 1.35 <= rec[0] <= t_off]
    slip = max(np.linalg.norm((r[1] - r[2]) - offset_held) for r in during)
    # 5 mm: the pads' give under 1 g moves it 1.5 mm here; more is the case sliding on the lip.
    assert slip < 0.005, f"case moved {1000 * slip:.1f} mm on the cup under 1 g"
    assert rig.port("suction_pressure")[F3_LARGE] > 50.0  # sealed: the supply's 60 kPa here
    # The case really was accelerated at about 1 g (second difference of its position).
    t = np.array([r[0] for r in during])
    y = np.array([r[1][1] for r in during])
    dt = np.diff(t).mean()
    accel = np.abs(np.convolve(y, [1, -2, 1], "valid")) / dt**2
    accel = np.convolve(accel, np.ones(15) / 15, "valid")  # 15 ms moving average
    # 0.9 g: the 15 ms average rounds the 1 g peak down (to 9.4 m/s² here).
    assert accel.max() > 0.9 * 9.81, f"peak lateral acceleration only {accel.max():.1f} m/s²"
    # After the valve closes the cup lets go within 100 ms.
    rig.advance(t_off + 0.2)
    after = [r for r in log if r[0] > t_off]
    released = [r[0] for r in after if np.linalg.norm((r[1] - r[2]) - offset_held) > 0.002]
    assert released, "the case never left the cup"
    # 100 ms: the tasks' release phase (min_duration 0.1 s); 68 ms here.
    assert released[0] - t_off < 0.100, f"let go after {1000 * (released[0] - t_off):.0f} ms"


def test_cup_beyond_its_capture_band_exerts_no_force_and_within_it_does():
    s = _scenario("resin_case_10cm")
    grasp, _ = _grasp_world(s, "resin_case_10cm")
    frame = "finger_3_cup_large_lip"
    band = s.suction.capture_gap
    results = {}
    for gap in (band + 0.002, band - 0.0015):
        p = grasp + [0, 0, gap]
        rig = build_rig(s, frame, [0.0, 1.0], [p, p], suction=((0.0, _valve(F3_LARGE)),))
        z0 = rig.part_pose().translation()[2]
        rig.advance(0.4)
        results[gap] = (
            rig.part_pose().translation()[2] - z0,
            rig.port("suction_pressure")[F3_LARGE],
        )
    far, near = results[band + 0.002], results[band - 0.0015]
    # Far: the case only settles on the belt (-3 µm), no vacuum (0 kPa); near: the pull lifts
    # it to the cup (2.2 mm) and seals (60 kPa). The bounds sit well between the two.
    assert abs(far[0]) < 1e-5 and far[1] < 0.05, f"force beyond the capture band: {far}"
    assert near[0] > 0.001 and near[1] > 5.0, f"no pull within the capture band: {near}"


@pytest.mark.slow
def test_small_cup_holds_off_centre_part_and_settles(record_property):
    part = "resin_part_1cm"
    s = _scenario(part)
    grasp, spec = _grasp_world(s, part)
    com = np.asarray(spec.com if spec.com is not None else [0, 0, 0])
    assert abs(spec.grasp_point[0] - com[0]) > 0.005, "the part's suction spot is not off its COM"
    frame = "finger_3_cup_small_lip"
    up = grasp + [0, 0, 0.05]
    rig = build_rig(
        s,
        frame,
        [0.0, 0.4, 0.7, 1.1, 2.2],
        [grasp + [0, 0, 0.006], grasp - [0, 0, 0.0015], grasp - [0, 0, 0.0015], up, up],
        suction=((0.0, np.zeros(6)), (0.3, _valve(F3_SMALL))),
    )
    log = _monitor(rig, frame)
    rig.advance(2.2)
    assert rig.part_pose().translation()[2] > 0.04, "the small cup dropped the part"
    tilt = [math.degrees(math.acos(min(1.0, r[3][2, 2]))) for r in log if r[0] > 1.5]
    final = tilt[-1]
    record_property("settled_tilt_deg", float(final))
    print(f"1 cm part settles at {final:.2f} deg tilt on the small cup")
    assert max(tilt[-300:]) - min(tilt[-300:]) < 0.2, "the part is still swinging"  # 0.01° here
    # 5.6° here; past the pads' ±20° tilt range (TILT_LIMITS) only a part peeling off the lip.
    assert final < 30.0


def test_pad_push_in_grows_monotonically_with_force():
    s = _scenario("resin_case_10cm")
    # Press the tip-side cup on the bare belt, away from the part.
    surface = pose6(s.pick_surface_pose).multiply(np.array([0.0, 0.12, 0.0]))
    frame = "finger_3_cup_large_lip"
    depths = [0.0005, 0.001, 0.002, 0.003, 0.004]
    times, positions = [0.0, 0.3], [surface + [0, 0, 0.004], surface + [0, 0, 0.004]]
    for k, d in enumerate(depths):
        times += [0.5 + 0.5 * k, 0.8 + 0.5 * k]
        positions += [surface - [0, 0, d], surface - [0, 0, d]]
    rig = build_rig(s, frame, times, positions)
    plant = rig.station.plant
    cup_body = plant.GetBodyByName("finger_3_cup_large").index()
    push, force = [], []
    for k in range(len(depths)):
        rig.advance(0.8 + 0.5 * k)
        push.append(rig.port("pad_readings")[3 * F3_LARGE])
        cr = rig.port("contact_results")
        f = 0.0
        for i in range(cr.num_hydroelastic_contacts()):
            info = cr.hydroelastic_contact_info(i)
            f += abs(info.F_Ac_W().translational()[2])
        for i in range(cr.num_point_pair_contacts()):
            info = cr.point_pair_contact_info(i)
            if cup_body in (info.bodyA_index(), info.bodyB_index()):
                f += abs(info.contact_force()[2])
        force.append(f)
    print("force N", np.round(force, 3), "push-in mm", np.round(1000 * np.array(push), 3))
    assert all(np.diff(force) > 0), f"contact force not increasing: {force}"
    assert all(np.diff(push) > 0), f"push-in not increasing with force: {push}"
    assert push[0] > 0


@pytest.mark.parametrize("axis", ["roll", "pitch"])
def test_pad_tilt_on_a_1p5_degree_slope(axis):
    angle = 1.5
    pose = [
        0.50,
        -0.25,
        0.0,
        angle if axis == "roll" else 0.0,
        angle if axis == "pitch" else 0.0,
        0.0,
    ]
    s = _scenario("resin_case_10cm", pick_surface_pose=pose)
    X_WS = pose6(pose)
    surface = X_WS.multiply(np.array([0.0, 0.12, 0.0]))
    frame = "finger_3_cup_large_lip"
    rig = build_rig(
        s,
        frame,
        [0.0, 0.3, 0.8, 1.3],
        [
            surface + [0, 0, 0.004],
            surface + [0, 0, 0.004],
            surface - [0, 0, 0.003],
            surface - [0, 0, 0.003],
        ],
    )
    rig.advance(1.3)
    r = rig.port("pad_readings")[3 * F3_LARGE : 3 * F3_LARGE + 3]
    # Expected: the tilts that turn the undeflected lip normal onto the surface's inward normal.
    d = DOWN.inverse().multiply(-X_WS.rotation().col(2))
    expected = np.array([math.atan2(-d[1], d[2]), math.asin(d[0])])
    print(axis, "tilt readings (deg)", np.degrees(r[1:]), "expected", np.degrees(expected))
    big = int(np.argmax(np.abs(expected)))
    assert np.sign(r[1 + big]) == np.sign(expected[big])
    # 20 %: the pads read 12-16 % short of the 1.5° slope here (1.25° roll, 1.32° pitch), and
    # 6 % of it on the other axis.
    assert abs(r[1 + big] - expected[big]) < 0.2 * abs(expected[big])
    assert abs(r[2 - big]) < 0.2 * abs(expected[big])


def test_palm_camera_centroid_moves_as_intrinsics_predict():
    from drake_kitting.station.camera import camera_info
    from drake_kitting.station.vision import FeatureSpec, extract_features

    s = _scenario("resin_case_10cm")
    spec = load_part("resin_case_10cm")
    height = 0.12
    grasp, _ = _grasp_world(s, "resin_case_10cm")
    centroids = []
    for dy in (0.0, 0.005):
        s2 = s.replace(parts=[PartPlacement(part="resin_case_10cm", pose=[0, dy, 0, 0, 0, 0])])
        cam = grasp + [0, 0, height]
        rig = build_rig(s2, "palm_camera", [0.0, 1.0], [cam, cam], camera_on=True, with_camera=True)
        rig.advance(0.1)
        image = rig.port("camera_image").data
        vf = spec.visual_feature
        f = extract_features(
            image,
            FeatureSpec(
                kind=vf.kind,
                color_rgb=list(vf.color_rgb),
                tolerance=vf.tolerance,
                min_area_px=200.0,
                max_area_px=60000.0,
            ),
        )
        assert f.valid
        assert rig.port("camera_frame_count")[0] >= 1
        centroids.append(np.array(f.centroid_px))
        depth = rig.frame_pose("palm_camera").translation()[2] - grasp[2]
    info = camera_info(s.camera)
    predicted = info.focal_y() * 0.005 / depth
    moved = np.linalg.norm(centroids[1] - centroids[0])
    # 10 %: a wrong focal length or depth (the Monte Carlo's camera errors reach 30 %) fails;
    # the render moves 6.50 px for 6.52 predicted here.
    assert abs(moved - predicted) < 0.1 * predicted, (moved, predicted)


def test_camera_renders_only_when_enabled():
    s = _scenario("resin_case_10cm")
    grasp, _ = _grasp_world(s, "resin_case_10cm")
    cam = grasp + [0, 0, 0.12]
    rig = build_rig(s, "palm_camera", [0.0, 1.0], [cam, cam], camera_on=False, with_camera=True)
    rig.advance(0.2)
    assert rig.port("camera_frame_count")[0] == 0


def test_everything_at_rest_for_two_seconds_does_not_drift():
    s = load_scenario()
    station = make_station(s, camera=False)
    sim = Simulator(station.diagram)
    station.attach(sim)
    ctx = sim.get_mutable_context()
    fix_default_inputs(station, ctx)
    plant = station.plant
    pc = plant.GetMyContextFromRoot(ctx)
    tool = plant.GetFrameByName("palm", plant.GetModelInstanceByName("hand"))
    sim.AdvanceTo(0.05)  # settle contact
    part0 = station.part_pose(ctx).translation().copy()
    tool0 = plant.CalcRelativeTransform(pc, plant.world_frame(), tool).translation().copy()
    sim.AdvanceTo(2.05)
    assert np.all(np.isfinite(plant.GetPositionsAndVelocities(pc)))
    part_drift = np.linalg.norm(station.part_pose(ctx).translation() - part0)
    tool_drift = np.linalg.norm(
        plant.CalcRelativeTransform(pc, plant.world_frame(), tool).translation() - tool0
    )
    assert part_drift < 1e-4, f"part drifted {1e3 * part_drift:.3f} mm"
    assert tool_drift < 1e-4, f"hand drifted {1e3 * tool_drift:.3f} mm"


def test_station_builds_with_and_without_meshcat_and_writes_graphviz(tmp_path):
    s = load_scenario()
    plain = make_station(s)
    meshcat = Meshcat()
    shown = make_station(s, meshcat=meshcat)
    for st in (plain, shown):
        ctx = st.diagram.CreateDefaultContext()
        st.diagram.ForcedPublish(ctx)
    dot = plain.diagram.GetGraphvizString(max_depth=2)
    out = tmp_path / "station.dot"
    out.write_text(dot)
    assert "suction_cups" in dot and "pad_sensors" in dot and "arm_driver" in dot
    for port in ("arm_position", "pad_readings", "suction_pressure", "camera_image"):
        assert plain.diagram.HasOutputPort(port)
    assert out.stat().st_size > 1000


@pytest.mark.parametrize(
    "data, field",
    [
        ({"time_step": 0.001, "bogus": 1}, "bogus"),
        ({"pick_surface_pose": [0.5, 0.0, 0.0]}, "pick_surface_pose"),
        ({"suction": {"vacuum_kpa": float("nan")}}, "suction.vacuum_kpa"),
        ({"suction": {"tau_build": -1.0}}, "suction.tau_build"),
        ({"parts": [{"part": "no_such_part"}]}, "parts[0].part"),
        ({"camera": {"rate_hz": "fast"}}, "camera.rate_hz"),
    ],
)
def test_bad_scenario_is_rejected_with_file_and_field(data, field):
    with pytest.raises(InputError) as err:
        scenario_from_dict(data, "bad.yaml")
    msg = str(err.value)
    assert msg.startswith("bad.yaml: ") and f" {field}" in msg and "\n" not in msg, msg


def test_bad_scenario_file_is_rejected_before_simulation(tmp_path):
    p = tmp_path / "scenario.yaml"
    p.write_text("time_step: 0.001\narm:\n  velocity_limit: [1, 2]\n")
    with pytest.raises(InputError, match=r"scenario.yaml: arm.velocity_limit: expected shape 6"):
        load_scenario(p)


def test_idle_joints_lock_while_clear_and_unlock_before_the_cup_touches():
    """Issue 14, lock what is idle (``station/idle_lock.py``): with the hand at rest 40 mm over
    the case every pad joint and finger joint is locked; as finger 3's large cup comes down,
    its pads and finger 3 are unlocked before the lip touches, the pads then give as before,
    and fingers 1-2 and their cups stay locked throughout. A finger command unlocks a finger
    on the step the driver starts moving it."""
    s = _scenario("resin_case_10cm", lock_idle_joints=True)
    grasp, _ = _grasp_world(s, "resin_case_10cm")
    frame = "finger_3_cup_large_lip"
    times = [0.0, 0.3, 0.8, 1.1]
    above, pressed = grasp + [0, 0, 0.04], grasp - [0, 0, 0.003]
    positions = [above, above, pressed, pressed]
    rig = build_rig(s, frame, times, positions)
    station, plant = rig.station, rig.station.plant
    hand = plant.GetModelInstanceByName("hand")
    joints = [plant.GetJointByName(n, hand) for n in hg.pad_joint_names()]
    fingers = [plant.GetJointByName(n, hand) for n in hg.finger_joint_names()]
    log = []

    def record(context):
        pc = plant.GetMyContextFromRoot(context)
        gap = rig.frame_pose(frame).translation()[2] - grasp[2]
        log.append(
            (
                context.get_time(),
                gap,
                [j.is_locked(pc) for j in joints],
                [j.is_locked(pc) for j in fingers],
            )
        )

    station.attach(rig.simulator, lambda c: (record(c), None)[1])
    rig.advance(1.1)
    at_rest = [r for r in log if 0.2 <= r[0] <= 0.3]
    assert at_rest and all(all(r[2]) and all(r[3]) for r in at_rest), "idle hand not locked"
    f3 = slice(3 * F3_LARGE, 3 * F3_LARGE + 3)
    unlocked = [r for r in log if r[0] > 0.3 and not any(r[2][f3])]
    assert unlocked, "finger 3's large cup was never unlocked"
    first = unlocked[0]
    assert first[1] > 0.001, f"unlocked only {1000 * first[1]:.2f} mm above the case"
    assert not any(first[3][4:6]), "finger 3 still locked when its cup came near"
    touching = [r for r in log if r[1] < 0.0]
    assert touching and not any(any(r[2][f3]) for r in touching)
    assert rig.port("pad_readings")[3 * F3_LARGE] > 0.002  # pressed 3 mm: the pad gives
    # Fingers 1 and 2 and their cups touch nothing: locked all along from the step after the
    # second decision (the first knows no speed, so it locks nothing).
    others = slice(0, 3 * 2 * hg.CUPS_PER_FINGER)
    settled = 2 * DECISION_PERIOD + 2 * s.time_step
    assert all(all(r[2][others]) and all(r[3][0:4]) for r in log if r[0] >= settled)


def test_a_finger_command_unlocks_the_finger_on_the_step_it_moves():
    s = _scenario("resin_case_10cm", lock_idle_joints=True)
    grasp, _ = _grasp_world(s, "resin_case_10cm")
    frame = "finger_3_cup_large_lip"
    up = grasp + [0, 0, 0.06]
    moved = SUCTION_FINGERS.copy()
    moved[0] += 0.2  # finger 1 spreads at t = 0.3 s
    rig = build_rig(s, frame, [0.0, 1.0], [up, up], fingers=((0.0, SUCTION_FINGERS), (0.3, moved)))
    plant = rig.station.plant
    hand = plant.GetModelInstanceByName("hand")
    spread = plant.GetJointByName("finger_1_spread", hand)
    log = []

    def record(context):
        pc = plant.GetMyContextFromRoot(context)
        log.append((context.get_time(), spread.is_locked(pc), spread.get_angle(pc)))

    rig.station.attach(rig.simulator, lambda c: (record(c), None)[1])
    rig.advance(0.6)
    q0 = [r[2] for r in log if r[0] <= 0.3][-1]
    assert [r[1] for r in log if 0.2 <= r[0] < 0.3] and all(r[1] for r in log if 0.2 <= r[0] < 0.3)
    # The step after the command, the finger is free and on its way.
    moving = [r for r in log if r[0] > 0.3 and abs(r[2] - q0) > 1e-4]
    assert moving and not any(r[1] for r in log if 0.3 < r[0] <= moving[0][0])
    assert moving[0][0] - 0.3 < 0.005
    assert abs(log[-1][2] - moved[0]) < 0.01  # it got there
