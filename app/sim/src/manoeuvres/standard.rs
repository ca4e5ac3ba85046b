//! The standard figures a tuner compares after each edit: turning circle, 20/20 zig-zag and
//! dive, each flown from the vehicle's trim at the requested shaft speed, with the ITTC
//! definitions of [`super::ittc`].
//!
//! Every manoeuvre starts from [`crate::trim::trim`]'s steady, straight, level flight at `rpm`
//! (position at the origin, heading north), at t = 0 the fin group is commanded and the figures
//! are measured from there. Fin angles are offsets from the trim's: a vehicle that needs a
//! rudder offset to fly straight (REMUS 100's screw torque) turns with `trim + δ`. The rudder
//! is Fossen's (positive turns to port), the stern plane too (positive pitches the nose down).

use super::ittc::{TurnTracker, ZigZagLogic};
use super::{command_group, fit_circle, fly_zigzag, track_point, ZigZagPlan, DT_S};
use crate::environment::Current;
use crate::scenario::Mode;
use crate::simulation::Simulation;
use crate::trim::{trim, Trim};
use crate::vehicle::groups;
use crate::vehicle::VehicleModel;
use serde::Serialize;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::sync::Arc;

/// The heading change at which the zig-zag reverses its rudder (deg): the second 20 of ITTC's
/// 20/20 zig-zag.
pub const ZIGZAG_SWITCH_DEG: f64 = 20.0;
/// The stern-plane angle of the dive when none is asked for (deg): the 5° of the reference
/// dives of Healey & Lienard's NPS AUV in `tests/data/mss_npsauv`.
pub const DIVE_STERN_PLANE_DEG: f64 = 5.0;
/// How long the dive runs (s): its figures are depth and pitch at this time.
pub const DIVE_TIME_S: f64 = 60.0;
/// The zig-zag stops once this many overshoots are known (two full cycles).
const ZIGZAG_OVERSHOOTS: usize = 4;
/// The longest zig-zag (s).
const ZIGZAG_MAX_S: f64 = 300.0;
/// The longest turning circle (s).
const TURN_MAX_S: f64 = 600.0;
/// A turn is steady when yaw rate and speed have each varied by no more than
/// `STEADY_TOLERANCE` of their value over the last `STEADY_WINDOW_S`.
const STEADY_WINDOW_S: f64 = 10.0;
const STEADY_TOLERANCE: f64 = 1e-3;

/// Turning-circle figures (ITTC): heading change measured from the moment the rudder is
/// commanded; `None` where the turn never got there in the time allowed (600 s).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TurningFigures {
    /// Rudder angle, from the trim's (deg).
    pub rudder_deg: f64,
    /// Main-screw speed (rpm).
    pub rpm: f64,
    /// Distance along the initial heading at 90° of heading change (m).
    pub advance_m: Option<f64>,
    /// Distance across the initial heading at 90° of heading change (m).
    pub transfer_m: Option<f64>,
    /// Distance across the initial heading at 180° of heading change (m).
    pub tactical_diameter_m: Option<f64>,
    /// Diameter of the horizontal track once the turn is steady: the least-squares circle
    /// through its last 10 s (m); `None` for a vehicle that goes straight on.
    pub steady_diameter_m: Option<f64>,
    /// Speed through the water `|(u, v, w)|` once the turn is steady (m/s).
    pub steady_speed_mps: Option<f64>,
    /// How long the turn was flown (s).
    pub duration_s: f64,
    /// Depth at the end below the start (m, positive deeper): a turn that did not stay level
    /// (at fixed planes a turning vehicle may spiral down or up) says so here.
    pub depth_change_m: f64,
    /// Depth rate at the end (m/s, positive descending).
    pub depth_rate_mps: f64,
    /// Pitch at the end (deg, nose up positive).
    pub pitch_deg: f64,
    /// Roll at the end (deg, starboard down positive).
    pub roll_deg: f64,
    /// Whether the depth autopilot held the starting depth with the stern planes (else the
    /// planes stayed at the trim's angle).
    pub depth_held: bool,
}

/// A turn that ends farther than this from its starting depth did not stay level (m).
pub const LEVEL_TOLERANCE_M: f64 = 1.0;

