//! What the operator can ask of the console ([`Action`]) and how the run carries it out
//! ([`apply`]).

use crate::control::{rpm_actuator, FinBar, Hold};
use dynasim_sim::holds::{HoldChange, HoldChanges};
use dynasim_sim::mission::{MissionKind, MissionSpec};
use dynasim_sim::Mode;
use dynasim_world::WorldRun;

/// What the operator asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// A fin bar moved (rad).
    Fin {
        /// Which bar.
        bar: FinBar,
        /// Where to (rad).
        rad: f64,
    },
    /// An RPM bar moved.
    Rpm {
        /// Which of the six.
        bar: usize,
        /// Where to (rpm).
        rpm: f64,
    },
    /// Box, Snake or Figure 8.
    Mission(MissionKind),
    /// Back to manual control (the mission stops; its last commands stay).
    Manual,
    /// Every fin and rpm to zero.
    Neutral,
    /// An Auto box switched.
    Hold {
        /// Which.
        hold: Hold,
        /// On or off.
        on: bool,
    },
    /// DYNASIM's Dynamics box: the full hydrodynamic model (true) or kinematic mode.
    Dynamics(bool),
    /// A sonar switched on or off.
    Sonar {
        /// Which (scenario order).
        index: usize,
        /// On or off.
        on: bool,
    },
    /// Another terrain: `pool`, `harbor` or `bay` (the host rebuilds the run).
    Terrain(&'static str),
    /// Back to the start (the host rebuilds the run; the view dials stay).
    Reset,
    /// End the program.
    Exit,
}

/// Carries out `action` on the run; `Ok(false)` for what only the host can do (terrain,
/// reset, exit), an error naming what could not be done.
pub fn apply(action: &Action, w: &mut WorldRun) -> Result<bool, String> {
    let run = &mut w.run;
    match *action {
        Action::Fin { bar, rad } => {
            if let Some(g) = bar.group(&run.sim.model) {
                run.sim.command_group(g, rad);
            }
        }
        Action::Rpm { bar, rpm } => {
            if let Some(i) = rpm_actuator(&run.sim.model, bar) {
                run.sim.actuators.command(i, rpm);
            }
        }
        Action::Mission(kind) => {
            let spec = pattern(kind, w)?;
            w.run
                .start_mission(&spec, std::path::Path::new("control panel"))
                .map_err(|e| e.to_string())?;
        }
        Action::Manual => run.stop_mission(),
        Action::Neutral => {
            run.stop_mission();
            run.switch_holds(&HoldChanges {
                depth: Some(HoldChange::Off),
                course: Some(HoldChange::Off),
                speed: Some(HoldChange::Off),
                hover: Some(false),
            });
            for i in 0..run.sim.actuators.actuators.len() {
                run.sim.actuators.command(i, 0.0);
            }
        }
        Action::Hold { hold, on } => {
            let change = Some(if on {
                HoldChange::Current
            } else {
                HoldChange::Off
            });
            let mut c = HoldChanges::default();
            match hold {
                Hold::Depth => c.depth = change,
                Hold::Course => c.course = change,
                Hold::Speed => c.speed = change,
            }
            run.switch_holds(&c);
        }
        Action::Dynamics(dynamic) => {
            if !dynamic && run.sim.model.kinematic.is_none() {
                return Err(format!(
                    "{} has no kinematic calibration (a [kinematic] table in its vehicle file): \
                     it cannot run in kinematic mode",
                    run.sim.model.spec.name
                ));
            }
            run.sim.mode = if dynamic {
                Mode::Dynamic
            } else {
                Mode::Kinematic
            };
        }
        Action::Sonar { index, on } => {
            let s = w
                .sensors
                .spec
                .sonar
                .get_mut(index)
                .ok_or_else(|| format!("no sonar {index}"))?;
            s.enabled = on;
        }
        Action::Terrain(_) | Action::Reset | Action::Exit => return Ok(false),
    }
    Ok(true)
}

/// The preprogrammed pattern `kind`, flown at the vehicle's present depth and speed (at least
/// 0.3 m/s) with spatial tracking.
fn pattern(kind: MissionKind, w: &WorldRun) -> Result<MissionSpec, String> {
    if !matches!(
        kind,
        MissionKind::Box | MissionKind::Snake | MissionKind::Figure8
    ) {
        return Err(format!("{kind:?} is not a preprogrammed pattern"));
    }
    let nav = w.run.nav_state();
    let speed = nav.velocity_rel_body_mps.x.max(0.3);
    let depth = nav.position_ned_m.z.max(0.3);
    Ok(MissionSpec::pattern(kind, speed, depth))
}
