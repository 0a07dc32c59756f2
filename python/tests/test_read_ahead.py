"""A run's tables read while the run draws its plots, and its temporary directory removed off the
calling thread: the same tables as reading the files, and no directory left behind."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

import contact_station as cs
from contact_station import _native, _run
from conftest import ROOT

TABLES = ["operations", "truth", "cycles", "resistance", "faults"]
KEPT = ROOT / "campaigns/ci-short.toml"


def _assert_same_run(a: cs.Run, b: cs.Run) -> None:
    for t in TABLES:
        pd.testing.assert_frame_equal(getattr(a, t), getattr(b, t), check_exact=True)
    assert a.summary == b.summary
    assert a.traces.keys() == b.traces.keys()
    for op in a.traces:
        assert a.traces[op].dtype == b.traces[op].dtype
        np.testing.assert_array_equal(a.traces[op].view(np.float64), b.traces[op].view(np.float64))


def test_the_tables_read_while_the_run_draws_equal_the_files(tmp_path):
    d = {"name": "kept-traces", "experiment": "exp1", "seed": 11,
         "sequence": {"cycles": 2, "mechanical_per_cycle": 3, "electrical_per_cycle": 3, "cooldown_s": 0},
         "output": {"trace_ops": [2, 5, 11]}}
    r = cs.run(d, out=tmp_path / "r")
    # Built during run(): in the instance's dict before anything asks for them.
    assert set(TABLES) | {"traces"} <= set(r.__dict__)
    assert sorted(r.traces) == [2, 5, 11]
    _assert_same_run(r, cs.Run.from_dir(tmp_path / "r"))


@pytest.mark.skipif(not hasattr(os, "sched_getaffinity"), reason="CPU affinity is Linux's")
def test_the_callers_cpus_are_its_own_again_after_run():
    # run() reads the tables off the run thread's CPU and gives the caller its CPUs back.
    before = os.sched_getaffinity(0)
    for _ in range(5):
        cs.run()
        assert os.sched_getaffinity(0) == before


def test_over_the_size_limit_the_tables_are_read_when_asked_for(tmp_path, monkeypatch):
    monkeypatch.setattr(_run, "READ_AHEAD_BYTES", 0)
    r = cs.run(KEPT, out=tmp_path / "r")
    assert not set(TABLES) & set(r.__dict__)
    _assert_same_run(r, cs.Run.from_dir(tmp_path / "r"))


def _gone(path, within_s=10.0) -> bool:
    end = time.monotonic() + within_s
    while time.monotonic() < end:
        if not path.exists():
            return True
        time.sleep(0.01)
    return False


def test_the_temporary_directory_goes_with_its_run():
    r = cs.run()
    d = r.directory
    assert (d / "operations.csv").is_file()
    del r
    assert _gone(d), f"{d} is still there"


def test_no_temporary_directory_outlives_the_process(tmp_path):
    # Runs alive at exit, and one dropped just before it: every directory is removed.
    code = (
        "import contact_station as cs, sys\n"
        "runs = [cs.run() for _ in range(4)]\n"
        "print('\\n'.join(str(r.directory) for r in runs))\n"
        "del runs[0]\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=tmp_path)
    dirs = out.stdout.split()
    assert len(dirs) == 4
    for d in dirs:
        assert not (tmp_path / d).exists(), f"{d} outlived the process"


def _order(x):
    if isinstance(x, dict):
        return [(k, _order(v)) for k, v in x.items()]
    if isinstance(x, list):
        return [_order(v) for v in x]
    return (type(x).__name__, x)


@pytest.mark.parametrize("campaign", [None, "campaigns/ci-short-exp2.toml"])
def test_the_summary_is_json_loads_of_the_file_in_its_order(tmp_path, campaign):
    import json

    r = cs.run(str(ROOT / campaign) if campaign else None, out=tmp_path / "r")
    want = json.loads((tmp_path / "r/summary.json").read_text())
    assert _order(r.summary) == _order(want)


def test_json_the_native_reader_refuses_falls_back_to_json_loads(tmp_path):
    import json

    cs.run(out=tmp_path / "r")
    p = tmp_path / "r/summary.json"
    d = json.loads(p.read_text())
    d["k_ms"] = float("nan")
    d["big"] = 2**70
    p.write_text(json.dumps(d))
    with pytest.raises(ValueError):
        _native.read_json(str(p))
    s = cs.Run.from_dir(tmp_path / "r").summary
    assert s["big"] == 2**70 and s["k_ms"] != s["k_ms"]
