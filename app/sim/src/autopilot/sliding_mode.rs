//! Sliding-mode depth control (Lekkas & Fossen §5.3.2, after Healey & Lienard 1993 and Fossen 2011
//! §12.4): the stern planes drive the sliding surface `σ = hᵀ x̃`, `x̃ = [w, q, θ, z − z_d]`,
//! to zero, on a linear model of the pitch plane identified from the vehicle model itself.
//!
//! Model at cruise speed `u0` (numerical derivatives of the full 6-DOF model at level flight):
//! `ẇ = a_ww w + a_wq q + a_wθ θ + b_w δs`, `q̇ = a_qw w + a_qq q + a_qθ θ + b_q δs`,
//! `θ̇ = q`, `ż = w − u0 θ`. Heave is in the model because the Munk moment couples it
//! strongly into pitch (REMUS 100 is unstable without it). Pole placement (Ackermann) puts the
//! closed-loop poles at `{0, p1, p2, p3}`; `h` is the left null vector of `A − b kᵀ`, so that
//! `σ̇ = hᵀb · (δs + kᵀx̃)` and the control `δs = −kᵀx̃ − η sat(σ/φ) / (hᵀb)` makes
//! `σ̇ = −η sat(σ/φ)`: σ reaches zero, and on σ = 0 the state decays with p1, p2, p3. The
//! boundary layer φ replaces sign(σ) by a saturation to avoid chattering.

use crate::dynamics::{ActuatorValues, VehicleState};
use crate::math::quat_from_euler_zyx;
use crate::vehicle::VehicleModel;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Design parameters, in a mission's `[mission.sliding_mode]`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SlidingModeParams {
    /// The three non-zero closed-loop poles (1/s, negative, distinct).
    pub poles_per_s: [f64; 3],
    /// Switching gain η (1/s).
    pub eta_per_s: f64,
    /// Boundary-layer width φ (in units of σ).
    pub boundary_layer: f64,
}

/// The designed controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingModeDepth {
    /// State feedback `k` on `[w, q, θ, z − z_d]`.
    pub k: [f64; 4],
    /// Surface `h`.
    pub h: [f64; 4],
    /// `hᵀ b`.
    pub hb: f64,
    /// η.
    pub eta: f64,
    /// φ.
    pub phi: f64,
    /// Plane limit (rad).
    pub limit_rad: f64,
    /// The trim the model was linearised about: heave (m/s), pitch (rad), stern plane (rad).
    pub trim: (f64, f64, f64),
}

/// Why a design failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// The planes do not control the pitch plane at this speed.
    #[error("the stern planes cannot control the pitch plane at {0} m/s (uncontrollable model)")]
    NoAuthority(f64),
    /// Poles must be negative and distinct.
    #[error("poles must be negative and distinct, got {0:?}")]
    BadPoles([f64; 3]),
    /// η and φ must be positive.
    #[error("eta_per_s and boundary_layer must be > 0")]
    BadGains,
}

type M4 = [[f64; 4]; 4];

