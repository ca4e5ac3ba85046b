//! Kanayama's cross-track (trajectory-tracking) guidance (Magrino 1991 §V.A, App. A).
//!
//! A reference posture moves along the path at the reference speed `u_r`; each tick the
//! error posture is the reference seen from the vehicle's body axes (eqs. 5-9…5-14) and the
//! law asks for a surge speed and body rates (eqs. 5-16, 5-20…5-22, App. A's code):
//!
//! - `u = u_r cos ψe cos θe + Kx x_e`
//! - `q = −z_e u_r / K2 + K2 sin θe`
//! - `r = y_e u_r cos θe / K3 + K3 sin ψe`
//!
//! with roll left out (the vehicle does not steer in roll; with φ = 0 and zero reference rates
//! the code's p, q, r reduce to these). App. A's printed `r` divides the `y_e` term by K2 where
//! the same bracket in `p` divides by K3; we take K2 there for an OCR or typing slip and use
//! K3, which is also what the text's eq. 5-22 fragment suggests. Defaults are App. A's:
//! Kx = 1.0, K2 = 5.07, K3 = 0.75.
//!
//! Signs are NED: App. A's rotation matrix is the standard ZYX one with z down, so the law
//! carries over unchanged (y_e > 0: reference to starboard, turn right; z_e > 0: reference
//! below, nose down).

use super::path::{PathErrors, Segment};
use super::{GuidanceLaw, GuidanceOutput, NavState};
use crate::math::{quat_from_euler_zyx, wrap_pi};
use glam::DVec3;

/// App. A's gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossTrackGains {
    /// Kx (1/s).
    pub kx: f64,
    /// K2.
    pub k2: f64,
    /// K3.
    pub k3: f64,
}

impl Default for CrossTrackGains {
    fn default() -> Self {
        CrossTrackGains {
            kx: 1.0,
            k2: 5.07,
            k3: 0.75,
        }
    }
}

/// Target speed and body rates for an error posture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetVelocities {
    /// Surge (m/s).
    pub u_mps: f64,
    /// Pitch rate (rad/s).
    pub q_radps: f64,
    /// Yaw rate (rad/s).
    pub r_radps: f64,
}

/// A position and the two angles the law steers (roll is not steered).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position (m, NED).
    pub position_ned_m: DVec3,
    /// Pitch (rad).
    pub pitch_rad: f64,
    /// Yaw (rad).
    pub yaw_rad: f64,
}

/// The law (eqs. 5-9…5-22) for the vehicle's pose, the reference pose and the reference speed
/// `u_r`.
pub fn target_velocities(
    g: &CrossTrackGains,
    vehicle: &Pose,
    reference: &Pose,
    u_r: f64,
) -> TargetVelocities {
    let body_from_world = quat_from_euler_zyx(0.0, vehicle.pitch_rad, vehicle.yaw_rad).conjugate();
    let e = body_from_world * (reference.position_ned_m - vehicle.position_ned_m);
    let theta_e = wrap_pi(reference.pitch_rad - vehicle.pitch_rad);
    let psi_e = wrap_pi(reference.yaw_rad - vehicle.yaw_rad);
    TargetVelocities {
        u_mps: u_r * psi_e.cos() * theta_e.cos() + g.kx * e.x,
        q_radps: -e.z * u_r / g.k2 + g.k2 * theta_e.sin(),
        r_radps: e.y * u_r * theta_e.cos() / g.k3 + g.k3 * psi_e.sin(),
    }
}

/// The steepest pitch the law asks for (rad, about 69°, as before any tuning).
const MAX_PITCH_RAD: f64 = 1.2;

/// Cross-track guidance as a law: a reference point runs along the active segment at `u_r`.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossTrack {
    /// Gains.
    pub gains: CrossTrackGains,
    /// Reference speed (m/s).
    pub u_ref_mps: f64,
    /// The slowest it asks the vehicle to go (m/s); 0 as in App. A.
    pub min_speed_mps: f64,
    s_ref: Option<f64>,
    pitch_cmd: Option<f64>,
}

