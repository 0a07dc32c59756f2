"""The files of a run parsed ahead (``_native.Prefetch``) and its temporary directory removed off
the calling thread: the same tables as reading the files, in any order, and no directory left."""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

import contact_station as cs
from contact_station import _frames, _native, _run, _schema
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


def test_a_prefetched_run_equals_the_run_read_from_its_files(tmp_path):
    d = {"name": "kept-traces", "experiment": "exp1", "seed": 11,
         "sequence": {"cycles": 2, "mechanical_per_cycle": 3, "electrical_per_cycle": 3, "cooldown_s": 0},
         "output": {"trace_ops": [2, 5, 11]}}
    r = cs.run(d, out=tmp_path / "r")
    assert r._prefetch is not None
    assert sorted(r.traces) == [2, 5, 11]
    _assert_same_run(r, cs.Run.from_dir(tmp_path / "r"))


@pytest.mark.parametrize("order", [["traces", "faults", "summary", "operations"], ["summary", "operations", "traces"]])
def test_asking_out_of_order_gives_the_same_tables(tmp_path, order):
    r = cs.run(KEPT, out=tmp_path / "r")
    for name in order:
        getattr(r, name)
    _assert_same_run(r, cs.Run.from_dir(tmp_path / "r"))


def test_a_file_is_handed_over_once_and_others_are_refused(tmp_path):
    cs.run(out=tmp_path / "r")
    pre = _native.Prefetch(str(tmp_path / "r"), _run._PREFETCH[0], _run._PREFETCH[1], 1 << 20)
    assert pre.names[:6] == [f for f, _ in _schema.FILES.values()] + ["summary.json"]
    assert pre.names[6:] == ["trace_6.csv"]
    names, rows, _ = pre.take("operations.csv")
    assert rows == 200 and names[0] == "op"
    with pytest.raises(KeyError):
        pre.take("operations.csv")
    with pytest.raises(KeyError):
        pre.take("bounce_times.svg")
    assert pre.take("summary.json").startswith(b"{")


def test_files_over_the_limit_are_parsed_by_whoever_asks(tmp_path):
    cs.run(out=tmp_path / "r")
    # A limit of 0 bytes leaves every file to the caller: the same parse.
    pre = _native.Prefetch(str(tmp_path / "r"), _run._PREFETCH[0], _run._PREFETCH[1], 0)
    time.sleep(0.01)
    schema = _frames.native_schema(_schema.OPERATIONS)
    a = _frames.frame(tmp_path / "r/operations.csv", _schema.OPERATIONS, pre.take("operations.csv"))
    b = _frames.frame(tmp_path / "r/operations.csv", _schema.OPERATIONS, _native.read_table(str(tmp_path / "r/operations.csv"), schema))
    pd.testing.assert_frame_equal(a, b, check_exact=True)


def test_a_bad_cell_raises_from_the_prefetched_parse(tmp_path):
    cs.run(out=tmp_path / "r")
    p = tmp_path / "r/cycles.csv"
    lines = p.read_text().splitlines()
    lines[1] = "x" + lines[1][1:]
    p.write_text("\n".join(lines) + "\n")
    pre = _native.Prefetch(str(tmp_path / "r"), _run._PREFETCH[0], _run._PREFETCH[1], 1 << 20)
    with pytest.raises(ValueError, match="row 1, column cycle: a cell that is not its kind"):
        pre.take("cycles.csv")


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
