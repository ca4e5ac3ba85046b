//! Autopilots: heading (rudders), pitch and depth (stern planes), speed (main screws), and a
//! yaw-rate loop that turns a commanded curvature into rudder, as the thesis's autopilot turns
//! spatial postures into fin angles. PID with conditional-integration anti-windup, outputs
//! saturated at the actuator limits. DYNASIM's hold modes (Auto Depth, Auto Course, Auto
//! Speed) are these loops holding the value they find when switched on.

pub mod sliding_mode;

use crate::math::wrap_pi;
use crate::vehicle::groups;
use crate::vehicle::spec::AutopilotGains;
use crate::vehicle::VehicleModel;
use sliding_mode::SlidingModeDepth;

/// A PID loop with conditional-integration anti-windup.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain (per second).
    pub ki: f64,
    /// Derivative gain (seconds), applied to the measured rate.
    pub kd: f64,
    /// Output limit (symmetric).
    pub limit: f64,
    integral: f64,
}

impl Pid {
    /// A loop at rest.
    pub fn new(kp: f64, ki: f64, kd: f64, limit: f64) -> Pid {
        Pid {
            kp,
            ki,
            kd,
            limit,
            integral: 0.0,
        }
    }

    /// Output for `error` and measured `rate` (of the controlled variable) over `dt_s`.
    /// The integral grows only while the output is not saturated in the error's direction.
    pub fn update(&mut self, error: f64, rate: f64, dt_s: f64) -> f64 {
        let unsat = self.kp * error + self.ki * self.integral - self.kd * rate;
        let saturated = unsat.abs() >= self.limit && unsat.signum() == error.signum();
        if !saturated {
            self.integral += error * dt_s;
        }
        (self.kp * error + self.ki * self.integral - self.kd * rate).clamp(-self.limit, self.limit)
    }

    /// Clears the integral.
    pub fn reset(&mut self) {
        self.integral = 0.0;
    }
}

/// The set of loops one vehicle flies with.
#[derive(Debug, Clone, PartialEq)]
pub struct Autopilot {
    /// Gains.
    pub gains: AutopilotGains,
    heading: Pid,
    pitch: Pid,
    depth: Pid,
    speed: Pid,
    rudder_limit_rad: f64,
    /// Feedforward: rpm per m/s of speed.
    rpm_per_mps: f64,
    max_rpm: f64,
    /// Curvature at full rudder (1/m), for the curvature feedforward.
    curvature_at_full_rudder: f64,
    /// Sliding-mode depth control instead of the depth → pitch → plane cascade.
    pub sliding_mode: Option<SlidingModeDepth>,
}

/// What the autopilots put out (rad, rpm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutopilotOutput {
    /// Rudder group angle (rad).
    pub rudder_rad: f64,
    /// Stern-plane group angle (rad).
    pub stern_plane_rad: f64,
    /// Main screws (rpm).
    pub rpm: f64,
    /// The pitch the depth loop asked for (rad), when it ran.
    pub pitch_cmd_rad: Option<f64>,
}

/// What the vehicle is doing, as the autopilots measure it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// Heading (rad).
    pub yaw_rad: f64,
    /// Pitch (rad).
    pub pitch_rad: f64,
    /// Depth (m).
    pub depth_m: f64,
    /// Surge through the water (m/s).
    pub u_mps: f64,
    /// Heave through the water (m/s).
    pub w_mps: f64,
    /// Pitch rate (rad/s).
    pub q_radps: f64,
    /// Yaw rate (rad/s).
    pub r_radps: f64,
    /// Vertical speed over ground, positive down (m/s).
    pub depth_rate_mps: f64,
}

/// What the autopilots are asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoints {
    /// Heading (rad), or
    pub heading_rad: Option<f64>,
    /// curvature (1/m, positive to starboard).
    pub curvature_per_m: Option<f64>,
    /// Pitch (rad), or
    pub pitch_rad: Option<f64>,
    /// depth (m).
    pub depth_m: Option<f64>,
    /// Speed through the water (m/s).
    pub speed_mps: Option<f64>,
}

impl Autopilot {
    /// Loops for a vehicle with these limits.
    pub fn new(
        gains: AutopilotGains,
        rudder_limit_rad: f64,
        plane_limit_rad: f64,
        rpm_per_mps: f64,
        max_rpm: f64,
        curvature_at_full_rudder: f64,
    ) -> Autopilot {
        Autopilot {
            heading: Pid::new(
                gains.heading_kp,
                gains.heading_ki,
                gains.heading_kd,
                rudder_limit_rad,
            ),
            pitch: Pid::new(
                gains.pitch_kp,
                gains.pitch_ki,
                gains.pitch_kd,
                plane_limit_rad,
            ),
            depth: Pid::new(
                gains.depth_kp,
                gains.depth_ki,
                gains.depth_kd,
                gains.max_pitch_deg.to_radians(),
            ),
            speed: Pid::new(gains.speed_kp, gains.speed_ki, 0.0, max_rpm),
            gains,
            rudder_limit_rad,
            rpm_per_mps,
            max_rpm,
            curvature_at_full_rudder,
            sliding_mode: None,
        }
    }

