//! `RecoveryFlight`: one run of a recovery study flown a control period at a time, the fins
//! from Python or from the study's controllers (the `Recovery-v0` environment).

use crate::errors::{self, OrPy};
use dynasim_render::SceneRenderer;
use dynasim_sim::recovery::fly::{FinOverride, Flight, Outcome, Setup, TraceRow};
use dynasim_sim::recovery::study::RunId;
use dynasim_sim::recovery::Study;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};

/// The study `Recovery-v0` flies when given none.
const DEFAULT_STUDY: &str = include_str!("recovery-v0.toml");

/// One recovery run, its start drawn from `seed` within the study's start distribution.
#[pyclass(module = "dynasim._dynasim")]
pub struct RecoveryFlight {
    /// The run's setup (kept too when it cannot be flown).
    setup: Setup,
    flight: Option<Flight>,
    outcome: Option<Outcome>,
    /// One row per control step, kept for pictures.
    trace: Option<Vec<TraceRow>>,
    renderer: Option<SceneRenderer>,
}

fn outcome_dict<'py>(py: Python<'py>, o: &Outcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("success", o.success)?;
    d.set_item("arrival_time_s", o.arrival_time_s)?;
    d.set_item("position_error_h_m", o.position_error_h_m)?;
    d.set_item("position_error_v_m", o.position_error_v_m)?;
    d.set_item("bearing_error_yaw_deg", o.bearing_error_yaw_deg)?;
    d.set_item("bearing_error_pitch_deg", o.bearing_error_pitch_deg)?;
    d.set_item("steps", o.steps)?;
    d.set_item("plan_length_m", o.plan_length_m)?;
    match &o.failure {
        Some(f) => {
            d.set_item("failure", f.kind.label())?;
            d.set_item("message", &f.message)?;
            d.set_item("failure_time_s", f.time_s)?;
        }
        None => {
            d.set_item("failure", py.None())?;
            d.set_item("message", py.None())?;
            d.set_item("failure_time_s", py.None())?;
        }
    }
    Ok(d)
}

/// The study `study` names (the embedded Recovery-v0 study when None) and its cell `cell`.
fn study_cell(
    py: Python<'_>,
    study: Option<&Path>,
    cell: usize,
) -> PyResult<(Study, dynasim_sim::recovery::study::Cell)> {
    let study = match study {
        Some(p) => Study::read(p),
        None => Study::from_toml(Path::new("<Recovery-v0 study>"), DEFAULT_STUDY),
    }
    .or_py(py)?;
    let cells = study.cells();
    let Some(&c) = cells.get(cell) else {
        return Err(errors::argument(
            py,
            "cell",
            format!(
                "the study has {} cells (0 to {})",
                cells.len(),
                cells.len().saturating_sub(1)
            ),
        ));
    };
    Ok((study, c))
}

/// The run of `cell` whose start and noise `seed` draws, set up and started.
fn start_flight(
    study: &Study,
    cell: dynasim_sim::recovery::study::Cell,
    seed: u64,
) -> (Setup, Option<Flight>, Option<Outcome>) {
    let id = RunId {
        index: 0,
        cell,
        run: 0,
        seed,
    };
    let setup = study.setup(&id);
    match Flight::new(&setup, seed) {
        Ok(f) => (setup, Some(f), None),
        Err(o) => (setup, None, Some(*o)),
    }
}

/// What the controllers see at the next control step and the truth's attitude and rates
/// (`RecoveryFlight.observation`'s 15 numbers); zeros without a vehicle.
fn observe(setup: &Setup, flight: Option<&Flight>) -> [f64; 15] {
    let Some(f) = flight else {
        return [0.0; 15];
    };
    let (e, b) = f.look();
    let s = &f.sim.state;
    let (roll, pitch, yaw) = f.sim.euler_rad();
    let heading = setup.platform.pose(f.time_s()).heading_rad;
    [
        b.x,
        b.y,
        b.z,
        e.horizontal_m,
        e.vertical_m,
        e.yaw_rad,
        e.climb_rad,
        e.speed_mps,
        e.distance_m,
        roll,
        pitch,
        dynasim_sim::math::wrap_pi(yaw - heading),
        s.nu[0],
        s.nu[4],
        s.nu[5],
    ]
}

