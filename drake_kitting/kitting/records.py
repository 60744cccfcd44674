"""Trial records streamed as JSON Lines, and runs resumed from them (issue 13, item 2: "nothing
finished is lost").

A long ``montecarlo`` or ``generalize`` run writes each trial's record the moment that trial
ends, so that a run that is killed keeps every finished trial, and ``--resume`` runs only what is
missing. (Before, a montecarlo of 140 trials killed after 28 had finished wrote nothing.)

File convention
---------------
``--json FILE`` streams to :func:`stream_path` ``(FILE)``: ``FILE`` with its ``.json`` suffix
replaced by ``.jsonl`` (``out/mc.json`` → ``out/mc.jsonl``), or ``.jsonl`` appended to any other
name. Line 1 is the run's header, ``{"run": {...}}``: the command and everything that decides
its jobs (parts, seed, trials, ...). Every further line is one finished trial, in the order the
trials finished::

    {"job": {"part": P, "seed": S, "trial": k}, "record": {TrialRecord fields, wall_time_s too}}

Each line is flushed when written; a kill can at worst cut the last line short, which a resume
drops (and re-runs that trial).

Job key
-------
A trial is identified by its job key ``(part, seed, trial)``: the part as the run names it (a
part name or file for montecarlo, the generated part's name for generalize), the run's seed and
the trial index. A resumed run's records are equal to an uninterrupted run's, since a trial
depends on its job only; the final JSON lists them in job order either way.
"""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path

from drake_kitting.errors import InputError
from drake_kitting.kitting.trial import TrialRecord

CMDLINE = "<command line>"


def stream_path(json_path) -> Path:
    """The JSON Lines file beside the final JSON ``json_path``: ``.json`` → ``.jsonl``."""
    p = Path(json_path)
    return p.with_suffix(".jsonl") if p.suffix == ".json" else p.with_name(p.name + ".jsonl")


def job_key(part, seed: int, trial: int) -> tuple[str, int, int]:
    """A trial's identity in a run: ``(part, seed, trial)``."""
    return (str(part), int(seed), int(trial))


def record_json(record: TrialRecord) -> dict:
    """All of a record's fields (``as_json`` plus the wall time, which the final JSON omits)."""
    return {**record.as_json(), "wall_time_s": record.wall_time_s}


def record_from_json(data: dict) -> TrialRecord:
    return TrialRecord(**data)


def _line(key, record: TrialRecord) -> str:
    job = {"part": key[0], "seed": key[1], "trial": key[2]}
    return json.dumps({"job": job, "record": record_json(record)}) + "\n"


class RecordStream:
    """A run's JSON Lines file, open for appending one line per finished trial.

    Created with its header and the records kept from an earlier run (``kept``: key → record,
    e.g. from :func:`load_stream`), written to a temporary file and renamed over ``path``, so
    that a resumed file never ends up half rewritten.
    """

    def __init__(self, path, header: dict, kept: dict | None = None):
        self.path = Path(path)
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "w") as f:
            f.write(json.dumps({"run": header}) + "\n")
            for key, record in (kept or {}).items():
                f.write(_line(key, record))
        os.replace(tmp, self.path)
        #: Trials in the file (kept and written).
        self.count = len(kept or {})
        self._file = open(self.path, "a")

    def write(self, key, record: TrialRecord) -> None:
        """Append one finished trial (an ``on_record`` callback of ``montecarlo.run_jobs``)."""
        self._file.write(_line(key, record))
        self._file.flush()
        self.count += 1

    def close(self) -> None:
        self._file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _describe(value) -> str:
    return json.dumps(value)


def load_stream(path, header: dict, keys, option: str = "--resume") -> dict:
    """The finished trials of the run streamed to ``path``: ``{key: TrialRecord}``.

    An :class:`InputError` naming ``option`` if the file is missing, is not such a file, or is of
    another run (its header differs from ``header``, or it holds a job that is not one of
    ``keys``). A last line cut short (a kill mid-write) is dropped; a repeated job keeps its
    first record.
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(CMDLINE, option, f"no such file {str(path)!r}")
    lines = p.read_text().splitlines()
    if not lines:
        raise InputError(CMDLINE, option, f"{path} is empty (no run header)")
    try:
        theirs = json.loads(lines[0])["run"]
        if not isinstance(theirs, dict):
            raise TypeError
    except (ValueError, KeyError, TypeError):
        raise InputError(
            CMDLINE, option, f'{path} line 1 is not a run header {{"run": ...}}'
        ) from None
    for field in dict.fromkeys([*header, *theirs]):
        if theirs.get(field) != header.get(field):
            raise InputError(
                CMDLINE,
                option,
                f"{path} is of another run: {field} {_describe(theirs.get(field))} there, "
                f"{_describe(header.get(field))} here",
            )
    wanted = set(keys)
    done: dict = {}
    for n, text in enumerate(lines[1:], start=2):
        if not text.strip():
            continue
        try:
            entry = json.loads(text)
            job = entry["job"]
            key = job_key(job["part"], job["seed"], job["trial"])
            record = record_from_json(entry["record"])
        except (ValueError, KeyError, TypeError) as e:
            if n == len(lines):  # the last line, cut short by a kill
                break
            raise InputError(
                CMDLINE, option, f"{path} line {n} is not a trial record ({type(e).__name__})"
            ) from None
        if key not in wanted:
            raise InputError(
                CMDLINE,
                option,
                f"{path} line {n}: job {list(key)} is not one of this run's (another run?)",
            )
        done.setdefault(key, record)
    return done


def stream_file(json_path, resume) -> Path | None:
    """Where a run streams its records: the ``--resume`` file (appended to), else beside the
    ``--json`` file (:func:`stream_path`), else nowhere (None)."""
    if resume is not None:
        return Path(resume)
    return stream_path(json_path) if json_path is not None else None


def open_stream(path, header: dict, kept: dict):
    """A :class:`RecordStream` at ``path`` (a context manager), or ``nullcontext(None)``."""
    return RecordStream(path, header, kept) if path is not None else contextlib.nullcontext()


def in_job_order(keys, done: dict, new) -> list:
    """All of a run's records in job order: ``done`` (key → record, from the resumed file) and
    ``new``, the records of the other jobs, in job order (what ``run_jobs`` returns)."""
    new = iter(new)
    return [done[key] if key in done else next(new) for key in keys]


def interrupted_message(stream) -> str:
    """What an interrupted run tells: how many finished trials its file keeps, how to go on."""
    if stream is None:
        return "interrupted: no records kept (give --json FILE to stream them to FILE.jsonl)"
    return (
        f"interrupted: {stream.count} finished trial(s) kept in {stream.path}; "
        f"the same command with --resume {stream.path} runs the rest"
    )
