//! The 6-DOF hydrodynamic step: `M ν̇_r + C(ν_r)ν_r + D(ν_r)ν_r + g(η) = τ` (Fossen 2021,
//! eq. 10.1 with an irrotational current), integrated by classic fixed-step RK4 with the
//! attitude as a unit quaternion.
//!
//! Per evaluation: relative velocity `ν_r = ν − ν_c`; hydrodynamic derivative terms (which
//! carry the linear and quadratic damping, body lift, Munk moment and control derivatives of
//! the published models); strip-theory cross-flow drag; fin lift; propeller and thruster thrust
//! and torque; weight and buoyancy; rigid-body (and optionally added-mass) Coriolis–centripetal
//! forces from Kirchhoff's equations. The actuator values are held over the step.

use crate::math::{join6, mat6_mul_vec, split6, Vec6};
use crate::vehicle::terms::{F_ABS, F_FIN0, F_ONE, F_SPEED, F_U, F_U_EPS, MAX_FINS, N_FACTORS};
use crate::vehicle::{VehicleModel, MAX_PROPELLERS};
use glam::{DQuat, DVec3};

/// The vehicle's motion state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleState {
    /// Position of the body origin in NED (m).
    pub position_ned_m: DVec3,
    /// Attitude, the rotation `world_from_body`.
    pub world_from_body: DQuat,
    /// Body velocities over ground `[u v w p q r]` (m/s, rad/s).
    pub nu: Vec6,
}

impl Default for VehicleState {
    fn default() -> Self {
        VehicleState::at_rest()
    }
}

impl VehicleState {
    /// At rest at the origin, level, heading north.
    pub fn at_rest() -> VehicleState {
        VehicleState {
            position_ned_m: DVec3::ZERO,
            world_from_body: DQuat::IDENTITY,
            nu: [0.0; 6],
        }
    }
}

/// Actuator values held over one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorValues {
    /// Effective fin deflections (rad): actual angle × effectiveness.
    pub fin_rad: [f64; MAX_FINS],
    /// Effective shaft speeds (rpm).
    pub rpm: [f64; MAX_PROPELLERS],
}

impl Default for ActuatorValues {
    fn default() -> Self {
        ActuatorValues {
            fin_rad: [0.0; MAX_FINS],
            rpm: [0.0; MAX_PROPELLERS],
        }
    }
}

/// Time derivative of [`VehicleState`].
#[derive(Debug, Clone, Copy)]
struct StateDot {
    position: DVec3,
    attitude: DQuat,
    nu: Vec6,
}

/// Generalised forces on the vehicle, split by origin (N, N·m; body frame), for logging and
/// panels.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ForceBreakdown {
    /// Hydrodynamic derivative terms.
    pub hydro: Vec6,
    /// Cross-flow drag.
    pub crossflow: Vec6,
    /// Fin lift and drag.
    pub fins: Vec6,
    /// Propellers and thrusters.
    pub propulsion: Vec6,
    /// Weight and buoyancy.
    pub restoring: Vec6,
    /// `−C(ν_r)ν_r`.
    pub coriolis: Vec6,
}

impl ForceBreakdown {
    /// The sum of every part.
    pub fn total(&self) -> Vec6 {
        let mut t = [0.0; 6];
        for part in [
            &self.hydro,
            &self.crossflow,
            &self.fins,
            &self.propulsion,
            &self.restoring,
            &self.coriolis,
        ] {
            for i in 0..6 {
                t[i] += part[i];
            }
        }
        t
    }
}

/// Kirchhoff's Coriolis–centripetal vector for momentum `p = M ν`:
/// `C(ν)ν = [ω × p₁; ω × p₂ + v × p₁]`.
#[inline]
fn kirchhoff(nu: &Vec6, p: &Vec6) -> Vec6 {
    let (v, w) = split6(nu);
    let (p1, p2) = split6(p);
    join6(w.cross(p1), w.cross(p2) + v.cross(p1))
}