impl TurningFigures {
    /// Whether the turn stayed within [`LEVEL_TOLERANCE_M`] of its starting depth.
    pub fn level(&self) -> bool {
        self.depth_change_m.abs() <= LEVEL_TOLERANCE_M
    }
}

/// Zig-zag figures: the rudder to `rudder_deg` (a turn to port), reversed each time the heading
/// change passes ±20° ([`ZIGZAG_SWITCH_DEG`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZigZagFigures {
    /// Rudder angle, from the trim's (deg).
    pub rudder_deg: f64,
    /// Main-screw speed (rpm).
    pub rpm: f64,
    /// How far the heading went beyond ±20° after each reversal, the first reversal's first
    /// (deg); up to four, fewer if the heading never got that far in 300 s.
    pub overshoots_deg: Vec<f64>,
}

/// Dive figures: the stern planes to `stern_plane_deg` at t = 0.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiveFigures {
    /// Stern-plane angle, from the trim's (deg); positive pitches the nose down.
    pub stern_plane_deg: f64,
    /// Main-screw speed (rpm).
    pub rpm: f64,
    /// Depth below the start after 60 s (m).
    pub depth_at_60s_m: f64,
    /// Pitch after 60 s (deg, nose up positive).
    pub pitch_at_60s_deg: f64,
}

/// The three standard manoeuvres' figures, serialised as
/// `{"turning_circle": {...}, "zigzag": {...}, "dive": {...}}`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StandardFigures {
    /// Turning circle.
    pub turning_circle: TurningFigures,
    /// 20/20 zig-zag.
    pub zigzag: ZigZagFigures,
    /// Dive.
    pub dive: DiveFigures,
}

/// What to fly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FigureRequest {
    /// Rudder angle of the turning circle and the zig-zag (deg).
    pub rudder_deg: f64,
    /// Stern-plane angle of the dive (deg).
    pub stern_plane_deg: f64,
    /// Main-screw speed (rpm).
    pub rpm: f64,
    /// Hold the starting depth with the vehicle's depth autopilot during the turning circle
    /// (its stern planes); false, the planes at the trim's angle.
    pub hold_depth: bool,
}

impl FigureRequest {
    /// `rudder_deg` at `rpm`, the dive at [`DIVE_STERN_PLANE_DEG`], the planes fixed.
    pub fn new(rudder_deg: f64, rpm: f64) -> FigureRequest {
        FigureRequest {
            rudder_deg,
            stern_plane_deg: DIVE_STERN_PLANE_DEG,
            rpm,
            hold_depth: false,
        }
    }
}

/// The standard figures of `model` with `rudder_deg` at `rpm` (the dive at
/// [`DIVE_STERN_PLANE_DEG`]). Fails when the vehicle has no `main`, `rudder` or
/// `stern_plane` group or does not trim at `rpm`.
pub fn standard_figures(
    model: &VehicleModel,
    rudder_deg: f64,
    rpm: f64,
) -> Result<StandardFigures, String> {
    standard_figures_for(model, &FigureRequest::new(rudder_deg, rpm))
}

/// The standard figures of `model` for `request`.
pub fn standard_figures_for(
    model: &VehicleModel,
    request: &FigureRequest,
) -> Result<StandardFigures, String> {
    compute(model, request, &AtomicBool::new(false))
}

const CANCELLED: &str = "the figures computation was cancelled";