impl CrossTrack {
    /// A law whose reference starts at the vehicle's image point.
    pub fn new(gains: CrossTrackGains, u_ref_mps: f64) -> CrossTrack {
        CrossTrack {
            gains,
            u_ref_mps,
            min_speed_mps: 0.0,
            s_ref: None,
            pitch_cmd: None,
        }
    }
}

impl GuidanceLaw for CrossTrack {
    fn name(&self) -> &'static str {
        "cross-track"
    }

    fn update(
        &mut self,
        nav: &NavState,
        e: &PathErrors,
        segment: &Segment,
        dt_s: f64,
    ) -> GuidanceOutput {
        let (_, pitch, yaw) = nav.euler_rad;
        let s = self.s_ref.unwrap_or(e.along_m.max(0.0));
        let p_r = segment.point_at(s);
        let r_err = segment.errors(p_r);
        let vehicle = Pose {
            position_ned_m: nav.position_ned_m,
            pitch_rad: pitch,
            yaw_rad: yaw,
        };
        let reference = Pose {
            position_ned_m: p_r,
            pitch_rad: r_err.climb_rad,
            yaw_rad: r_err.course_rad,
        };
        let v = target_velocities(&self.gains, &vehicle, &reference, self.u_ref_mps);
        // The reference moves on, but never past the end of its segment.
        self.s_ref = Some((s + self.u_ref_mps * dt_s).min(e.length_m));
        let u = nav.velocity_rel_body_mps.x.max(0.05);
        // The commanded pitch rate is integrated into the pitch target the autopilot tracks.
        let target = self.pitch_cmd.unwrap_or(pitch) + v.q_radps * dt_s;
        self.pitch_cmd = Some(target.clamp(-MAX_PITCH_RAD, MAX_PITCH_RAD));
        GuidanceOutput {
            heading_rad: None,
            pitch_rad: self.pitch_cmd,
            depth_m: None,
            curvature_per_m: Some(v.r_radps / u),
            // App. A's point mass may stop dead where the reference turns away; a vehicle that
            // needs way on to hold its depth (a positively buoyant REMUS 100) sets a floor.
            speed_mps: Some(v.u_mps.max(self.min_speed_mps)),
            errors: *e,
            los_point_ned_m: Some(p_r),
            forerunner_ned_m: None,
        }
    }

    fn on_segment_change(&mut self) {
        self.s_ref = None;
    }
}

/// A point mass flown by cross-track guidance after a reference moving along +x from the
/// origin (App. A's runs): returns (x, y, z, pitch, yaw) at every tick, integrated as App. A
/// does (midpoint angles, the target velocities achieved exactly).
pub fn point_mass_run(
    g: &CrossTrackGains,
    start: DVec3,
    pitch0: f64,
    yaw0: f64,
    u_r: f64,
    dt_s: f64,
    ticks: usize,
) -> Vec<(DVec3, f64, f64)> {
    let (mut p, mut pitch, mut yaw) = (start, pitch0, yaw0);
    let mut x_r = 0.0;
    let mut out = Vec::with_capacity(ticks);
    for _ in 0..ticks {
        let vehicle = Pose {
            position_ned_m: p,
            pitch_rad: pitch,
            yaw_rad: yaw,
        };
        let reference = Pose {
            position_ned_m: DVec3::new(x_r, 0.0, 0.0),
            pitch_rad: 0.0,
            yaw_rad: 0.0,
        };
        let v = target_velocities(g, &vehicle, &reference, u_r);
        let (dq, dr) = (v.q_radps * dt_s, v.r_radps * dt_s);
        let (pm, ym) = (pitch + 0.5 * dq, yaw + 0.5 * dr);
        let ds = v.u_mps * dt_s;
        p += DVec3::new(
            ds * ym.cos() * pm.cos(),
            ds * ym.sin() * pm.cos(),
            -ds * pm.sin(),
        );
        pitch += dq;
        yaw = wrap_pi(yaw + dr);
        x_r += u_r * dt_s;
        out.push((p, pitch, yaw));
    }
    out
}
