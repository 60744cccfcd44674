"""What several benchmarks share: the benchmarks' trial, and this host's Python speed."""


def bench_trial_spec(part: str, camera: bool, time_limit: float = 10.0):
    """The trial the benchmarks run for ``part``: its own task with the camera; without it, the
    camera-free variant of its grasp method's task (the shipped tasks pick by the camera; for
    the case: ``phases/tasks/large_suction_blind.yaml``). ValueError if there is none."""
    from drake_kitting.config.part import load_part
    from drake_kitting.kitting.trial import TrialSpec, task_path

    task = None
    if not camera:
        blind = task_path(f"{load_part(part).grasp_method}_blind")
        if not blind.exists():
            raise ValueError(f"{part}: no camera-free task ({blind.name}); run it with the camera")
        task = str(blind)
    return TrialSpec(part=part, camera=camera, task=task, time_limit=time_limit)


def host_python_speed_us() -> float:
    """This host's Python speed: the best of 5 timings of ``sum(range(1000))`` [µs], as
    ``python3 -m timeit "sum(range(1000))"`` reports it. The tick and the Python share of a run
    scale with it; it lets figures measured on different hosts be compared."""
    import timeit

    timer = timeit.Timer("sum(range(1000))")
    number, _ = timer.autorange()
    return 1e6 * min(timer.repeat(5, number)) / number
