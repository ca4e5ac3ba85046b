//! Linearisation at an operating point: the trim at a surge speed, the Jacobians `A = ∂f/∂x`
//! and `B = ∂f/∂u` of the nonlinear model's state equation `ẋ = f(x, u)` by central
//! differences refined by Richardson's extrapolation, the eigenvalues with their modes named
//! by participation factors, and the stability derivatives that decide straight-line
//! (directional) and depth stability (Fossen 2021, §7.5 and §13.1; Lewis 1988 for the criteria).
//! [`loops`] closes the vehicle's autopilot loops on the linear model and reads their margins.
//!
//! The state is `x = [u v w p q r φ θ ψ z]` (body velocities over ground in m/s and rad/s, the
//! ZYX Euler angles in rad, the depth in m); the inputs are every actuator's effective value
//! (fins in rad, screws and thrusters in rpm) and every group's (its members moved alike).
//! North and east do not enter the dynamics and are left out; heading and depth do not either,
//! so their two zero eigenvalues are the pure integrators every vehicle has.

pub mod loops;

use crate::dynamics::{ActuatorValues, VehicleState};
use crate::math::quat_from_euler_zyx;
use crate::trim::{actuator_values, trim, Trim};
use crate::vehicle::groups;
use crate::vehicle::VehicleModel;
use glam::DVec3;
use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

/// The states, in order.
pub const STATES: [&str; N] = [
    "u", "v", "w", "p", "q", "r", "roll", "pitch", "yaw", "depth",
];
/// Their units.
pub const STATE_UNITS: [&str; N] = [
    "m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s", "rad", "rad", "rad", "m",
];
/// States.
pub const N: usize = 10;
/// The states that decide the dynamics (all but heading and depth).
const DYN: usize = 8;

/// Indices into the state.
pub mod ix {
    /// Surge (m/s).
    pub const U: usize = 0;
    /// Sway (m/s).
    pub const V: usize = 1;
    /// Heave (m/s).
    pub const W: usize = 2;
    /// Roll rate (rad/s).
    pub const P: usize = 3;
    /// Pitch rate (rad/s).
    pub const Q: usize = 4;
    /// Yaw rate (rad/s).
    pub const R: usize = 5;
    /// Roll (rad).
    pub const ROLL: usize = 6;
    /// Pitch (rad).
    pub const PITCH: usize = 7;
    /// Heading (rad).
    pub const YAW: usize = 8;
    /// Depth (m).
    pub const DEPTH: usize = 9;
}

/// Where the model is linearised: straight, level flight at a surge speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OperatingPoint {
    /// Surge speed asked for (m/s).
    pub speed_mps: f64,
    /// Depth (m): the model has no depth effects, so it only places the point.
    pub depth_m: f64,
    /// Main screws' speed that holds it (rpm).
    pub rpm: f64,
    /// Sway and heave at the trim (m/s).
    pub v_mps: f64,
    /// Heave at the trim (m/s).
    pub w_mps: f64,
    /// Roll at the trim (rad).
    pub roll_rad: f64,
    /// Pitch at the trim (rad).
    pub pitch_rad: f64,
    /// Rudder group at the trim (rad).
    pub rudder_rad: f64,
    /// Stern-plane group at the trim (rad).
    pub stern_plane_rad: f64,
}

/// One input: an actuator, or a group of them moved alike.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Input {
    /// The actuator's name, or `group:NAME`.
    pub name: String,
    /// `rad` for fins, `rpm` for screws and thrusters.
    pub unit: &'static str,
    /// The actuators it moves (indices into the vehicle's actuators).
    pub members: Vec<usize>,
}

/// One mode: a real eigenvalue or a complex pair.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// Its name, from the states that take part in it most.
    pub name: String,
    /// Real part of the eigenvalue (1/s).
    pub re: f64,
    /// Imaginary part (rad/s; the pair's positive one, 0 for a real mode).
    pub im: f64,
    /// Whether it decays (real part below zero).
    pub stable: bool,
    /// `−1/λ` for a real mode (s); `None` for a pair or an integrator.
    pub time_constant_s: Option<f64>,
    /// `|λ|` (rad/s).
    pub natural_frequency_radps: f64,
    /// `−Re λ / |λ|` (1 for a real decaying mode).
    pub damping_ratio: f64,
    /// `2π / Im λ` for a pair (s).
    pub period_s: Option<f64>,
    /// Each state's participation factor (they sum to 1).
    pub participation: Vec<f64>,
}

