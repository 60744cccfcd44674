"""``drake-kitting tune`` (issue 16): the phase parameters tuned for speed and accuracy.

The paper's open problem (Abe et al. §5: "automatic setting of phase parameters", the
speed/accuracy trade-off its 10 cm case showed: 4.0 mm at 4.0 s, 1 mm when slowed to 4.2 s). A
multi-objective search with Optuna over a task's search space (``phases/search/<task>.yaml``,
``config/search.py``):

* a configuration is a value per search parameter; it becomes a phase-parameter overlay
  (``config/params.py``) on the task;
* it is scored on the same K Monte Carlo draws of every part (``montecarlo.trial_spec(part, S,
  k)``, k < K: common random numbers, so that two configurations meet the same errors);
* objectives: the cycle time's p95 and the placement error's p95 over the kitted trials, both
  minimised; constraint: the success rate ≥ ``min_success`` (99 %), as Optuna's constraint
  value ``min_success − success`` ≤ 0 (``Trial.set_constraint``; infeasible configurations
  stay in the study, apart);
* the first configuration is the library's own (each parameter at its library value), so that
  the front is drawn beside today's hand-set point, measured on the same draws;
* the sampler: Optuna's multi-objective TPE, which ranks infeasible configurations below
  feasible ones by their constraint values.
  NSGA-II needs generations of about 50 configurations to work; a tuning budget here is tens.

The study (``--study FILE``: SQLite for ``.db``/``.sqlite``, else an Optuna journal file) keeps
every configuration's scores and the seeds, parts and draws it was tuned on, so that a stopped
run resumes, and so that the validation can be told which seeds not to use.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_kitting.config.params import TunedOn, overlay_yaml, params_from_data
from drake_kitting.config.phases import load_phase_library
from drake_kitting.config.search import SearchSpace
from drake_kitting.errors import InputError
from drake_kitting.kitting.experiments import PAPER_TABLE_2
from drake_kitting.kitting.montecarlo import run_montecarlo

STUDY_NAME = "drake_kitting_tune"
MIN_SUCCESS = 0.99
#: The objectives of a configuration that kitted nothing [s, mm] (worse than any real one).
NOTHING_KITTED = (99.0, 999.0)
#: The paper's 10 cm case slowed to meet 1 mm (§4.2: "a cycle of about 4.2 s at most").
PAPER_SLOWED_CASE = (4.2, 1.0)


@dataclass
class Score:
    """A configuration's measured figures on its draws."""

    success: float
    cycle_p95: float
    error_p95: float
    trials: int

    @property
    def objectives(self) -> tuple[float, float]:
        return (self.cycle_p95, self.error_p95)


def score(records) -> Score:
    """Success rate, and the p95 of cycle time [s] and placement error [mm] over kitted trials."""
    ok = [r for r in records if r.success]
    if not ok:
        return Score(0.0, *NOTHING_KITTED, len(records))
    return Score(
        success=len(ok) / len(records),
        cycle_p95=float(np.percentile([r.cycle_time_s for r in ok], 95)),
        error_p95=float(np.percentile([r.place_error_mm for r in ok], 95)),
        trials=len(records),
    )


def storage_for(path: str | None):
    """Optuna storage of ``--study FILE``: SQLite for .db/.sqlite/.sqlite3, else a journal file
    (append-only: safe to stop at any time); None: in memory."""
    import optuna

    if path is None:
        return None
    if Path(path).suffix in (".db", ".sqlite", ".sqlite3"):
        return f"sqlite:///{Path(path).resolve()}"
    from optuna.storages.journal import JournalFileBackend

    return optuna.storages.JournalStorage(JournalFileBackend(str(path)))


def _distributions(space: SearchSpace) -> dict:
    from optuna.distributions import FloatDistribution

    return {p.name: FloatDistribution(p.low, p.high, log=p.log) for p in space.parameters}


def study_attrs(space: SearchSpace, parts, trials: int, seed: int) -> dict:
    """What a study was tuned on (``parts`` as the command line named them); a resumed study
    must be of the same."""
    return {
        "task": Path(space.task_file).stem,
        "space": [dataclasses.asdict(p) for p in space.parameters],
        "parts": list(parts),
        "trials": trials,
        "seed": seed,
        "min_success": MIN_SUCCESS,
    }


