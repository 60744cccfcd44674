"""Bad input on the command line (issue 5): every bad option or file exits 2 with one line on
stderr naming the file and the field (for options: the option), no traceback, nothing simulated.

The loaders' own checks are tested in ``test_parts.py`` and ``test_phases_loader.py``; here each
case goes through ``drake_kitting.cli.main`` in-process with every way to simulate (and to reach a
Dask scheduler) replaced by a tripwire, plus a few in a subprocess for the real exit code.
"""

from __future__ import annotations

import subprocess
import sys

import pytest
import yaml
from cli_checks import expect_exit_2

from drake_kitting import paths
from drake_kitting.kitting import montecarlo

PART = "resin_case_10cm"


def _tripwire(*args, **kwargs):
    raise AssertionError("bad input must be rejected before anything is simulated or connected")


@pytest.fixture
def no_simulation(monkeypatch):
    import drake_kitting.bench.demo as demo
    import drake_kitting.kitting.experiments as experiments
    import drake_kitting.kitting.trial as trial

    monkeypatch.setattr(trial, "build_trial", _tripwire)
    monkeypatch.setattr(trial, "run_trial", _tripwire)
    monkeypatch.setattr(montecarlo, "run_trial", _tripwire)
    monkeypatch.setattr(montecarlo, "_probe", _tripwire)
    monkeypatch.setattr(experiments, "run_trial", _tripwire)
    monkeypatch.setattr(demo, "run_station_demo", _tripwire)


def _expect_2(capsys, argv, *needles) -> str:
    return expect_exit_2(capsys, argv, *needles)


# --- files written for the tests ---------------------------------------------------------------


def _part_data() -> dict:
    return yaml.safe_load((paths.PARTS_DIR / f"{PART}.yaml").read_text())


def _part_file(tmp_path, data=None, text=None):
    """A part file named like the part (the loader checks the name against the file's stem)."""
    path = tmp_path / f"{PART}.yaml"
    path.write_text(text if text is not None else yaml.safe_dump(data))
    return path


def _scenario_file(tmp_path, **changes):
    data = yaml.safe_load((paths.SCENARIOS_DIR / "default.yaml").read_text())
    for key, value in changes.items():
        section, _, field = key.partition("__")
        if field:
            data[section][field] = value
        else:
            data[section] = value
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


# --- run: numbers on the command line ----------------------------------------------------------


@pytest.mark.parametrize(
    "option, values, words",
    [
        ("--pick-error", ["1", "2", "3", "4", "5", "nan"], "finite"),
        ("--pick-error", ["inf", "0", "0", "0", "0", "0"], "finite"),
        ("--place-error", ["0", "0", "0", "0", "0", "-inf"], "finite"),
        ("--pick-error", ["1", "2", "3", "4", "5"], "expected 6 arguments"),
        ("--place-error", ["1", "2", "3", "4", "x", "6"], "expected 6 numbers"),
        ("--pick-error", ["1e4", "0", "0", "0", "0", "0"], "beyond"),
        ("--place-error", ["0", "0", "0", "0", "0", "400"], "beyond"),
    ],
)
def test_run_rejects_a_bad_pose_error(capsys, no_simulation, option, values, words):
    _expect_2(capsys, ["run", option, *values], "<command line>", option, words)


def test_run_rejects_extra_values_and_unknown_options(capsys, no_simulation):
    _expect_2(capsys, ["run", "--pick-error", *"1234567"], "unrecognized arguments: 7")
    _expect_2(capsys, ["run", "--pick_error", "1"], "unrecognized arguments")
    _expect_2(capsys, ["no-such-command"], "command", "invalid choice")


@pytest.mark.parametrize("seed", ["-1", "4294967296", "1.5"])
def test_run_rejects_a_bad_seed(capsys, no_simulation, seed):
    _expect_2(capsys, ["run", "--seed", seed], "--seed")


def test_run_rejects_an_output_path_in_a_missing_directory(capsys, no_simulation, tmp_path):
    for option in ("--json", "--plot", "--html"):
        _expect_2(capsys, ["run", option, tmp_path / "nowhere" / "out"], option, "no such dir")
    _expect_2(capsys, ["run", "--json", tmp_path], "--json", "is a directory")


