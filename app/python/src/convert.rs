//! Python values to TOML (a scenario or mission given as a dict) and columns to bytes.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A Python value as TOML: dicts (string keys; a `None` value leaves the key out), lists and
/// tuples, bool, int, float and str. `at` names the value in errors (`initial.x_m`).
pub fn to_toml(py: Python<'_>, v: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    let bad = |what: String| crate::errors::input_at(py, what, None, Some(at), None, None);
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        let i: i64 = v
            .extract()
            .map_err(|_| bad(format!("{at}: the integer {v} does not fit 64 bits")))?;
        return Ok(toml::Value::Integer(i));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, val) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| bad(format!("{at}: a key {k} is not a string")))?;
            if val.is_none() {
                continue;
            }
            let sub = if at.is_empty() {
                key.clone()
            } else {
                format!("{at}.{key}")
            };
            t.insert(key, to_toml(py, &val, &sub)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut a = Vec::new();
        for (i, item) in v.try_iter()?.enumerate() {
            a.push(to_toml(py, &item?, &format!("{at}[{i}]"))?);
        }
        return Ok(toml::Value::Array(a));
    }
    // numpy scalars and anything else with __float__ / __int__.
    if let Ok(f) = v.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    let type_name = v
        .get_type()
        .name()
        .map_or_else(|_| "?".to_string(), |n| n.to_string());
    Err(bad(format!(
        "{at}: a {type_name} cannot be written in a scenario (expected a dict, list, bool, int, float or str)"
    )))
}

/// `values` as the bytes of little-endian f64s (numpy's `frombuffer` reads them).
pub fn f64_bytes<'py>(py: Python<'py>, values: &[f64]) -> PyResult<Bound<'py, PyBytes>> {
    PyBytes::new_with(py, values.len() * 8, |buf| {
        for (chunk, v) in buf.chunks_exact_mut(8).zip(values) {
            chunk.copy_from_slice(&v.to_le_bytes());
        }
        Ok(())
    })
}

/// A picture's size from Python's `width` and `height`, as the library checks it; the error
/// names the argument out of range.
pub fn picture_size(
    py: Python<'_>,
    width: u32,
    height: u32,
) -> PyResult<dynasim_ops::render_cmd::Size> {
    dynasim_ops::render_cmd::Size::new(width, height).map_err(|e| {
        use dynasim_ops::render_cmd::Size;
        let field = match (Size::MIN_PX..=Size::MAX_PX).contains(&width) {
            true => "height",
            false => "width",
        };
        crate::errors::argument(py, field, e.to_string())
    })
}