/// The derivatives that decide stability, from the body forces' Jacobian `∂τ/∂ν` at the
/// operating point (the rigid-body and added-mass Coriolis terms included: `Y_r` holds `−mU`,
/// `N_r` holds `−m x_G U`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stability {
    /// `∂Y/∂v` (N·s/m).
    pub y_v: f64,
    /// `∂Y/∂r` (N·s).
    pub y_r: f64,
    /// `∂N/∂v` (N·s).
    pub n_v: f64,
    /// `∂N/∂r` (N·m·s).
    pub n_r: f64,
    /// Straight-line stability index `C = Y_v N_r − N_v Y_r` (N²·s²): positive, a disturbed
    /// vehicle settles on a new straight course; negative, it turns away.
    pub directional_index: f64,
    /// Whether the sway–yaw subsystem (`v`, `r` at fixed rudder) is stable.
    pub directionally_stable: bool,
    /// `∂Z/∂w` (N·s/m).
    pub z_w: f64,
    /// `∂Z/∂q` (N·s).
    pub z_q: f64,
    /// `∂M/∂w` (N·s).
    pub m_w: f64,
    /// `∂M/∂q` (N·m·s).
    pub m_q: f64,
    /// `∂M/∂θ` (N·m/rad): the restoring moment of the centre of gravity under the centre of
    /// buoyancy (negative restores).
    pub m_theta: f64,
    /// `Z_w M_q − M_w Z_q` (N²·s²): the vertical plane's dynamic stability index without the
    /// restoring moment.
    pub vertical_index: f64,
    /// Whether the heave–pitch subsystem (`w`, `q`, `θ` at fixed planes) is stable.
    pub depth_stable: bool,
}

/// A linear model at an operating point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Linearization {
    /// The vehicle's name.
    pub vehicle: String,
    /// Where.
    pub point: OperatingPoint,
    /// The state's names ([`STATES`]).
    pub states: Vec<&'static str>,
    /// Their units.
    pub state_units: Vec<&'static str>,
    /// The inputs: every actuator, then every group.
    pub inputs: Vec<Input>,
    /// `∂f/∂x` (10 × 10), row-major.
    pub a: Vec<Vec<f64>>,
    /// `∂f/∂u` (10 × inputs), row-major.
    pub b: Vec<Vec<f64>>,
    /// The modes, slowest first.
    pub modes: Vec<Mode>,
    /// The stability derivatives and criteria.
    pub stability: Stability,
}

/// `x` as the model's state (north and east at 0).
fn state_of(x: &[f64; N]) -> VehicleState {
    VehicleState {
        position_ned_m: DVec3::new(0.0, 0.0, x[ix::DEPTH]),
        world_from_body: quat_from_euler_zyx(x[ix::ROLL], x[ix::PITCH], x[ix::YAW]),
        nu: [x[0], x[1], x[2], x[3], x[4], x[5]],
    }
}

/// `ẋ = f(x, u)` with the actuators' effective values `act`.
pub fn state_derivative(model: &VehicleModel, x: &[f64; N], act: &ActuatorValues) -> [f64; N] {
    let s = state_of(x);
    let a = model.acceleration(&s, DVec3::ZERO, act);
    let (sf, cf) = x[ix::ROLL].sin_cos();
    let (st, ct) = x[ix::PITCH].sin_cos();
    let (p, q, r) = (x[ix::P], x[ix::Q], x[ix::R]);
    let depth_rate = (s.world_from_body * DVec3::new(x[0], x[1], x[2])).z;
    [
        a[0],
        a[1],
        a[2],
        a[3],
        a[4],
        a[5],
        p + (q * sf + r * cf) * st / ct,
        q * cf - r * sf,
        (q * sf + r * cf) / ct,
        depth_rate,
    ]
}

/// The derivative of `f` at 0 along a step of `h`: central differences at `h` and `h/2`
/// combined by Richardson's extrapolation (error of order h⁴ for a smooth `f`).
fn derivative<const M: usize>(f: impl Fn(f64) -> [f64; M], h: f64) -> [f64; M] {
    let central = |h: f64| {
        let (p, m) = (f(h), f(-h));
        let mut d = [0.0; M];
        for i in 0..M {
            d[i] = (p[i] - m[i]) / (2.0 * h);
        }
        d
    };
    let (d1, d2) = (central(h), central(0.5 * h));
    let mut d = [0.0; M];
    for i in 0..M {
        d[i] = (4.0 * d2[i] - d1[i]) / 3.0;
    }
    d
}

