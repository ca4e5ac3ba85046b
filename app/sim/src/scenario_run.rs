//! A scenario flown: a [`Simulation`] with the scenario's command and casualty schedule, its
//! mission, DYNASIM's holds and its recovery approach ([`ScenarioRun`]); the live controls
//! it shares with `[[commands]]` are in [`crate::controls`].

use crate::autopilot::{Autopilot, AutopilotOutput, Measured};
use crate::error::InputError;
use crate::guard::{Phase, StepError};
use crate::guidance::NavState;
use crate::holds::{rpm_for_thrust, HoldChanges, Holds, Hover};
use crate::mission::{MissionRun, MissionSpec};
use crate::scenario::{Scenario, TimedCasualty, TimedCommand};
use crate::simulation::Simulation;
use crate::vehicle::groups;
use glam::DVec3;
use std::path::Path;

/// A part of a `[[commands]]` entry that could not be carried out when it came due, though it
/// was checked when the scenario was loaded: a `mission_start` checked from the start that
/// cannot be built from where the vehicle is now. The run goes on without it, and says so
/// (the world logs it as an event; the window's status line and the CLI's event list show it).
#[derive(Debug, Clone, PartialEq)]
pub struct CommandRefused {
    /// When the command came due (s).
    pub t_s: f64,
    /// The command's field that was refused, e.g. `mission_start`.
    pub field: &'static str,
    /// Why.
    pub message: String,
}

impl std::fmt::Display for CommandRefused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "t = {:.2} s: [[commands]] {} refused where the vehicle is now: {}; the run goes on without it",
            self.t_s, self.field, self.message
        )
    }
}

/// A scenario being run: the simulation plus what is still to happen. A clone is the run at
/// this instant, every part of its state copied: stepped on, it goes exactly where the
/// original goes.
#[derive(Debug, Clone)]
pub struct ScenarioRun {
    /// The simulation.
    pub sim: Simulation,
    /// Total steps to take.
    pub total_steps: u64,
    /// The mission, if the scenario has one.
    pub mission: Option<MissionRun>,
    /// DYNASIM's hold modes and hover in force.
    pub holds: Holds,
    /// The scenario's approach into the platform's cage, if it has a `[recovery]`.
    pub approach: Option<crate::recovery::approach::Approach>,

    hold_autopilot: Option<Autopilot>,
    commands: Vec<TimedCommand>,
    casualties: Vec<TimedCasualty>,
    next_command: usize,
    next_casualty: usize,
    /// Sonar switches the commands made, for the world (which owns the sensors) to take.
    pub(crate) pending_sonars: Vec<(usize, bool)>,
    /// Commands (or parts of them) that could not be carried out when they came due, for the
    /// world to log as events and take.
    pub refused: Vec<CommandRefused>,
    /// The navigation sensors and estimator, if the scenario has a `[navigation]`: guidance
    /// then flies on the estimate.
    pub navigation: Option<crate::navigation::Navigation>,
    /// The platform carrying the USBL's transceiver, when there is one.
    usbl_platform: Option<crate::recovery::platform::Platform>,
    /// The floor's height under the vehicle (m), where the world knows a terrain: the DVL's
    /// bottom lock. The world sets it after each step.
    pub bottom_altitude_m: Option<f64>,
}

impl ScenarioRun {
    /// The scenario's simulation at time 0: its vehicle at its initial state, the main screws
    /// at its initial rpm, its current (its seeded variations from their start), its mode and
    /// physics step. A run starts from it; a replay of its log does too (`compare`).
    pub fn initial_simulation(scenario: &Scenario) -> Simulation {
        let spec = &scenario.spec;
        let mut sim = Simulation::new(
            scenario.model.clone(),
            scenario.initial_state,
            scenario.current.clone(),
            spec.mode,
            spec.dt_s,
        );
        sim.start_group_at(groups::MAIN, scenario.initial_rpm);
        sim
    }