#[pymethods]
impl RecoveryFlight {
    /// A run of `study` (a file; the embedded Recovery-v0 study when None) in its cell
    /// `cell`, the start and the sensor noise drawn from `seed`. `trace`: keep a row per
    /// control step, for `render`.
    #[new]
    #[pyo3(signature = (seed, study = None, cell = 0, trace = false))]
    fn new(
        py: Python<'_>,
        seed: u64,
        study: Option<PathBuf>,
        cell: usize,
        trace: bool,
    ) -> PyResult<Self> {
        let (study, c) = study_cell(py, study.as_deref(), cell)?;
        let (setup, flight, outcome) = py.detach(|| start_flight(&study, c, seed));
        Ok(RecoveryFlight {
            setup,
            flight,
            outcome,
            trace: trace.then(Vec::new),
            renderer: None,
        })
    }

    /// One control period: the fins at `rudder_rad` and `stern_plane_rad` (the actuators'
    /// own angles; both None: the study's controllers steer), the screw on the speed
    /// controller. Returns the outcome dict when the run ends, else None.
    #[pyo3(signature = (rudder_rad = None, stern_plane_rad = None))]
    fn advance<'py>(
        &mut self,
        py: Python<'py>,
        rudder_rad: Option<f64>,
        stern_plane_rad: Option<f64>,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        if let Some(o) = &self.outcome {
            return outcome_dict(py, o).map(Some);
        }
        let fins = match (rudder_rad, stern_plane_rad) {
            (None, None) => None,
            (r, p) => {
                let (r, p) = (r.unwrap_or(0.0), p.unwrap_or(0.0));
                if !(r.is_finite() && p.is_finite()) {
                    return Err(errors::argument(
                        py,
                        "fins",
                        format!("expected finite angles, got rudder {r}, stern plane {p}"),
                    ));
                }
                Some(FinOverride {
                    rudder_rad: r,
                    stern_plane_rad: p,
                })
            }
        };
        let Some(flight) = self.flight.as_mut() else {
            return Err(errors::DynasimError::new_err("the flight has no vehicle"));
        };
        let trace = self.trace.as_mut();
        let ended = py.detach(|| flight.advance(fins, trace));
        match ended {
            Some(o) => {
                let d = outcome_dict(py, &o)?;
                self.outcome = Some(o);
                Ok(Some(d))
            }
            None => Ok(None),
        }
    }

    /// What the controllers will see at the next control step, and the truth's attitude and
    /// rates: the estimated bow in the platform's frame x, y, z (m; x < 0 before the recovery
    /// point), e_h, e_z (m), ξ_h, ξ_z (rad), e_v (m/s), distance to the plan point (m), then
    /// the true roll, pitch, yaw relative to the platform (rad), u (m/s), q, r (rad/s).
    fn observation(&self) -> Vec<f64> {
        observe(&self.setup, self.flight.as_ref()).to_vec()
    }

    /// The plan's points in the platform's frame (m).
    fn plan_points(&self) -> Vec<[f64; 3]> {
        self.flight.as_ref().map_or_else(Vec::new, |f| {
            f.plan()
                .points
                .iter()
                .map(|p| p.position_m.to_array())
                .collect()
        })
    }

    /// A picture of the run's last control step by the offscreen renderer: (RGBA bytes,
    /// width, height). The vehicle from behind and beside it, `distance_m` away; the plan
    /// carried into the world as it was tracked (magenta), the flown trail (orange), the cage
    /// and the hull above it. Needs `trace=True`.
    #[pyo3(signature = (width = 480, height = 270, distance_m = 7.0))]
    fn render(
        &mut self,
        py: Python<'_>,
        width: u32,
        height: u32,
        distance_m: f64,
    ) -> PyResult<(Vec<u8>, u32, u32)> {
        let size = crate::convert::picture_size(py, width, height)?;
        if !(distance_m.is_finite() && distance_m > 0.0) {
            return Err(errors::argument(
                py,
                "distance_m",
                format!("expected a distance above 0, got {distance_m}"),
            ));
        }
        let (Some(flight), Some(trace)) = (self.flight.as_ref(), self.trace.as_ref()) else {
            return Err(errors::argument(
                py,
                "trace",
                "a flight draws only what it kept: create it with trace=True",
            ));
        };
        let Some(last) = trace.last() else {
            return Err(errors::argument(
                py,
                "trace",
                "nothing flown yet: advance the flight first",
            ));
        };
        let (setup, renderer) = (flight.setup(), &mut self.renderer);
        let picture = py
            .detach(|| -> anyhow::Result<_> {
                // The device is made once; the scenery each picture.
                let r = match renderer {
                    Some(r) => r,
                    None => renderer.insert(SceneRenderer::new(None, last.position_ned_m)?),
                };
                dynasim_ops::recovery_view::from_behind(
                    r,
                    setup,
                    flight.plan(),
                    trace,
                    trace.len() - 1,
                    distance_m,
                    size,
                )
            })
            .or_py(py)?;
        let (w, h) = picture.dimensions();
        Ok((picture.into_raw(), w, h))
    }

    /// The cage's forbidden zones in the platform's frame: (name, min corner, max corner) (m).
    fn zones(&self) -> Vec<(&'static str, [f64; 3], [f64; 3])> {
        self.setup
            .cage
            .zones()
            .iter()
            .map(|z| (z.name, z.min_m.to_array(), z.max_m.to_array()))
            .collect()
    }

    /// The outcome, once the run has ended.
    fn outcome<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.outcome
            .as_ref()
            .map(|o| outcome_dict(py, o))
            .transpose()
    }

    /// Simulated time (s).
    #[getter]
    fn t_s(&self) -> f64 {
        self.flight.as_ref().map_or(0.0, Flight::time_s)
    }

    /// Physics step (s).
    #[getter]
    fn dt_s(&self) -> f64 {
        self.setup.dt_s
    }

    /// Control period (s): one `advance`.
    #[getter]
    fn period_s(&self) -> f64 {
        self.setup.gains.period_s
    }

    /// Longest run (s).
    #[getter]
    fn max_time_s(&self) -> f64 {
        self.setup.max_time_s
    }

    /// The fins' limit (rad).
    #[getter]
    fn fin_limit_rad(&self) -> f64 {
        self.setup.gains.fin_limit_deg.to_radians()
    }

    /// The bow's start in the platform's frame (m).
    #[getter]
    fn start_m(&self) -> [f64; 3] {
        self.setup.start_m.to_array()
    }
}

