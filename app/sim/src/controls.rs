//! The live controls of a [`ScenarioRun`] that the console's buttons and a scenario's
//! `[[commands]]` share (Magrino 1991, App. C: the Control Panel, the Dynamics box, the Sonar
//! panel). [`ScenarioRun::apply`] carries out a resolved command through exactly these
//! functions, so a session driven live and its recording replayed cannot drift apart.
//!
//! The other live controls are [`ScenarioRun::start_mission`], [`ScenarioRun::stop_mission`],
//! [`ScenarioRun::switch_holds`], [`crate::Simulation::command_group`] and
//! [`crate::actuators::ActuatorBank::command`]; the sonars belong to the world, which takes
//! the switches a command made with [`ScenarioRun::take_sonar_switches`] and carries them out
//! with [`crate::sensors::Sensors::switch_sonar`] before the step's sensor readings.

use crate::holds::{HoldChange, HoldChanges};
use crate::scenario::{MissionChange, Mode, TimedCommand};
use crate::scenario_run::{CommandRefused, ScenarioRun};
use crate::VehicleModel;
use std::path::Path;

impl ScenarioRun {
    /// Carries out `c` now, in the order its fields act (see [`crate::scenario::CommandSpec`]):
    /// coefficients, Neutral, mission stop, mode, actuator settings, holds, mission start, sonar switches.
    /// A mission that cannot be built where the vehicle now is (it was checked from the start
    /// when the scenario was loaded) leaves the run as it was, as the console's button does,
    /// and is noted in [`ScenarioRun::refused`].
    pub fn apply(&mut self, c: &TimedCommand) {
        let t_s = self.sim.time_s();
        if let Some(model) = &c.model {
            // Compiled from the same file with other coefficients: the same actuators.
            if let Err(e) = self.sim.set_model(VehicleModel::clone(model)) {
                self.refused.push(CommandRefused {
                    t_s,
                    field: "coefficients",
                    message: e.to_string(),
                });
            }
        }
        if c.neutral {
            self.neutral();
        }
        if c.mission == Some(MissionChange::Stop) {
            self.stop_mission();
        }
        if let Some(mode) = c.mode {
            // Checked against the vehicle when the scenario was loaded.
            self.set_mode(mode);
        }
        for &(i, v) in &c.settings {
            self.sim.actuators.command(i, v);
        }
        if c.holds != HoldChanges::default() {
            self.switch_holds(&c.holds);
        }
        if let Some(MissionChange::Start(spec)) = &c.mission {
            if let Err(e) = self.start_mission(spec, Path::new("[[commands]] mission_start")) {
                self.refused.push(CommandRefused {
                    t_s,
                    field: "mission_start",
                    message: e.to_string(),
                });
            }
        }
        self.pending_sonars.extend_from_slice(&c.sonars);
        if let Some(p) = &c.push {
            self.push(p);
        }
        if c.recovery_start {
            self.start_recovery();
        }
    }

    /// Pushes the vehicle from now on for `p.for_s` (the Control Panel's Push): `p`'s force
    /// and moment act on the body in the dynamic model's step, replacing a push still acting.
    pub fn push(&mut self, p: &crate::scenario::PushSpec) {
        let until_s = self.sim.time_s() + p.for_s;
        self.sim.push = Some((p.wrench(), until_s));
    }

    /// Starts the scenario's `[recovery]` approach now (the Recover button), planned at this
    /// step from where the bow is; `false` without one.
    pub fn start_recovery(&mut self) -> bool {
        let t = self.sim.time_s();
        match self.approach.as_mut() {
            Some(a) => {
                a.start_at(t);
                true
            }
            None => false,
        }
    }

    /// DYNASIM's Neutral button: the mission stops, every hold and hover ends, and every fin
    /// and screw is commanded to zero.
    pub fn neutral(&mut self) {
        self.stop_mission();
        self.switch_holds(&HoldChanges {
            depth: Some(HoldChange::Off),
            course: Some(HoldChange::Off),
            speed: Some(HoldChange::Off),
            hover: Some(false),
        });
        for i in 0..self.sim.actuators.actuators.len() {
            self.sim.actuators.command(i, 0.0);
        }
    }

    /// DYNASIM's Dynamics box: the full model or kinematic mode from the next step on; `false`
    /// (and no change) for kinematic mode on a vehicle without kinematic calibration (a
    /// `[kinematic]` table).
    pub fn set_mode(&mut self, mode: Mode) -> bool {
        if mode == Mode::Kinematic && self.sim.model.kinematic.is_none() {
            return false;
        }
        self.sim.mode = mode;
        true
    }

    /// The sonar switches (index, on) that commands made since the last call, in order, for
    /// the world to carry out; a run without a world leaves them here.
    pub fn take_sonar_switches(&mut self) -> Vec<(usize, bool)> {
        std::mem::take(&mut self.pending_sonars)
    }
}
