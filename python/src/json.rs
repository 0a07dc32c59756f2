//! A JSON file (a run's `summary.json`) read straight into Python objects: one pass of
//! `serde_json` that builds the dicts, lists and scalars as it parses, with no tree in between.
//!
//! # Contract
//! - The objects equal what Python's `json.loads` gives for the text, in the same key order: a
//!   number with a fraction or an exponent is the nearest float (`float_roundtrip`), an integer
//!   is an `int`, `null` is `None`.
//! - Text `serde_json` refuses (and `json.loads` may take, e.g. `NaN`, or an integer beyond
//!   64 bits) raises `ValueError`, so the caller can fall back to `json.loads`.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyNone};
use serde::de::{DeserializeSeed, Deserializer, Error, MapAccess, SeqAccess, Visitor};
use std::borrow::Cow;
use std::convert::Infallible;
use std::fmt;
use std::path::PathBuf;

/// Reads the JSON file at `path` into Python objects.
#[pyfunction]
pub fn read_json(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyAny>> {
    let bytes = std::fs::read(&path).map_err(|e| {
        PyValueError::new_err(format!("{}: cannot read the file: {e}", path.display()))
    })?;
    let mut de = serde_json::Deserializer::from_slice(&bytes);
    let value = Objects(py)
        .deserialize(&mut de)
        .and_then(|v| de.end().map(|()| v))
        .map_err(|e| PyValueError::new_err(format!("{}: {e}", path.display())))?;
    Ok(value)
}

/// Builds the Python object of the JSON value it is handed.
#[derive(Clone, Copy)]
struct Objects<'py>(Python<'py>);

impl<'de, 'py> DeserializeSeed<'de> for Objects<'py> {
    type Value = Bound<'py, PyAny>;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

fn py_err<E: Error>(e: PyErr) -> E {
    E::custom(e.to_string())
}

/// A conversion that cannot fail.
fn never<E>(e: Infallible) -> E {
    match e {}
}

impl<'de, 'py> Visitor<'de> for Objects<'py> {
    type Value = Bound<'py, PyAny>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a JSON value")
    }

    fn visit_bool<E: Error>(self, v: bool) -> Result<Self::Value, E> {
        Ok(v.into_pyobject(self.0)
            .map_err(never)?
            .to_owned()
            .into_any())
    }

    fn visit_i64<E: Error>(self, v: i64) -> Result<Self::Value, E> {
        Ok(v.into_pyobject(self.0).map_err(never)?.into_any())
    }

    fn visit_u64<E: Error>(self, v: u64) -> Result<Self::Value, E> {
        Ok(v.into_pyobject(self.0).map_err(never)?.into_any())
    }

    fn visit_f64<E: Error>(self, v: f64) -> Result<Self::Value, E> {
        Ok(v.into_pyobject(self.0).map_err(never)?.into_any())
    }

    fn visit_str<E: Error>(self, v: &str) -> Result<Self::Value, E> {
        Ok(v.into_pyobject(self.0).map_err(never)?.into_any())
    }

    fn visit_unit<E: Error>(self) -> Result<Self::Value, E> {
        Ok(PyNone::get(self.0).to_owned().into_any())
    }

    fn visit_none<E: Error>(self) -> Result<Self::Value, E> {
        self.visit_unit()
    }

    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let list = PyList::empty(self.0);
        while let Some(v) = seq.next_element_seed(self)? {
            list.append(v).map_err(py_err)?;
        }
        Ok(list.into_any())
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let dict = PyDict::new(self.0);
        while let Some(k) = map.next_key::<Cow<'de, str>>()? {
            let v = map.next_value_seed(self)?;
            dict.set_item(k.as_ref(), v).map_err(py_err)?;
        }
        Ok(dict.into_any())
    }
}