impl VehicleModel {
    /// All forces on the vehicle for relative body velocity `nu_r`, attitude and actuators.
    #[inline]
    pub fn forces(
        &self,
        nu_r: &Vec6,
        world_from_body: DQuat,
        act: &ActuatorValues,
    ) -> ForceBreakdown {
        let (vr, wr) = split6(nu_r);
        let body_from_world = world_from_body.conjugate();

        // Factor table for the derivative terms.
        let mut f = [0.0; N_FACTORS];
        for i in 0..6 {
            f[F_U + i] = nu_r[i];
            f[F_ABS + i] = nu_r[i].abs();
        }
        f[F_SPEED] = vr.length();
        f[F_ONE] = 1.0;
        if let Some(s) = &self.slipstream {
            let n_mean_rpm =
                s.propellers.iter().map(|&j| act.rpm[j]).sum::<f64>() / s.propellers.len() as f64;
            let n_radps = n_mean_rpm * (std::f64::consts::TAU / 60.0);
            let a = s.gain * n_radps.abs();
            let u = nu_r[0];
            // At n = 0, a = 0 and this is −u (ε = −1), as Healey's ε gives.
            f[F_U_EPS] = -u + n_radps.signum() * ((a * a + u * u).sqrt() - u.abs()) / s.normaliser;
        }
        let n_fins = self.spec.fins.len();
        f[F_FIN0..F_FIN0 + n_fins].copy_from_slice(&act.fin_rad[..n_fins]);
        let hydro = self.polynomial.eval(&f);

        // Cross-flow drag: drag along each strip's cross-flow velocity.
        let mut crossflow = self.kernel.crossflow(vr, wr);
        crossflow[3] -= self.roll_drag_nms2 * wr.x * wr.x.abs();

        // Fins as lifting surfaces.
        let (fin_force, fin_moment) = self.kernel.fins(vr, wr, &act.fin_rad);

        // Propellers and thrusters.
        let mut prop_force = DVec3::ZERO;
        let mut prop_moment = DVec3::ZERO;
        for (j, p) in self.propellers.iter().enumerate() {
            let n = act.rpm[j];
            if n == 0.0 {
                continue;
            }
            let mut thrust = p.thrust_n_per_rpm2 * n * n.abs();
            if n > 0.0 && p.thrust_advance != 0.0 {
                let ua = (vr + wr.cross(p.position_m)).dot(p.axis);
                thrust += p.thrust_advance * n * ua.max(0.0);
            }
            if p.attenuation_inv_speed2 > 0.0 {
                thrust /= 1.0 + vr.x * vr.x * p.attenuation_inv_speed2;
            }
            let force = p.axis * thrust;
            prop_force += force;
            prop_moment +=
                p.position_m.cross(force) + p.axis * (p.torque_nm_per_rpm2 * n * n.abs());
        }

        // Weight and buoyancy: −g(η).
        let down = body_from_world * DVec3::Z;
        let f_g = down * self.weight_n;
        let f_b = -down * self.buoyancy_n;
        let restoring = join6(f_g + f_b, self.cg_m.cross(f_g) + self.cb_m.cross(f_b));

        // Coriolis and centripetal forces.
        let mut c = kirchhoff(nu_r, &mat6_mul_vec(&self.m_rb, nu_r));
        if self.added_mass_coriolis {
            let ca = kirchhoff(nu_r, &mat6_mul_vec(&self.m_a, nu_r));
            for i in 0..6 {
                c[i] += ca[i];
            }
        }
        let coriolis = c.map(|x| -x);

        ForceBreakdown {
            hydro,
            crossflow,
            fins: join6(fin_force, fin_moment),
            propulsion: join6(prop_force, prop_moment),
            restoring,
            coriolis,
        }
    }

    /// Body accelerations `ν̇` for a state in a current with NED velocity `current_ned_mps`.
    pub fn acceleration(
        &self,
        state: &VehicleState,
        current_ned_mps: DVec3,
        act: &ActuatorValues,
    ) -> Vec6 {
        self.derivative(state, current_ned_mps, act, None).nu
    }

    fn derivative(
        &self,
        s: &VehicleState,
        current_ned_mps: DVec3,
        act: &ActuatorValues,
        push: Option<&Vec6>,
    ) -> StateDot {
        let q = s.world_from_body;
        let vc_body = q.conjugate() * current_ned_mps;
        let (v, w) = split6(&s.nu);
        let nu_r = join6(v - vc_body, w);
        let mut tau = self.forces(&nu_r, q, act).total();
        if let Some(p) = push {
            for (t, f) in tau.iter_mut().zip(p) {
                *t += f;
            }
        }
        let mut nu_dot = mat6_mul_vec(&self.m_inv, &tau);
        // The current is constant in NED, so in the body it turns: ν̇_c = −ω × v_c.
        let vc_dot = -w.cross(vc_body);
        nu_dot[0] += vc_dot.x;
        nu_dot[1] += vc_dot.y;
        nu_dot[2] += vc_dot.z;
        StateDot {
            position: q * v,
            attitude: q * DQuat::from_xyzw(w.x, w.y, w.z, 0.0) * 0.5,
            nu: nu_dot,
        }
    }

    /// One classic RK4 step of `dt_s` with the actuators and current held.
    pub fn rk4_step(
        &self,
        s: &VehicleState,
        current_ned_mps: DVec3,
        act: &ActuatorValues,
        dt_s: f64,
    ) -> VehicleState {
        self.rk4_step_pushed(s, current_ned_mps, act, dt_s, None)
    }