    /// Sets up a scenario at time 0.
    pub fn new(scenario: &Scenario) -> ScenarioRun {
        let spec = &scenario.spec;
        let mut sim = Self::initial_simulation(scenario);
        let total_steps = (spec.duration_s / spec.dt_s).round() as u64;
        // A scenario builds its mission from where it starts: checked when it was loaded and
        // again when it was moved ([`Scenario::start_at`]). Should it not build all the same
        // (the scenario's fields edited by hand since), the run refuses to step rather than
        // fly without it.
        let mission = match spec.mission.as_ref().map(|m| {
            MissionRun::new(
                m,
                &scenario.path,
                &scenario.model,
                scenario.initial_state.position_ned_m,
                scenario.initial_rpm,
                spec.dt_s,
            )
        }) {
            None => None,
            Some(Ok(m)) => Some(m),
            Some(Err(e)) => {
                sim.fault = Some(StepError {
                    t_s: 0.0,
                    step: 0,
                    dt_s: spec.dt_s,
                    quantity: format!("the mission cannot be built: {e}"),
                    value: f64::NAN,
                    unit: "",
                    phase: Phase::Setup,
                    limit: None,
                });
                None
            }
        };
        let hold_autopilot = scenario
            .model
            .spec
            .autopilot
            .and_then(|g| Autopilot::for_vehicle(&scenario.model, g));
        use crate::navigation::spec::FilterKind;
        let reset = spec.navigation.filter(|n| n.filter == FilterKind::Reset);
        // A `[platform]` without a `[recovery]` still has the approach, waiting for the
        // Recover button, where the study's controllers can fly the vehicle.
        let approach_spec = match (&spec.recovery, &scenario.platform) {
            (Some(r), Some(_)) => Some(r.clone()),
            (None, Some(_)) if crate::recovery::fly::Drive::of(&scenario.model).is_ok() => {
                Some(crate::recovery::approach::ApproachSpec::on_request())
            }
            _ => None,
        };
        let approach = match (approach_spec, &scenario.platform) {
            (Some(r), Some((platform, _))) => Some(crate::recovery::approach::Approach::new(
                r, *platform, spec.dt_s, spec.seed, reset,
            )),
            _ => None,
        };
        // The USBL's transceiver rides on the platform unless the file places it.
        let usbl_platform = match (&scenario.platform, spec.navigation.and_then(|n| n.usbl)) {
            (Some((platform, _)), Some(u)) if u.transceiver_ned_m.is_none() => Some(*platform),
            _ => None,
        };
        let mut run = ScenarioRun {
            sim,
            total_steps,
            mission,
            approach,
            holds: Holds::default(),
            hold_autopilot,
            commands: scenario.commands.clone(),
            casualties: scenario.casualties.clone(),
            next_command: 0,
            next_casualty: 0,
            pending_sonars: Vec::new(),
            refused: Vec::new(),
            navigation: None,
            usbl_platform,
            bottom_altitude_m: None,
        };
        if let Some(n) = spec.navigation.filter(|n| n.filter == FilterKind::Ekf) {
            let truth = run.truth();
            run.navigation = Some(crate::navigation::Navigation::new(
                n,
                truth,
                scenario.model.water.gravity_mps2,
                spec.dt_s,
                spec.seed,
            ));
        }
        run
    }

    /// The true motion now, as the navigation sensors see it.
    pub fn truth(&self) -> crate::navigation::Truth {
        let s = &self.sim.state;
        crate::navigation::Truth {
            t_s: self.sim.time_s(),
            position_ned_m: s.position_ned_m,
            world_from_body: s.world_from_body,
            nu: s.nu,
            current_ned_mps: self.sim.current.velocity_ned_mps(),
            altitude_m: self.bottom_altitude_m,
        }
    }

    /// Brings the navigation estimate up to the present state (the IMU's sample of the last
    /// step, then the sensors due now); nothing when it is there already, or there is none.
    /// The world calls it after each step's contacts; a step calls it first in any case.
    pub fn navigate(&mut self) {
        self.navigate_over(None);
    }

    /// As [`ScenarioRun::navigate`], with the terrain's `map` for terrain matching.
    pub fn navigate_over(&mut self, map: Option<&dyn crate::navigation::terrain::FloorMap>) {
        let truth = self.truth();
        let Some(n) = self.navigation.as_mut() else {
            return;
        };
        if let Some(p) = &self.usbl_platform {
            n.usbl_transceiver_ned_m = Some(p.pose(truth.t_s).origin_ned_m);
        }
        if n.truth().t_s + 0.5 * self.sim.dt_s < truth.t_s {
            n.advance_over(truth, map);
        }
    }

    /// Drops the scheduled commands that have not acted yet (a playback stopped: the session
    /// goes on live from here).
    pub fn clear_schedule(&mut self) {
        self.commands.truncate(self.next_command);
    }

    /// Runs on without end (an interactive session): `finished` stays false.
    pub fn run_endlessly(&mut self) {
        self.total_steps = u64::MAX;
    }

