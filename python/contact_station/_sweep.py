"""``sweep``: a grid of campaigns, on a thread pool here or mapped over Dask workers."""

from __future__ import annotations

import concurrent.futures as cf
import json
import os
import time
from functools import cached_property
from pathlib import Path
from typing import Any, Dict, Iterator, List, Optional, Sequence, Union

import pandas as pd

from . import _frames, _native, _progress, _schema
from ._run import Run
from ._source import Source, out_dir, split


class Runs(Sequence[Run]):
    """The sweep's campaigns in grid order, each a ``Run`` read from its directory on demand."""

    def __init__(self, directory: Path, dirs: List[str]) -> None:
        self._directory = directory
        self._dirs = dirs

    def __len__(self) -> int:
        return len(self._dirs)

    def __getitem__(self, i):  # type: ignore[override]
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        return Run.from_dir(self._directory / self._dirs[i])

    def __iter__(self) -> Iterator[Run]:
        return (self[i] for i in range(len(self)))


class Sweep:
    """The results of a sweep: sweep.csv, sweep-summary.json and each campaign's ``Run``."""

    def __init__(self, directory: Union[str, "os.PathLike[str]"], *, _keep: Any = None) -> None:
        self.directory = Path(directory)
        self._keep = _keep

    @classmethod
    def from_dir(cls, directory: Union[str, "os.PathLike[str]"]) -> "Sweep":
        """The results ``station sweep FILE --out DIR`` (or ``station sweep merge ... --out DIR``)
        wrote into ``DIR``."""
        return cls(directory)

    @cached_property
    def table(self) -> pd.DataFrame:
        """sweep.csv: one row per campaign, its settings, status and means."""
        return _frames.frame(self.directory / "sweep.csv", _schema.SWEEP)

    @cached_property
    def summary(self) -> Dict[str, Any]:
        """sweep-summary.json as a dict: the grid, statuses, the fitted reduction
        ``T'_e = max(0, T'_m - c)`` per current, the eq. 2.26 energy check."""
        with open(self.directory / "sweep-summary.json", encoding="utf-8") as f:
            return json.load(f)

    @cached_property
    def runs(self) -> Runs:
        """Each grid point's ``Run``, by grid index."""
        return Runs(self.directory, list(self.table["dir"]))

    def __repr__(self) -> str:
        s = self.summary
        return f"<Sweep {s.get('name')}: {s.get('campaigns')} campaigns, in {self.directory}>"


def _point(index: int, text: str, file: str, out: str) -> str:
    """A Dask task: grid point ``index`` of the sweep with ``text``, run into ``out``."""
    return _native.sweep_point(text, file, index, out)


# How often the calling thread looks for Ctrl-C while the campaigns run.
_LOOK_EVERY_S = 0.05


def _on_threads(job, indices: List[int], jobs: Optional[int], tick) -> List[str]:
    outcomes: Dict[int, str] = {}
    pool = cf.ThreadPoolExecutor(max_workers=jobs or os.cpu_count() or 1)
    futures = {pool.submit(job.run_point, i): i for i in indices}
    pending = set(futures)
    try:
        while pending:
            # A wait with a timeout: Ctrl-C is seen within one look even without a signal.
            done, pending = cf.wait(pending, timeout=_LOOK_EVERY_S, return_when=cf.FIRST_COMPLETED)
            for f in done:
                outcomes[futures[f]] = f.result()
            if done:
                tick(len(outcomes))
    except BaseException:
        # Ctrl-C or a failed point: no new campaign starts, and the running ones stop at their
        # next operation boundary with their results up to there, as a run does at Ctrl-C.
        for f in futures:
            f.cancel()
        job.stop()
        pool.shutdown(wait=True)
        raise
    pool.shutdown(wait=True)
    return [outcomes[i] for i in indices]


def _on_dask(client, job, indices: List[int], out: str, tick) -> List[str]:
    from distributed import as_completed

    text, file = job.text
    futures = client.map(_point, indices, text=text, file=file, out=out, pure=False)
    done = 0
    try:
        for _ in as_completed(futures):
            done += 1
            tick(done)
    except BaseException:
        client.cancel(futures)
        raise
    return client.gather(futures)


def sweep(
    sweep: Source,
    *,
    client: Any = None,
    jobs: Optional[int] = None,
    out: Union[str, "os.PathLike[str]", None] = None,
    replace: bool = False,
    progress: _progress.Progress = None,
) -> Sweep:
    """Runs a sweep (a campaign file with a ``[sweep]`` table of lists), as ``station sweep FILE``.

    Without ``client`` the campaigns run on ``jobs`` threads (default: one per core), the GIL
    released. With a ``dask.distributed.Client`` they are mapped over its workers, each running
    one grid point into its directory under ``out`` (so the workers must share ``out``'s file
    system: one machine, or a cluster file system); ``jobs`` is then the cluster's business.
    Either way each point is seeded from its grid position, and the table is the one
    ``station sweep`` writes. ``out``, ``replace`` and ``progress`` (campaigns done) as for
    ``run``. Ctrl-C starts no more campaigns, stops the running ones at their next operation
    boundary (each writes its results up to the stop into its directory, as ``run`` does) and
    raises ``KeyboardInterrupt``: a sweep's table and summary need every point, so there is no
    partial ``Sweep``. On Dask, tasks not yet started are cancelled and running ones end on their
    workers.
    """
    path, text = split(sweep, "sweep")
    if path is None and text is None:
        raise TypeError("sweep() needs a sweep file's path or a dict")
    directory, keep = out_dir(out, "contact-station-sweep-")
    job = _native.SweepJob(path, text, directory, bool(replace))
    indices = [i for i, _, _ in job.points()]
    callback, close = _progress.make(progress, "campaign", "sweep")

    def tick(done: int) -> None:
        if callback is not None:
            callback(done, len(indices))

    started = time.perf_counter()
    try:
        if client is None:
            outcomes = _on_threads(job, indices, jobs, tick)
        else:
            outcomes = _on_dask(client, job, indices, os.path.abspath(directory), tick)
        job.finish(list(outcomes), time.perf_counter() - started)
    except BaseException:
        job.close()
        raise
    finally:
        close()
    return Sweep(directory, _keep=keep)