fn compute(
    model: &VehicleModel,
    req: &FigureRequest,
    cancel: &AtomicBool,
) -> Result<StandardFigures, String> {
    let stop = || cancel.load(Ordering::Relaxed);
    let (start, tr) = trimmed_start(model, req.rpm)?;
    let rudder = group(model, groups::RUDDER)?;
    let depth_pilot = if req.hold_depth {
        let gains = model.spec.autopilot.ok_or_else(|| {
            format!(
                "vehicle `{}` has no [autopilot] to hold depth with",
                model.spec.name
            )
        })?;
        Some(
            crate::autopilot::Autopilot::for_vehicle(model, gains).ok_or_else(|| {
                format!(
                    "vehicle `{}`: its depth autopilot needs rudder, stern-plane and main groups and a [kinematic] table",
                    model.spec.name
                )
            })?,
        )
    } else {
        None
    };
    let turn = fly_turn(&start, &tr, req.rudder_deg.to_radians(), depth_pilot, &stop)?;
    let switch_rad = ZIGZAG_SWITCH_DEG.to_radians();
    // The zig-zag's first leg is the turning circle's start: if the turn would not reach the
    // switch heading within the zig-zag's time, neither would the zig-zag.
    let reaches_switch = turn.heading_change_rad.abs() >= switch_rad
        || turn.heading_change_rad.abs() + turn.heading_rate_radps.abs() * ZIGZAG_MAX_S
            >= switch_rad;
    let mut overshoots_deg = Vec::new();
    if reaches_switch {
        let mut sim = start.clone();
        let plan = ZigZagPlan {
            rudder: &rudder,
            centre_rad: tr.rudder_rad,
            rudder_rad: req.rudder_deg.to_radians(),
            switch_rad,
            seconds: ZIGZAG_MAX_S,
            overshoots: ZIGZAG_OVERSHOOTS,
        };
        let z: ZigZagLogic = fly_zigzag(&mut sim, &plan, &stop)?;
        overshoots_deg = z.overshoots_rad().iter().map(|o| o.to_degrees()).collect();
    }
    if stop() {
        return Err(CANCELLED.into());
    }
    let (depth_at_60s_m, pitch_at_60s_deg) =
        fly_dive(&start, &tr, req.stern_plane_deg.to_radians(), &stop)?;
    Ok(StandardFigures {
        turning_circle: TurningFigures {
            rudder_deg: req.rudder_deg,
            rpm: req.rpm,
            advance_m: turn.tracker.advance_m(),
            transfer_m: turn.tracker.transfer_m(),
            tactical_diameter_m: turn.tracker.tactical_diameter_m(),
            steady_diameter_m: turn.steady.and_then(|s| s.0),
            steady_speed_mps: turn.steady.map(|s| s.1),
            duration_s: turn.end.duration_s,
            depth_change_m: turn.end.depth_change_m,
            depth_rate_mps: turn.end.depth_rate_mps,
            pitch_deg: turn.end.pitch_rad.to_degrees(),
            roll_deg: turn.end.roll_rad.to_degrees(),
            depth_held: req.hold_depth,
        },
        zigzag: ZigZagFigures {
            rudder_deg: req.rudder_deg,
            rpm: req.rpm,
            overshoots_deg,
        },
        dive: DiveFigures {
            stern_plane_deg: req.stern_plane_deg,
            rpm: req.rpm,
            depth_at_60s_m,
            pitch_at_60s_deg,
        },
    })
}

fn group(model: &VehicleModel, name: &str) -> Result<Vec<usize>, String> {
    model
        .group(name)
        .map(<[usize]>::to_vec)
        .ok_or_else(|| format!("vehicle `{}` has no `{name}` group", model.spec.name))
}

/// The simulation at `model`'s trim at `rpm`, at the origin heading north, fins at the trim.
fn trimmed_start(model: &VehicleModel, rpm: f64) -> Result<(Simulation, Trim), String> {
    group(model, groups::MAIN)?;
    let guesses = [
        model.kinematic.map(|k| k.speed_mps_per_rpm * rpm),
        Some(1.0),
        Some(0.5),
        Some(2.0),
    ];
    let tr = guesses
        .into_iter()
        .flatten()
        .find_map(|u| trim(model, rpm, u))
        .ok_or_else(|| {
            format!(
                "vehicle `{}` does not trim at {rpm} rpm (no steady, straight, level flight within its fin limits)",
                model.spec.name
            )
        })?;
    let mut sim = Simulation::new(
        model.clone(),
        tr.state(0.0, 0.0),
        Current::none(),
        Mode::Dynamic,
        DT_S,
    );
    sim.start_group_at(groups::MAIN, rpm);
    sim.start_group_at(groups::RUDDER, tr.rudder_rad);
    sim.start_group_at(groups::STERN_PLANE, tr.stern_plane_rad);
    Ok((sim, tr))
}

/// Where a turn ended, in the vertical.
struct TurnEnd {
    duration_s: f64,
    depth_change_m: f64,
    depth_rate_mps: f64,
    pitch_rad: f64,
    roll_rad: f64,
}

