//! The vehicle's autopilot ([`crate::autopilot`]) holding heading, depth and speed (DYNASIM's
//! Auto Course, Auto Depth and Auto Speed), closed on the linear model: whether the closed
//! loop is stable, and each loop's open-loop frequency response `L(jω)` broken at one point
//! with the other loops closed (loop-at-a-time margins), its crossovers and margins.
//!
//! The loops are the autopilot's, signs and all: the heading PID moves the rudder group from
//! the heading error with derivative action on the yaw rate (`δr = −(kp e + ki ∫e − kd r)`),
//! the depth PID asks the pitch loop for a pitch from the depth error and the depth rate, the
//! pitch PID moves the stern planes from the pitch error and the pitch rate, and the speed PI
//! adds to the screws' feed-forward. The break points: the rudder command (`heading`), the
//! stern-plane command (`planes`: the pitch and depth loops at once), the pitch setpoint the
//! depth loop gives (`depth`, the outer loop) and the screws' command (`speed`).
//!
//! Each actuator's first-order lag `1/(τs + 1)` is in its loop (an actuator without one gets
//! 0.1 ms, which adds under 0.01° of phase at 1 rad/s); rate limits and saturation are not (a
//! small-signal analysis). The autopilot runs every physics step: its sampling adds a delay of
//! half a step, under 0.3° of phase at 1 rad/s with 0.01 s, left out. With the characteristic
//! `1 + L(s)`, the phase margin is `180° + ∠L` where `|L| = 1` and the gain margin `1/|L|`
//! where `∠L = −180°` (mod 360°), `∠L` unwrapped from its low-frequency asymptote.

use super::{ix, Linearization, N};
use crate::vehicle::groups;
use crate::vehicle::spec::AutopilotGains;
use crate::vehicle::VehicleModel;
use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

/// The frequencies the responses are given at: 10⁻³ to 10² rad/s, 40 a decade.
pub fn frequencies_radps() -> Vec<f64> {
    (0..=200)
        .map(|k| 10f64.powf(-3.0 + k as f64 / 40.0))
        .collect()
}

/// A pole counts as unstable with its real part above this (1/s: a doubling time of two hours).
/// An open loop's integrators are a multiple pole at zero (the depth, the depth PID's and the
/// pitch PID's integrals: a triple one), which the eigen-solver splits by about the cube root
/// of the rounding, a few 1e-6: they are not counted.
const UNSTABLE_RE: f64 = 1e-4;

/// The least actuator lag (s): an actuator without one gets this.
const MIN_LAG_S: f64 = 1e-4;

/// One loop's response and margins.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoopResponse {
    /// `heading`, `planes`, `depth` or `speed`.
    pub name: &'static str,
    /// Where it is broken and what its controller is.
    pub description: String,
    /// Where `|L| = 1` (rad/s), lowest first.
    pub gain_crossovers_radps: Vec<f64>,
    /// The phase margin at each gain crossover (deg).
    pub phase_margins_deg: Vec<f64>,
    /// Where `∠L = −180°` (mod 360°) (rad/s), lowest first.
    pub phase_crossovers_radps: Vec<f64>,
    /// The gain margin at each phase crossover (a factor on the loop's gains).
    pub gain_margins: Vec<f64>,
    /// The least phase margin (deg).
    pub phase_margin_deg: Option<f64>,
    /// The upper gain margin: the least margin above 1 (a factor).
    pub gain_margin: Option<f64>,
    /// The same in dB.
    pub gain_margin_db: Option<f64>,
    /// Its phase crossover (rad/s): where the loop with its gains raised by the margin
    /// oscillates.
    pub gain_margin_radps: Option<f64>,
    /// The loop's own unstable poles (the other loops closed, this one open; a real part above
    /// 1e-4 1/s, so that the integrators' zero poles do not count):
    /// with any, the Nyquist criterion asks for as many counter-clockwise encirclements of
    /// −1, and the margins are distances to the crossings rather than a stable loop's room.
    pub open_loop_unstable_poles: usize,
    /// A lower gain margin (the greatest margin below 1: the loop goes unstable if its gains
    /// drop by this factor).
    pub lower_gain_margin: Option<f64>,
    /// The response's frequencies ([`frequencies_radps`], rad/s).
    pub frequency_radps: Vec<f64>,
    /// `|L|` (dB).
    pub magnitude_db: Vec<f64>,
    /// `∠L` (deg), unwrapped from its low-frequency asymptote.
    pub phase_deg: Vec<f64>,
}