/// The main screws' speed (rpm) and trim at which `model` flies straight and level at surge
/// `speed_mps`, by the secant method on the trim's surge.
pub fn trim_at_speed(model: &VehicleModel, speed_mps: f64) -> Result<(f64, Trim), String> {
    let name = &model.spec.name;
    if !(speed_mps.is_finite() && speed_mps > 0.0) {
        return Err(format!("expected a speed above 0 m/s, got {speed_mps}"));
    }
    let main = model
        .group(groups::MAIN)
        .and_then(|g| g.first())
        .ok_or_else(|| format!("vehicle `{name}` has no `main` screw group"))?;
    let max_rpm = model.actuators[*main].limit;
    let surge = |rpm: f64| -> Option<(f64, Trim)> {
        [speed_mps, 1.0, 0.5, 2.0]
            .into_iter()
            .find_map(|u| trim(model, rpm, u))
            .map(|t| (t.velocity_mps[0] - speed_mps, t))
    };
    let guess = model
        .kinematic
        .map_or(0.5 * max_rpm, |k| speed_mps / k.speed_mps_per_rpm)
        .clamp(1.0, max_rpm);
    let unreachable = || {
        format!(
            "vehicle `{name}` does not trim at {speed_mps} m/s within its screws' {max_rpm} rpm \
             (no steady, straight, level flight there within its fin limits)"
        )
    };
    let (mut x0, mut x1) = (guess, (guess * 1.05).min(max_rpm));
    if x1 == x0 {
        x0 = 0.95 * x1;
    }
    let (mut f0, _) = surge(x0).ok_or_else(unreachable)?;
    let (mut f1, mut t1) = surge(x1).ok_or_else(unreachable)?;
    for _ in 0..60 {
        if f1.abs() < 1e-10 {
            return Ok((x1, t1));
        }
        if f1 == f0 {
            break;
        }
        let x2 = (x1 - f1 * (x1 - x0) / (f1 - f0)).clamp(1.0, max_rpm);
        let (f2, t2) = surge(x2).ok_or_else(unreachable)?;
        (x0, f0) = (x1, f1);
        (x1, f1, t1) = (x2, f2, t2);
    }
    if f1.abs() < 1e-7 {
        Ok((x1, t1))
    } else {
        Err(unreachable())
    }
}

/// The inputs of `model`: every actuator, then every group it has.
pub fn inputs(model: &VehicleModel) -> Vec<Input> {
    let n_fins = model.fin_count();
    let unit = |i: usize| if i < n_fins { "rad" } else { "rpm" };
    let mut out: Vec<Input> = model
        .actuators
        .iter()
        .enumerate()
        .map(|(i, a)| Input {
            name: a.name.clone(),
            unit: unit(i),
            members: vec![i],
        })
        .collect();
    for g in [
        groups::RUDDER,
        groups::STERN_PLANE,
        groups::BOW_PLANE,
        groups::MAIN,
        groups::LATERAL,
        groups::VERTICAL,
    ] {
        if let Some(m) = model.group(g) {
            out.push(Input {
                name: format!("group:{g}"),
                unit: unit(m[0]),
                members: m.to_vec(),
            });
        }
    }
    out
}

/// `act` with `members` moved by `by` (rad or rpm).
fn moved(model: &VehicleModel, act: &ActuatorValues, members: &[usize], by: f64) -> ActuatorValues {
    let n_fins = model.fin_count();
    let mut a = *act;
    for &i in members {
        if i < n_fins {
            a.fin_rad[i] += by;
        } else {
            a.rpm[i - n_fins] += by;
        }
    }
    a
}

