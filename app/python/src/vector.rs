//! `VectorSession`: N scenario runs stepped together ([`dynasim_ops::batch::Batch`]), the GIL
//! released for the whole batch, numbers in and out as flat `f64` buffers (numpy reads them
//! without a copy). What vector environments and batch studies step.

use crate::convert::f64_bytes;
use crate::errors;
use crate::scenario::PyScenario;
use dynasim_ops::batch::Batch;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::session::{state_numbers, STATE_WIDTH};

/// The most runs one vector session may hold (each is a whole simulation: about 100 kB).
const MAX_RUNS: usize = 65_536;

/// A batch of scenario runs stepped together across the cores.
#[pyclass(module = "dynasim._dynasim")]
pub struct VectorSession {
    batch: Batch,
}

impl VectorSession {
    fn check_index(&self, py: Python<'_>, i: usize) -> PyResult<()> {
        if i < self.batch.len() {
            Ok(())
        } else {
            Err(errors::argument(
                py,
                "index",
                format!("run {i}: the session has {} runs", self.batch.len()),
            ))
        }
    }
}

#[pymethods]
impl VectorSession {
    /// The runs of `scenarios` at time 0 (one each, in order). `endless`: step past each
    /// scenario's duration (an environment). `threads`: worker threads (one per core when
    /// None).
    #[new]
    #[pyo3(signature = (scenarios, endless = false, threads = None))]
    fn new(
        py: Python<'_>,
        scenarios: Vec<PyRef<'_, PyScenario>>,
        endless: bool,
        threads: Option<usize>,
    ) -> PyResult<VectorSession> {
        if threads.is_some_and(|t| !(1..=256).contains(&t)) {
            return Err(errors::argument(
                py,
                "threads",
                format!("expected 1 to 256 worker threads, got {threads:?}"),
            ));
        }
        if scenarios.is_empty() || scenarios.len() > MAX_RUNS {
            return Err(errors::argument(
                py,
                "scenarios",
                format!(
                    "expected 1 to {MAX_RUNS} scenarios, got {}",
                    scenarios.len()
                ),
            ));
        }
        let prepared = scenarios
            .iter()
            .map(|s| s.prepared(py))
            .collect::<PyResult<Vec<_>>>()?;
        let batch = py.detach(|| Batch::with_threads(prepared, endless, threads));
        Ok(VectorSession { batch })
    }

    /// How many worker threads step the batch.
    #[getter]
    fn threads(&self) -> usize {
        self.batch.threads()
    }

    fn __len__(&self) -> usize {
        self.batch.len()
    }

    /// Takes up to `n` steps of every run with the GIL released (a run the guard stopped, or
    /// one at its scenario's end, takes none); returns the steps each took.
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> Vec<u64> {
        let batch = &mut self.batch;
        py.detach(|| batch.step(n))
    }