    /// Starts flying `spec` from where the vehicle is now (DYNASIM's mission buttons): holds
    /// and any mission before it end. `path` names where the spec came from, for errors.
    pub fn start_mission(&mut self, spec: &MissionSpec, path: &Path) -> Result<(), InputError> {
        let rpm = self.group_command(groups::MAIN);
        let run = MissionRun::new(
            spec,
            path,
            &self.sim.model,
            self.nav_state().position_ned_m,
            rpm,
            self.sim.dt_s,
        )?;
        self.holds = Holds::default();
        self.mission = Some(run);
        Ok(())
    }

    /// Stops the mission: the actuators keep their last commands until told otherwise.
    pub fn stop_mission(&mut self) {
        self.mission = None;
        // Manual and Neutral take the vehicle from a recovery approach too.
        let t = self.sim.time_s();
        if let Some(a) = self.approach.as_mut() {
            a.hand_over(t, "the operator (Manual or Neutral)");
        }
    }

    /// What `group` is commanded (its first member's command), if the vehicle has it. The
    /// manual controls command through [`Simulation::command_group`]; a mission in flight
    /// overrides fins and screws at its next update.
    pub fn commanded(&self, group: &str) -> Option<f64> {
        let &i = self.sim.model.group(group)?.first()?;
        Some(self.sim.actuators.actuators[i].command)
    }

    /// Whether every step has been taken.
    pub fn finished(&self) -> bool {
        self.sim.step_index() >= self.total_steps
    }

    /// What guidance sees: the navigation estimate when the scenario has a `[navigation]`,
    /// else the true state.
    pub fn nav_state(&self) -> NavState {
        if let Some(n) = &self.navigation {
            return n.nav_state();
        }
        let s = &self.sim.state;
        let v_body = DVec3::new(s.nu[0], s.nu[1], s.nu[2]);
        let current_body = s.world_from_body.conjugate() * self.sim.current.velocity_ned_mps();
        NavState {
            position_ned_m: s.position_ned_m,
            velocity_ned_mps: s.world_from_body * v_body,
            euler_rad: self.sim.euler_rad(),
            velocity_rel_body_mps: v_body - current_body,
        }
    }

    /// Applies what is due now (commands and casualties at or before the current time, within
    /// half a step: [`crate::steps::is_due`]; each command through [`ScenarioRun::apply`]),
    /// runs guidance and the autopilots, then takes one step. A step the guard refuses
    /// ([`Simulation::step`]) ends the run: this and every later step return its error.
    pub fn step(&mut self) -> Result<(), StepError> {
        if let Some(f) = self.sim.fault() {
            return Err(f.clone());
        }
        self.navigate();
        let (now, dt) = (self.sim.time_s(), self.sim.dt_s);
        let t = now + 0.5 * dt;
        while let Some(c) = self
            .commands
            .get(self.next_command)
            .filter(|c| crate::steps::is_due(c.at_s, now, dt))
            .cloned()
        {
            self.next_command += 1;
            self.apply(&c);
        }
        while let Some(c) = self
            .casualties
            .get(self.next_casualty)
            .filter(|c| c.at_s <= t)
        {
            for &i in &c.actuators {
                self.sim.actuators.actuators[i].casualty = Some(c.casualty);
            }
            self.next_casualty += 1;
        }
        let approaching = match self.approach.as_mut() {
            Some(a) => {
                // A mission or a hold started since (a command, the console) takes over.
                if a.flying() && (self.mission.is_some() || self.holds.any()) {
                    a.hand_over(now, "a mission or a hold");
                }
                let estimate = self.navigation.as_ref().map(|n| {
                    let f = &n.filter;
                    (f.position_ned_m, f.world_from_body, f.velocity_ned_mps)
                });
                if a.control(&mut self.sim, estimate) {
                    // The approach takes the vehicle: the mission and the holds end.
                    self.mission = None;
                    self.holds = Holds::default();
                }
                a.flying()
            }
            None => false,
        };
        if approaching {
        } else if self.mission.is_some() {
            self.fly_mission();
        } else if self.holds.any() || self.holds.hover.is_some() {
            self.hold();
        }
        self.sim.step()?;
        if let Some(a) = self.approach.as_mut() {
            a.judge(&mut self.sim);
        }
        Ok(())
    }

    fn group_command(&self, group: &str) -> f64 {
        self.commanded(group).unwrap_or(0.0)
    }

    /// Commands actuator `i` (a propeller) to give `force_n`.
    fn thrust_one(&mut self, i: usize, force_n: f64) {
        let n_fins = self.sim.model.fin_count();
        let Some(p) = i
            .checked_sub(n_fins)
            .and_then(|j| self.sim.model.propellers.get(j))
        else {
            return;
        };
        let rpm = rpm_for_thrust(
            force_n,
            p.thrust_n_per_rpm2,
            self.sim.model.actuators[i].limit,
        );
        self.sim.actuators.command(i, rpm);
    }

