//! Python values to TOML (a scenario or mission given as a dict) and columns to bytes.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// How deep a scenario given as a dict may nest (a scenario file nests 4 deep; a dict that
/// contains itself would recurse until the stack overflows).
pub const MAX_DEPTH: usize = 32;

/// The most values a scenario given as a dict may hold in all (dicts, lists and scalars):
/// about what the 32 MiB a scenario file may have holds.
pub const MAX_VALUES: usize = 2_000_000;

/// A Python value as TOML: dicts (string keys; a `None` value leaves the key out), lists and
/// tuples, bool, int, float and str. `at` names the value in errors (`initial.x_m`). At most
/// [`MAX_DEPTH`] deep and [`MAX_VALUES`] values, counted as they are read.
pub fn to_toml(py: Python<'_>, v: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    let mut left = MAX_VALUES;
    value_to_toml(py, v, at, 0, &mut left)
}

fn value_to_toml(
    py: Python<'_>,
    v: &Bound<'_, PyAny>,
    at: &str,
    depth: usize,
    left: &mut usize,
) -> PyResult<toml::Value> {
    let bad = |what: String| crate::errors::input_at(py, what, None, Some(at), None, None);
    let shown = if at.is_empty() { "the scenario" } else { at };
    if depth > MAX_DEPTH {
        return Err(bad(format!(
            "{shown}: nested more than {MAX_DEPTH} deep (a dict or list that contains itself?)"
        )));
    }
    if *left == 0 {
        return Err(bad(format!(
            "{shown}: more than {MAX_VALUES} values in all, past what a scenario file may hold"
        )));
    }
    *left -= 1;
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
            t.insert(key, value_to_toml(py, &val, &sub, depth + 1, left)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut a = Vec::new();
        for (i, item) in v.try_iter()?.enumerate() {
            a.push(value_to_toml(
                py,
                &item?,
                &format!("{at}[{i}]"),
                depth + 1,
                left,
            )?);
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

/// Little-endian f64 bytes (numpy's `tobytes()`) as numbers; a trailing part of fewer than
/// 8 bytes is left out (the callers check the length first).
pub fn f64_values(bytes: &[u8]) -> Vec<f64> {
    bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
        .collect()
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
