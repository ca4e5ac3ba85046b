//! Trim: the steady, straight, level flight of a vehicle at a given main-screw speed.
//!
//! Unknowns: surge, sway and heave velocity, roll, pitch, and the rudder and stern-plane
//! group angles. Equations: all six body accelerations zero (p = q = r = 0) and zero depth
//! rate. Solved by Newton's method with a finite-difference Jacobian. A positively buoyant
//! vehicle (REMUS 100) needs a nose-down pitch and stern plane to stay level; a screw's torque
//! needs a roll and a rudder offset.

use crate::dynamics::{ActuatorValues, VehicleState};
use crate::math::quat_from_euler_zyx;
use crate::vehicle::groups;
use crate::vehicle::VehicleModel;
use glam::DVec3;

/// A trimmed condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trim {
    /// Body velocities `[u, v, w]` (m/s).
    pub velocity_mps: [f64; 3],
    /// Roll (rad).
    pub roll_rad: f64,
    /// Pitch (rad).
    pub pitch_rad: f64,
    /// Rudder group angle (rad).
    pub rudder_rad: f64,
    /// Stern-plane group angle (rad).
    pub stern_plane_rad: f64,
    /// Largest residual acceleration left (m/s² or rad/s²).
    pub residual: f64,
}

impl Trim {
    /// The state at depth `depth_m` heading `yaw_rad`.
    pub fn state(&self, depth_m: f64, yaw_rad: f64) -> VehicleState {
        VehicleState {
            position_ned_m: DVec3::new(0.0, 0.0, depth_m),
            world_from_body: quat_from_euler_zyx(self.roll_rad, self.pitch_rad, yaw_rad),
            nu: [
                self.velocity_mps[0],
                self.velocity_mps[1],
                self.velocity_mps[2],
                0.0,
                0.0,
                0.0,
            ],
        }
    }
}

/// Actuator values for a main-screw speed and group angles (members of a group set alike).
pub fn actuator_values(
    model: &VehicleModel,
    rpm: f64,
    rudder_rad: f64,
    stern_plane_rad: f64,
) -> ActuatorValues {
    let mut v = ActuatorValues::default();
    let n_fins = model.fin_count();
    let mut set = |group: &str, value: f64| {
        if let Some(g) = model.group(group) {
            for &i in g {
                if i < n_fins {
                    v.fin_rad[i] = value;
                } else {
                    v.rpm[i - n_fins] = value;
                }
            }
        }
    };
    set(groups::MAIN, rpm);
    set(groups::RUDDER, rudder_rad);
    set(groups::STERN_PLANE, stern_plane_rad);
    v
}

fn residual(model: &VehicleModel, rpm: f64, x: &[f64; 7]) -> [f64; 7] {
    let t = Trim {
        velocity_mps: [x[0], x[1], x[2]],
        roll_rad: x[3],
        pitch_rad: x[4],
        rudder_rad: x[5],
        stern_plane_rad: x[6],
        residual: 0.0,
    };
    let s = t.state(10.0, 0.0);
    let act = actuator_values(model, rpm, x[5], x[6]);
    let a = model.acceleration(&s, DVec3::ZERO, &act);
    let depth_rate = (s.world_from_body * DVec3::new(x[0], x[1], x[2])).z;
    [a[0], a[1], a[2], a[3], a[4], a[5], depth_rate]
}

/// Trims `model` at `rpm` starting from surge `u_guess_mps`; `None` if Newton's method does not
/// converge or the fins would have to exceed their limits.
pub fn trim(model: &VehicleModel, rpm: f64, u_guess_mps: f64) -> Option<Trim> {
    let has_rudder = model.group(groups::RUDDER).is_some();
    let has_planes = model.group(groups::STERN_PLANE).is_some();
    let mut x = [u_guess_mps, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    for _ in 0..50 {
        let r = residual(model, rpm, &x);
        let norm = r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if norm < 1e-11 {
            return finish(model, x, norm);
        }
        // Jacobian by central differences.
        let mut j = [[0.0; 7]; 7];
        for k in 0..7 {
            let h = 1e-6 * x[k].abs().max(1e-3);
            let mut xp = x;
            let mut xm = x;
            xp[k] += h;
            xm[k] -= h;
            let rp = residual(model, rpm, &xp);
            let rm = residual(model, rpm, &xm);
            for i in 0..7 {
                j[i][k] = (rp[i] - rm[i]) / (2.0 * h);
            }
        }
        // A vehicle without a group keeps that angle at zero: replace its column by identity
        // on an equation it cannot influence anyway.
        if !has_rudder {
            for row in j.iter_mut() {
                row[5] = 0.0;
            }
            j[5][5] += 1.0;
        }
        if !has_planes {
            for row in j.iter_mut() {
                row[6] = 0.0;
            }
            j[6][6] += 1.0;
        }
        let dx = solve7(j, r.map(|v| -v))?;
        for (xi, d) in x.iter_mut().zip(dx) {
            *xi += d;
        }
        // A trim beyond ±57° of roll or ±69° of pitch is no trim.
        if x[3].abs() > 1.0 || x[4].abs() > 1.2 {
            return None;
        }
    }
    let r = residual(model, rpm, &x);
    let norm = r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if norm < 1e-8 {
        finish(model, x, norm)
    } else {
        None
    }
}

fn finish(model: &VehicleModel, x: [f64; 7], residual: f64) -> Option<Trim> {
    let limit = |g: &str| {
        model
            .group(g)
            .map_or(f64::INFINITY, |m| model.actuators[m[0]].limit)
    };
    if x[5].abs() > limit(groups::RUDDER) || x[6].abs() > limit(groups::STERN_PLANE) {
        return None;
    }
    Some(Trim {
        velocity_mps: [x[0], x[1], x[2]],
        roll_rad: x[3],
        pitch_rad: x[4],
        rudder_rad: x[5],
        stern_plane_rad: x[6],
        residual,
    })
}

/// Solves `a x = b` by Gaussian elimination with partial pivoting.
fn solve7(mut a: [[f64; 7]; 7], mut b: [f64; 7]) -> Option<[f64; 7]> {
    for col in 0..7 {
        let p = (col..7).max_by(|&i, &k| a[i][col].abs().total_cmp(&a[k][col].abs()))?;
        if a[p][col].abs() < 1e-14 {
            return None;
        }
        a.swap(col, p);
        b.swap(col, p);
        for row in col + 1..7 {
            let f = a[row][col] / a[col][col];
            for k in col..7 {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 7];
    for row in (0..7).rev() {
        let s: f64 = (row + 1..7).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    Some(x)
}
