"""`rocker.run` and `rocker.optimise` against `station rocker`."""

from __future__ import annotations

import contact_station as cs
from conftest import ROOT, assert_frame_is_csv


def test_rocker_run_gives_the_clis_runs_csv(station, tmp_path):
    for switch in ("standard.toml", "sweep-spring-speed.toml"):
        station("rocker", "run", ROOT / "switches" / switch, "--out", tmp_path / switch, "-q")
        df = cs.rocker.run(ROOT / "switches" / switch)
        assert_frame_is_csv(df, tmp_path / switch / "runs.csv")
        assert df.attrs["summary"]["name"]
    assert {"k_n_per_mm", "alpha_dot_rad_s", "time_to_make_ms", "ke_impact_j", "outcome", "post_impact"} <= set(df.columns)


def test_rocker_run_takes_a_dict():
    df = cs.rocker.run({"name": "stiff", "spring": {"k_n_per_mm": 2.0}, "drive": {"alpha_dot_rad_s": [20.0, 40.0]}})
    assert len(df) == 2 and list(df["alpha_dot_rad_s"]) == [20.0, 40.0]


def test_rocker_optimise_runs_the_optimised_switch(station, tmp_path):
    df = cs.rocker.optimise(ROOT / "switches/optimise.toml", out=tmp_path / "opt")
    assert (tmp_path / "opt/optimised.toml").is_file() and (tmp_path / "opt/runs/runs.csv").is_file()
    assert "ke_impact_j" in df.columns and len(df) >= 1
    assert df.attrs["optimise"] and "[spring]" in df.attrs["switch"]
