//! The vehicle list, the manoeuvre figures, the linear model and the recovery sweep.

use crate::errors::OrPy;
use pyo3::prelude::*;
use std::path::PathBuf;

/// The vehicles scenarios can name: (name, source, description or the error reading it,
/// whether it hides a built-in).
#[pyfunction]
pub fn vehicles() -> Vec<(String, String, String, bool, bool)> {
    dynasim_sim::catalog::list()
        .into_iter()
        .map(|e| {
            let (ok, d) = match e.description {
                Ok(d) => (true, d),
                Err(err) => (false, err),
            };
            (e.name, e.source, d, ok, e.shadows_builtin)
        })
        .collect()
}

/// The scenario's command keys for actuator groups and the group each moves
/// (`("rudder_deg", "rudder")`, …; `_deg` keys are in degrees).
#[pyfunction]
pub fn group_keys() -> Vec<(&'static str, &'static str)> {
    dynasim_sim::scenario::GROUP_KEYS.to_vec()
}

/// `dynasim manoeuvres VEHICLE --json` (with `--rudder-deg`, `--rpm`, `--set`, `--hold-depth`): the figures
/// as the CLI's JSON text, and its text report. Every failure here comes of the arguments (a
/// vehicle, a coefficient, an angle or speed it cannot fly), so each is an `InputError`.
#[pyfunction]
#[pyo3(signature = (vehicle, rudder_deg = 20.0, rpm = None, set = Vec::new(), hold_depth = false))]
pub fn manoeuvres_json(
    py: Python<'_>,
    vehicle: String,
    rudder_deg: f64,
    rpm: Option<f64>,
    set: Vec<String>,
    hold_depth: bool,
) -> PyResult<(String, String)> {
    py.detach(|| -> anyhow::Result<(String, String)> {
        let (name, f) =
            dynasim_ops::manoeuvres::figures(&vehicle, rudder_deg, rpm, &set, hold_depth)?;
        Ok((
            serde_json::to_string_pretty(&f)?,
            dynasim_ops::manoeuvres::text(&name, &set, &f),
        ))
    })
    .map_err(|e| match e.downcast_ref::<dynasim_sim::InputError>() {
        Some(i) => crate::errors::input(py, i),
        None => crate::errors::input_at(py, format!("{e:#}"), None, None, None, None),
    })
}

/// `dynasim linearize VEHICLE --speed U --json` (with `--depth`, `--set`, `--gain`): the report
/// as the CLI's JSON text, and its text report. Every failure comes of the arguments (a
/// vehicle, a coefficient or gain, a speed it does not trim at), so each is an `InputError`.
#[pyfunction]
#[pyo3(signature = (vehicle, speed_mps, depth_m = 10.0, set = Vec::new(), gain = Vec::new()))]
pub fn linearize_json(
    py: Python<'_>,
    vehicle: String,
    speed_mps: f64,
    depth_m: f64,
    set: Vec<String>,
    gain: Vec<String>,
) -> PyResult<(String, String)> {
    py.detach(|| -> anyhow::Result<(String, String)> {
        let r = dynasim_ops::linearize::report(&vehicle, speed_mps, depth_m, &set, &gain)?;
        Ok((
            serde_json::to_string_pretty(&r)?,
            dynasim_ops::linearize::text(&r),
        ))
    })
    .map_err(|e| match e.downcast_ref::<dynasim_sim::InputError>() {
        Some(i) => crate::errors::input(py, i),
        None => crate::errors::input_at(py, format!("{e:#}"), None, None, None, None),
    })
}

/// `dynasim sweep STUDY --out OUT [--shard K/N] [--threads N]`, the GIL released.
#[pyfunction]
#[pyo3(signature = (study, out, shard = None, threads = None))]
pub fn sweep_to(
    py: Python<'_>,
    study: PathBuf,
    out: PathBuf,
    shard: Option<(u64, u64)>,
    threads: Option<usize>,
) -> PyResult<()> {
    let shard = shard
        .map(|(k, n)| dynasim_ops::sweep::Shard::new(k, n))
        .transpose()
        .map_err(|e| crate::errors::argument(py, "shard", e.to_string()))?;
    if threads == Some(0) {
        return Err(crate::errors::argument(
            py,
            "workers",
            "expected at least 1",
        ));
    }
    crate::errors::interruptible(py, |cancel| {
        dynasim_ops::sweep::sweep_until(&study, &out, shard, threads, cancel)
    })?
    .or_py(py)
}