# --- run: parts --------------------------------------------------------------------------------


def test_unknown_part_name_names_the_option(capsys, no_simulation):
    line = _expect_2(capsys, ["run", "--part", "no_such_part"], "--part", "unknown part")
    assert PART in line  # the known parts are listed


def test_part_path_to_a_missing_file(capsys, no_simulation, tmp_path):
    missing = tmp_path / "missing.yaml"
    _expect_2(capsys, ["run", "--part", missing], "--part", "no such part file", missing)


def test_part_file_with_malformed_yaml(capsys, no_simulation, tmp_path):
    path = _part_file(tmp_path, text="name: resin_case_10cm\nmass: [0.1\ngeometry: {\n")
    _expect_2(capsys, ["run", "--part", path], f"{path}: <root>: malformed YAML")


def test_part_file_with_a_python_tag_is_not_executed(capsys, no_simulation, tmp_path):
    """Safe loaders only: a ``!!python`` tag is malformed YAML, never a call."""
    marker = tmp_path / "executed"
    text = f"name: !!python/object/apply:os.system ['touch {marker}']\n"
    path = _part_file(tmp_path, text=text)
    _expect_2(capsys, ["run", "--part", path], str(path), "malformed YAML")
    assert not marker.exists()


def test_part_file_with_a_key_given_twice(capsys, no_simulation, tmp_path):
    text = yaml.safe_dump(_part_data()) + "mass: 0.2\n"
    path = _part_file(tmp_path, text=text)
    _expect_2(capsys, ["run", "--part", path], f"{path}: <root>: malformed YAML", "duplicate key")


def test_part_file_that_is_not_text(capsys, no_simulation, tmp_path):
    path = tmp_path / f"{PART}.yaml"
    path.write_bytes(b"name: resin_case_10cm\nmass: \xff\xfe\n")
    _expect_2(capsys, ["run", "--part", path], f"{path}: <root>: not UTF-8")


def test_part_file_with_an_unknown_key(capsys, no_simulation, tmp_path):
    path = _part_file(tmp_path, {**_part_data(), "colour": "grey"})
    _expect_2(capsys, ["run", "--part", path], f"{path}: colour: unknown key")


@pytest.mark.parametrize("mass, words", [(-0.1, "must be > 0"), (0.0, "must be > 0")])
def test_part_file_with_a_non_positive_mass(capsys, no_simulation, tmp_path, mass, words):
    path = _part_file(tmp_path, {**_part_data(), "mass": mass})
    _expect_2(capsys, ["run", "--part", path], f"{path}: mass: {words}")


@pytest.mark.parametrize("bad", [".nan", ".inf", "-.inf"])
def test_part_file_with_a_non_finite_number(capsys, no_simulation, tmp_path, bad):
    text = yaml.safe_dump(_part_data()).replace("mass: 0.1\n", f"mass: {bad}\n")
    assert f"mass: {bad}" in text
    path = _part_file(tmp_path, text=text)
    _expect_2(capsys, ["run", "--part", path], f"{path}: mass: must be finite")


def test_part_file_with_a_wrong_shape(capsys, no_simulation, tmp_path):
    path = _part_file(tmp_path, {**_part_data(), "grasp_point": [0.0, 0.03]})
    _expect_2(capsys, ["run", "--part", path], f"{path}: grasp_point: expected shape 3")


def test_part_file_with_a_missing_mesh(capsys, no_simulation, tmp_path):
    data = _part_data()
    data["geometry"].append({"shape": "mesh", "file": "meshes/missing.obj", "collision": False})
    path = _part_file(tmp_path, data)
    _expect_2(capsys, ["run", "--part", path], f"{path}: geometry[1].file", "missing.obj")


def test_part_file_with_an_unknown_grasp_method(capsys, no_simulation, tmp_path):
    path = _part_file(tmp_path, {**_part_data(), "grasp_method": "vacuum"})
    _expect_2(capsys, ["run", "--part", path], f"{path}: grasp_method: must be one of")


# --- run: tasks, phases and scenarios ----------------------------------------------------------