/// Linearises `model` at surge `speed_mps` and `depth_m`.
pub fn linearize(
    model: &VehicleModel,
    speed_mps: f64,
    depth_m: f64,
) -> Result<Linearization, String> {
    if !depth_m.is_finite() {
        return Err(format!("expected a finite depth, got {depth_m}"));
    }
    let (rpm, t) = trim_at_speed(model, speed_mps)?;
    let act = actuator_values(model, rpm, t.rudder_rad, t.stern_plane_rad);
    let x0 = [
        t.velocity_mps[0],
        t.velocity_mps[1],
        t.velocity_mps[2],
        0.0,
        0.0,
        0.0,
        t.roll_rad,
        t.pitch_rad,
        0.0,
        depth_m,
    ];
    // Steps of about 1e-4 of each state's scale (a tenth of a millirad, a tenth of a mm/s).
    let u_scale = speed_mps.max(0.1);
    let h_state = [
        1e-4 * u_scale,
        1e-4 * u_scale,
        1e-4 * u_scale,
        1e-4,
        1e-4,
        1e-4,
        1e-4,
        1e-4,
        1e-4,
        1e-3,
    ];
    let mut a = DMatrix::<f64>::zeros(N, N);
    for k in 0..N {
        let col = derivative(
            |h| {
                let mut x = x0;
                x[k] += h;
                state_derivative(model, &x, &act)
            },
            h_state[k],
        );
        for i in 0..N {
            a[(i, k)] = col[i];
        }
    }
    let ins = inputs(model);
    let n_fins = model.fin_count();
    let mut b = DMatrix::<f64>::zeros(N, ins.len());
    for (k, input) in ins.iter().enumerate() {
        let h = if input.members[0] < n_fins {
            1e-4
        } else {
            1e-4 * rpm.abs().max(100.0)
        };
        let col = derivative(
            |by| state_derivative(model, &x0, &moved(model, &act, &input.members, by)),
            h,
        );
        for i in 0..N {
            b[(i, k)] = col[i];
        }
    }
    let modes = modes(&a);
    let stability = stability(model, &a, &x0, &act, &h_state);
    let rows = |m: &DMatrix<f64>| -> Vec<Vec<f64>> {
        (0..m.nrows())
            .map(|i| m.row(i).iter().copied().collect())
            .collect()
    };
    Ok(Linearization {
        vehicle: model.spec.name.clone(),
        point: OperatingPoint {
            speed_mps,
            depth_m,
            rpm,
            v_mps: t.velocity_mps[1],
            w_mps: t.velocity_mps[2],
            roll_rad: t.roll_rad,
            pitch_rad: t.pitch_rad,
            rudder_rad: t.rudder_rad,
            stern_plane_rad: t.stern_plane_rad,
        },
        states: STATES.to_vec(),
        state_units: STATE_UNITS.to_vec(),
        inputs: ins,
        a: rows(&a),
        b: rows(&b),
        modes,
        stability,
    })
}

impl Linearization {
    /// `A` as a matrix.
    pub fn a_matrix(&self) -> DMatrix<f64> {
        DMatrix::from_fn(N, N, |i, k| self.a[i][k])
    }

    /// `B` as a matrix.
    pub fn b_matrix(&self) -> DMatrix<f64> {
        DMatrix::from_fn(N, self.inputs.len(), |i, k| self.b[i][k])
    }

    /// The column of `B` for the input named `name` (an actuator, or `group:NAME`).
    pub fn input(&self, name: &str) -> Option<DVector<f64>> {
        let k = self.inputs.iter().position(|i| i.name == name)?;
        Some(DVector::from_fn(N, |i, _| self.b[i][k]))
    }

    /// Whether every mode but the integrators decays.
    pub fn stable(&self) -> bool {
        self.modes
            .iter()
            .all(|m| m.stable || m.name.ends_with("(integrator)"))
    }
}

/// The null vector of `m` (the right singular vector of its least singular value).
fn null_vector(m: &DMatrix<Complex<f64>>) -> Option<DVector<Complex<f64>>> {
    let svd = m.clone().svd(false, true);
    let v_t = svd.v_t?;
    let k = (0..svd.singular_values.len())
        .min_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]))?;
    // The row of Vᴴ, conjugated, is the column of V.
    Some(DVector::from_fn(m.ncols(), |i, _| v_t[(k, i)].conj()))
}

/// The eigenvalues of `a`'s dynamic block with their modes, and the two integrators.
fn modes(a: &DMatrix<f64>) -> Vec<Mode> {
    let dyn_block = a.view((0, 0), (DYN, DYN)).into_owned();
    let eig = dyn_block.complex_eigenvalues();
    let ac = dyn_block.map(|x| Complex::new(x, 0.0));
    let groups: [(&str, &[usize]); 4] = [
        ("surge", &[ix::U]),
        ("sway–yaw", &[ix::V, ix::R]),
        ("heave–pitch", &[ix::W, ix::Q, ix::PITCH]),
        ("roll", &[ix::P, ix::ROLL]),
    ];
    let mut out = Vec::new();
    for lambda in eig.iter() {
        // A pair once, by its upper member.
        if lambda.im < -1e-12 {
            continue;
        }
        let shifted = &ac - DMatrix::<Complex<f64>>::identity(DYN, DYN) * *lambda;
        let right = null_vector(&shifted);
        let left = null_vector(&shifted.adjoint());
        let mut participation = vec![0.0; N];
        if let (Some(v), Some(w)) = (right, left) {
            let p: Vec<f64> = (0..DYN).map(|k| (w[k].conj() * v[k]).norm()).collect();
            let total: f64 = p.iter().sum();
            if total > 0.0 {
                for k in 0..DYN {
                    participation[k] = p[k] / total;
                }
            }
        }
        let name = groups
            .iter()
            .map(|(name, states)| (name, states.iter().map(|&k| participation[k]).sum::<f64>()))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map_or("", |(n, _)| n);
        let (re, im) = (lambda.re, lambda.im.max(0.0));
        let wn = lambda.norm();
        let pair = im > 1e-9;
        out.push(Mode {
            name: if pair {
                format!("{name} oscillation")
            } else {
                name.to_string()
            },
            re,
            im,
            stable: re < 0.0,
            time_constant_s: (!pair && re != 0.0).then(|| -1.0 / re),
            natural_frequency_radps: wn,
            damping_ratio: if wn > 0.0 { -re / wn } else { 0.0 },
            period_s: pair.then(|| std::f64::consts::TAU / im),
            participation,
        });
    }
    out.sort_by(|a, b| b.re.total_cmp(&a.re));
    for (name, k) in [
        ("heading (integrator)", ix::YAW),
        ("depth (integrator)", ix::DEPTH),
    ] {
        let mut participation = vec![0.0; N];
        participation[k] = 1.0;
        out.push(Mode {
            name: name.into(),
            re: a[(k, k)],
            im: 0.0,
            stable: false,
            time_constant_s: None,
            natural_frequency_radps: a[(k, k)].abs(),
            damping_ratio: 0.0,
            period_s: None,
            participation,
        });
    }
    out
}