    /// Commands actuator group `name` (as `Session.command_group`: rad or rpm) of every run,
    /// `values` one per run.
    fn command_group(&mut self, py: Python<'_>, name: &str, values: Vec<f64>) -> PyResult<()> {
        if values.len() != self.batch.len() {
            return Err(errors::argument(
                py,
                name,
                format!(
                    "expected {} values (one per run), got {}",
                    self.batch.len(),
                    values.len()
                ),
            ));
        }
        if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(errors::argument(
                py,
                name,
                format!("run {i}: expected a finite command, got {v}"),
            ));
        }
        for (w, v) in self.batch.runs_mut().zip(values) {
            let g = crate::session::group_members(py, &w.run.sim.model, name)?;
            w.run.sim.actuators.command_all(&g, v);
        }
        Ok(())
    }

    /// One control step of the whole batch in one call: commands actuator groups `groups` of
    /// every run from `values` (little-endian f64 bytes, run by run, one per group: N × G
    /// numbers, as numpy's `tobytes()` of an (N, G) float64 array), takes up to `n` steps of
    /// every run with the GIL released, and returns every run's state as `states()` does and
    /// how many runs the guard has stopped.
    fn drive<'py>(
        &mut self,
        py: Python<'py>,
        groups: Vec<String>,
        values: &[u8],
        n: u64,
    ) -> PyResult<(Bound<'py, PyBytes>, usize)> {
        let (runs, g) = (self.batch.len(), groups.len());
        if values.len() != runs * g * 8 {
            return Err(errors::argument(
                py,
                "values",
                format!(
                    "expected {runs} × {g} float64 values ({} bytes), got {} bytes",
                    runs * g * 8,
                    values.len()
                ),
            ));
        }
        let numbers = crate::convert::f64_values(values);
        if let Some((k, v)) = numbers.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(errors::argument(
                py,
                &groups[k % g],
                format!("run {}: expected a finite command, got {v}", k / g),
            ));
        }
        for (i, w) in self.batch.runs_mut().enumerate() {
            for (j, name) in groups.iter().enumerate() {
                let members = crate::session::group_members(py, &w.run.sim.model, name)?;
                w.run
                    .sim
                    .actuators
                    .command_all(&members, numbers[i * g + j]);
            }
        }
        let batch = &mut self.batch;
        py.detach(|| batch.step(n));
        let stopped = (0..self.batch.len())
            .filter(|&i| self.batch.error(i).is_some())
            .count();
        Ok((self.states(py)?, stopped))
    }

    /// Whether each run flies a mission (which takes the fins and screws back at its next
    /// update).
    fn missions_active(&self) -> Vec<bool> {
        self.batch.runs().map(|w| w.run.mission.is_some()).collect()
    }

    /// Every run's state, run by run, [`STATE_WIDTH`] numbers each (t_s, x, y, z, roll, pitch,
    /// yaw, qw, qx, qy, qz, u, v, w, p, q, r), as little-endian f64 bytes.
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let mut out = Vec::with_capacity(self.batch.len() * STATE_WIDTH);
        for w in self.batch.runs() {
            state_numbers(w, &mut out);
        }
        f64_bytes(py, &out)
    }

    /// Numbers per run in `states()`.
    #[classattr]
    fn state_width() -> usize {
        STATE_WIDTH
    }

    /// Why each run stopped: the guard's message, or None for a run that goes on.
    fn errors(&self) -> Vec<Option<String>> {
        (0..self.batch.len())
            .map(|i| self.batch.error(i).map(ToString::to_string))
            .collect()
    }

    /// Sets run `index` up again at time 0, from `scenario` when given (else its own).
    #[pyo3(signature = (index, scenario = None))]
    fn restart(
        &mut self,
        py: Python<'_>,
        index: usize,
        scenario: Option<PyRef<'_, PyScenario>>,
    ) -> PyResult<()> {
        self.check_index(py, index)?;
        let prepared = scenario.map(|s| s.prepared(py)).transpose()?;
        self.batch.restart(index, prepared);
        Ok(())
    }

    /// Each run's physics step (s).
    fn dt_s(&self) -> Vec<f64> {
        self.batch.runs().map(|w| w.run.sim.dt_s).collect()
    }

    /// Run `index`'s actuator groups: name → actuator indices.
    fn groups(&self, py: Python<'_>, index: usize) -> PyResult<Vec<(String, Vec<usize>)>> {
        self.check_index(py, index)?;
        Ok(self
            .batch
            .run(index)
            .map(|w| w.run.sim.model.groups.clone())
            .unwrap_or_default())
    }

    /// Run `index`'s actuators: (name, "fin" or "propeller", limit in rad or rpm).
    fn actuators(
        &self,
        py: Python<'_>,
        index: usize,
    ) -> PyResult<Vec<(String, &'static str, f64)>> {
        self.check_index(py, index)?;
        Ok(self
            .batch
            .run(index)
            .map(|w| crate::session::actuator_list(&w.run.sim.model))
            .unwrap_or_default())
    }
}