/// The autopilot closed on the linear model, and its loops.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClosedLoop {
    /// Whether every closed-loop eigenvalue has a negative real part.
    pub stable: bool,
    /// The closed-loop eigenvalues `(re, im)` (1/s, rad/s; pairs once, by their upper
    /// member), the slowest first.
    pub eigenvalues: Vec<(f64, f64)>,
    /// The loops.
    pub loops: Vec<LoopResponse>,
}

type C = Complex<f64>;

/// A linear expression over the closed-loop state, plus a multiple of the injected signal.
#[derive(Debug, Clone)]
struct Expr {
    z: DVector<f64>,
    w: f64,
}

impl Expr {
    fn zero(nz: usize) -> Expr {
        Expr {
            z: DVector::zeros(nz),
            w: 0.0,
        }
    }
    fn unit(nz: usize, k: usize) -> Expr {
        let mut e = Expr::zero(nz);
        e.z[k] = 1.0;
        e
    }
    fn injected(nz: usize) -> Expr {
        Expr {
            z: DVector::zeros(nz),
            w: 1.0,
        }
    }
    fn scaled(&self, k: f64) -> Expr {
        Expr {
            z: &self.z * k,
            w: self.w * k,
        }
    }
    fn plus(&self, o: &Expr) -> Expr {
        Expr {
            z: &self.z + &o.z,
            w: self.w + o.w,
        }
    }
}

/// Where a loop is broken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Break {
    None,
    Rudder,
    Planes,
    PitchSetpoint,
    Main,
}

/// The closed loop with the actuators and controller states, for one break point.
struct Plant {
    a: DMatrix<f64>,
    gains: AutopilotGains,
    /// (input column, lag (s)) of the rudder, stern-plane and main groups, where present.
    rudder: Option<(DVector<f64>, f64)>,
    planes: Option<(DVector<f64>, f64)>,
    main: Option<(DVector<f64>, f64)>,
}

impl Plant {
    fn new(model: &VehicleModel, lin: &Linearization, gains: AutopilotGains) -> Plant {
        let lag = |group: &str| {
            model
                .group(group)
                .and_then(|g| g.first())
                .map_or(0.0, |&i| model.actuators[i].time_constant_s)
        };
        let column = |group: &str| {
            lin.input(&format!("group:{group}"))
                .map(|b| (b, lag(group)))
        };
        Plant {
            a: lin.a_matrix(),
            gains,
            rudder: column(groups::RUDDER),
            planes: column(groups::STERN_PLANE),
            main: column(groups::MAIN),
        }
    }