fn mul(a: &M4, b: &M4) -> M4 {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            c[i][j] = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn mul_v(a: &M4, v: &[f64; 4]) -> [f64; 4] {
    [0, 1, 2, 3].map(|i| (0..4).map(|k| a[i][k] * v[k]).sum())
}

/// Solves `m x = rhs` (n ≤ 4 used) by Gaussian elimination with partial pivoting.
fn solve<const N: usize>(mut m: [[f64; N]; N], mut rhs: [f64; N]) -> Option<[f64; N]> {
    for col in 0..N {
        let p = (col..N).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        if m[p][col].abs() < 1e-12 {
            return None;
        }
        m.swap(col, p);
        rhs.swap(col, p);
        for row in col + 1..N {
            let f = m[row][col] / m[col][col];
            for k in col..N {
                m[row][k] -= f * m[col][k];
            }
            rhs[row] -= f * rhs[col];
        }
    }
    let mut x = [0.0; N];
    for row in (0..N).rev() {
        let s: f64 = (row + 1..N).map(|k| m[row][k] * x[k]).sum();
        x[row] = (rhs[row] - s) / m[row][row];
    }
    Some(x)
}

/// The pitch-plane model `(A, b)` on `[w, q, θ, z]` about `trim` (heave, pitch, stern plane)
/// at `u0`, rpm `rpm`.
pub fn identify(
    model: &VehicleModel,
    u0_mps: f64,
    rpm: f64,
    trim: (f64, f64, f64),
) -> (M4, [f64; 4]) {
    let (w0, theta0, ds0) = trim;
    let accel = |w: f64, q: f64, theta: f64, ds: f64| {
        let s = VehicleState {
            position_ned_m: DVec3::new(0.0, 0.0, 10.0),
            world_from_body: quat_from_euler_zyx(0.0, theta0 + theta, 0.0),
            nu: [u0_mps, 0.0, w0 + w, 0.0, q, 0.0],
        };
        let act: ActuatorValues = crate::trim::actuator_values(model, rpm, 0.0, ds0 + ds);
        let a = model.acceleration(&s, DVec3::ZERO, &act);
        (a[2], a[4])
    };
    let h = 1e-4;
    let d = |f: &dyn Fn(f64) -> (f64, f64)| {
        let (p, m) = (f(h), f(-h));
        ((p.0 - m.0) / (2.0 * h), (p.1 - m.1) / (2.0 * h))
    };
    let (w_w, q_w) = d(&|x| accel(x, 0.0, 0.0, 0.0));
    let (w_q, q_q) = d(&|x| accel(0.0, x, 0.0, 0.0));
    let (w_t, q_t) = d(&|x| accel(0.0, 0.0, x, 0.0));
    let (w_d, q_d) = d(&|x| accel(0.0, 0.0, 0.0, x));
    let a = [
        [w_w, w_q, w_t, 0.0],
        [q_w, q_q, q_t, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [1.0, 0.0, -u0_mps, 0.0],
    ];
    (a, [w_d, q_d, 0.0, 0.0])
}

impl SlidingModeDepth {
    /// Designs the controller for `model` at cruise `u0` and `rpm`.
    pub fn design(
        model: &VehicleModel,
        u0_mps: f64,
        rpm: f64,
        p: &SlidingModeParams,
        limit_rad: f64,
    ) -> Result<SlidingModeDepth, DesignError> {
        let [p1, p2, p3] = p.poles_per_s;
        let distinct = (p1 - p2).abs() > 1e-9 && (p1 - p3).abs() > 1e-9 && (p2 - p3).abs() > 1e-9;
        if !(p1 < 0.0 && p2 < 0.0 && p3 < 0.0 && distinct) {
            return Err(DesignError::BadPoles(p.poles_per_s));
        }
        if !(p.eta_per_s > 0.0 && p.boundary_layer > 0.0) {
            return Err(DesignError::BadGains);
        }
        // Linearise about the trim (a positively buoyant vehicle flies level nose-down with its
        // planes deflected); without one, about straight level flight.
        let trim = crate::trim::trim(model, rpm, u0_mps).map_or((0.0, 0.0, 0.0), |t| {
            (t.velocity_mps[2], t.pitch_rad, t.stern_plane_rad)
        });
        let (a, b) = identify(model, u0_mps, rpm, trim);
        // Ackermann: kᵀ = e₄ᵀ C⁻¹ φ(A), φ(s) = s (s − p1)(s − p2)(s − p3).
        let ab = mul_v(&a, &b);
        let aab = mul_v(&a, &ab);
        let aaab = mul_v(&a, &aab);
        let mut ctrb_t = [[0.0; 4]; 4];
        for (r, v) in [b, ab, aab, aaab].iter().enumerate() {
            ctrb_t[r] = *v;
        }
        // e₄ᵀ C⁻¹ is the row y with y C = e₄ᵀ, i.e. Cᵀ y = e₄.
        let y = solve(ctrb_t, [0.0, 0.0, 0.0, 1.0]).ok_or(DesignError::NoAuthority(u0_mps))?;
        let a2 = mul(&a, &a);
        let a3 = mul(&a2, &a);
        let a4 = mul(&a3, &a);
        // (s − p1)(s − p2)(s − p3) = s³ + c2 s² + c1 s + c0; times s.
        let c2 = -(p1 + p2 + p3);
        let c1 = p1 * p2 + p1 * p3 + p2 * p3;
        let c0 = -(p1 * p2 * p3);
        let mut phi = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                phi[i][j] = a4[i][j] + c2 * a3[i][j] + c1 * a2[i][j] + c0 * a[i][j];
            }
        }
        let k = [0, 1, 2, 3].map(|j| (0..4).map(|i| y[i] * phi[i][j]).sum::<f64>());
        // h: left null vector of A_c = A − b kᵀ; fix h₄ = 1 and solve three of A_cᵀ h = 0.
        let mut ac = a;
        for i in 0..4 {
            for j in 0..4 {
                ac[i][j] -= b[i] * k[j];
            }
        }
        let m3 = [
            [ac[0][0], ac[1][0], ac[2][0]],
            [ac[0][1], ac[1][1], ac[2][1]],
            [ac[0][2], ac[1][2], ac[2][2]],
        ];
        let rhs = [-ac[3][0], -ac[3][1], -ac[3][2]];
        let h3 = solve(m3, rhs).ok_or(DesignError::NoAuthority(u0_mps))?;
        let mut h = [h3[0], h3[1], h3[2], 1.0];
        let mut hb: f64 = (0..4).map(|i| h[i] * b[i]).sum();
        if hb.abs() < 1e-12 {
            return Err(DesignError::NoAuthority(u0_mps));
        }
        if hb < 0.0 {
            h = h.map(|x| -x);
            hb = -hb;
        }
        Ok(SlidingModeDepth {
            k,
            h,
            hb,
            eta: p.eta_per_s,
            phi: p.boundary_layer,
            limit_rad,
            trim,
        })
    }

    /// Stern-plane angle for heave `w`, pitch rate `q`, pitch `theta`, depth error `z − z_d`.
    pub fn update(&self, w: f64, q: f64, theta: f64, depth_error_m: f64) -> f64 {
        let (w0, theta0, ds0) = self.trim;
        let x = [w - w0, q, theta - theta0, depth_error_m];
        let sigma: f64 = (0..4).map(|i| self.h[i] * x[i]).sum();
        let kx: f64 = (0..4).map(|i| self.k[i] * x[i]).sum();
        let sat = (sigma / self.phi).clamp(-1.0, 1.0);
        (ds0 - kx - self.eta * sat / self.hb).clamp(-self.limit_rad, self.limit_rad)
    }
}