/// A turning circle flown until steady (and past 180°).
struct Turn {
    end: TurnEnd,
    tracker: TurnTracker,
    /// Once steady: the diameter (m; `None` when it goes straight on) and the speed (m/s).
    steady: Option<(Option<f64>, f64)>,
    heading_change_rad: f64,
    heading_rate_radps: f64,
}

/// Flies the turning circle with the rudder at `trim + rudder_rad` until the turn is steady and
/// has passed 180° (or cannot get there in the time left), at most [`TURN_MAX_S`]; with
/// `depth_pilot`, its depth loop holds the starting depth on the stern planes every step.
fn fly_turn(
    start: &Simulation,
    tr: &Trim,
    rudder_rad: f64,
    mut depth_pilot: Option<crate::autopilot::Autopilot>,
    stop: &dyn Fn() -> bool,
) -> Result<Turn, String> {
    let mut sim = start.clone();
    command_group(&mut sim, groups::RUDDER, tr.rudder_rad + rudder_rad)?;
    let z0 = sim.state.position_ned_m.z;
    let mut tracker = TurnTracker::new(track_point(&sim));
    let mut steadiness = Steadiness::new(STEADY_WINDOW_S, STEADY_TOLERANCE);
    let mut track: VecDeque<(f64, f64, f64)> = VecDeque::new();
    let per_second = (1.0 / DT_S).round() as u64;
    let steps = (TURN_MAX_S / DT_S).round() as u64;
    let mut steady = false;
    let mut last_heading = 0.0;
    // Over the last whole second (rad/s).
    let mut heading_rate = 0.0;
    for k in 1..=steps {
        if let Some(ap) = depth_pilot.as_mut() {
            let m = sim.measured_truth();
            let sp = crate::autopilot::Setpoints {
                heading_rad: None,
                curvature_per_m: None,
                pitch_rad: None,
                depth_m: Some(z0),
                speed_mps: None,
            };
            let hold = crate::autopilot::AutopilotOutput {
                rudder_rad: tr.rudder_rad + rudder_rad,
                stern_plane_rad: tr.stern_plane_rad,
                rpm: 0.0,
                pitch_cmd_rad: None,
            };
            let out = ap.update(&m, &sp, &hold, sim.dt_s);
            command_group(&mut sim, groups::STERN_PLANE, out.stern_plane_rad)?;
        }
        sim.step().map_err(|e| e.to_string())?;
        tracker.push(track_point(&sim));
        if k % 10 == 0 {
            let p = sim.state.position_ned_m;
            track.push_back((p.x, p.y, p.z));
            // One window of samples, every 0.1 s.
            if track.len() > (STEADY_WINDOW_S / (10.0 * DT_S)).round() as usize + 1 {
                track.pop_front();
            }
        }
        if k % per_second != 0 {
            continue;
        }
        if stop() {
            return Err(CANCELLED.into());
        }
        let h = tracker.heading_change_rad();
        heading_rate = h - last_heading;
        last_heading = h;
        steady = steadiness.push(sim.state.nu[5], speed(&sim));
        if steady {
            let left_s = TURN_MAX_S - sim.time_s();
            let to_180 = std::f64::consts::PI - h.abs();
            if tracker.at_180().is_some() || to_180 > heading_rate.abs() * left_s {
                break;
            }
        }
    }
    let steady = steady.then(|| {
        let d = 2.0 * fit_circle(track.make_contiguous());
        let turning = d.is_finite() && heading_rate.abs() > 1e-6;
        (turning.then_some(d), speed(&sim))
    });
    let (roll_rad, pitch_rad, _) = sim.euler_rad();
    let end = TurnEnd {
        duration_s: sim.time_s(),
        depth_change_m: sim.state.position_ned_m.z - z0,
        depth_rate_mps: sim.measured_truth().depth_rate_mps,
        pitch_rad,
        roll_rad,
    };
    Ok(Turn {
        end,
        heading_change_rad: tracker.heading_change_rad(),
        heading_rate_radps: heading_rate,
        tracker,
        steady,
    })
}

/// `|(u, v, w)|`: speed through still water (m/s).
fn speed(sim: &Simulation) -> f64 {
    let nu = sim.state.nu;
    (nu[0] * nu[0] + nu[1] * nu[1] + nu[2] * nu[2]).sqrt()
}

