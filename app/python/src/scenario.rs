//! `Scenario`: a validated scenario, read from a file, from TOML text or from a dict.

use crate::errors::OrPy;
use dynasim_sim::scenario::ScenarioSpec;
use dynasim_sim::Scenario;
use dynasim_world::Terrain;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// A scenario, checked as `dynasim check` checks it. Its terrain is resolved (and the start
/// moved to the terrain's default where the file gives none) once, on first use.
#[pyclass(module = "dynasim._dynasim", name = "Scenario", frozen)]
pub struct PyScenario {
    pub scenario: Scenario,
    prepared: OnceLock<(Scenario, Option<Terrain>)>,
}

impl PyScenario {
    pub fn new(scenario: Scenario) -> PyScenario {
        PyScenario {
            scenario,
            prepared: OnceLock::new(),
        }
    }

    /// The scenario in its world: terrain loaded, start placed (cached).
    pub fn prepared(&self, py: Python<'_>) -> PyResult<(Scenario, Option<Terrain>)> {
        if let Some(p) = self.prepared.get() {
            return Ok(p.clone());
        }
        let mut s = self.scenario.clone();
        let t = py.detach(|| dynasim_world::prepare(&mut s)).or_py(py)?;
        // Another thread may have set it first: the same scenario prepared the same way.
        let _ = self.prepared.set((s, t));
        self.prepared
            .get()
            .cloned()
            .ok_or_else(|| crate::errors::DynasimError::new_err("the scenario's world was lost"))
    }
}

#[pymethods]
impl PyScenario {
    /// Reads and checks a scenario file.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<PyScenario> {
        let s = py.detach(|| Scenario::load(&path)).or_py(py)?;
        Ok(PyScenario::new(s))
    }

    /// Parses and checks scenario TOML; `name` names it in errors and anchors relative
    /// vehicle and terrain paths (default `<scenario from Python>` in the working directory).
    #[staticmethod]
    #[pyo3(signature = (text, name = None))]
    fn from_toml(py: Python<'_>, text: &str, name: Option<PathBuf>) -> PyResult<PyScenario> {
        let path = name.unwrap_or_else(|| PathBuf::from("<scenario from Python>"));
        Ok(PyScenario::new(Scenario::from_toml(&path, text).or_py(py)?))
    }

    /// Checks a scenario given as a dict of the file's tables (`{"vehicle": "remus100",
    /// "duration_s": 60, "initial": {"u_mps": 1.5}}`).
    #[staticmethod]
    #[pyo3(signature = (spec, name = None))]
    fn from_dict(
        py: Python<'_>,
        spec: &Bound<'_, PyDict>,
        name: Option<PathBuf>,
    ) -> PyResult<PyScenario> {
        let path = name.unwrap_or_else(|| PathBuf::from("<scenario from Python>"));
        let value = crate::convert::to_toml(py, spec.as_any(), "")?;
        let spec: ScenarioSpec = value.try_into().map_err(|e: toml::de::Error| {
            crate::errors::input_at(
                py,
                format!(
                    "{}: {}",
                    path.display(),
                    e.message().replace('\n', " ").trim()
                ),
                Some(&path.display().to_string()),
                None,
                None,
                None,
            )
        })?;
        Ok(PyScenario::new(Scenario::from_spec(&path, spec).or_py(py)?))
    }

    /// The scenario as a TOML file would write it (every field it set).
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.scenario.spec)
            .map_err(|e| crate::errors::DynasimError::new_err(e.to_string()))
    }

    /// Pickling: the scenario goes as its TOML text and its path (which anchors relative
    /// vehicle and terrain paths), and comes back through `from_toml`.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        let from_toml = py.get_type::<PyScenario>().getattr("from_toml")?;
        Ok((from_toml, (self.to_toml()?, self.path())))
    }

    /// Checks the scenario in its world (terrain, start inside its water, mission inside it)
    /// and returns `dynasim check`'s line.
    fn check(&self, py: Python<'_>) -> PyResult<String> {
        let (s, terrain) = self.prepared(py)?;
        Ok(dynasim_ops::check::scenario_check_line(
            &s,
            terrain.as_ref(),
        ))
    }

    /// The file (or name) it came from.
    #[getter]
    fn path(&self) -> String {
        self.scenario.path.display().to_string()
    }

    /// The vehicle's name.
    #[getter]
    fn vehicle(&self) -> String {
        self.scenario.model.spec.name.clone()
    }

    /// Simulated time (s).
    #[getter]
    fn duration_s(&self) -> f64 {
        self.scenario.spec.duration_s
    }

    /// Physics step (s).
    #[getter]
    fn dt_s(&self) -> f64 {
        self.scenario.spec.dt_s
    }

    /// The seed of every random process.
    #[getter]
    fn seed(&self) -> u64 {
        self.scenario.spec.seed
    }

    /// The terrain's name or file, None for open water.
    #[getter]
    fn terrain(&self) -> Option<String> {
        self.scenario.spec.terrain.clone()
    }

    /// Whether it has a mission.
    #[getter]
    fn has_mission(&self) -> bool {
        self.scenario.spec.mission.is_some()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({}, vehicle {}, {} s at dt {} s{})",
            Path::new(&self.scenario.path).display(),
            self.scenario.model.spec.name,
            self.scenario.spec.duration_s,
            self.scenario.spec.dt_s,
            self.scenario
                .spec
                .terrain
                .as_ref()
                .map_or(String::new(), |t| format!(", terrain {t}"))
        )
    }
}
