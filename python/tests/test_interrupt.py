"""Ctrl-C stops a run, and the running campaigns of a sweep, cleanly: at an operation boundary,
with the results up to the stop."""

from __future__ import annotations

import _thread
import json
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

import contact_station as cs
from conftest import endurance


def test_ctrl_c_in_process_stops_the_run_with_its_results(tmp_path):
    campaign = endurance(tmp_path, 1_000_000)
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.warns(RuntimeWarning, match="Ctrl-C"):
            r = cs.run(campaign, out=tmp_path / "d")
    finally:
        timer.cancel()
    assert r.interrupted
    s = r.summary
    assert s["status"] == "stopped: stopped by the operator", s["status"]
    assert 0 < s["operations"] < s["operations_planned"]
    assert len(r.operations) == sum(s["recorded"].values())
    # Resumable as the CLI's stopped run is.
    assert (tmp_path / "d/.station-checkpoint").is_file()


def test_sigint_to_a_python_process_stops_the_run(tmp_path):
    campaign = endurance(tmp_path, 1_000_000)
    code = (
        "import contact_station as cs, sys\n"
        "def ready(done, total):\n"
        "    if done:\n"
        "        print('READY', flush=True)\n"
        f"r = cs.run({str(campaign)!r}, out={str(tmp_path / 'd')!r}, progress=ready)\n"
        "print('STATUS', r.summary['status'], r.summary['operations'], flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "READY"
        os.kill(p.pid, signal.SIGINT)
        out, err = p.communicate(timeout=60)
    finally:
        p.kill()
    assert p.returncode == 0, err
    assert "STATUS stopped: stopped by the operator" in out, out + err
    assert "Ctrl-C stopped the run" in err


def endurance_sweep(tmp_path, makes: int) -> str:
    """Two Experiment 2 endurance campaigns of `makes` makes each, one in 5 recorded (about 1.7 s
    per 100,000), as a sweep over the current."""
    text = endurance(tmp_path, makes).read_text().replace("record_every = 50", "record_every = 5")
    return text + "\n[sweep]\ncurrent_a = [0.2, 0.3]\n"


def test_ctrl_c_stops_the_running_campaigns_of_a_sweep(tmp_path):
    # Each campaign would take about 17 s; Ctrl-C at 0.5 s stops both at an operation boundary.
    p = tmp_path / "sweep.toml"
    p.write_text(endurance_sweep(tmp_path, 1_000_000))
    timer = threading.Timer(0.5, _thread.interrupt_main)
    started = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            cs.sweep(p, jobs=2, out=tmp_path / "s")
    finally:
        timer.cancel()
    assert time.monotonic() - started < 5
    summaries = sorted((tmp_path / "s").glob("*/summary.json"))
    assert len(summaries) == 2, summaries
    for path in summaries:
        s = json.loads(path.read_text())
        assert s["status"] == "stopped: stopped by the operator", (path, s["status"])
        assert 0 < s["operations"] < s["operations_planned"], path
        # The results up to the stop, as a stopped run writes them.
        r = cs.Run.from_dir(path.parent)
        assert len(r.operations) == sum(s["recorded"].values())
    # The sweep's own files need every point: none is written.
    assert not (tmp_path / "s/sweep.csv").exists()


def test_sigint_to_a_python_process_stops_its_sweep(tmp_path):
    p = tmp_path / "sweep.toml"
    p.write_text(endurance_sweep(tmp_path, 1_000_000))
    code = (
        "import contact_station as cs, threading, time\n"
        "threading.Timer(0.3, lambda: print('READY', flush=True)).start()\n"
        "t = time.monotonic()\n"
        "try:\n"
        f"    cs.sweep({str(p)!r}, jobs=2, out={str(tmp_path / 's')!r})\n"
        "except KeyboardInterrupt:\n"
        "    print('INTERRUPTED', round(time.monotonic() - t, 1), flush=True)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "READY"
        os.kill(proc.pid, signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    assert "INTERRUPTED" in out, out + err
    assert float(out.split()[-1]) < 5, out
    summaries = list((tmp_path / "s").glob("*/summary.json"))
    assert summaries, out + err
    for path in summaries:
        assert json.loads(path.read_text())["status"] == "stopped: stopped by the operator"