/// The dive: stern planes at `trim + plane_rad` for [`DIVE_TIME_S`]; depth below the start
/// (m) and pitch (deg) at its end.
fn fly_dive(
    start: &Simulation,
    tr: &Trim,
    plane_rad: f64,
    stop: &dyn Fn() -> bool,
) -> Result<(f64, f64), String> {
    let mut sim = start.clone();
    command_group(
        &mut sim,
        groups::STERN_PLANE,
        tr.stern_plane_rad + plane_rad,
    )?;
    let z0 = sim.state.position_ned_m.z;
    let per_second = (1.0 / DT_S).round() as u64;
    let steps = (DIVE_TIME_S / DT_S).round() as u64;
    for k in 1..=steps {
        sim.step().map_err(|e| e.to_string())?;
        if k % per_second == 0 && stop() {
            return Err(CANCELLED.into());
        }
    }
    Ok((
        sim.state.position_ned_m.z - z0,
        sim.euler_rad().1.to_degrees(),
    ))
}

/// Whether a set of quantities has settled: over a window of samples spanning `window_s`
/// seconds (one sample a second), each varied by no more than `tolerance` of its latest
/// magnitude (plus `1e-6` for quantities near zero).
#[derive(Debug, Clone)]
struct Steadiness {
    samples: VecDeque<(f64, f64)>,
    len: usize,
    tolerance: f64,
}

impl Steadiness {
    fn new(window_s: f64, tolerance: f64) -> Steadiness {
        Steadiness {
            samples: VecDeque::new(),
            len: window_s.round() as usize + 1,
            tolerance,
        }
    }

    /// Adds this second's sample; whether the window is full and steady.
    fn push(&mut self, a: f64, b: f64) -> bool {
        self.samples.push_back((a, b));
        if self.samples.len() > self.len {
            self.samples.pop_front();
        }
        if self.samples.len() < self.len {
            return false;
        }
        let settled = |get: fn(&(f64, f64)) -> f64, latest: f64| {
            let (lo, hi) = self
                .samples
                .iter()
                .map(get)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                    (l.min(x), h.max(x))
                });
            hi - lo <= self.tolerance * latest.abs() + 1e-6
        };
        settled(|s| s.0, a) && settled(|s| s.1, b)
    }
}

/// The standard figures computed on a thread of their own, so that a panel can ask for them
/// after each edit and show them when they come: [`FiguresJob::poll`] each frame. Dropping the
/// job (or a newer job replacing it) cancels the computation within a simulated second.
#[derive(Debug)]
pub struct FiguresJob {
    rx: Option<Receiver<Result<StandardFigures, String>>>,
    cancel: Arc<AtomicBool>,
    done: Option<Result<StandardFigures, String>>,
}

impl FiguresJob {
    /// Starts computing `model`'s figures for `request`.
    pub fn spawn(model: VehicleModel, request: FigureRequest) -> FiguresJob {
        let cancel = Arc::new(AtomicBool::new(false));
        let (tx, rx) = mpsc::channel();
        let flag = Arc::clone(&cancel);
        let started = std::thread::Builder::new()
            .name("dynasim-figures".into())
            .spawn(move || {
                // The receiver may be gone (the job was dropped): nothing to tell.
                let _ = tx.send(compute(&model, &request, &flag));
            });
        match started {
            Ok(_) => FiguresJob {
                rx: Some(rx),
                cancel,
                done: None,
            },
            Err(e) => FiguresJob {
                rx: None,
                cancel,
                done: Some(Err(format!("cannot start the figures thread: {e}"))),
            },
        }
    }

    /// The result, once it has come; `None` while the computation runs.
    pub fn poll(&mut self) -> Option<&Result<StandardFigures, String>> {
        if self.done.is_none() {
            let got = match self.rx.as_ref().map(Receiver::try_recv) {
                Some(Ok(r)) => Some(r),
                Some(Err(TryRecvError::Empty)) => None,
                Some(Err(TryRecvError::Disconnected)) | None => Some(Err(
                    "the figures computation stopped without a result".into(),
                )),
            };
            self.done = got;
        }
        self.done.as_ref()
    }

    /// Waits for the result.
    pub fn wait(mut self) -> Result<StandardFigures, String> {
        if let Some(done) = self.done.take() {
            return done;
        }
        match self.rx.as_ref().map(Receiver::recv) {
            Some(Ok(r)) => r,
            _ => Err("the figures computation stopped without a result".into()),
        }
    }

