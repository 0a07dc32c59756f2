"""Shared fixtures: the repository's files and the `station` CLI to compare with.

The CLI is `$STATION_BIN`, else `station` on PATH, else the repository's
target/release/station (or $CARGO_TARGET_DIR/release/station)."""

from __future__ import annotations

import csv
import math
import os
import shutil
import subprocess
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]

SMALL_SWEEP = """name = "small"
experiment = "exp1"
seed = 5
[rig]
stop_mm = 0.75
force_n = 2.7
[supply]
kind = "dc"
voltage_v = 120
current_a = 12
[sequence]
cycles = 2
mechanical_per_cycle = 5
electrical_per_cycle = 5
[sweep]
contacts = ["rivet", "pivot"]
stop_mm = [0.5, 1.5]
current_a = [12, 30]
"""


def endurance(tmp_path: Path, makes: int) -> Path:
    """An Experiment 2 endurance campaign of `makes` makes (about 0.6 s per 100,000), one in 50
    recorded, at 0.3 A: below the minimum arc current, so no arc wears the contacts through and
    the campaign runs its whole length (at 16 A the rivets weld on exposed copper after about
    100,000 makes)."""
    text = (ROOT / "campaigns/exp2-rivet-endurance.toml").read_text()
    p = tmp_path / f"endurance-{makes}.toml"
    text = text.replace("cycles = 10000", f"cycles = {makes}")
    p.write_text(text.replace("current_a = 16", "current_a = 0.3"))
    return p


def _station() -> str | None:
    env = os.environ.get("STATION_BIN")
    if env:
        return env
    found = shutil.which("station")
    if found:
        return found
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    p = target / "release" / "station"
    return str(p) if p.is_file() else None


@pytest.fixture(scope="session")
def station():
    """Runs the CLI; fails the test when it exits with another code than `code`."""
    exe = _station()
    if exe is None:
        pytest.skip("no station binary (set STATION_BIN or build it: cargo build --release)")

    def call(*args, code: int = 0) -> subprocess.CompletedProcess:
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        assert p.returncode == code, f"station {args}: {p.returncode}\n{p.stderr}"
        return p

    return call


@pytest.fixture
def small_sweep(tmp_path) -> Path:
    p = tmp_path / "small.toml"
    p.write_text(SMALL_SWEEP)
    return p


def assert_frame_is_csv(df: pd.DataFrame, path: Path) -> None:
    """Every cell of `df` is the CLI's cell of the CSV at `path`: the same columns, rows and
    values (a number as float() of the cell, an empty cell missing)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert list(df.columns) == header, path
    assert len(df) == len(body), path
    for j, name in enumerate(header):
        col = df[name].tolist()
        for i, row in enumerate(body):
            cell, v = row[j], col[i]
            if cell == "":
                assert v is None or v is pd.NA or (isinstance(v, float) and math.isnan(v)), (path, i, name, v)
            elif isinstance(v, bool):
                assert cell == ("true" if v else "false"), (path, i, name, cell, v)
            elif isinstance(v, int):
                assert int(cell) == v, (path, i, name, cell, v)
            elif isinstance(v, float):
                assert float(cell) == v, (path, i, name, cell, v)
            else:
                assert cell == v, (path, i, name, cell, v)


def json_without_wall_clock(path: Path) -> dict:
    import json

    d = json.loads(Path(path).read_text())
    for k in ("wall_time_s", "speedup"):
        d.pop(k, None)
    return d