/// One run of a batch of recovery flights.
struct FlightSlot {
    setup: Setup,
    flight: Option<Flight>,
    outcome: Option<Outcome>,
}

/// `n` recovery flights of one study cell flown together, a control period at a time, across
/// the cores (the GIL released): what `Recovery-v0`'s vector environment steps. Flight i after
/// `start(i, seed)` is `RecoveryFlight(seed, study, cell)` bit for bit.
#[pyclass(module = "dynasim._dynasim")]
pub struct RecoveryFlights {
    study: Study,
    cell: dynasim_sim::recovery::study::Cell,
    slots: Vec<FlightSlot>,
    pool: Option<rayon::ThreadPool>,
}

#[pymethods]
impl RecoveryFlights {
    /// `n` flights of `study`'s cell `cell` (the embedded Recovery-v0 study when None), each
    /// flying the run of the zero seed until `start` gives it its own; `threads` worker threads (one per
    /// core when None).
    #[new]
    #[pyo3(signature = (n, study = None, cell = 0, threads = None))]
    fn new(
        py: Python<'_>,
        n: usize,
        study: Option<PathBuf>,
        cell: usize,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        if !(1..=65_536).contains(&n) {
            return Err(errors::argument(
                py,
                "n",
                format!("expected 1 to 65536 flights, got {n}"),
            ));
        }
        if threads.is_some_and(|t| !(1..=256).contains(&t)) {
            return Err(errors::argument(
                py,
                "threads",
                format!("expected 1 to 256 worker threads, got {threads:?}"),
            ));
        }
        let (study, cell) = study_cell(py, study.as_deref(), cell)?;
        let (setup, flight, outcome) = py.detach(|| start_flight(&study, cell, 0));
        let first = FlightSlot {
            setup,
            flight,
            outcome,
        };
        let mut slots = Vec::with_capacity(n);
        for _ in 1..n {
            slots.push(FlightSlot {
                setup: first.setup.clone(),
                flight: first.flight.clone(),
                outcome: first.outcome.clone(),
            });
        }
        slots.push(first);
        let workers = threads
            .or_else(|| std::thread::available_parallelism().ok().map(|n| n.get()))
            .unwrap_or(1);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(workers)
            .build()
            .ok();
        Ok(RecoveryFlights {
            study,
            cell,
            slots,
            pool,
        })
    }

