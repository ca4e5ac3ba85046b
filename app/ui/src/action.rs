//! What the operator can ask of the console ([`Action`]) and how the run carries it out
//! ([`apply`]). Every change to the run comes back as the scenario command that does the same
//! thing (`[[commands]]`, carried out by the same functions), so that a recorded session
//! replays bit for bit (Magrino 1991, App. C §B).

use crate::control::{fin_members, rpm_actuator, FinBar, FinSet, Hold};
use dynasim_sim::holds::{HoldChange, HoldChanges};
use dynasim_sim::mission::{MissionKind, MissionSpec};
use dynasim_sim::scenario::CommandSpec;
use dynasim_sim::Mode;
use dynasim_world::WorldRun;

/// What the operator asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// A fin bar moved (deg, as the bar reads; the run is commanded `deg.to_radians()`, as a
    /// scenario's `fins_deg` is).
    Fin {
        /// Which bar.
        bar: FinBar,
        /// Which fins it drives.
        set: FinSet,
        /// Where to (deg).
        deg: f64,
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
    /// Fly a planned mission from where the vehicle is (Execute Mission).
    Plan(Box<MissionSpec>),
    /// Write a planned mission as a scenario file (the host does it).
    SavePlan {
        /// The mission.
        mission: Box<MissionSpec>,
        /// Where.
        path: std::path::PathBuf,
    },
    /// Back to manual control (the mission stops; its last commands stay).
    Manual,
    /// Start the scenario's `[recovery]` approach now (the Recover button).
    Recover,
    /// Push the vehicle: a body-frame force or moment for a while (the Push button).
    Push(dynasim_sim::scenario::PushSpec),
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
    /// The Recorder's buttons and the Coefficients panel (the host does them).
    Host(HostAction),
}

/// What only the host (the session) can do.
#[derive(Debug, Clone, PartialEq)]
pub enum HostAction {
    /// Record: write the session since its start to this file, and every change from now on.
    Record(std::path::PathBuf),
    /// Play this recording (or any scenario with commands) from its start.
    Play(std::path::PathBuf),
    /// Off: end the recording or the playback.
    RecorderOff,
    /// Playback speed (0 pauses, up to 5×).
    PlaySpeed(f64),
    /// A coefficient set (key as `Tuning` names it) to a value.
    Coefficient {
        /// Which.
        key: String,
        /// To what.
        value: f64,
    },
    /// A coefficient back to its base value.
    ResetCoefficient(String),
    /// Every coefficient of a table back to its base.
    ResetTable(dynasim_sim::tuning::CoefficientTable),
    /// Save File: the tuned vehicle to this file.
    SaveVehicle(std::path::PathBuf),
    /// Read File: this vehicle file as the new base.
    ReadVehicle(std::path::PathBuf),
    /// Fit to log: the changed coefficients estimated from the session's measured run.
    FitToLog,
}

/// What [`apply`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum Applied {
    /// Changed the run; this command (at the run's present time) does the same in a scenario.
    Run(Box<CommandSpec>),
    /// Only the host can do it (terrain, reset, exit, saving, the Recorder, the coefficients).
    Host,
}

