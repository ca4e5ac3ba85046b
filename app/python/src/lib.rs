//! The native half of the `dynasim` Python package (`dynasim._dynasim`): scenarios, whole runs
//! as columns, stepping sessions, recovery flights, the manoeuvre figures and the recovery
//! sweep, each a thin layer over the Rust crates the CLI uses, so Python sees the CLI's numbers
//! bit for bit. The Python package (`python/dynasim/`) wraps these in numpy arrays and
//! Gymnasium environments.
//!
//! Numbers cross as `f64` (lists, or `bytes` of little-endian `f64` for whole columns, which
//! numpy reads without a copy). Every error is a Python exception: [`InputError`] for bad
//! input (with the file, field, line and column the CLI names), [`SimulationError`] for a
//! step the guard refused, [`DynasimError`] for the rest. Long work releases the GIL.

mod convert;
mod errors;
mod examples;
mod extras;
mod flight;
mod scenario;
mod session;
mod vector;

use pyo3::prelude::*;

pub use errors::{DynasimError, InputError, SimulationError};

/// The module.
#[pymodule]
fn _dynasim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // As the CLI does first thing: no `error:` line from a graphics probe where there is
    // nothing to probe (a server). Imported before the renderer makes any thread.
    if let Some((key, value)) = dynasim_render::quiet_instance_env() {
        std::env::set_var(key, value);
    }
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("DynasimError", py.get_type::<DynasimError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // Which cargo profile built the module: benchmarks say what they measured.
    m.add(
        "build_profile",
        if cfg!(debug_assertions) {
            "dev"
        } else {
            "release"
        },
    )?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<session::Session>()?;
    m.add_class::<session::SessionState>()?;
    m.add_class::<flight::RecoveryFlight>()?;
    m.add_class::<flight::RecoveryFlights>()?;
    m.add_class::<vector::VectorSession>()?;
    m.add_function(wrap_pyfunction!(extras::vehicles, m)?)?;
    m.add_function(wrap_pyfunction!(extras::trim, m)?)?;
    m.add_function(wrap_pyfunction!(examples::example_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(extras::group_keys, m)?)?;
    m.add_function(wrap_pyfunction!(extras::manoeuvres_json, m)?)?;
    m.add_function(wrap_pyfunction!(extras::linearize_json, m)?)?;
    m.add_function(wrap_pyfunction!(extras::compare_json, m)?)?;
    m.add_function(wrap_pyfunction!(extras::identify_json, m)?)?;
    m.add_function(wrap_pyfunction!(extras::sweep_to, m)?)?;
    m.add_function(wrap_pyfunction!(session::run_columns, m)?)?;
    Ok(())
}