    fn __len__(&self) -> usize {
        self.slots.len()
    }

    /// Starts flight `index` anew, its start and sensor noise drawn from `seed`; returns its
    /// outcome at once where it cannot be flown (a start inside the cage), else None.
    fn start<'py>(
        &mut self,
        py: Python<'py>,
        index: usize,
        seed: u64,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let n = self.slots.len();
        let (study, cell) = (&self.study, self.cell);
        let Some(slot) = self.slots.get_mut(index) else {
            return Err(errors::argument(
                py,
                "index",
                format!("flight {index}: there are {n}"),
            ));
        };
        let (setup, flight, outcome) = py.detach(|| start_flight(study, cell, seed));
        *slot = FlightSlot {
            setup,
            flight,
            outcome,
        };
        slot.outcome
            .as_ref()
            .map(|o| outcome_dict(py, o))
            .transpose()
    }

    /// One control period of every flight: the fins of flight i at `fins[2 i]` (rudder) and
    /// `fins[2 i + 1]` (stern planes), rad, as little-endian f64 bytes (numpy's `tobytes()` of
    /// an (n, 2) array). Returns every flight's outcome (a dict where its run has ended, at
    /// this step or before; else None).
    fn advance<'py>(
        &mut self,
        py: Python<'py>,
        fins: &[u8],
    ) -> PyResult<Vec<Option<Bound<'py, PyDict>>>> {
        let n = self.slots.len();
        if fins.len() != n * 16 {
            return Err(errors::argument(
                py,
                "fins",
                format!(
                    "expected {n} × 2 float64 values ({} bytes), got {} bytes",
                    n * 16,
                    fins.len()
                ),
            ));
        }
        let angles = crate::convert::f64_values(fins);
        if let Some((k, v)) = angles.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(errors::argument(
                py,
                "fins",
                format!("flight {}: expected finite angles, got {v}", k / 2),
            ));
        }
        let fly = |(slot, a): (&mut FlightSlot, &[f64])| {
            if slot.outcome.is_some() {
                return;
            }
            if let Some(f) = slot.flight.as_mut() {
                let over = FinOverride {
                    rudder_rad: a[0],
                    stern_plane_rad: a[1],
                };
                slot.outcome = f.advance(Some(over), None);
            }
        };
        let slots = &mut self.slots;
        py.detach(|| {
            use rayon::prelude::*;
            match &self.pool {
                Some(p) => p.install(|| {
                    slots
                        .par_iter_mut()
                        .zip(angles.par_chunks_exact(2))
                        .for_each(fly)
                }),
                None => slots.iter_mut().zip(angles.chunks_exact(2)).for_each(fly),
            }
        });
        self.slots
            .iter()
            .map(|s| s.outcome.as_ref().map(|o| outcome_dict(py, o)).transpose())
            .collect()
    }

    /// Every flight's observation (`RecoveryFlight.observation`'s 15 numbers each), as
    /// little-endian f64 bytes, flight by flight.
    fn observations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyBytes>> {
        let mut out = Vec::with_capacity(self.slots.len() * 15);
        for s in &self.slots {
            out.extend_from_slice(&observe(&s.setup, s.flight.as_ref()));
        }
        crate::convert::f64_bytes(py, &out)
    }

    /// Every flight's time (s).
    fn times(&self) -> Vec<f64> {
        self.slots
            .iter()
            .map(|s| s.flight.as_ref().map_or(0.0, Flight::time_s))
            .collect()
    }

    /// The fins' limit (rad).
    #[getter]
    fn fin_limit_rad(&self) -> f64 {
        self.slots
            .first()
            .map_or(0.0, |s| s.setup.gains.fin_limit_deg.to_radians())
    }

    /// Each flight's bow start in the platform's frame (m).
    fn starts(&self) -> Vec<[f64; 3]> {
        self.slots
            .iter()
            .map(|s| s.setup.start_m.to_array())
            .collect()
    }
}
