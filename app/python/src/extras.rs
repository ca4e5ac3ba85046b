//! The vehicle list, the manoeuvre figures, the linear model, the comparison with a measured
//! run and the recovery sweep.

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

/// The columns of a comparison: (name, measured (or `None`), simulated), each as the bytes of
/// little-endian f64s.
type CompareColumns<'py> = Vec<(
    &'static str,
    Option<Bound<'py, pyo3::types::PyBytes>>,
    Bound<'py, pyo3::types::PyBytes>,
)>;

/// `dynasim compare LOG [SCENARIO | --vehicle V] [--map] [--set] [--dt] --json`: the report as
/// the CLI's JSON text, its text report, the rows' times and each channel's measured and
/// simulated values (numpy reads the bytes). Every failure comes of the arguments or the files
/// they name, so each is an `InputError`.
#[pyfunction]
#[pyo3(signature = (log, scenario = None, vehicle = None, map = None, set = Vec::new(), dt_s = dynasim_ops::compare::DEFAULT_DT_S))]
#[allow(clippy::too_many_arguments)]
pub fn compare_json<'py>(
    py: Python<'py>,
    log: PathBuf,
    scenario: Option<PathBuf>,
    vehicle: Option<String>,
    map: Option<PathBuf>,
    set: Vec<String>,
    dt_s: f64,
) -> PyResult<(
    String,
    String,
    Bound<'py, pyo3::types::PyBytes>,
    CompareColumns<'py>,
)> {
    let model = dynasim_ops::compare::Model::choose(scenario, vehicle, dt_s)
        .map_err(|e| crate::errors::argument(py, "vehicle", e.to_string()))?;
    let r = py
        .detach(|| -> anyhow::Result<_> {
            let r = dynasim_ops::compare::report(&log, map.as_deref(), &model, &set)?;
            let js = serde_json::to_string_pretty(&r)?;
            Ok((r, js))
        })
        .map_err(|e| match e.downcast_ref::<dynasim_sim::InputError>() {
            Some(i) => crate::errors::input(py, i),
            None => crate::errors::input_at(py, format!("{e:#}"), None, None, None, None),
        })?;
    let (r, js) = r;
    let c = &r.comparison;
    let mut columns = Vec::new();
    for (k, ch) in dynasim_sim::compare::log::CHANNELS.iter().enumerate() {
        let measured = c.measured[k]
            .as_deref()
            .map(|m| crate::convert::f64_bytes(py, m))
            .transpose()?;
        columns.push((
            ch.0,
            measured,
            crate::convert::f64_bytes(py, &c.simulated[k])?,
        ));
    }
    Ok((
        js,
        dynasim_ops::compare::text(&r),
        crate::convert::f64_bytes(py, &c.t_s)?,
        columns,
    ))
}

/// `dynasim identify LOG... (--vehicle V | --scenario S) --fit KEY... [--map] [--set] [--dt]
/// [--out] --json`: the identification as the CLI's JSON text and its text report.
#[pyfunction]
#[pyo3(signature = (logs, fit, vehicle = None, scenario = None, map = None, set = Vec::new(), dt_s = dynasim_ops::compare::DEFAULT_DT_S, out = None, method = "output-error".to_string()))]
#[allow(clippy::too_many_arguments)]
pub fn identify_json(
    py: Python<'_>,
    logs: Vec<PathBuf>,
    fit: Vec<String>,
    vehicle: Option<String>,
    scenario: Option<PathBuf>,
    map: Option<PathBuf>,
    set: Vec<String>,
    dt_s: f64,
    out: Option<PathBuf>,
    method: String,
) -> PyResult<(String, String)> {
    use dynasim_ops::identify::Method;
    let method = match method.as_str() {
        "output-error" => Method::OutputError,
        "equation-error" => Method::EquationError,
        other => {
            return Err(crate::errors::argument(
                py,
                "method",
                format!("`{other}` is no method; expected output-error or equation-error"),
            ))
        }
    };
    let model = dynasim_ops::compare::Model::choose(scenario, vehicle, dt_s)
        .map_err(|e| crate::errors::argument(py, "vehicle", e.to_string()))?;
    py.detach(|| -> anyhow::Result<(String, String)> {
        let (name, id) = dynasim_ops::identify::run(
            &logs,
            &model,
            map.as_deref(),
            &fit,
            &set,
            out.as_deref(),
            method,
        )?;
        Ok((
            serde_json::to_string_pretty(&id)?,
            dynasim_ops::identify::text(&name, &logs, &id),
        ))
    })
    .map_err(|e| match e.downcast_ref::<dynasim_sim::InputError>() {
        Some(i) => crate::errors::input(py, i),
        None => crate::errors::input_at(py, format!("{e:#}"), None, None, None, None),
    })
}

/// `dynasim sweep STUDY --out OUT [--shard K/N] [--threads N]`, the GIL released; returns
/// the lines the CLI would print (nothing is printed).
#[pyfunction]
#[pyo3(signature = (study, out, shard = None, threads = None))]
pub fn sweep_to(
    py: Python<'_>,
    study: PathBuf,
    out: PathBuf,
    shard: Option<(u64, u64)>,
    threads: Option<usize>,
) -> PyResult<Vec<String>> {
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
    let lines = std::sync::Mutex::new(Vec::new());
    let keep = |l: &str| {
        lines
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push(l.to_string())
    };
    let report = dynasim_ops::sweep::Report::To(&keep);
    crate::errors::interruptible(py, |cancel| {
        dynasim_ops::sweep::sweep_until(&study, &out, shard, threads, cancel, &report)
    })?
    .or_py(py)?;
    Ok(lines
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner))
}

/// The vehicle trimmed for straight and level flight at `rpm` (Newton's method from surge
/// `u_guess_mps`): body velocities u, v, w (m/s), roll and pitch (rad), the rudder and stern
/// plane groups' angles (rad) and the largest residual acceleration left. An `InputError` for
/// an unknown vehicle, a bad rpm or one it does not trim at.
#[pyfunction]
#[pyo3(signature = (vehicle, rpm, u_guess_mps = 1.5))]
pub fn trim<'py>(
    py: Python<'py>,
    vehicle: &str,
    rpm: f64,
    u_guess_mps: f64,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    for (name, v) in [("rpm", rpm), ("u_guess_mps", u_guess_mps)] {
        if !v.is_finite() {
            return Err(crate::errors::argument(
                py,
                name,
                format!("expected a finite number, got {v}"),
            ));
        }
    }
    let water = dynasim_sim::environment::Water::default();
    let (model, _) = dynasim_sim::catalog::resolve(std::path::Path::new("."), vehicle, water)
        .map_err(|e| crate::errors::input(py, &e))?;
    let t = py
        .detach(|| dynasim_sim::trim::trim(&model, rpm, u_guess_mps))
        .ok_or_else(|| {
            crate::errors::argument(
                py,
                "rpm",
                format!(
                    "vehicle {vehicle} does not trim at {rpm} rpm from u = {u_guess_mps} m/s \
                     (Newton's method did not converge, or the fins would pass their limits)"
                ),
            )
        })?;
    let d = pyo3::types::PyDict::new(py);
    d.set_item("velocity_body_mps", t.velocity_mps.to_vec())?;
    d.set_item("roll_rad", t.roll_rad)?;
    d.set_item("pitch_rad", t.pitch_rad)?;
    d.set_item("rudder_rad", t.rudder_rad)?;
    d.set_item("stern_plane_rad", t.stern_plane_rad)?;
    d.set_item("residual", t.residual)?;
    d.set_item("rpm", rpm)?;
    Ok(d)
}