    /// `ż = F z + G w`, `y = H z + J w` with the loop broken at `at`.
    fn system(&self, at: Break) -> (DMatrix<f64>, DVector<f64>, DVector<f64>, f64) {
        let g = &self.gains;
        // z = [x, δr?, δs?, n?, ξψ?, ξz?, ξθ?, ξu?]
        let mut nz = N;
        let mut slot = || {
            nz += 1;
            nz - 1
        };
        let dr = self.rudder.as_ref().map(|_| slot());
        let ds = self.planes.as_ref().map(|_| slot());
        let dn = self.main.as_ref().map(|_| slot());
        let xi_psi = dr.map(|_| slot());
        let xi_z = ds.map(|_| slot());
        let xi_th = ds.map(|_| slot());
        let xi_u = dn.map(|_| slot());
        let e = |k: usize| Expr::unit(nz, k);
        let mut f = DMatrix::<f64>::zeros(nz, nz);
        let mut gw = DVector::<f64>::zeros(nz);
        f.view_mut((0, 0), (N, N)).copy_from(&self.a);
        let mut output = Expr::zero(nz);
        // The depth rate, as the state equation gives it (no direct actuator term).
        let mut zdot = Expr::zero(nz);
        for k in 0..N {
            zdot.z[k] = self.a[(ix::DEPTH, k)];
        }
        let set_row = |f: &mut DMatrix<f64>, gw: &mut DVector<f64>, row: usize, ex: &Expr| {
            for k in 0..nz {
                f[(row, k)] += ex.z[k];
            }
            gw[row] += ex.w;
        };
        let actuator = |f: &mut DMatrix<f64>,
                        gw: &mut DVector<f64>,
                        at_here: bool,
                        state: usize,
                        (b, tau): &(DVector<f64>, f64),
                        command: Expr,
                        output: &mut Expr| {
            for i in 0..N {
                f[(i, state)] += b[i];
            }
            let tau = tau.max(MIN_LAG_S);
            let driven = if at_here {
                *output = command;
                Expr::injected(nz)
            } else {
                command
            };
            let row = driven.plus(&e(state).scaled(-1.0)).scaled(1.0 / tau);
            set_row(f, gw, state, &row);
        };
        if let (Some(d), Some(xi), Some(b)) = (dr, xi_psi, &self.rudder) {
            let cmd = e(ix::YAW)
                .scaled(g.heading_kp)
                .plus(&e(xi).scaled(g.heading_ki))
                .plus(&e(ix::R).scaled(g.heading_kd));
            actuator(&mut f, &mut gw, at == Break::Rudder, d, b, cmd, &mut output);
            set_row(&mut f, &mut gw, xi, &e(ix::YAW));
        }
        if let (Some(d), Some(xz), Some(xt), Some(b)) = (ds, xi_z, xi_th, &self.planes) {
            let theta_d = e(ix::DEPTH)
                .scaled(g.depth_kp)
                .plus(&e(xz).scaled(g.depth_ki))
                .plus(&zdot.scaled(g.depth_kd));
            let theta_d_used = if at == Break::PitchSetpoint {
                output = theta_d.clone();
                Expr::injected(nz)
            } else {
                theta_d
            };
            let err = theta_d_used.plus(&e(ix::PITCH).scaled(-1.0));
            let cmd = err
                .scaled(-g.pitch_kp)
                .plus(&e(xt).scaled(-g.pitch_ki))
                .plus(&e(ix::Q).scaled(g.pitch_kd));
            actuator(&mut f, &mut gw, at == Break::Planes, d, b, cmd, &mut output);
            set_row(&mut f, &mut gw, xz, &e(ix::DEPTH));
            set_row(&mut f, &mut gw, xt, &err);
        }
        if let (Some(d), Some(xi), Some(b)) = (dn, xi_u, &self.main) {
            let cmd = e(ix::U)
                .scaled(-g.speed_kp)
                .plus(&e(xi).scaled(-g.speed_ki));
            actuator(&mut f, &mut gw, at == Break::Main, d, b, cmd, &mut output);
            set_row(&mut f, &mut gw, xi, &e(ix::U));
        }
        (f, gw, output.z, output.w)
    }
}

/// `L(jω) = −(H (jωI − F)⁻¹ G + J)`.
fn open_loop(sys: &(DMatrix<f64>, DVector<f64>, DVector<f64>, f64), w: f64) -> C {
    let (f, g, h, j) = sys;
    let n = f.nrows();
    let m = DMatrix::<C>::from_fn(n, n, |i, k| {
        let diag = if i == k {
            C::new(0.0, w)
        } else {
            C::new(0.0, 0.0)
        };
        diag - C::new(f[(i, k)], 0.0)
    });
    let gc = g.map(|x| C::new(x, 0.0));
    match m.lu().solve(&gc) {
        Some(x) => {
            let y: C = h.iter().zip(x.iter()).map(|(hk, xk)| xk * *hk).sum();
            -(y + *j)
        }
        None => C::new(f64::NAN, f64::NAN),
    }
}