def open_study(space: SearchSpace, parts, trials: int, seed: int, study_path: str | None):
    """A new study, or the stored one at ``study_path`` if it was tuned on the same task, space,
    parts, draws and seed (else an InputError naming ``--study``). Configurations a stopped run
    left unfinished are marked failed; the library's own configuration is queued first."""
    import optuna
    from optuna.trial import TrialState

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        study_name=STUDY_NAME,
        storage=storage_for(study_path),
        directions=["minimize", "minimize"],
        load_if_exists=True,
    )
    # Seeded by the draws' seed and the study's length: a resumed run samples afresh, not the
    # configurations its first session already scored. Constraints: ``Trial.set_constraint``.
    study.sampler = optuna.samplers.TPESampler(
        seed=(seed * 7919 + len(study.trials)) % 2**32, multivariate=True, n_startup_trials=5
    )
    attrs = study_attrs(space, parts, trials, seed)
    if study.user_attrs:
        for key, value in attrs.items():
            if study.user_attrs.get(key) != value:
                raise InputError(
                    "<command line>",
                    "--study",
                    f"{study_path} was tuned with another {key} ({study.user_attrs.get(key)!r}, "
                    f"not {value!r}): resume it with the same options, or start a new study",
                )
    else:
        for key, value in attrs.items():
            study.set_user_attr(key, value)
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study.tell(t.number, state=TrialState.FAIL)
    if not study.get_trials(deepcopy=False):
        study.enqueue_trial(space.baseline(space.task), user_attrs={"baseline": True})
    return study


def completed(study) -> list:
    from optuna.trial import TrialState

    return study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))


def config_values(space: SearchSpace, trial) -> dict[str, float]:
    """A configuration's values, each rounded to 4 significant digits: what is scored is what
    an overlay file says (``write_overlay``), in numbers a person can read."""
    return {p.name: float(f"{trial.params[p.name]:.4g}") for p in space.parameters}


def run_tune(
    space: SearchSpace,
    parts,
    budget: int,
    trials: int,
    seed: int = 0,
    study_path: str | None = None,
    workers: int = 1,
    scheduler=None,
    progress=None,
    on_config=None,
    parts_label=None,
    study=None,
):
    """Score configurations until the study holds ``budget`` of them; returns the study.

    ``parts``: part names or files; each configuration runs ``trials`` draws of each
    (``len(parts) * trials`` trials, on ``workers`` local processes or the Dask ``scheduler``).
    ``parts_label``: how the study records them (default ``parts``; e.g. ``family:pinch_3:4``
    for generated files). ``progress``: told of each finished trial; ``on_config(number,
    values, score)`` after each configuration. ``study``: one :func:`open_study` opened already
    (else it is opened here)."""
    if study is None:
        study = open_study(space, parts_label or parts, trials, seed, study_path)
    task = space.task
    library = load_phase_library()
    distributions = _distributions(space)
    while len(completed(study)) < budget:
        trial = study.ask(distributions)
        values = config_values(space, trial)
        overlay = params_from_data(
            {"phases": space.overlay(task, values), "rules": space.rules(values)},
            f"<tune configuration {trial.number}>",
            library,
        )
        records = run_montecarlo(
            parts,
            trials,
            seed=seed,
            workers=workers,
            progress=progress,
            scheduler=scheduler,
            params=overlay,
        )
        s = score(records)
        trial.set_user_attr("success", s.success)
        trial.set_constraint("success", MIN_SUCCESS - s.success)
        trial.set_user_attr("failures", [r.failure_reason for r in records if not r.success][:10])
        study.tell(trial, list(s.objectives))
        if on_config is not None:
            on_config(trial.number, values, s)
    return study


def feasible(t) -> bool:
    return bool(t.constraints) and all(v <= 0.0 for v in t.constraints.values())


def pareto_front(study) -> list:
    """The feasible configurations no other feasible one beats on both objectives, fastest
    first."""
    pts = [t for t in completed(study) if feasible(t)]
    front = [
        t
        for t in pts
        if not any(
            all(a <= b for a, b in zip(o.values, t.values, strict=True)) and o.values != t.values
            for o in pts
        )
    ]
    return sorted(front, key=lambda t: tuple(t.values))


def choose(front, max_error_mm: float = 0.5):
    """The configuration to write: the fastest on the front whose error p95 ≤ ``max_error_mm``,
    else the most accurate; None if the front is empty."""
    if not front:
        return None
    within = [t for t in front if t.values[1] <= max_error_mm]
    return within[0] if within else min(front, key=lambda t: t.values[1])