    /// [`VehicleModel::rk4_step`] with `push`, a body-frame force and moment (N, N·m), added
    /// to the forces at every stage.
    pub fn rk4_step_pushed(
        &self,
        s: &VehicleState,
        current_ned_mps: DVec3,
        act: &ActuatorValues,
        dt_s: f64,
        push: Option<&Vec6>,
    ) -> VehicleState {
        let c = current_ned_mps;
        let k1 = self.derivative(s, c, act, push);
        let k2 = self.derivative(&advance(s, &k1, 0.5 * dt_s), c, act, push);
        let k3 = self.derivative(&advance(s, &k2, 0.5 * dt_s), c, act, push);
        let k4 = self.derivative(&advance(s, &k3, dt_s), c, act, push);
        let h6 = dt_s / 6.0;
        let mut nu = s.nu;
        for (i, x) in nu.iter_mut().enumerate() {
            *x += h6 * (k1.nu[i] + 2.0 * k2.nu[i] + 2.0 * k3.nu[i] + k4.nu[i]);
        }
        let position = s.position_ned_m
            + (k1.position + 2.0 * k2.position + 2.0 * k3.position + k4.position) * h6;
        let attitude = s.world_from_body
            + (k1.attitude + k2.attitude * 2.0 + k3.attitude * 2.0 + k4.attitude) * h6;
        VehicleState {
            position_ned_m: position,
            world_from_body: attitude.normalize(),
            nu,
        }
    }
}

/// `s + h · d` (the quaternion is not renormalised inside a step).
fn advance(s: &VehicleState, d: &StateDot, h: f64) -> VehicleState {
    let mut nu = s.nu;
    for (i, x) in nu.iter_mut().enumerate() {
        *x += h * d.nu[i];
    }
    VehicleState {
        position_ned_m: s.position_ned_m + d.position * h,
        world_from_body: s.world_from_body + d.attitude * h,
        nu,
    }
}

/// The case the step's benchmarks time (`benches/rk4_step.rs`, `examples/step_cost.rs`): the
/// vehicle 10 m deep in a turn (roll 0.05, pitch 0.02, yaw 0.3 rad; 1.5 m/s ahead and every
/// other velocity non-zero), every fin at 0.2 rad and every screw at 900 rpm, in a current of
/// (0.2, 0.1, 0) m/s NED: every term of the model active.
pub fn benchmark_case(model: &VehicleModel) -> (VehicleState, ActuatorValues, DVec3) {
    let state = VehicleState {
        position_ned_m: DVec3::new(0.0, 0.0, 10.0),
        world_from_body: crate::math::quat_from_euler_zyx(0.05, 0.02, 0.3),
        nu: [1.5, 0.1, 0.05, 0.01, 0.02, 0.1],
    };
    let mut act = ActuatorValues::default();
    for v in act.fin_rad.iter_mut().take(model.fin_count()) {
        *v = 0.2;
    }
    for v in act.rpm.iter_mut().take(model.propellers.len()) {
        *v = 900.0;
    }
    (state, act, DVec3::new(0.2, 0.1, 0.0))
}

/// One RK4 step of pure kinematics: body velocities `nu_body_rel` (relative to the water)
/// held, plus drift with the current.
pub fn kinematic_step(
    s: &VehicleState,
    nu_body_rel: &Vec6,
    current_ned_mps: DVec3,
    dt_s: f64,
) -> VehicleState {
    let (v, w) = split6(nu_body_rel);
    let omega = DQuat::from_xyzw(w.x, w.y, w.z, 0.0);
    let deriv = |q: DQuat| (q * v + current_ned_mps, q * omega * 0.5);
    let q0 = s.world_from_body;
    let (p1, a1) = deriv(q0);
    let (p2, a2) = deriv(q0 + a1 * (0.5 * dt_s));
    let (p3, a3) = deriv(q0 + a2 * (0.5 * dt_s));
    let (p4, a4) = deriv(q0 + a3 * dt_s);
    let h6 = dt_s / 6.0;
    let attitude = (q0 + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * h6).normalize();
    let vc_body_new = attitude.conjugate() * current_ned_mps;
    VehicleState {
        position_ned_m: s.position_ned_m + (p1 + p2 * 2.0 + p3 * 2.0 + p4) * h6,
        world_from_body: attitude,
        nu: [
            v.x + vc_body_new.x,
            v.y + vc_body_new.y,
            v.z + vc_body_new.z,
            w.x,
            w.y,
            w.z,
        ],
    }
}