/// Bisection on `log ω` between `lo` and `hi` for the root of `f` (which changes sign there).
fn refine(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let f_lo = f(lo);
    for _ in 0..60 {
        let mid = (lo * hi).sqrt();
        if (f(mid) > 0.0) == (f_lo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo * hi).sqrt()
}

/// `phase` (rad) moved by whole turns to lie nearest `near`.
fn nearest_branch(phase: f64, near: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    phase + ((near - phase) / tau).round() * tau
}

/// Samples of `l` between `w0` and `w1` (exclusive of `w0`, inclusive of `w1`), halving the
/// interval on log ω where the phase turns by more than 15° or the magnitude moves by more
/// than 3 dB, so that a sharp resonance is followed closely enough to unwrap its phase.
fn sample_between(
    l: &dyn Fn(f64) -> C,
    (w0, l0): (f64, C),
    (w1, l1): (f64, C),
    depth: u32,
    out: &mut Vec<(f64, C)>,
) {
    let turn = (l1 / l0).arg().abs().to_degrees();
    let db = 20.0 * (l1.norm() / l0.norm()).log10().abs();
    let finite = turn.is_finite() && db.is_finite();
    if depth > 0 && finite && (turn > 15.0 || db > 3.0) {
        let wm = (w0 * w1).sqrt();
        let lm = l(wm);
        sample_between(l, (w0, l0), (wm, lm), depth - 1, out);
        sample_between(l, (wm, lm), (w1, l1), depth - 1, out);
    } else {
        out.push((w1, l1));
    }
}

fn response(name: &'static str, description: String, l: &dyn Fn(f64) -> C) -> LoopResponse {
    let pi = std::f64::consts::PI;
    let grid = frequencies_radps();
    let mut samples = vec![(grid[0], l(grid[0]))];
    for k in 1..grid.len() {
        let prev = *samples.last().unwrap_or(&(grid[0], l(grid[0])));
        sample_between(l, prev, (grid[k], l(grid[k])), 10, &mut samples);
    }
    let ws: Vec<f64> = samples.iter().map(|s| s.0).collect();
    let ls: Vec<C> = samples.iter().map(|s| s.1).collect();
    let magnitude_db: Vec<f64> = ls.iter().map(|l| 20.0 * l.norm().log10()).collect();
    // The low-frequency asymptote: −90° per integrator, counted from the slope over the
    // first step of the grid (a fortieth of a decade).
    let slope_db_per_decade =
        20.0 * (l(grid[1]).norm() / ls[0].norm()).log10() / (grid[1] / grid[0]).log10();
    let integrators = (-slope_db_per_decade / 20.0).round();
    let mut phase = Vec::with_capacity(ls.len());
    let mut prev = -0.5 * pi * integrators;
    for l in &ls {
        let p = nearest_branch(l.arg(), prev);
        phase.push(p);
        prev = p;
    }
    let mut out = LoopResponse {
        name,
        description,
        gain_crossovers_radps: Vec::new(),
        phase_margins_deg: Vec::new(),
        phase_crossovers_radps: Vec::new(),
        gain_margins: Vec::new(),
        phase_margin_deg: None,
        gain_margin: None,
        gain_margin_db: None,
        gain_margin_radps: None,
        open_loop_unstable_poles: 0,
        lower_gain_margin: None,
        frequency_radps: ws.clone(),
        magnitude_db: magnitude_db.clone(),
        phase_deg: phase.iter().map(|p| p.to_degrees()).collect(),
    };
    let turns = |p: f64| ((p + pi) / std::f64::consts::TAU).floor();
    for k in 1..ws.len() {
        let (w0, w1) = (ws[k - 1], ws[k]);
        if !(magnitude_db[k - 1].is_finite() && magnitude_db[k].is_finite()) {
            continue;
        }
        if (magnitude_db[k - 1] > 0.0) != (magnitude_db[k] > 0.0) {
            let wc = refine(|w| l(w).norm().ln(), w0, w1);
            let p = nearest_branch(l(wc).arg(), 0.5 * (phase[k - 1] + phase[k]));
            // The margin from −180° (mod 360°), in (−180°, 180°].
            let pm = nearest_branch(pi + p, 0.0);
            out.gain_crossovers_radps.push(wc);
            out.phase_margins_deg.push(pm.to_degrees());
        }
        // Crossing −180° + n·360°: the negative real axis.
        if turns(phase[k - 1]) != turns(phase[k]) {
            let level = -pi + turns(phase[k - 1].max(phase[k])) * std::f64::consts::TAU;
            let mid = 0.5 * (phase[k - 1] + phase[k]);
            let wp = refine(|w| nearest_branch(l(w).arg(), mid) - level, w0, w1);
            out.phase_crossovers_radps.push(wp);
            out.gain_margins.push(1.0 / l(wp).norm());
        }
    }
    out.phase_margin_deg = out.phase_margins_deg.iter().copied().min_by(f64::total_cmp);
    let upper = out
        .gain_margins
        .iter()
        .zip(&out.phase_crossovers_radps)
        .filter(|(g, _)| **g > 1.0)
        .min_by(|a, b| a.0.total_cmp(b.0));
    out.gain_margin = upper.map(|(g, _)| *g);
    out.gain_margin_radps = upper.map(|(_, w)| *w);
    out.gain_margin_db = out.gain_margin.map(|g| 20.0 * g.log10());
    out.lower_gain_margin = out
        .gain_margins
        .iter()
        .copied()
        .filter(|g| *g < 1.0)
        .max_by(f64::total_cmp);
    out
}

/// The autopilot with `gains` holding heading, depth and speed on `lin`, for the loops the
/// vehicle has the actuators for.
pub fn closed_loop_with(
    model: &VehicleModel,
    lin: &Linearization,
    gains: AutopilotGains,
) -> ClosedLoop {
    let plant = Plant::new(model, lin, gains);
    let (f, ..) = plant.system(Break::None);
    let mut eigenvalues: Vec<(f64, f64)> = f
        .complex_eigenvalues()
        .iter()
        .filter(|l| l.im >= -1e-12)
        .map(|l| (l.re, l.im.max(0.0)))
        .collect();
    eigenvalues.sort_by(|a, b| b.0.total_cmp(&a.0));
    let stable = eigenvalues.iter().all(|(re, _)| *re < 0.0);
    let g = gains;
    let mut loops = Vec::new();
    let mut add = |at: Break, name: &'static str, description: String| {
        let sys = plant.system(at);
        let mut r = response(name, description, &|w| open_loop(&sys, w));
        r.open_loop_unstable_poles = sys
            .0
            .complex_eigenvalues()
            .iter()
            .filter(|l| l.re > UNSTABLE_RE)
            .count();
        loops.push(r);
    };
    if plant.rudder.is_some() {
        add(
            Break::Rudder,
            "heading",
            format!(
                "broken at the rudder command; heading PID kp {}, ki {} 1/s, kd {} s on the yaw rate",
                g.heading_kp, g.heading_ki, g.heading_kd
            ),
        );
    }
    if plant.planes.is_some() {
        add(
            Break::Planes,
            "planes",
            format!(
                "broken at the stern-plane command (pitch and depth loops); pitch PID kp {}, ki {} 1/s, kd {} s on the pitch rate",
                g.pitch_kp, g.pitch_ki, g.pitch_kd
            ),
        );
        add(
            Break::PitchSetpoint,
            "depth",
            format!(
                "broken at the pitch setpoint (the outer loop); depth PID kp {} rad/m, ki {} rad/(m·s), kd {} rad·s/m on the depth rate",
                g.depth_kp, g.depth_ki, g.depth_kd
            ),
        );
    }
    if plant.main.is_some() {
        add(
            Break::Main,
            "speed",
            format!(
                "broken at the screws' command; speed PI kp {} rpm·s/m, ki {} rpm/m on top of the feed-forward",
                g.speed_kp, g.speed_ki
            ),
        );
    }
    ClosedLoop {
        stable,
        eigenvalues,
        loops,
    }
}

