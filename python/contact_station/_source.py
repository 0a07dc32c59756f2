"""A campaign, sweep or switch as the native module takes it: a path, or TOML text made from a
mapping with the file's keys."""

from __future__ import annotations

import atexit
import json
import os
import tempfile
import weakref
from typing import Any, Mapping, Optional, Tuple, Union

from . import _native

Source = Union[str, "os.PathLike[str]", Mapping[str, Any], None]


def _plain(o: Any) -> Any:
    item = getattr(o, "item", None)  # numpy scalars
    if callable(item):
        return item()
    if isinstance(o, (tuple, set, frozenset)):
        return list(o)
    raise TypeError(f"a campaign value of type {type(o).__name__} has no TOML form")


def toml_text(mapping: Mapping[str, Any]) -> str:
    """The TOML text of a mapping with a campaign (sweep, switch) file's keys."""
    return _native.toml_of_json(json.dumps(mapping, default=_plain))


def split(source: Source, what: str = "campaign") -> Tuple[Optional[str], Optional[str]]:
    """``(path, text)``: one of them, or neither for the built-in default campaign."""
    if source is None:
        return None, None
    if isinstance(source, Mapping):
        return None, toml_text(source)
    if isinstance(source, (str, os.PathLike)):
        return os.fspath(source), None
    raise TypeError(f"a {what} is a path to its file or a dict with its keys, not {type(source).__name__}")


class Scratch:
    """A temporary directory that lives as long as this object. When the object goes, the
    directory is handed to a background thread that removes it (``_native.remove_later``), so
    dropping a ``Run`` costs the caller no file system work. At interpreter exit the package waits
    until every such directory is gone."""

    def __init__(self, prefix: str) -> None:
        self.name = tempfile.mkdtemp(prefix=prefix)
        self._finalizer = weakref.finalize(self, _native.remove_later, self.name)

    def cleanup(self) -> None:
        """Hands the directory over for removal now."""
        self._finalizer()

    def __repr__(self) -> str:
        return f"<Scratch {self.name}>"


# At exit: every directory handed over is waited for, and a finalizer that runs later (weakref's
# own exit hook may come after this one) removes its directory before it returns.
atexit.register(_native.finish_removals)


def out_dir(out: Union[str, "os.PathLike[str]", None], prefix: str) -> Tuple[str, Any]:
    """The directory a command writes into, and what keeps it: ``out``, or a temporary directory
    that lives as long as the object kept (its results)."""
    if out is not None:
        return os.fspath(out), None
    keep = Scratch(prefix)
    return keep.name, keep