def baseline_trial(study):
    return next((t for t in completed(study) if t.user_attrs.get("baseline")), None)


def format_front(study, space: SearchSpace) -> str:
    """Every configuration's scores, the front's marked (*), the library's (L)."""
    front = {t.number for t in pareto_front(study)}
    names = [p.name for p in space.parameters]
    head = f"{'#':>4} {'':2} {'success':>8} {'cycle p95 s':>12} {'error p95 mm':>13}  " + " ".join(
        f"{n[:12]:>12}" for n in names
    )
    lines = [head]
    for t in sorted(completed(study), key=lambda t: tuple(t.values)):
        mark = ("*" if t.number in front else " ") + ("L" if t.user_attrs.get("baseline") else " ")
        lines.append(
            f"{t.number:>4} {mark} {100 * t.user_attrs.get('success', 0):>7.1f}% "
            f"{t.values[0]:>12.3f} {t.values[1]:>13.3f}  "
            + " ".join(f"{t.params[n]:>12.4g}" for n in names)
        )
    lines.append("* on the Pareto front (feasible: success ≥ 99 %); L the library's own values")
    return "\n".join(lines)


def write_overlay(path, study, trial, space: SearchSpace) -> None:
    """Write ``trial``'s configuration as a phase-parameter overlay (``--params FILE``)."""
    values = config_values(space, trial)
    a = study.user_attrs
    tuned_on = TunedOn(
        task=a["task"],
        parts=list(a["parts"]),
        seeds=[int(a["seed"])],
        trials=int(a["trials"]),
        study=str(trial.number),
    )
    description = (
        f"drake-kitting tune, configuration {trial.number}: cycle p95 {trial.values[0]:.3f} s, "
        f"error p95 {trial.values[1]:.3f} mm, success "
        f"{100 * trial.user_attrs.get('success', 0):.1f} % on the tuning draws"
    )
    text = overlay_yaml(
        space.overlay(space.task, values), tuned_on, description, space.rules(values)
    )
    Path(path).write_text(text)


def plot_front(study, path, parts) -> None:
    """PNG: error p95 against cycle p95 of every configuration (grey: infeasible), the Pareto
    front, the library's point and the paper's Table 2 points of the parts tuned on."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    done = [t for t in completed(study) if t.values[0] < NOTHING_KITTED[0]]
    bad = [t for t in done if not feasible(t)]
    good = [t for t in done if feasible(t)]
    if bad:
        ax.scatter(
            [t.values[0] for t in bad],
            [t.values[1] for t in bad],
            marker="x",
            c="0.6",
            label="success < 99 %",
        )
    if good:
        ax.scatter(
            [t.values[0] for t in good],
            [t.values[1] for t in good],
            c="tab:blue",
            s=18,
            label="configurations",
        )
    front = pareto_front(study)
    if front:
        ax.plot(
            [t.values[0] for t in front],
            [t.values[1] for t in front],
            "-o",
            c="tab:red",
            label="Pareto front",
        )
    base = baseline_trial(study)
    if base is not None and base.values[0] < NOTHING_KITTED[0]:
        ax.scatter(
            [base.values[0]],
            [base.values[1]],
            marker="*",
            s=220,
            c="tab:green",
            zorder=5,
            label="library (hand-set)",
        )
    for part in parts:
        paper = PAPER_TABLE_2.get(Path(part).stem)
        if paper is not None:
            (_, err_max), (_, t_max) = paper
            ax.scatter([t_max], [err_max], marker="s", c="k", zorder=5)
            ax.annotate(f"paper: {Path(part).stem} (max)", (t_max, err_max), fontsize=8)
            if Path(part).stem == "resin_case_10cm":
                ax.scatter(*PAPER_SLOWED_CASE, marker="s", c="k", zorder=5)
                ax.annotate("paper: 10 cm case slowed", PAPER_SLOWED_CASE, fontsize=8)
    ax.margins(0.2)
    ax.set_xlabel("cycle time p95 [s]")
    ax.set_ylabel("placement error p95 [mm]")
    a = study.user_attrs
    ax.set_title(
        f"tune {a.get('task')}: {len(completed(study))} configurations × {len(parts)} parts × "
        f"{a.get('trials')} draws (seed {a.get('seed')})",
        fontsize=9,
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
