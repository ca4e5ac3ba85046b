//! Measured runs against the model (Magrino 1991's purpose for DYNASIM's Velocities panel:
//! checking the vehicle model against in-pool test data): a log's initial state and actuator
//! commands replayed on a vehicle model, and per channel the RMS and the worst difference of
//! the logged against the simulated state.
//!
//! The replay steps the model at its physics step from the log's first row, the commands held
//! as the log's timing says ([`log::Timing`]), the current from the log where it has one, and
//! reads the simulated state at every row's time (interpolated between the two steps around a
//! time that falls between steps). Replaying dynasim's own CSV, logged every step, with the
//! scenario it came from reproduces the run bit for bit: the scenario gives the exact initial
//! state, actuators and current (its seeded variations), and the log the commands.

pub mod log;
pub mod table;

use crate::dynamics::VehicleState;
use crate::environment::Current;
use crate::math::{quat_from_euler_zyx, wrap_pi};
use crate::simulation::{Mode, Simulation};
use crate::vehicle::VehicleModel;
use glam::DVec3;
use log::{Log, Timing, CHANNELS};
use serde::Serialize;

/// How the replay starts.
#[derive(Debug, Clone)]
pub enum Start {
    /// From the log's first row (its state, its actuators' first commands or actual values),
    /// at physics step `dt_s`, in `mode`.
    FromLog {
        /// Physics step (s).
        dt_s: f64,
        /// Dynamic or kinematic.
        mode: Mode,
    },
    /// From this simulation at time 0 (a scenario's initial state, actuators and current):
    /// the log must start at t = 0 where it does.
    Simulation(Box<Simulation>),
}

/// One channel's fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelFit {
    /// Its name ([`CHANNELS`]).
    pub name: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// Root mean square of simulated − measured over the rows compared (angles wrapped).
    pub rms: f64,
    /// The largest |simulated − measured|.
    pub max_abs: f64,
    /// Where it was (s, the log's time).
    pub max_at_s: f64,
    /// The measured channel's root mean square about its mean: a scale for the difference.
    pub measured_spread: f64,
}

/// A log replayed on a model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// The vehicle.
    pub vehicle: String,
    /// The log's rows compared (all, or those before the model stopped).
    pub rows: usize,
    /// The log's rows.
    pub log_rows: usize,
    /// Time compared (s).
    pub duration_s: f64,
    /// The physics step (s).
    pub dt_s: f64,
    /// Why the replay stopped early (the step guard refused a step), if it did.
    pub stopped: Option<String>,
    /// Per channel the log has.
    pub channels: Vec<ChannelFit>,
    /// Each compared row's time (s).
    #[serde(skip)]
    pub t_s: Vec<f64>,
    /// The measured channels ([`CHANNELS`] order; `None` where the log lacks one).
    #[serde(skip)]
    pub measured: Vec<Option<Vec<f64>>>,
    /// The simulated channels at the same rows ([`CHANNELS`] order).
    #[serde(skip)]
    pub simulated: Vec<Vec<f64>>,
    /// The actuators' effective values at each compared row (at the step that ends at or
    /// after it): what the commands made of them.
    #[serde(skip)]
    pub actuators: Vec<crate::dynamics::ActuatorValues>,
}

impl Comparison {
    /// The fit of channel `name`.
    pub fn channel(&self, name: &str) -> Option<&ChannelFit> {
        self.channels.iter().find(|c| c.name == name)
    }
}

/// The simulation's state as the log's channels.
fn channels_of(sim: &Simulation) -> [f64; 12] {
    let (roll, pitch, yaw) = sim.euler_rad();
    let p = sim.state.position_ned_m;
    let nu = sim.state.nu;
    [
        p.x, p.y, p.z, roll, pitch, yaw, nu[0], nu[1], nu[2], nu[3], nu[4], nu[5],
    ]
}

