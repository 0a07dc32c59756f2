"""Type stubs of the contact_station package (docs/python.md)."""

import os
from typing import Any, Callable, Dict, Iterator, Mapping, Optional, Sequence, Union, overload

import numpy as np
import pandas as pd

from . import rocker as rocker

__version__: str

PathLike = Union[str, os.PathLike[str]]
Source = Union[PathLike, Mapping[str, Any]]
Progress = Union[None, bool, Callable[[int, int], object]]

class CampaignError(ValueError):
    """A campaign, sweep or switch file (or dict) the station refuses; ``str(e)`` is the CLI's
    message."""

    file: str
    line: Optional[int]
    column: Optional[int]
    key: Optional[str]
    value: Optional[str]
    allowed: Optional[str]
    message: str
    def __init__(
        self,
        text: str,
        file: str,
        line: Optional[int] = ...,
        column: Optional[int] = ...,
        key: Optional[str] = ...,
        message: str = ...,
    ) -> None: ...

class RunError(RuntimeError):
    """A run, sweep or merge that could not write its results."""

    exit_code: int
    def __init__(self, message: str, exit_code: int = ...) -> None: ...

class Run:
    """The results of one campaign, as ``station run`` writes them."""

    directory: os.PathLike[str]
    interrupted: bool
    def __init__(self, directory: PathLike, *, interrupted: bool = ..., _keep: Any = ...) -> None: ...
    @classmethod
    def from_dir(cls, directory: PathLike) -> Run: ...
    @property
    def operations(self) -> pd.DataFrame: ...
    @property
    def truth(self) -> pd.DataFrame: ...
    @property
    def cycles(self) -> pd.DataFrame: ...
    @property
    def resistance(self) -> pd.DataFrame: ...
    @property
    def faults(self) -> pd.DataFrame: ...
    @property
    def summary(self) -> Dict[str, Any]: ...
    @property
    def traces(self) -> Dict[int, np.ndarray]: ...
    @property
    def status(self) -> str: ...
    @property
    def verdict(self) -> Optional[str]: ...

class Runs(Sequence[Run]):
    """A sweep's campaigns in grid order, each read on demand."""

    def __len__(self) -> int: ...
    @overload
    def __getitem__(self, i: int) -> Run: ...
    @overload
    def __getitem__(self, i: slice) -> list[Run]: ...
    def __iter__(self) -> Iterator[Run]: ...

class Sweep:
    """The results of a sweep, as ``station sweep`` writes them."""

    directory: os.PathLike[str]
    def __init__(self, directory: PathLike, *, _keep: Any = ...) -> None: ...
    @classmethod
    def from_dir(cls, directory: PathLike) -> Sweep: ...
    @property
    def table(self) -> pd.DataFrame: ...
    @property
    def summary(self) -> Dict[str, Any]: ...
    @property
    def runs(self) -> Runs: ...

def run(
    campaign: Optional[Source] = ...,
    *,
    seed: Optional[int] = ...,
    out: Optional[PathLike] = ...,
    progress: Progress = ...,
    replace: bool = ...,
) -> Run:
    """Runs a campaign as ``station run`` does (docs/python.md)."""

def check(campaign: Source) -> Dict[str, Any]:
    """Checks a campaign as ``station check`` does; raises ``CampaignError``."""

def sweep(
    sweep: Source,
    *,
    client: Any = ...,
    jobs: Optional[int] = ...,
    out: Optional[PathLike] = ...,
    replace: bool = ...,
    progress: Progress = ...,
) -> Sweep:
    """Runs a sweep as ``station sweep`` does, on threads or over a Dask client."""

def default_campaign() -> str:
    """The built-in default campaign's TOML text."""