def test_task_file_with_an_unknown_phase_name(capsys, no_simulation, tmp_path):
    task = tmp_path / "task.yaml"
    library = paths.PHASES_DIR / "library.yaml"
    task.write_text(f"library: {library}\nphases: [approach_pick_large_cup, fly_away]\n")
    _expect_2(capsys, ["run", "--task", task], f"{task}: phases[1]: unknown phase 'fly_away'")


def test_task_whose_library_has_a_tolerance_of_zero(capsys, no_simulation, tmp_path):
    (tmp_path / "lib.yaml").write_text("phases:\n  hold:\n    eps_arm: 0\n")
    task = tmp_path / "task.yaml"
    task.write_text("library: lib.yaml\nphases: [hold]\n")
    _expect_2(
        capsys,
        ["run", "--task", task],
        f"{tmp_path / 'lib.yaml'}: phases.hold.eps_arm: must be > 0",
    )


def test_missing_task_file(capsys, no_simulation, tmp_path):
    _expect_2(capsys, ["run", "--task", tmp_path / "nope.yaml"], "--task", "no such task file")


@pytest.mark.parametrize(
    "changes, field, words",
    [
        ({"time_step": -0.001}, "time_step", "must be > 0"),
        ({"suction__vacuum_kpa": float("nan")}, "suction.vacuum_kpa", "must be finite"),
        ({"pad_sensor__push_scale": [1.0, 1.0]}, "pad_sensor.push_scale", "expected shape 6"),
        ({"camera__fov_y_deg": 0.0}, "camera.fov_y_deg", "must be > 0"),
        ({"camera__focal_scale": -1.1}, "camera.focal_scale", "must be > 0"),
        ({"arm__zz": 1}, "arm.zz", "unknown key"),
        ({"parts": [{"part": "no_such_part"}]}, "parts[0].part", "unknown part"),
        ({"seed": -1}, "seed", "must be within"),
    ],
)
def test_scenario_with_a_bad_field(capsys, no_simulation, tmp_path, changes, field, words):
    path = _scenario_file(tmp_path, **changes)
    _expect_2(capsys, ["run", "--scenario", path], f"{path}: {field}: {words}")
    _expect_2(capsys, ["montecarlo", "--scenario", path], f"{path}: {field}: {words}")


def test_station_rejects_a_bad_scenario_and_duration(capsys, no_simulation, tmp_path):
    path = _scenario_file(tmp_path, time_step=0.0)
    _expect_2(capsys, ["station", "--scenario", path], f"{path}: time_step: must be > 0")
    _expect_2(capsys, ["station", "--scenario", tmp_path / "x.yaml"], "--scenario", "no such")
    for duration in ("nan", "0", "-1", "inf"):
        _expect_2(capsys, ["station", "--duration", duration], "--duration")


# --- experiment --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "argv, needles",
    [
        (["experiment", "3"], ("experiment", "no experiment 3")),
        (["experiment", "0"], ("experiment", "no experiment 0")),
        (["experiment", "two"], ("number", "invalid int value")),
        (["experiment"], ("required", "number")),
        (["experiment", "2", "--trials", "0"], ("--trials", "at least 1")),
        (["experiment", "2", "--trials", "-3"], ("--trials", "at least 1")),
        (["experiment", "1", "--trials", "many"], ("--trials", "invalid int value")),
    ],
)
def test_experiment_rejects(capsys, no_simulation, argv, needles):
    _expect_2(capsys, argv, *needles)


def test_experiment_rejects_an_output_path_in_a_missing_directory(capsys, no_simulation, tmp_path):
    _expect_2(capsys, ["experiment", "2", "--json", tmp_path / "a" / "b.json"], "--json")


# --- montecarlo --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "argv, needles",
    [
        (["--trials", "0"], ("--trials", "at least 1")),
        (["--trials", "-10"], ("--trials", "at least 1")),
        (["--trials", "1.5"], ("--trials", "invalid int value")),
        (["--workers", "0"], ("--workers", "at least 1")),
        (["--workers", "-2"], ("--workers", "at least 1")),
        (["--seed", "-1"], ("--seed",)),
        (["--part", "no_such_part"], ("--part", "unknown part")),
        (["--part", "all", "--trials", "0"], ("--trials",)),
        (["--workers", "2", "--scheduler", "tcp://127.0.0.1:8786"], ("--workers", "--scheduler")),
    ],
)
def test_montecarlo_rejects(capsys, no_simulation, argv, needles):
    _expect_2(capsys, ["montecarlo", *argv], *needles)