/// The stability derivatives at `x0` (steps `h` as for `A`).
fn stability(
    model: &VehicleModel,
    a: &DMatrix<f64>,
    x0: &[f64; N],
    act: &ActuatorValues,
    h: &[f64; N],
) -> Stability {
    let q0 = quat_from_euler_zyx(x0[ix::ROLL], x0[ix::PITCH], 0.0);
    let nu0 = [x0[0], x0[1], x0[2], x0[3], x0[4], x0[5]];
    let force_column = |k: usize| {
        derivative(
            |d| {
                let mut nu = nu0;
                nu[k] += d;
                model.forces(&nu, q0, act).total()
            },
            h[k],
        )
    };
    let (fv, fw, fq, fr) = (
        force_column(ix::V),
        force_column(ix::W),
        force_column(ix::Q),
        force_column(ix::R),
    );
    let m_theta = derivative(
        |d| {
            let q = quat_from_euler_zyx(x0[ix::ROLL], x0[ix::PITCH] + d, 0.0);
            model.forces(&nu0, q, act).restoring
        },
        1e-4,
    )[4];
    let (y_v, y_r, n_v, n_r) = (fv[1], fr[1], fv[5], fr[5]);
    let (z_w, z_q, m_w, m_q) = (fw[2], fq[2], fw[4], fq[4]);
    let sub_stable = |idx: &[usize]| {
        let m = DMatrix::from_fn(idx.len(), idx.len(), |i, k| a[(idx[i], idx[k])]);
        m.complex_eigenvalues().iter().all(|l| l.re < 0.0)
    };
    Stability {
        y_v,
        y_r,
        n_v,
        n_r,
        directional_index: y_v * n_r - n_v * y_r,
        directionally_stable: sub_stable(&[ix::V, ix::R]),
        z_w,
        z_q,
        m_w,
        m_q,
        m_theta,
        vertical_index: z_w * m_q - m_w * z_q,
        depth_stable: sub_stable(&[ix::W, ix::Q, ix::PITCH]),
    }
}

/// The linear model's response to `u(t)` from x = 0 (deviations from the operating point),
/// every `dt_s` for `steps` steps, by the exact discretisation `x⁺ = e^{A dt} x + Γ u` with the
/// input held over each step.
pub fn simulate(
    lin: &Linearization,
    input: &DVector<f64>,
    dt_s: f64,
    steps: usize,
) -> Vec<[f64; N]> {
    let a = lin.a_matrix();
    // [A b; 0 0] exponentiated gives e^{A dt} and Γ = ∫ e^{A s} ds b together.
    let mut aug = DMatrix::<f64>::zeros(N + 1, N + 1);
    aug.view_mut((0, 0), (N, N)).copy_from(&(a * dt_s));
    aug.view_mut((0, N), (N, 1)).copy_from(&(input * dt_s));
    let e = aug.exp();
    let phi = e.view((0, 0), (N, N)).into_owned();
    let gamma = e.view((0, N), (N, 1)).into_owned();
    let mut x = DVector::<f64>::zeros(N);
    let mut out = Vec::with_capacity(steps + 1);
    let row = |x: &DVector<f64>| {
        let mut r = [0.0; N];
        r.copy_from_slice(x.as_slice());
        r
    };
    out.push(row(&x));
    for _ in 0..steps {
        x = &phi * &x + &gamma;
        out.push(row(&x));
    }
    out
}
