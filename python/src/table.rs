//! A result CSV handed to pandas as blocks: the columns of one dtype in one 2-D buffer, laid out
//! as pandas' block manager keeps them (one row of the buffer per column), so a DataFrame is
//! built without a copy or a pass per column.
//!
//! Each column's kind comes from the caller's schema, or, for a column it does not name, from
//! the values (all integers: `int`; all numbers or empty: `float`; else `cat`):
//!
//! | kind    | block                                   | pandas dtype |
//! |---------|-----------------------------------------|--------------|
//! | `int`   | every `int` column: i64, (k, rows)      | `int64`      |
//! | `float` | every `float` column: f64, (k, rows)    | `float64`    |
//! | `bool`  | every `bool` column: u8, (k, rows)      | `bool`       |
//! | `int?`  | one column: i64 and a mask (1 = missing)| `Int64`      |
//! | `cat`   | one column: i32 codes (-1 empty), names | `category`   |
//! | `str`   | one column: a list of str               | `str`/object |
//!
//! An `int` column with an empty cell is `int?`. Buffers are `bytearray`s in the machine's byte
//! order, so numpy takes them writable and without a copy.
//!
//! # Contract
//! - The cells are those of [`crate::csvparse`]: a number is the f64 nearest its decimal text.
//! - A cell that does not fit its column's kind raises `ValueError` naming file, row and column.

use crate::csvparse::{parse_file, Builder, Kind, Parsed};
use crate::records::{parse_records, Records};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyList, PyTuple};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A column's parts (one per chunk of the file), by what it becomes.
enum Group {
    Int,
    NullableInt,
    Float,
    Bool,
    Cat,
    Str,
}

fn group(parts: &[Builder], declared: Option<Kind>) -> Group {
    match parts.first() {
        Some(Builder::Int(..)) => {
            let missing = parts
                .iter()
                .any(|b| matches!(b, Builder::Int(_, m) if m.contains(&1)));
            if declared == Some(Kind::NullableInt) || missing {
                Group::NullableInt
            } else {
                Group::Int
            }
        }
        Some(Builder::Bool(_)) => Group::Bool,
        Some(Builder::Cat(..)) => Group::Cat,
        Some(Builder::Str(_)) => Group::Str,
        _ => Group::Float,
    }
}

/// Writes `src` into the front of `dst` in the machine's byte order; the bytes written.
fn put<T: Copy, const N: usize>(dst: &mut [u8], src: &[T], f: fn(T) -> [u8; N]) -> usize {
    for (d, &x) in dst.chunks_exact_mut(N).zip(src) {
        d.copy_from_slice(&f(x));
    }
    src.len() * N
}

/// One `bytearray` of `width`-byte cells holding `columns` one after the other, each written by
/// `fill` (which returns the bytes it wrote).
fn block<'py, C>(
    py: Python<'py>,
    columns: &[C],
    rows: usize,
    width: usize,
    fill: impl Fn(&mut [u8], &C) -> usize,
) -> PyResult<Bound<'py, PyByteArray>> {
    PyByteArray::new_with(py, columns.len() * rows * width, |buf| {
        let mut at = 0;
        for c in columns {
            at += fill(&mut buf[at..], c);
        }
        Ok(())
    })
}

/// The i64 values of an int column's parts, written into `dst`.
fn put_ints(dst: &mut [u8], parts: &[Builder]) -> usize {
    let mut at = 0;
    for b in parts {
        if let Builder::Int(v, _) = b {
            at += put(&mut dst[at..], v, i64::to_ne_bytes);
        }
    }
    at
}

/// The missing-masks of an int column's parts, written into `dst`.
fn put_mask(dst: &mut [u8], parts: &[Builder]) -> usize {
    let mut at = 0;
    for b in parts {
        if let Builder::Int(_, m) = b {
            dst[at..at + m.len()].copy_from_slice(m);
            at += m.len();
        }
    }
    at
}

fn put_floats(dst: &mut [u8], parts: &[Builder]) -> usize {
    let mut at = 0;
    for b in parts {
        if let Builder::Float(v) = b {
            at += put(&mut dst[at..], v.values(), f64::to_ne_bytes);
        }
    }
    at
}

fn put_bools(dst: &mut [u8], parts: &[Builder]) -> usize {
    let mut at = 0;
    for b in parts {
        if let Builder::Bool(v) = b {
            dst[at..at + v.len()].copy_from_slice(v);
            at += v.len();
        }
    }
    at
}