    /// Asks the computation to stop; it then ends with an error.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}

impl Drop for FiguresJob {
    fn drop(&mut self) {
        self.cancel();
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn steadiness_needs_a_full_window_within_tolerance() {
        let mut s = Steadiness::new(10.0, 1e-3);
        for k in 0..10 {
            assert!(!s.push(0.5, 2.0), "window not full at {k}");
        }
        assert!(s.push(0.5, 2.0));
        // A step of 0.2 % in the second quantity is unsteady for ten more samples.
        assert!(!s.push(0.5, 2.004));
        for _ in 0..9 {
            assert!(!s.push(0.5, 2.004));
        }
        assert!(s.push(0.5, 2.004));
        // An exponential approach r(t) = 1 − e^(−t/20) is steady once its change over 10 s,
        // e^(−t/20)(e^(1/2) − 1), is at most 1e-3 · r(t): from t = 20 ln(1 + 648.7…) ≈ 129.6 s.
        let mut s = Steadiness::new(10.0, 1e-3);
        let first = (0..400)
            .find(|&t| s.push(1.0 - (-(t as f64) / 20.0).exp(), 1.0))
            .unwrap();
        let expect = 20.0 * (1.0 + (0.5f64.exp() - 1.0) / 1e-3).ln();
        assert!((first as f64 - expect).abs() <= 1.0, "{first} vs {expect}");
    }

    #[test]
    fn a_cancelled_computation_stops_with_an_error() {
        let text = crate::catalog::builtin_text("nps-auv").unwrap();
        let model = VehicleModel::from_toml(
            std::path::Path::new("nps-auv"),
            text,
            crate::environment::Water::default(),
        )
        .unwrap();
        let request = FigureRequest::new(20.0, 1500.0);
        assert_eq!(
            compute(&model, &request, &AtomicBool::new(true)),
            Err(CANCELLED.to_string())
        );
        let job = FiguresJob::spawn(model.clone(), request);
        job.cancel();
        // Cancelled within its first simulated second, unless it had already finished.
        match job.wait() {
            Err(e) => assert_eq!(e, CANCELLED),
            Ok(f) => assert_eq!(f, standard_figures_for(&model, &request).unwrap()),
        }
    }

    #[test]
    fn figures_serialise_to_the_documented_shape() {
        let f = StandardFigures {
            turning_circle: TurningFigures {
                rudder_deg: 20.0,
                rpm: 1500.0,
                advance_m: Some(23.0),
                transfer_m: Some(14.0),
                tactical_diameter_m: Some(33.0),
                steady_diameter_m: None,
                steady_speed_mps: Some(1.3),
                duration_s: 84.0,
                depth_change_m: 11.0,
                depth_rate_mps: 0.125,
                pitch_deg: -18.0,
                roll_deg: -6.5,
                depth_held: false,
            },
            zigzag: ZigZagFigures {
                rudder_deg: 20.0,
                rpm: 1500.0,
                overshoots_deg: vec![4.2, 4.8],
            },
            dive: DiveFigures {
                stern_plane_deg: 5.0,
                rpm: 1500.0,
                depth_at_60s_m: 31.0,
                pitch_at_60s_deg: -25.0,
            },
        };
        let json = serde_json::to_value(&f).unwrap();
        let expect = serde_json::json!({
            "turning_circle": {
                "rudder_deg": 20.0, "rpm": 1500.0, "advance_m": 23.0, "transfer_m": 14.0,
                "tactical_diameter_m": 33.0, "steady_diameter_m": null, "steady_speed_mps": 1.3,
                "duration_s": 84.0, "depth_change_m": 11.0, "depth_rate_mps": 0.125,
                "pitch_deg": -18.0, "roll_deg": -6.5, "depth_held": false
            },
            "zigzag": {"rudder_deg": 20.0, "rpm": 1500.0, "overshoots_deg": [4.2, 4.8]},
            "dive": {"stern_plane_deg": 5.0, "rpm": 1500.0, "depth_at_60s_m": 31.0, "pitch_at_60s_deg": -25.0}
        });
        assert_eq!(json, expect);
    }
}