/// Why a replay could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReplayError {
    /// A simulation start (a scenario) and a log that does not begin where it does.
    #[error("the log does not start where the scenario does: {0}; replay it with --vehicle to start from the log's first row")]
    StartMismatch(String),
    /// A bad physics step.
    #[error("expected a physics step above 0 s, got {0}")]
    Step(f64),
    /// More physics steps than a replay may take.
    #[error("the log spans {span_s} s over {rows} rows: replaying it at {dt_s} s would take {steps:.3e} physics steps, more than {limit:.0e} (at most {per_row:.0e} a row); give a larger physics step or a log with more rows")]
    TooLong {
        /// The log's time span (s).
        span_s: f64,
        /// Its rows.
        rows: usize,
        /// The physics step (s).
        dt_s: f64,
        /// The steps it would take.
        steps: f64,
        /// The limit for this log.
        limit: f64,
        /// Steps a row at most.
        per_row: f64,
    },
}

/// The most physics steps a replay takes a row of its log, on average: a log at 1 Hz replays
/// at 1e-5 s steps; one that says it spans years in a handful of rows is refused at once.
pub const MAX_STEPS_PER_ROW: f64 = 1e5;

/// Replays `log` on `model` from `start` and compares every channel the log has.
pub fn compare(model: &VehicleModel, log: &Log, start: Start) -> Result<Comparison, ReplayError> {
    let t0 = log.t_s[0];
    let own_start = matches!(start, Start::Simulation(_));
    let mut sim = match start {
        Start::Simulation(sim) => {
            let sim = *sim;
            let x = channels_of(&sim);
            if t0 != 0.0 {
                return Err(ReplayError::StartMismatch(format!(
                    "its first row is at t = {t0} s, not 0"
                )));
            }
            for (k, ch) in CHANNELS.iter().enumerate() {
                if let Some(v) = &log.channels[k] {
                    let d = if (3..6).contains(&k) {
                        wrap_pi(v[0] - x[k])
                    } else {
                        v[0] - x[k]
                    };
                    if d.abs() > 1e-9 * (1.0 + x[k].abs()) {
                        return Err(ReplayError::StartMismatch(format!(
                            "{} is {} in its first row and {} in the scenario",
                            ch.0, v[0], x[k]
                        )));
                    }
                }
            }
            let mut sim = sim;
            sim.set_model(model.clone())
                .map_err(|e| ReplayError::StartMismatch(e.to_string()))?;
            sim
        }
        Start::FromLog { dt_s, mode } => {
            if !(dt_s.is_finite() && dt_s > 0.0) {
                return Err(ReplayError::Step(dt_s));
            }
            let x = log.initial;
            let state = VehicleState {
                position_ned_m: DVec3::new(x[0], x[1], x[2]),
                world_from_body: quat_from_euler_zyx(x[3], x[4], x[5]),
                nu: [x[6], x[7], x[8], x[9], x[10], x[11]],
            };
            let mut sim = Simulation::new(model.clone(), state, Current::none(), mode, dt_s);
            // Each actuator where the log has it at the start: its actual value (dynasim's
            // CSV) or its first command.
            for c in &log.commands {
                for &i in &c.members {
                    let a = &mut sim.actuators.actuators[i];
                    a.actual = log.actual0[i].unwrap_or(c.values[0]);
                    sim.actuators.command(i, c.values[0]);
                }
            }
            for (members, v) in &log.fixed {
                for &i in members {
                    sim.actuators.actuators[i].actual = *v;
                    sim.actuators.command(i, *v);
                }
            }
            sim
        }
    };
    let dt = sim.dt_s;
    let rows = log.rows();
    let t_end = log.t_s[rows - 1];
    let steps = (t_end - t0) / dt;
    let limit = crate::scenario::MAX_STEPS.min(MAX_STEPS_PER_ROW * rows as f64);
    if steps.is_nan() || steps > limit {
        return Err(ReplayError::TooLong {
            span_s: t_end - t0,
            rows,
            dt_s: dt,
            steps,
            limit,
            per_row: MAX_STEPS_PER_ROW,
        });
    }
    let mut simulated: Vec<Vec<f64>> = (0..12).map(|_| Vec::with_capacity(rows)).collect();
    let mut push = |x: &[f64; 12]| {
        for k in 0..12 {
            simulated[k].push(x[k]);
        }
    };
    push(&channels_of(&sim));
    let mut actuators = vec![sim.actuators.values()];
    let mut next_row = 1;
    let mut prev = channels_of(&sim);
    let mut stopped = None;
    // The row whose command drives the step from t to t + dt.
    let command_row = |t_start: f64, t_stop: f64| -> usize {
        let eps = 1e-6 * dt;
        match log.timing {
            // The first row at or after the step's end.
            Timing::HeldUntil => log.t_s.partition_point(|&t| t < t_stop - eps).min(rows - 1),
            // The last row at or before the step's start.
            Timing::HeldFrom => log
                .t_s
                .partition_point(|&t| t <= t_start + eps)
                .saturating_sub(1),
        }
    };
    let mut k: u64 = 0;
    while next_row < rows {
        let t_start = t0 + k as f64 * dt;
        let t_stop = t0 + (k + 1) as f64 * dt;
        let row = command_row(t_start, t_stop);
        for c in &log.commands {
            for &i in &c.members {
                sim.actuators.command(i, c.values[row]);
            }
        }
        if !own_start {
            if let Some((n, e)) = &log.current_ned_mps {
                // The current a row gives acts from it on (dynasim's CSV logs the current of
                // the next step).
                let j = log
                    .t_s
                    .partition_point(|&t| t <= t_start + 1e-6 * dt)
                    .saturating_sub(1);
                sim.current = Current::new(n[j].hypot(e[j]), e[j].atan2(n[j]), None, None, 0);
            }
        }
        if let Err(e) = sim.step() {
            stopped = Some(e.to_string());
            break;
        }
        k += 1;
        let now = channels_of(&sim);
        // Every row up to this step's end: exactly at it, or between the last step and it.
        while next_row < rows && log.t_s[next_row] <= t_stop + 1e-6 * dt {
            let t = log.t_s[next_row];
            actuators.push(sim.actuators.values());
            if (t - t_stop).abs() <= 1e-6 * dt {
                push(&now);
            } else {
                let f = ((t - t_start) / dt).clamp(0.0, 1.0);
                let mut x = [0.0; 12];
                for c in 0..12 {
                    x[c] = if (3..6).contains(&c) {
                        prev[c] + f * wrap_pi(now[c] - prev[c])
                    } else {
                        prev[c] + f * (now[c] - prev[c])
                    };
                }
                push(&x);
            }
            next_row += 1;
        }
        prev = now;
        if t_stop > t_end + dt {
            break;
        }
    }
    let compared = simulated[0].len();
    let t_s = log.t_s[..compared].to_vec();
    let mut channels = Vec::new();
    for (c, ch) in CHANNELS.iter().enumerate() {
        let Some(m) = &log.channels[c] else {
            continue;
        };
        let angle = (3..6).contains(&c);
        let (mut sum, mut max_abs, mut max_at) = (0.0, 0.0, t_s[0]);
        for j in 0..compared {
            let d = if angle {
                wrap_pi(simulated[c][j] - m[j])
            } else {
                simulated[c][j] - m[j]
            };
            sum += d * d;
            if d.abs() > max_abs {
                max_abs = d.abs();
                max_at = t_s[j];
            }
        }
        let mean = m[..compared].iter().sum::<f64>() / compared as f64;
        let spread = (m[..compared]
            .iter()
            .map(|x| (x - mean) * (x - mean))
            .sum::<f64>()
            / compared as f64)
            .sqrt();
        channels.push(ChannelFit {
            name: ch.0,
            unit: ch.1,
            rms: (sum / compared as f64).sqrt(),
            max_abs,
            max_at_s: max_at,
            measured_spread: spread,
        });
    }
    Ok(Comparison {
        vehicle: model.spec.name.clone(),
        rows: compared,
        log_rows: rows,
        duration_s: t_s[compared - 1] - t_s[0],
        dt_s: dt,
        stopped,
        channels,
        measured: log
            .channels
            .iter()
            .map(|c| c.as_ref().map(|v| v[..compared].to_vec()))
            .collect(),
        simulated,
        actuators,
        t_s,
    })
}