/// [`closed_loop_with`] the vehicle's own `[autopilot]` gains; fails without them.
pub fn closed_loop(model: &VehicleModel, lin: &Linearization) -> Result<ClosedLoop, String> {
    let gains = model.spec.autopilot.ok_or_else(|| {
        format!(
            "vehicle `{}` has no [autopilot] gains: no loops to close",
            model.spec.name
        )
    })?;
    Ok(closed_loop_with(model, lin, gains))
}

/// The open-loop response `L(jω)` (ω in rad/s) of the loop named `name` (`heading`, `planes`,
/// `depth` or `speed`) of the autopilot with `gains` on `lin`, broken where
/// [`LoopResponse::description`] says, the other loops closed; `None` for a loop the vehicle
/// has no actuators for or a name that is none of these.
pub fn loop_transfer(
    model: &VehicleModel,
    lin: &Linearization,
    gains: AutopilotGains,
    name: &str,
) -> Option<impl Fn(f64) -> Complex<f64>> {
    let plant = Plant::new(model, lin, gains);
    let (at, present) = match name {
        "heading" => (Break::Rudder, plant.rudder.is_some()),
        "planes" => (Break::Planes, plant.planes.is_some()),
        "depth" => (Break::PitchSetpoint, plant.planes.is_some()),
        "speed" => (Break::Main, plant.main.is_some()),
        _ => return None,
    };
    present.then(|| {
        let sys = plant.system(at);
        move |w: f64| open_loop(&sys, w)
    })
}
