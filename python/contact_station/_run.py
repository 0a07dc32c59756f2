"""``run`` and ``check``: one campaign, as ``station run`` and ``station check``."""

from __future__ import annotations

import json
import os
import re
import warnings
from functools import cached_property
from pathlib import Path
from typing import Any, Dict, List, Optional, Union

import numpy as np
import pandas as pd

from . import _frames, _native, _progress, _schema
from ._errors import CampaignError
from ._source import Source, out_dir, split

MAX_SEED = 2**63 - 1

_TRACE = re.compile(r"trace_(\d+)\.csv")


class Run:
    """The results of one campaign: the files ``station run`` writes, read as pandas and numpy.

    Each table is read from its file the first time it is asked for, except after ``run()``:
    there the tables and traces (files of up to 4 MB in all) are read while the run draws its
    plots and writes its summary, so they are ready when ``run()`` returns. ``directory`` is
    where the files are (a temporary directory, removed with the ``Run``, when ``run()`` had no
    ``out=``).
    """

    def __init__(
        self,
        directory: Union[str, "os.PathLike[str]"],
        *,
        interrupted: bool = False,
        _keep: Any = None,
    ) -> None:
        self.directory = Path(directory)
        #: Whether Ctrl-C stopped the run (its results go up to the stop).
        self.interrupted = interrupted
        self._keep = _keep

    def _read_ahead(self) -> None:
        """Builds every table and the traces now, when their files are small (the summary is
        not written yet: the traces are found in the directory). A file that cannot be read is
        left to be read, and to raise, when asked for."""
        files = [file for file, _ in _schema.FILES.values()]
        try:
            names = os.listdir(self.directory)
            size = sum(os.stat(os.path.join(self.directory, n)).st_size for n in files)
            if size > READ_AHEAD_BYTES:
                return
            for name in _schema.FILES:
                self.__dict__[name] = self._table(name)
            self.__dict__["traces"] = self._traces(names)
        except (OSError, ValueError):
            pass

    @classmethod
    def from_dir(cls, directory: Union[str, "os.PathLike[str]"]) -> "Run":
        """The results that ``station run --out DIR`` (or ``run(out=DIR)``) wrote into ``DIR``."""
        d = Path(directory)
        if not (d / "summary.json").is_file():
            raise FileNotFoundError(f"{d} holds no finished run (no summary.json)")
        return cls(d)

    def _table(self, name: str) -> pd.DataFrame:
        file, schema = _schema.FILES[name]
        return _frames.frame(self.directory / file, schema)

    @cached_property
    def operations(self) -> pd.DataFrame:
        """operations.csv: one row per recorded operation, as the firmware measured it."""
        return self._table("operations")

    @cached_property
    def truth(self) -> pd.DataFrame:
        """truth.csv: the simulator's ground truth for the same rows."""
        return self._table("truth")

    @cached_property
    def cycles(self) -> pd.DataFrame:
        """cycles.csv: Experiment 1 per-cycle means and K, K1, K'."""
        return self._table("cycles")

    @cached_property
    def resistance(self) -> pd.DataFrame:
        """resistance.csv: Experiment 2 contact resistance."""
        return self._table("resistance")

    @cached_property
    def faults(self) -> pd.DataFrame:
        """faults.csv: the faults the firmware named."""
        return self._table("faults")

    @cached_property
    def summary(self) -> Dict[str, Any]:
        """summary.json as a dict."""
        path = self.directory / "summary.json"
        try:
            return _native.read_json(os.fspath(path))
        except ValueError:
            # Text serde_json refuses (NaN, an integer beyond 64 bits) but json takes, or the
            # error json gives.
            with open(path, "rb") as f:
                return json.loads(f.read())

    @cached_property
    def traces(self) -> Dict[int, np.ndarray]:
        """The kept traces (``[output] trace_ops``) by operation: structured arrays with the
        fields ``t_ms``, ``volts`` and ``amps`` of trace_<op>.csv."""
        # summary.json lists the files the run wrote; a directory without the list is looked at.
        listed = self.summary.get("files")
        return self._traces(listed if isinstance(listed, list) else os.listdir(self.directory))

    def _traces(self, names: List[Any]) -> Dict[int, np.ndarray]:
        found = []
        for name in names:
            m = _TRACE.fullmatch(name) if isinstance(name, str) else None
            if m:
                found.append((int(m.group(1)), name))
        out: Dict[int, np.ndarray] = {}
        for op, name in sorted(found):
            out[op] = _frames.records(os.path.join(self.directory, name), _schema.TRACE)
        return out

    @property
    def status(self) -> str:
        """``completed``, or ``stopped: <fault>``."""
        return self.summary["status"]

    @property
    def verdict(self) -> Optional[str]:
        """The firmware's verdict: ``pass``, ``fail`` or ``incomplete``."""
        v = self.summary.get("verdict")
        return v.get("verdict") if isinstance(v, dict) else None

    def __repr__(self) -> str:
        s = self.summary
        name = s.get("campaign", {}).get("name", "?")
        return f"<Run {name}: {s.get('status')}, {s.get('operations')} operations, in {self.directory}>"


