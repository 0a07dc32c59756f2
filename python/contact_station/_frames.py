"""Result CSVs as pandas DataFrames, parsed in Rust (``_native.read_table``) into blocks.

The native parser hands the columns of one dtype (every float, every int, every bool column)
as one 2-D buffer laid out as pandas' block manager keeps it, so a DataFrame is assembled from
its blocks (``pandas.api.internals.create_dataframe_from_blocks``) with no copy and no pass per
column. A pandas without that function gets the same DataFrame from a dict of the blocks' rows.
"""

from __future__ import annotations

import functools
import os
from typing import Any, Dict, List, Mapping, Tuple, Union

import numpy as np
import pandas as pd

from . import _native

PathLike = Union[str, "os.PathLike[str]"]

_FAST_CODES = tuple(int(x) for x in pd.__version__.split(".")[:2]) >= (2, 1)

try:
    from pandas.api.internals import create_dataframe_from_blocks as _from_blocks
except ImportError:  # pandas before 3.0
    _from_blocks = None

_NUMPY = {"int": np.int64, "float": np.float64, "bool": np.bool_}

# The dtype the DataFrame constructor gives a column of str: object, or pandas 3's str.
_STR = pd.DataFrame({"s": np.array([""], dtype=object)})["s"].dtype


@functools.lru_cache(maxsize=4096)
def _category(categories: Tuple[str, ...]) -> pd.CategoricalDtype:
    # A CategoricalDtype costs ~0.1 ms to make; the files' word columns have few, recurring sets.
    return pd.CategoricalDtype(list(categories))


@functools.lru_cache(maxsize=256)
def _header(names: Tuple[str, ...]) -> pd.Index:
    # Making an Index of 20 names costs ~35 us, a view of one 1 us; each frame gets its own
    # view, so setting one frame's ``columns.name`` leaves the others alone.
    return pd.Index(names)


# The native form of each schema in use, by identity (the schemas are module constants).
_NATIVE_SCHEMAS: Dict[int, Tuple[Mapping[str, str], Any]] = {}


def _native_schema(schema: Mapping[str, str]):
    hit = _NATIVE_SCHEMAS.get(id(schema))
    if hit is None or hit[0] is not schema:
        if len(_NATIVE_SCHEMAS) >= 64:
            _NATIVE_SCHEMAS.clear()
        hit = (schema, _native.Schema(dict(schema)))
        _NATIVE_SCHEMAS[id(schema)] = hit
    return hit[1]


def _categorical(codes, categories) -> pd.Categorical:
    dtype = _category(tuple(categories))
    if _FAST_CODES:
        return pd.Categorical.from_codes(codes, dtype=dtype, validate=False)
    return pd.Categorical.from_codes(codes, dtype=dtype)


def _block(kind: str, width: int, rows: int, data, extra):
    """A block's values: a (width, rows) numpy array, or a 1-D pandas extension array."""
    if kind in _NUMPY:
        return np.frombuffer(data, dtype=_NUMPY[kind]).reshape(width, rows)
    if kind == "cat":
        return _categorical(np.frombuffer(data, dtype=np.int32), extra)
    if kind == "int?":
        values = np.frombuffer(data, dtype=np.int64)
        return pd.arrays.IntegerArray(values, np.frombuffer(extra, dtype=np.bool_))
    values = np.array(data, dtype=object)
    return values.reshape(1, rows) if _STR == object else pd.array(values, dtype=_STR)


def _blocks(table: Any) -> Tuple[List[str], int, list]:
    names, rows, parsed = table
    blocks = [(_block(kind, len(positions), rows, data, extra), tuple(positions)) for kind, positions, data, extra in parsed]
    return names, rows, blocks


def _by_name(names: List[str], blocks: list) -> Dict[str, object]:
    found: Dict[int, object] = {}
    for values, positions in blocks:
        for k, j in enumerate(positions):
            found[j] = values[k] if isinstance(values, np.ndarray) else values
    return {names[j]: found[j] for j in range(len(names))}


@functools.lru_cache(maxsize=64)
def _record(names: Tuple[str, ...]) -> np.dtype:
    return np.dtype((np.record, [(n, np.float64) for n in names]))


def records(path: PathLike, schema: Mapping[str, str]) -> np.recarray:
    """The CSV at ``path``, every column a number, as a numpy record array of float64 fields."""
    names, rows, data = _native.read_records(os.fspath(path), _native_schema(schema))
    if not names:
        return np.recarray(0, dtype=[])
    return np.frombuffer(data, dtype=_record(tuple(names))).view(np.recarray)


# Empty frames by schema and header: an empty table (faults.csv of most runs, resistance.csv of
# Experiment 1) is a copy of the first one built, at a third of the cost of building it.
_EMPTY: Dict[Tuple[int, Tuple[str, ...]], pd.DataFrame] = {}


def frame(path: PathLike, schema: Mapping[str, str]) -> pd.DataFrame:
    """The CSV at ``path`` as a DataFrame with the file's column names and the schema's dtypes."""
    native = _native_schema(schema)
    parsed = _native.read_table(os.fspath(path), native)
    names, rows = parsed[0], parsed[1]
    if rows == 0 and names:
        key = (id(native), tuple(names))
        empty = _EMPTY.get(key)
        if empty is None:
            empty = _EMPTY.setdefault(key, _assemble(parsed))
        return empty.copy()
    return _assemble(parsed)


def _assemble(parsed: Any) -> pd.DataFrame:
    if _from_blocks is None:
        names, rows, blocks = _blocks(parsed)
        return pd.DataFrame(_by_name(names, blocks), copy=False)
    names, rows, parsed = parsed
    if not names:
        return pd.DataFrame()
    placed = [
        (_block(kind, len(positions), rows, data, extra), np.array(positions, dtype=np.intp))
        for kind, positions, data, extra in parsed
    ]
    return _from_blocks(placed, pd.RangeIndex(rows), _header(tuple(names)).view())