/// Carries out `action` on the run and gives the scenario command that does the same at the
/// run's present time; [`Applied::Host`] for what only the host can do; an error naming what
/// could not be done.
pub fn apply(action: &Action, w: &mut WorldRun) -> Result<Applied, String> {
    let t = w.run.sim.time_s();
    let missing = |what: &str| format!("{} has no {what}", w.run.sim.model.spec.name);
    let command = match action {
        Action::Fin { bar, set, deg } => {
            let model = &w.run.sim.model;
            let members = fin_members(model, *bar, *set);
            if members.is_empty() {
                return Err(missing(bar.label()));
            }
            let mut c = CommandSpec::at(t);
            for &(i, sign) in &members {
                c.fins_deg
                    .insert(model.actuators[i].name.clone(), deg * sign);
            }
            for (i, sign) in members {
                w.run.sim.actuators.command(i, (deg * sign).to_radians());
            }
            c
        }
        Action::Rpm { bar, rpm } => {
            let model = &w.run.sim.model;
            let i = rpm_actuator(model, *bar).ok_or_else(|| missing("such screw"))?;
            let c =
                CommandSpec::propeller(model, i, *rpm, t).ok_or_else(|| missing("such screw"))?;
            w.run.sim.actuators.command(i, *rpm);
            c
        }
        Action::Mission(kind) => start(w, &pattern(*kind, w)?, "control panel", t)?,
        Action::Plan(spec) => start(w, spec, "mission planner", t)?,
        Action::Manual => {
            w.run.stop_mission();
            CommandSpec {
                mission_stop: true,
                ..CommandSpec::at(t)
            }
        }
        Action::Recover => {
            if !w.run.start_recovery() {
                return Err("the scenario has no [platform] to recover into, or the recovery controller cannot fly its vehicle".into());
            }
            CommandSpec {
                recovery_start: true,
                ..CommandSpec::at(t)
            }
        }
        Action::Push(p) => {
            if w.run.sim.mode != Mode::Dynamic {
                return Err("a push acts on the dynamic model: tick Dynamics first".into());
            }
            w.run.push(p);
            CommandSpec {
                push: Some(*p),
                ..CommandSpec::at(t)
            }
        }
        Action::Neutral => {
            w.run.neutral();
            CommandSpec {
                neutral: true,
                ..CommandSpec::at(t)
            }
        }
        Action::Hold { hold, on } => {
            let change = Some(if *on {
                HoldChange::Current
            } else {
                HoldChange::Off
            });
            let mut c = HoldChanges::default();
            let mut cmd = CommandSpec::at(t);
            match hold {
                Hold::Depth => (c.depth, cmd.auto_depth) = (change, Some(*on)),
                Hold::Course => (c.course, cmd.auto_course) = (change, Some(*on)),
                Hold::Speed => (c.speed, cmd.auto_speed) = (change, Some(*on)),
            }
            w.run.switch_holds(&c);
            cmd
        }
        Action::Dynamics(dynamic) => {
            let mode = if *dynamic {
                Mode::Dynamic
            } else {
                Mode::Kinematic
            };
            if !w.run.set_mode(mode) {
                return Err(format!(
                    "{} has no kinematic calibration (a [kinematic] table in its vehicle file): \
                     it cannot run in kinematic mode",
                    w.run.sim.model.spec.name
                ));
            }
            CommandSpec {
                mode: Some(mode),
                ..CommandSpec::at(t)
            }
        }
        Action::Sonar { index, on } => {
            let c = CommandSpec::sonar(&w.sensors.spec, *index, *on, t)
                .ok_or_else(|| format!("no sonar {}", index + 1))?;
            w.sensors.switch_sonar(*index, *on);
            c
        }
        Action::Terrain(_)
        | Action::Reset
        | Action::Exit
        | Action::SavePlan { .. }
        | Action::Host(_) => return Ok(Applied::Host),
    };
    Ok(Applied::Run(Box::new(command)))
}

/// Starts `spec` from where the vehicle is; the command that does the same.
fn start(w: &mut WorldRun, spec: &MissionSpec, from: &str, t: f64) -> Result<CommandSpec, String> {
    w.run
        .start_mission(spec, std::path::Path::new(from))
        .map_err(|e| e.to_string())?;
    Ok(CommandSpec {
        mission_start: Some(spec.clone()),
        ..CommandSpec::at(t)
    })
}

/// The preprogrammed pattern `kind`, flown from where the vehicle is, at its depth and speed,
/// with spatial tracking, clear of the floor ([`dynasim_world::patterns::pattern_here`]).
fn pattern(kind: MissionKind, w: &WorldRun) -> Result<MissionSpec, String> {
    if !kind.is_pattern() {
        return Err(format!("{kind:?} is not a preprogrammed pattern"));
    }
    Ok(dynasim_world::patterns::pattern_here(w, kind))
}
