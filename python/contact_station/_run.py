"""``run`` and ``check``: one campaign, as ``station run`` and ``station check``."""

from __future__ import annotations

import json
import os
import re
import warnings
from functools import cached_property
from pathlib import Path
from typing import Any, Dict, Optional, Union

import numpy as np
import pandas as pd

from . import _frames, _native, _progress, _schema
from ._errors import CampaignError
from ._source import Source, out_dir, split

MAX_SEED = 2**63 - 1

_TRACE = re.compile(r"trace_(\d+)\.csv")


class Run:
    """The results of one campaign: the files ``station run`` writes, read as pandas and numpy.

    Each table is built the first time it is asked for. After ``run()`` a thread has parsed the
    files ahead (each up to 4 MB), so building a DataFrame is mostly pandas' assembly; a ``Run``
    of ``from_dir`` reads each file when asked for. ``directory`` is where the files are (a
    temporary directory, removed with the ``Run``, when ``run()`` had no ``out=``).
    """

    def __init__(
        self,
        directory: Union[str, "os.PathLike[str]"],
        *,
        interrupted: bool = False,
        _keep: Any = None,
        _prefetch: Any = None,
    ) -> None:
        self.directory = Path(directory)
        #: Whether Ctrl-C stopped the run (its results go up to the stop).
        self.interrupted = interrupted
        self._keep = _keep
        self._prefetch = _prefetch

    def _parsed(self, file: str) -> Any:
        """The prefetched parse of ``file``, or None (then the file is read when asked for)."""
        if self._prefetch is None:
            return None
        try:
            return self._prefetch.take(file)
        except KeyError:
            return None

    @classmethod
    def from_dir(cls, directory: Union[str, "os.PathLike[str]"]) -> "Run":
        """The results that ``station run --out DIR`` (or ``run(out=DIR)``) wrote into ``DIR``."""
        d = Path(directory)
        if not (d / "summary.json").is_file():
            raise FileNotFoundError(f"{d} holds no finished run (no summary.json)")
        return cls(d)

    def _table(self, name: str) -> pd.DataFrame:
        file, schema = _schema.FILES[name]
        return _frames.frame(self.directory / file, schema, self._parsed(file))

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
        text = self._parsed("summary.json")
        if text is None:
            with open(self.directory / "summary.json", "rb") as f:
                text = f.read()
        return json.loads(text)

    @cached_property
    def traces(self) -> Dict[int, np.ndarray]:
        """The kept traces (``[output] trace_ops``) by operation: structured arrays with the
        fields ``t_ms``, ``volts`` and ``amps`` of trace_<op>.csv."""
        # summary.json lists the files the run wrote; a directory without the list is looked at.
        listed = self.summary.get("files")
        names = listed if isinstance(listed, list) else os.listdir(self.directory)
        found = []
        for name in names:
            m = _TRACE.fullmatch(name) if isinstance(name, str) else None
            if m:
                found.append((int(m.group(1)), name))
        out: Dict[int, np.ndarray] = {}
        for op, name in sorted(found):
            out[op] = _frames.records(os.path.join(self.directory, name), _schema.TRACE, self._parsed(name))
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


#: Files larger than this are parsed when asked for, not ahead (docs/python.md, "Speed").
PREFETCH_LIMIT_BYTES = 4 << 20

#: What the run's thread parses once the run has ended: the tables, then summary.json, then the
#: kept traces, while the caller builds the DataFrames of those already parsed.
_PREFETCH = (
    [(file, _frames.native_schema(schema)) for file, schema in _schema.FILES.values()],
    _frames.native_schema(_schema.TRACE),
    PREFETCH_LIMIT_BYTES,
)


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
        interrupted, ahead = _native.run(path, text, seed, directory, bool(replace), callback, _PREFETCH)
    finally:
        close()
    result = Run(directory, interrupted=interrupted, _keep=keep, _prefetch=ahead)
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