    /// Shares `force_n` evenly over the members of a propeller group.
    fn thrust_group(&mut self, group: &str, force_n: f64) {
        let Some(g) = self.sim.model.group(group).map(<[usize]>::to_vec) else {
            return;
        };
        let share = force_n / g.len() as f64;
        for i in g {
            self.thrust_one(i, share);
        }
    }

    fn measured(&self, nav: &NavState) -> Measured {
        let s = &self.sim.state;
        // On navigation, the depth is the estimate's and the rates the gyros' less their
        // estimated bias.
        let (depth_m, q_radps, r_radps) = match &self.navigation {
            Some(n) => {
                let w = n.body_rates_radps();
                (nav.position_ned_m.z, w.y, w.z)
            }
            None => (s.position_ned_m.z, s.nu[4], s.nu[5]),
        };
        Measured {
            yaw_rad: nav.euler_rad.2,
            pitch_rad: nav.euler_rad.1,
            depth_m,
            u_mps: nav.velocity_rel_body_mps.x,
            w_mps: nav.velocity_rel_body_mps.z,
            q_radps,
            r_radps,
            depth_rate_mps: nav.velocity_ned_mps.z,
        }
    }

    /// Whether the vehicle has the autopilot DYNASIM's holds fly (its file's `[autopilot]`).
    pub fn can_hold(&self) -> bool {
        self.hold_autopilot.is_some()
    }

    /// Switches DYNASIM's holds (Auto Depth, Course, Speed, hover) as `c` says; a hold switched
    /// on to `Current` keeps what the vehicle has now.
    pub fn switch_holds(&mut self, c: &HoldChanges) {
        let nav = self.nav_state();
        self.holds.apply(
            c,
            nav.position_ned_m.z,
            nav.euler_rad.2,
            nav.velocity_rel_body_mps.x,
        );
        if let Some(on) = c.hover {
            let gains = self.sim.model.spec.autopilot.and_then(|a| a.hover);
            self.holds.hover = match (on, gains) {
                (true, Some(gains)) => Some(Hover {
                    gains,
                    target_ned_m: nav.position_ned_m,
                    heading_rad: nav.euler_rad.2,
                }),
                _ => None,
            };
        }
        if let Some(ap) = self.hold_autopilot.as_mut() {
            ap.reset();
        }
    }

    fn hold(&mut self) {
        let nav = self.nav_state();
        let dt = self.sim.dt_s;
        if let Some(h) = self.holds.hover {
            let f = h.update(nav.position_ned_m, nav.euler_rad.2, &self.sim.state.nu);
            self.thrust_group(groups::MAIN, f.main_n);
            self.thrust_group(groups::VERTICAL, f.vertical_n);
            if let Some(&[fwd, aft]) = self.sim.model.group(groups::LATERAL) {
                self.thrust_one(fwd, f.lateral_fwd_n);
                self.thrust_one(aft, f.lateral_aft_n);
            }
        }
        if !self.holds.any() {
            return;
        }
        let manual = AutopilotOutput {
            rudder_rad: self.group_command(groups::RUDDER),
            stern_plane_rad: self.group_command(groups::STERN_PLANE),
            rpm: self.group_command(groups::MAIN),
            pitch_cmd_rad: None,
        };
        let m = self.measured(&nav);
        let Some(ap) = self.hold_autopilot.as_mut() else {
            return;
        };
        let out = self.holds.autopilot(ap, &m, &manual, dt);
        if self.holds.heading_rad.is_some() {
            self.sim.command_group(groups::RUDDER, out.rudder_rad);
        }
        if self.holds.depth_m.is_some() {
            self.sim
                .command_group(groups::STERN_PLANE, out.stern_plane_rad);
        }
        if self.holds.speed_mps.is_some() {
            self.sim.command_group(groups::MAIN, out.rpm);
        }
    }

    fn fly_mission(&mut self) {
        let nav = self.nav_state();
        let measured = self.measured(&nav);
        let step = self.sim.step_index();
        let dt = self.sim.dt_s;
        let Some(out) = self
            .mission
            .as_mut()
            .and_then(|m| m.update(step, &nav, &measured, dt))
        else {
            return;
        };
        self.sim.command_group(groups::RUDDER, out.rudder_rad);
        self.sim
            .command_group(groups::STERN_PLANE, out.stern_plane_rad);
        self.sim.command_group(groups::MAIN, out.rpm);
    }
}
