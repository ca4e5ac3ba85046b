//! DYNASIM's hold modes (Magrino 1991, App. C, control panel 13–15): Auto Depth, Auto Course and
//! Auto Speed keep the value they find when switched on (or one given), and the operator's
//! rudder, plane or RPM inputs on that channel have no effect while they hold. Hover keeps the
//! NPS AUV III on a point with its tunnel thrusters and screws.

use crate::autopilot::{Autopilot, AutopilotOutput, Measured, Setpoints};
use crate::math::wrap_pi;
use crate::vehicle::spec::HoverGains;
use glam::DVec3;

/// How a command changes one hold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HoldChange {
    /// Stop holding.
    Off,
    /// Hold what the vehicle has now.
    Current,
    /// Hold this value (m, rad or m/s).
    Value(f64),
}

/// Changes of the holds at one command time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HoldChanges {
    /// Auto Depth.
    pub depth: Option<HoldChange>,
    /// Auto Course.
    pub course: Option<HoldChange>,
    /// Auto Speed.
    pub speed: Option<HoldChange>,
    /// Hover on the present point (true) or stop hovering (false).
    pub hover: Option<bool>,
}

/// The forces the hover controller asks for (N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoverForces {
    /// From the main screws together.
    pub main_n: f64,
    /// From the forward lateral thruster.
    pub lateral_fwd_n: f64,
    /// From the aft lateral thruster.
    pub lateral_aft_n: f64,
    /// From the vertical thrusters together.
    pub vertical_n: f64,
}

/// Station keeping: PD loops in the body frame on position, depth and heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hover {
    /// Gains.
    pub gains: HoverGains,
    /// The point held (m, NED).
    pub target_ned_m: DVec3,
    /// The heading held (rad).
    pub heading_rad: f64,
}

impl Hover {
    /// Forces for a vehicle at `p` with heading `yaw` and body velocities `nu`.
    pub fn update(&self, p: DVec3, yaw: f64, nu: &[f64; 6]) -> HoverForces {
        let g = &self.gains;
        let d = self.target_ned_m - p;
        // Horizontal error in the body frame (level approximation).
        let ex = d.x * yaw.cos() + d.y * yaw.sin();
        let ey = -d.x * yaw.sin() + d.y * yaw.cos();
        let sway = 0.5 * (g.sway_kp * ey - g.sway_kd * nu[1]);
        let yaw_cmd = g.yaw_kp * wrap_pi(self.heading_rad - yaw) - g.yaw_kd * nu[5];
        HoverForces {
            main_n: g.surge_kp * ex - g.surge_kd * nu[0],
            // A yaw moment to starboard pushes the bow to starboard and the stern to port.
            lateral_fwd_n: sway + yaw_cmd,
            lateral_aft_n: sway - yaw_cmd,
            vertical_n: g.heave_kp * d.z - g.heave_kd * nu[2],
        }
    }
}

/// The rpm that gives thrust `force_n` from a thruster with `T = c n|n|`, within `max_rpm`.
pub fn rpm_for_thrust(force_n: f64, c: f64, max_rpm: f64) -> f64 {
    if c <= 0.0 {
        return 0.0;
    }
    (force_n.signum() * (force_n.abs() / c).sqrt()).clamp(-max_rpm, max_rpm)
}

/// The holds in force.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Holds {
    /// Depth held (m).
    pub depth_m: Option<f64>,
    /// Heading held (rad).
    pub heading_rad: Option<f64>,
    /// Speed held (m/s).
    pub speed_mps: Option<f64>,
    /// Station keeping.
    pub hover: Option<Hover>,
}

impl Holds {
    /// Whether any autopilot hold is on.
    pub fn any(&self) -> bool {
        self.depth_m.is_some() || self.heading_rad.is_some() || self.speed_mps.is_some()
    }

    /// Applies changes; `now` is (depth, heading, speed, position) of the vehicle now.
    pub fn apply(&mut self, c: &HoldChanges, depth_m: f64, heading_rad: f64, speed_mps: f64) {
        let set = |slot: &mut Option<f64>, change: Option<HoldChange>, now: f64| match change {
            None => {}
            Some(HoldChange::Off) => *slot = None,
            Some(HoldChange::Current) => *slot = Some(now),
            Some(HoldChange::Value(v)) => *slot = Some(v),
        };
        set(&mut self.depth_m, c.depth, depth_m);
        set(&mut self.heading_rad, c.course, heading_rad);
        set(&mut self.speed_mps, c.speed, speed_mps);
    }

    /// The autopilots' output for the held channels; `manual` is what the commands ask for and
    /// stays on every channel not held.
    pub fn autopilot(
        &self,
        ap: &mut Autopilot,
        m: &Measured,
        manual: &AutopilotOutput,
        dt_s: f64,
    ) -> AutopilotOutput {
        let sp = Setpoints {
            heading_rad: self.heading_rad,
            curvature_per_m: None,
            pitch_rad: None,
            depth_m: self.depth_m,
            speed_mps: self.speed_mps,
        };
        ap.update(m, &sp, manual, dt_s)
    }
}