#: Above this size in all, the five tables are read when asked for, not while the run draws.
READ_AHEAD_BYTES = 4 << 20


def _seed(seed: Optional[int]) -> Optional[int]:
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed is an integer, not {type(seed).__name__}")
    seed = int(seed)
    if not 0 <= seed <= MAX_SEED:
        raise CampaignError(
            f"--seed: value {seed} is out of range (allowed 0 to {MAX_SEED})",
            "<seed>",
            key="seed",
            message=f"value {seed} is out of range (allowed 0 to {MAX_SEED})",
        )
    return seed


def run(
    campaign: Source = None,
    *,
    seed: Optional[int] = None,
    out: Union[str, "os.PathLike[str]", None] = None,
    progress: _progress.Progress = None,
    replace: bool = False,
) -> Run:
    """Runs a campaign on the simulated station, as ``station run CAMPAIGN [--out OUT] [--seed N]``.

    ``campaign`` is a path to a campaign file, a dict with the file's keys, or ``None`` for the
    built-in default campaign. With ``out=`` the run writes the files ``station run`` writes
    there (with ``replace=True``: ``--replace``); without, into a temporary directory that goes
    with the returned ``Run``. The GIL is released while the campaign runs. Ctrl-C stops the run
    at the next operation boundary: the ``Run`` holds the results up to the stop (status
    ``stopped: ...``, ``interrupted`` true) and a ``RuntimeWarning`` says so. ``progress`` is a
    callable ``f(done, total)`` (operations), or ``True`` for a bar.

    Raises ``CampaignError`` for a campaign the CLI refuses, ``RunError`` when the results cannot
    be written.
    """
    path, text = split(campaign)
    seed = _seed(seed)
    directory, keep = out_dir(out, "contact-station-")
    callback, close = _progress.make(progress, "op", "campaign")
    try:
        result = Run(directory, _keep=keep)
        # The tables are read on this thread while the run's thread draws the plots.
        result.interrupted = _native.run(path, text, seed, directory, bool(replace), callback, result._read_ahead)
    finally:
        close()
    interrupted = result.interrupted
    if interrupted:
        warnings.warn(
            f"Ctrl-C stopped the run at an operation boundary; the Run holds the results up to the "
            f"stop ({result.summary.get('operations')} operations, status {result.status!r})",
            RuntimeWarning,
            stacklevel=2,
        )
    return result


def check(campaign: Source) -> Dict[str, Any]:
    """Checks a campaign as ``station check`` does: its name, seed, experiment, operations, plan
    and limits, or ``CampaignError`` saying exactly what is wrong."""
    if campaign is None:
        raise TypeError("check() needs a campaign file's path or a dict")
    path, text = split(campaign)
    return dict(_native.check(path, text))