def test_montecarlo_rejects_bad_part_files_and_output_paths(capsys, no_simulation, tmp_path):
    path = _part_file(tmp_path, {**_part_data(), "mass": -1.0})
    _expect_2(capsys, ["montecarlo", "--part", path], f"{path}: mass: must be > 0")
    missing = tmp_path / "gone.yaml"
    _expect_2(capsys, ["montecarlo", "--part", missing], "--part", "no such part file")
    for option in ("--json", "--plot"):
        _expect_2(capsys, ["montecarlo", option, tmp_path / "no" / "f"], option, "no such dir")


@pytest.mark.parametrize(
    "address",
    [
        "not an address",
        "localhost",
        "tcp://127.0.0.1",
        "tcp://127.0.0.1:0",
        "tcp://127.0.0.1:65536",
        "127.0.0.1:port",
        "http://127.0.0.1:8786",
        "inproc://x",
        "",
        ":8786",
    ],
)
def test_montecarlo_rejects_a_malformed_scheduler_address_without_connecting(
    capsys, no_simulation, address
):
    _expect_2(capsys, ["montecarlo", "--scheduler", address], "--scheduler", "HOST:PORT")


def test_montecarlo_gives_up_on_an_unreachable_scheduler_quickly(capsys, monkeypatch):
    """A well-formed address where no scheduler listens: code 2, the connection attempt bounded
    by the connect timeout (how long giving up takes is a figure of ``drake-kitting bench``)."""
    import socket

    import distributed.comm

    real_connect = distributed.comm.connect
    timeouts = []

    async def connect(address, timeout=None, **kwargs):
        timeouts.append(timeout)
        return await real_connect(address, timeout=timeout, **kwargs)

    monkeypatch.setattr(distributed.comm, "connect", connect)
    monkeypatch.setattr(montecarlo, "run_trial", _tripwire)
    monkeypatch.setattr(montecarlo, "CONNECT_TIMEOUT_S", 1.0)
    with socket.socket() as s:  # a free loopback port, closed again: nothing listens there
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    _expect_2(
        capsys,
        ["montecarlo", "--trials", "1", "--scheduler", f"127.0.0.1:{port}"],
        "--scheduler",
        "no Dask scheduler answered",
        "within 1 s",
    )
    assert timeouts == [1.0]


def test_montecarlo_rejects_a_peer_that_is_not_a_dask_scheduler(capsys, monkeypatch):
    """Something listens but does not speak Dask (here: a socket that sends junk and closes)."""
    import socket
    import threading

    monkeypatch.setattr(montecarlo, "run_trial", _tripwire)
    monkeypatch.setattr(montecarlo, "CONNECT_TIMEOUT_S", 2.0)
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(1)

    def serve():
        conn, _ = server.accept()
        with conn:
            conn.sendall(b"HTTP/1.1 400 Bad Request\r\n\r\n" * 4)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        _expect_2(
            capsys,
            [
                "montecarlo",
                "--trials",
                "1",
                "--scheduler",
                f"tcp://127.0.0.1:{server.getsockname()[1]}",
            ],
            "--scheduler",
        )
    finally:
        server.close()


# --- the real process: exit code 2, one line, no traceback --------------------------------------


@pytest.mark.parametrize("case", ["part_file", "scheduler"])
def test_cli_process_exits_2_with_one_line(tmp_path, case):
    if case == "part_file":
        path = _part_file(tmp_path, {**_part_data(), "mass": -1.0})
        argv, needle = ["montecarlo", "--part", str(path)], f"{path}: mass: must be > 0"
    else:
        argv, needle = ["montecarlo", "--scheduler", "tcp://nowhere"], "--scheduler"
    proc = subprocess.run(
        [sys.executable, "-m", "drake_kitting", *argv], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 2, proc.stderr
    lines = [ln for ln in proc.stderr.strip().splitlines() if not ln.startswith("WARNING")]
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in proc.stderr
