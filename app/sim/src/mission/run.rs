//! [`MissionRun`]: a mission being flown, guidance at its rate and autopilots every step.

use super::{Mission, MissionSpec};
use crate::autopilot::{Autopilot, AutopilotOutput, Measured, Setpoints};
use crate::error::{Fields, InputError};
use crate::guidance::{GuidanceOutput, NavState};
use crate::vehicle::VehicleModel;
use glam::DVec3;
use std::path::Path;

/// A mission being flown: guidance at its rate, autopilots every step.
#[derive(Debug, Clone)]
pub struct MissionRun {
    /// Path, law, rate.
    pub mission: Mission,
    /// The loops.
    pub autopilot: Autopilot,
    /// The latest guidance output.
    pub last: Option<GuidanceOutput>,
    /// The latest autopilot output.
    pub output: AutopilotOutput,
    every_steps: u64,
}

impl MissionRun {
    /// `spec` built for `model`, starting at `start` (the first leg runs from it) with the
    /// screws at `rpm`; guidance every `spec.rate_hz`, autopilots every step of `dt_s`.
    /// `path` names the file the spec came from, for errors.
    pub fn new(
        spec: &MissionSpec,
        path: &Path,
        model: &VehicleModel,
        start: DVec3,
        rpm: f64,
        dt_s: f64,
    ) -> Result<MissionRun, InputError> {
        let f = Fields::new(path);
        let inv = |msg: &str| f.invalid("mission", msg);
        let curvature = model
            .kinematic
            .ok_or_else(|| inv("the vehicle has no turning radius for guidance"))?
            .curvature_per_m_at_full_rudder;
        let mission = spec.build(path, start, curvature)?;
        let gains = mission.gains.or(model.spec.autopilot).ok_or_else(|| {
            inv("no autopilot gains: give [mission.autopilot] or the vehicle's [autopilot]")
        })?;
        let mut autopilot = Autopilot::for_vehicle(model, gains)
            .ok_or_else(|| inv("the vehicle lacks the rudder, planes or screws to steer"))?;
        autopilot.sliding_mode = spec.sliding_mode_for(path, model)?;
        let every_steps = crate::steps::period_steps(mission.period_s, dt_s);
        Ok(MissionRun {
            mission,
            autopilot,
            last: None,
            output: AutopilotOutput {
                rudder_rad: 0.0,
                stern_plane_rad: 0.0,
                rpm,
                pitch_cmd_rad: None,
            },
            every_steps,
        })
    }

    /// Guidance runs at the steps whose index is a multiple of this.
    pub fn guidance_every_steps(&self) -> u64 {
        self.every_steps
    }

    /// One physics step `step` of `dt_s`: guidance when due (every `1 / rate_hz`), then the
    /// autopilots on what the vehicle measures. Returns the fin and screw commands.
    pub fn update(
        &mut self,
        step: u64,
        nav: &NavState,
        measured: &Measured,
        dt_s: f64,
    ) -> Option<AutopilotOutput> {
        let m = &mut self.mission;
        if step % self.every_steps == 0 {
            let (errors, changed) = m.follower.update(nav.position_ned_m);
            if changed {
                m.law.on_segment_change();
            }
            self.last = Some(
                m.law
                    .update(nav, &errors, m.follower.active_segment(), m.period_s),
            );
        }
        let mut g = self.last?;
        if m.follower.done() {
            // Past the last waypoint: hold its depth rather than carry on climbing or diving
            // along the last leg's line.
            let end = m.follower.active_segment();
            g.depth_m = Some(end.point_at(end.length_m()).z);
            g.pitch_rad = None;
        }
        let setpoints = Setpoints {
            heading_rad: g.heading_rad,
            curvature_per_m: g.curvature_per_m,
            pitch_rad: g.pitch_rad,
            depth_m: g.depth_m,
            speed_mps: Some(g.speed_mps.unwrap_or(m.follower.speed_mps())),
        };
        self.output = self
            .autopilot
            .update(measured, &setpoints, &self.output, dt_s);
        Some(self.output)
    }
}