/// A category column's codes and categories, its parts' categories joined in order of appearance.
fn cat_block<'py>(
    py: Python<'py>,
    parts: &[Builder],
    rows: usize,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let mut cats: Vec<&[u8]> = Vec::new();
    let maps: Vec<Vec<i32>> = parts
        .iter()
        .map(|b| match b {
            Builder::Cat(_, theirs, _) => theirs
                .iter()
                .map(|k| match cats.iter().position(|c| *c == k.as_slice()) {
                    Some(i) => i as i32,
                    None => {
                        cats.push(k);
                        cats.len() as i32 - 1
                    }
                })
                .collect(),
            _ => Vec::new(),
        })
        .collect();
    let codes = PyByteArray::new_with(py, rows * 4, |buf| {
        let mut at = 0;
        for (b, map) in parts.iter().zip(&maps) {
            if let Builder::Cat(v, _, _) = b {
                for (d, &c) in buf[at..].chunks_exact_mut(4).zip(v) {
                    let g = if c < 0 { c } else { map[c as usize] };
                    d.copy_from_slice(&g.to_ne_bytes());
                }
                at += v.len() * 4;
            }
        }
        Ok(())
    })?;
    let names: Vec<String> = cats
        .iter()
        .map(|c| String::from_utf8_lossy(c).into_owned())
        .collect();
    Ok((codes.into_any(), PyList::new(py, names)?.into_any()))
}

/// Writes a column's parts into a block, returning the bytes written.
type Fill = fn(&mut [u8], &[Builder]) -> usize;

/// A block's tuple: `(kind, positions, data, extra)`.
fn entry<'py>(
    py: Python<'py>,
    kind: &str,
    positions: &[usize],
    data: Bound<'py, PyAny>,
    extra: Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyTuple>> {
    PyTuple::new(
        py,
        [
            kind.into_pyobject(py)?.into_any(),
            PyList::new(py, positions)?.into_any(),
            data,
            extra,
        ],
    )
}

/// A schema, converted once: column names to kinds.
#[pyclass(frozen, module = "contact_station._native")]
pub struct Schema {
    kinds: HashMap<String, Kind>,
}

#[pymethods]
impl Schema {
    /// `schema` maps column names to kinds (`int`, `int?`, `float`, `bool`, `cat`, `str`).
    #[new]
    fn new(schema: HashMap<String, String>) -> PyResult<Schema> {
        let mut kinds = HashMap::new();
        for (k, v) in schema {
            let kind = Kind::of(&v)
                .ok_or_else(|| PyValueError::new_err(format!("column {k}: no kind {v}")))?;
            kinds.insert(k, kind);
        }
        Ok(Schema { kinds })
    }
}

/// Parses the CSV at `path` into `(names, rows, blocks)`, each block `(kind, positions, data,
/// extra)` as the module's table says, each column of the kind `schema` gives its name.
#[pyfunction]
pub fn read_table<'py>(
    py: Python<'py>,
    path: PathBuf,
    schema: PyRef<'py, Schema>,
) -> PyResult<Table<'py>> {
    let kinds = &schema.kinds;
    let parsed = py
        .detach(|| parse_file(&path, |name| kinds.get(name).copied()))
        .map_err(PyValueError::new_err)?;
    table_of(py, parsed, kinds)
}

/// What `read_table` returns: `(names, rows, blocks)`.
type Table<'py> = (Vec<String>, usize, Bound<'py, PyList>);

/// What `read_records` returns: `(names, rows, records)`.
type RecordsOut<'py> = (Vec<String>, usize, Bound<'py, PyByteArray>);

