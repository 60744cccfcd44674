"""The notebook runs, in reduced size, so that it cannot rot (its code cells, in order)."""

from __future__ import annotations

import json
import os

import pytest

from drake_kitting.paths import ROOT


@pytest.mark.slow
def test_kitting_notebook_runs(tmp_path):
    nb = json.loads((ROOT / "notebooks" / "kitting.ipynb").read_text())
    cells = ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]
    assert cells and cells[0].startswith("TRIALS = ")
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        env: dict = {}
        for source in cells:
            exec(compile(source, "kitting.ipynb", "exec"), env)
    finally:
        os.chdir(cwd)
    assert len(env["records"]) == env["TRIALS"] == 1
    assert env["records"][0].success, env["records"][0].failure_reason
    assert (tmp_path / env["PLOT"]).stat().st_size > 10_000