    /// The loops for `model` with `gains`, or `None` without rudder, stern-plane and main
    /// groups or a kinematic calibration (its speed per rpm is the speed loop's feedforward).
    pub fn for_vehicle(model: &VehicleModel, gains: AutopilotGains) -> Option<Autopilot> {
        let limit = |g: &str| model.group(g).map(|m| model.actuators[m[0]].limit);
        let k = model.kinematic?;
        Some(Autopilot::new(
            gains,
            limit(groups::RUDDER)?,
            limit(groups::STERN_PLANE)?,
            1.0 / k.speed_mps_per_rpm,
            limit(groups::MAIN)?,
            k.curvature_per_m_at_full_rudder,
        ))
    }

    /// Clears every integrator.
    pub fn reset(&mut self) {
        self.heading.reset();
        self.pitch.reset();
        self.depth.reset();
        self.speed.reset();
    }

    /// One update of `dt_s`. Loops whose setpoint is `None` leave their actuator at `hold`.
    pub fn update(
        &mut self,
        m: &Measured,
        sp: &Setpoints,
        hold: &AutopilotOutput,
        dt_s: f64,
    ) -> AutopilotOutput {
        // Fossen's signs: positive rudder turns to port (heading decreasing), positive stern
        // plane pitches the nose down.
        let feedforward = |k: f64| -(k / self.curvature_at_full_rudder) * self.rudder_limit_rad;
        let rudder_rad = match (sp.curvature_per_m, sp.heading_rad) {
            // Curvature feedforward plus heading feedback on the spatial posture's heading.
            (Some(k), Some(psi_d)) => (feedforward(k)
                - self
                    .heading
                    .update(wrap_pi(psi_d - m.yaw_rad), m.r_radps, dt_s))
            .clamp(-self.rudder_limit_rad, self.rudder_limit_rad),
            (Some(k), None) => {
                let r_d = k * m.u_mps;
                (feedforward(k) - self.gains.yaw_rate_kp * (r_d - m.r_radps))
                    .clamp(-self.rudder_limit_rad, self.rudder_limit_rad)
            }
            (None, Some(psi_d)) => {
                -self
                    .heading
                    .update(wrap_pi(psi_d - m.yaw_rad), m.r_radps, dt_s)
            }
            (None, None) => hold.rudder_rad,
        };
        let mut pitch_cmd_rad = sp.pitch_rad;
        let smc = match (pitch_cmd_rad, sp.depth_m, &self.sliding_mode) {
            (None, Some(z_d), Some(smc)) => {
                Some(smc.update(m.w_mps, m.q_radps, m.pitch_rad, m.depth_m - z_d))
            }
            _ => None,
        };
        if pitch_cmd_rad.is_none() && smc.is_none() {
            if let Some(z_d) = sp.depth_m {
                // Deeper wanted: nose down (negative pitch).
                pitch_cmd_rad = Some(-self.depth.update(z_d - m.depth_m, m.depth_rate_mps, dt_s));
            }
        }
        let stern_plane_rad = match (smc, pitch_cmd_rad) {
            (Some(ds), _) => ds,
            (None, Some(theta_d)) => -self.pitch.update(theta_d - m.pitch_rad, m.q_radps, dt_s),
            (None, None) => hold.stern_plane_rad,
        };
        let rpm = match sp.speed_mps {
            Some(u_d) => (u_d * self.rpm_per_mps + self.speed.update(u_d - m.u_mps, 0.0, dt_s))
                .clamp(-self.max_rpm, self.max_rpm),
            None => hold.rpm,
        };
        AutopilotOutput {
            rudder_rad,
            stern_plane_rad,
            rpm,
            pitch_cmd_rad,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pid_saturates_and_stops_integrating_while_saturated() {
        let mut pid = Pid::new(1.0, 1.0, 0.0, 0.5);
        for _ in 0..1000 {
            assert_eq!(pid.update(2.0, 0.0, 0.1), 0.5);
        }
        // Had it wound up, it would stay saturated long after the error reverses.
        let out = pid.update(-0.1, 0.0, 0.1);
        assert!(out < 0.5, "no wind-up: {out}");
    }

    #[test]
    fn pid_integral_removes_a_steady_offset() {
        // Plant: x' = u - 0.5 (a constant disturbance).
        let mut pid = Pid::new(2.0, 1.0, 0.0, 10.0);
        let mut x = 0.0;
        for _ in 0..2000 {
            let u = pid.update(1.0 - x, 0.0, 0.01);
            x += (u - 0.5 - x) * 0.01;
        }
        assert!((x - 1.0).abs() < 1e-2, "x = {x}");
    }
}