/// A parsed table as `read_table` returns it: the blocks handed to Python.
fn table_of<'py>(
    py: Python<'py>,
    parsed: Parsed,
    kinds: &HashMap<String, Kind>,
) -> PyResult<Table<'py>> {
    let rows = parsed.rows;
    let (mut ints, mut floats, mut bools) = (Vec::new(), Vec::new(), Vec::new());
    let out = PyList::empty(py);
    for (j, parts) in parsed.columns.iter().enumerate() {
        let none = || py.None().into_bound(py);
        match group(parts, kinds.get(&parsed.names[j]).copied()) {
            Group::Int => ints.push(j),
            Group::Float => floats.push(j),
            Group::Bool => bools.push(j),
            Group::NullableInt => {
                let values = block(py, &[parts], rows, 8, |d, p| put_ints(d, p))?;
                let mask = block(py, &[parts], rows, 1, |d, p| put_mask(d, p))?;
                out.append(entry(py, "int?", &[j], values.into_any(), mask.into_any())?)?;
            }
            Group::Cat => {
                let (codes, cats) = cat_block(py, parts, rows)?;
                out.append(entry(py, "cat", &[j], codes, cats)?)?;
            }
            Group::Str => {
                let cells: Vec<&String> = parts
                    .iter()
                    .flat_map(|b| match b {
                        Builder::Str(v) => v.as_slice(),
                        _ => &[][..],
                    })
                    .collect();
                out.append(entry(
                    py,
                    "str",
                    &[j],
                    PyList::new(py, cells)?.into_any(),
                    none(),
                )?)?;
            }
        }
    }
    let cols = &parsed.columns;
    let shared: [(&str, &Vec<usize>, usize, Fill); 3] = [
        ("int", &ints, 8, put_ints),
        ("float", &floats, 8, put_floats),
        ("bool", &bools, 1, put_bools),
    ];
    for (kind, members, width, fill) in shared {
        if members.is_empty() {
            continue;
        }
        let data = block(py, members, rows, width, |d, &j| fill(d, &cols[j]))?;
        out.append(entry(
            py,
            kind,
            members,
            data.into_any(),
            py.None().into_bound(py),
        )?)?;
    }
    Ok((parsed.names, rows, out))
}

/// Parses the CSV at `path`, every column a number, into `(names, rows, records)`: the values
/// row after row, as a numpy record array of f64 fields holds them. A file without a quote is
/// parsed straight into rows ([`crate::records`]); one with a quote column by column, then laid
/// out in rows.
#[pyfunction]
pub fn read_records<'py>(
    py: Python<'py>,
    path: PathBuf,
    schema: PyRef<'py, Schema>,
) -> PyResult<RecordsOut<'py>> {
    let kinds = &schema.kinds;
    let parsed = py
        .detach(|| records_of_file(&path, kinds))
        .map_err(PyValueError::new_err)?;
    records_out(py, parsed)
}

/// The rows of a numbers-only CSV, parsed directly or, for a file with a quote, column by column.
enum ParsedRecords {
    Rows(Records),
    Columns(PathBuf, Parsed),
}

/// Parses the numbers-only CSV at `path` (no GIL needed).
fn records_of_file(path: &Path, kinds: &HashMap<String, Kind>) -> Result<ParsedRecords, String> {
    Ok(match parse_records(path)? {
        Some(r) => ParsedRecords::Rows(r),
        None => ParsedRecords::Columns(
            path.to_path_buf(),
            parse_file(path, |name| kinds.get(name).copied())?,
        ),
    })
}

/// Parsed rows as `read_records` returns them.
fn records_out(py: Python<'_>, parsed: ParsedRecords) -> PyResult<RecordsOut<'_>> {
    let (path, parsed) = match parsed {
        ParsedRecords::Rows(r) => {
            let data = PyByteArray::new_with(py, r.values.len() * 8, |buf| {
                put(buf, &r.values, f64::to_ne_bytes);
                Ok(())
            })?;
            return Ok((r.names, r.rows, data));
        }
        ParsedRecords::Columns(path, parsed) => (path, parsed),
    };
    let mut columns = Vec::with_capacity(parsed.columns.len());
    for (name, parts) in parsed.names.iter().zip(&parsed.columns) {
        let values: Option<Vec<&[f64]>> = parts
            .iter()
            .map(|b| match b {
                Builder::Float(v) => Some(v.values()),
                _ => None,
            })
            .collect();
        let values = values.ok_or_else(|| {
            PyValueError::new_err(format!("{}: column {name} is not numbers", path.display()))
        })?;
        columns.push(values);
    }
    let chunks = columns.first().map_or(0, Vec::len);
    let width = columns.len() * 8;
    let data = PyByteArray::new_with(py, parsed.rows * width, |buf| {
        let mut rows = buf.chunks_exact_mut(width.max(1));
        for chunk in 0..chunks {
            let n = columns[0][chunk].len();
            for (r, row) in (0..n).zip(&mut rows) {
                for (cell, col) in row.chunks_exact_mut(8).zip(&columns) {
                    cell.copy_from_slice(&col[chunk][r].to_ne_bytes());
                }
            }
        }
        Ok(())
    })?;
    Ok((parsed.names, parsed.rows, data))
}
