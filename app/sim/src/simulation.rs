//! One vehicle in the water, stepped at a fixed dt: actuators → current → hydrodynamic (or
//! kinematic) step. [`ScenarioRun`] adds a scenario's command and casualty schedule.

use crate::actuators::ActuatorBank;
use crate::autopilot::{Autopilot, AutopilotOutput, Measured};
use crate::dynamics::{kinematic_step, ActuatorValues, VehicleState};
use crate::environment::Current;
use crate::error::InputError;
use crate::guard::{self, Phase, StepError};
use crate::guidance::NavState;
use crate::holds::{rpm_for_thrust, HoldChanges, Holds, Hover};
use crate::math::{euler_zyx_from_quat, Vec6};
use crate::mission::{MissionRun, MissionSpec};
use crate::scenario::{Mode, Scenario, TimedCasualty, TimedCommand};
use crate::vehicle::VehicleModel;
use glam::DVec3;
use std::path::Path;

/// Why [`Simulation::set_model`] refused a model.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ModelSwapError {
    /// The new model has another number of actuators.
    #[error("the new vehicle model has {new} actuators where the running one has {old}; a model swap keeps the actuators")]
    ActuatorCount {
        /// Actuators of the running model.
        old: usize,
        /// Actuators of the new model.
        new: usize,
    },
    /// An actuator differs in name or kind.
    #[error("actuator {index} is {old} in the running vehicle model but {new} in the new one; a model swap keeps the actuators")]
    Actuator {
        /// Its index (fins first, then propellers).
        index: usize,
        /// Name and kind in the running model.
        old: String,
        /// Name and kind in the new model.
        new: String,
    },
}

/// A vehicle, its actuators and its water, stepped at a fixed dt.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The vehicle.
    pub model: VehicleModel,
    /// Its motion state.
    pub state: VehicleState,
    /// Its actuators.
    pub actuators: ActuatorBank,
    /// The current.
    pub current: Current,
    /// Dynamic or kinematic.
    pub mode: Mode,
    /// Physics step (s).
    pub dt_s: f64,
    step_index: u64,
    last_values: ActuatorValues,
    step_acceleration: Vec6,
    /// The step the guard refused; once set, every step is refused with it.
    fault: Option<StepError>,
    /// The actuators' actual values before the step, to put back if it is refused.
    saved_actuals: Vec<f64>,
}

impl Simulation {
    /// A simulation at time 0.
    pub fn new(
        model: VehicleModel,
        state: VehicleState,
        current: Current,
        mode: Mode,
        dt_s: f64,
    ) -> Simulation {
        let actuators = ActuatorBank::new(&model);
        let last_values = actuators.values();
        Simulation {
            model,
            state,
            actuators,
            current,
            mode,
            dt_s,
            step_index: 0,
            last_values,
            step_acceleration: [0.0; 6],
            fault: None,
            saved_actuals: Vec::new(),
        }
    }

    /// Swaps in a recompiled vehicle (the Coefficients panel's tuning, Magrino 1991 App. C): the
    /// next physics step uses `model`, and nothing of the motion jumps. Position, attitude,
    /// velocities, every actuator's command, actual value and casualty, the current, the step
    /// count and the last step's acceleration are kept; each actuator takes the new file's
    /// limits and dynamics. The new model must have the same actuators in the same order (name
    /// and kind), or it is refused and the simulation keeps its model.
    pub fn set_model(&mut self, model: VehicleModel) -> Result<(), ModelSwapError> {
        let (old, new) = (&self.model.actuators, &model.actuators);
        if old.len() != new.len() {
            return Err(ModelSwapError::ActuatorCount {
                old: old.len(),
                new: new.len(),
            });
        }
        for (index, (a, b)) in old.iter().zip(new).enumerate() {
            if a.name != b.name || a.kind != b.kind {
                return Err(ModelSwapError::Actuator {
                    index,
                    old: format!("{} ({:?})", a.name, a.kind),
                    new: format!("{} ({:?})", b.name, b.kind),
                });
            }
        }
        for (a, spec) in self.actuators.actuators.iter_mut().zip(&model.actuators) {
            a.set_spec(spec.clone());
        }
        self.model = model;
        Ok(())
    }

    /// Steps taken.
    pub fn step_index(&self) -> u64 {
        self.step_index
    }

    /// Simulated time (s), `steps · dt` (no accumulated rounding).
    pub fn time_s(&self) -> f64 {
        self.step_index as f64 * self.dt_s
    }

    /// Advances one physics step, checked by the step guard ([`crate::guard`]): a step that
    /// makes a non-finite value or a body velocity beyond the guard's bounds is refused, the
    /// simulation stays at its last good state (state, actuators, current, step count), and
    /// this step and every later one return the error.
    pub fn step(&mut self) -> Result<(), StepError> {
        if let Some(f) = &self.fault {
            return Err(f.clone());
        }
        let dt = self.dt_s;
        self.saved_actuals.clear();
        self.saved_actuals
            .extend(self.actuators.actuators.iter().map(|a| a.actual));
        self.actuators.advance(dt);
        let values = self.actuators.values();
        let current = self.current.velocity_ned_mps();
        let next = match self.mode {
            Mode::Dynamic => self.model.rk4_step(&self.state, current, &values, dt),
            Mode::Kinematic => {
                kinematic_step(&self.state, &self.kinematic_velocity(&values), current, dt)
            }
        };
        let speed_limit = guard::speed_limit_mps(current.length());
        let (n_fins, n_props) = (self.model.fin_count(), self.model.propellers.len());
        if !(guard::values_ok(&values, n_fins, n_props) && guard::state_ok(&next, speed_limit)) {
            let e = self
                .diagnose(&next, &values, current)
                .at(self.step_index + 1, dt);
            for (a, &v) in self.actuators.actuators.iter_mut().zip(&self.saved_actuals) {
                a.actual = v;
            }
            self.fault = Some(e.clone());
            return Err(e);
        }
        for (a, (after, before)) in self
            .step_acceleration
            .iter_mut()
            .zip(next.nu.iter().zip(&self.state.nu))
        {
            *a = (after - before) / dt;
        }
        self.state = next;
        self.current.advance(dt);
        self.last_values = values;
        self.step_index += 1;
        Ok(())
    }

    /// The first bad quantity of a refused step (the slow path: it evaluates the forces
    /// again): in the state the step started from, the actuators, the forces at the start,
    /// the state it made.
    fn diagnose(
        &self,
        next: &VehicleState,
        values: &ActuatorValues,
        current: DVec3,
    ) -> guard::Culprit {
        let limit = guard::speed_limit_mps(current.length());
        if let Some(c) = guard::state_culprit(&self.state, limit, Phase::Start) {
            return c;
        }
        if let Some(c) = guard::actuator_culprit(&self.actuators) {
            return c;
        }
        let a = match self.mode {
            Mode::Dynamic => self.model.acceleration(&self.state, current, values),
            Mode::Kinematic => self.kinematic_velocity(values),
        };
        if let Some(mut c) = guard::force_culprit(&a) {
            if self.mode == Mode::Kinematic {
                c.quantity = "commanded kinematic velocity".into();
                c.unit = "";
            }
            return c;
        }
        guard::state_culprit(next, limit, Phase::AfterStep).unwrap_or(guard::Culprit {
            quantity: "state".into(),
            value: f64::NAN,
            unit: "",
            phase: Phase::AfterStep,
            limit: None,
        })
    }

    /// Checks `candidate`, a state the world made from this one after the step (a contact
    /// resolved), as the step guard checks a step: `Ok` to keep it; otherwise the simulation
    /// keeps its state, is faulted, and the error names the first bad quantity.
    pub fn guard_state(&mut self, candidate: &VehicleState, phase: Phase) -> Result<(), StepError> {
        if let Some(f) = &self.fault {
            return Err(f.clone());
        }
        let limit = guard::speed_limit_mps(self.current.velocity_ned_mps().length());
        if guard::state_ok(candidate, limit) {
            return Ok(());
        }
        let c = guard::state_culprit(candidate, limit, phase).unwrap_or(guard::Culprit {
            quantity: "state".into(),
            value: f64::NAN,
            unit: "",
            phase,
            limit: None,
        });
        let e = c.at(self.step_index, self.dt_s);
        self.fault = Some(e.clone());
        Err(e)
    }

    /// The step the guard refused, if one was.
    pub fn fault(&self) -> Option<&StepError> {
        self.fault.as_ref()
    }

    /// Body accelerations over the last step (m/s², rad/s²): the change of the body
    /// velocities divided by dt, which for the RK4 step is its weighted mean of the rates
    /// (free, unlike [`Simulation::acceleration`], which evaluates the forces again); zero
    /// before the first step.
    pub fn step_acceleration(&self) -> Vec6 {
        self.step_acceleration
    }

    /// Body accelerations now (m/s², rad/s²), as DYNASIM's Velocities panel shows them; zero in
    /// kinematic mode between command changes.
    pub fn acceleration(&self) -> Vec6 {
        match self.mode {
            Mode::Dynamic => self.model.acceleration(
                &self.state,
                self.current.velocity_ned_mps(),
                &self.last_values,
            ),
            Mode::Kinematic => [0.0; 6],
        }
    }

    /// The commanded motion in kinematic mode (body velocities relative to the water): speed
    /// from the main screws, turn rate from the rudders (curvature proportional to rudder, the
    /// vehicle's turning radius at full rudder), pitch rate from the planes, sway and heave from
    /// the tunnel thrusters.
    pub fn kinematic_velocity(&self, v: &ActuatorValues) -> Vec6 {
        let Some(k) = self.model.kinematic else {
            return [0.0; 6];
        };
        let mean = |group: &str| -> (f64, f64) {
            match self.model.group(group) {
                None => (0.0, 1.0),
                Some(g) => {
                    let n_fins = self.model.fin_count();
                    let val = |i: usize| {
                        if i < n_fins {
                            v.fin_rad[i]
                        } else {
                            v.rpm[i - n_fins]
                        }
                    };
                    let m = g.iter().map(|&i| val(i)).sum::<f64>() / g.len() as f64;
                    (m, self.model.actuators[g[0]].limit)
                }
            }
        };
        let (rpm, _) = mean("main");
        let (rudder, rudder_limit) = mean("rudder");
        let (stern, stern_limit) = mean("stern_plane");
        let (bow, bow_limit) = mean("bow_plane");
        let (lat, _) = mean("lateral");
        let (vert, _) = mean("vertical");
        let u = k.speed_mps_per_rpm * rpm;
        // Fossen's signs: positive rudder turns to port, positive stern plane pitches nose down,
        // positive bow plane nose up.
        let r = -u * k.curvature_per_m_at_full_rudder * rudder / rudder_limit;
        let plane = (-stern / stern_limit + bow / bow_limit).clamp(-1.0, 1.0);
        let q = k.pitch_rate_radps_at_full_plane * plane * u.signum();
        [
            u,
            k.lateral_mps_per_rpm * lat,
            k.vertical_mps_per_rpm * vert,
            0.0,
            q,
            r,
        ]
    }

    /// Commands every member of actuator group `group`; `false` if the vehicle has no such
    /// group.
    pub fn command_group(&mut self, group: &str, value: f64) -> bool {
        let Some(g) = self.model.group(group).map(<[usize]>::to_vec) else {
            return false;
        };
        self.actuators.command_all(&g, value);
        true
    }

    /// Puts every member of group `group` at `value` now (actual and command), as an initial
    /// condition; `false` if the vehicle has no such group.
    pub fn start_group_at(&mut self, group: &str, value: f64) -> bool {
        let Some(g) = self.model.group(group).map(<[usize]>::to_vec) else {
            return false;
        };
        for i in g {
            self.actuators.actuators[i].actual = value;
            self.actuators.command(i, value);
        }
        true
    }

    /// Roll, pitch, yaw (rad).
    pub fn euler_rad(&self) -> (f64, f64, f64) {
        euler_zyx_from_quat(self.state.world_from_body)
    }
}

/// A scenario being run: the simulation plus what is still to happen.
#[derive(Debug)]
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
}

impl ScenarioRun {
    /// Sets up a scenario at time 0.
    pub fn new(scenario: &Scenario) -> ScenarioRun {
        let spec = &scenario.spec;
        let mut sim = Simulation::new(
            scenario.model.clone(),
            scenario.initial_state,
            scenario.current.clone(),
            spec.mode,
            spec.dt_s,
        );
        sim.start_group_at("main", scenario.initial_rpm);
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
        let approach = match (&spec.recovery, &scenario.platform) {
            (Some(r), Some((platform, _))) => Some(crate::recovery::approach::Approach::new(
                r.clone(),
                *platform,
                spec.dt_s,
                spec.seed,
            )),
            _ => None,
        };
        ScenarioRun {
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
        let rpm = self.group_command("main");
        let run = MissionRun::new(
            spec,
            path,
            &self.sim.model,
            self.sim.state.position_ned_m,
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

    /// What guidance sees (the true state; a navigator with noise comes later).
    pub fn nav_state(&self) -> NavState {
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
    /// half a step: [`crate::scenario::is_due`]; each command through [`ScenarioRun::apply`]),
    /// runs guidance and the autopilots, then takes one step. A step the guard refuses
    /// ([`Simulation::step`]) ends the run: this and every later step return its error.
    pub fn step(&mut self) -> Result<(), StepError> {
        if let Some(f) = self.sim.fault() {
            return Err(f.clone());
        }
        let (now, dt) = (self.sim.time_s(), self.sim.dt_s);
        let t = now + 0.5 * dt;
        while let Some(c) = self
            .commands
            .get(self.next_command)
            .filter(|c| crate::scenario::is_due(c.at_s, now, dt))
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
                if a.control(&mut self.sim) {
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
        Measured {
            yaw_rad: nav.euler_rad.2,
            pitch_rad: nav.euler_rad.1,
            depth_m: s.position_ned_m.z,
            u_mps: nav.velocity_rel_body_mps.x,
            w_mps: nav.velocity_rel_body_mps.z,
            q_radps: s.nu[4],
            r_radps: s.nu[5],
            depth_rate_mps: nav.velocity_ned_mps.z,
        }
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
            self.thrust_group("main", f.main_n);
            self.thrust_group("vertical", f.vertical_n);
            if let Some(&[fwd, aft]) = self.sim.model.group("lateral") {
                self.thrust_one(fwd, f.lateral_fwd_n);
                self.thrust_one(aft, f.lateral_aft_n);
            }
        }
        if !self.holds.any() {
            return;
        }
        let manual = AutopilotOutput {
            rudder_rad: self.group_command("rudder"),
            stern_plane_rad: self.group_command("stern_plane"),
            rpm: self.group_command("main"),
            pitch_cmd_rad: None,
        };
        let m = self.measured(&nav);
        let Some(ap) = self.hold_autopilot.as_mut() else {
            return;
        };
        let out = self.holds.autopilot(ap, &m, &manual, dt);
        if self.holds.heading_rad.is_some() {
            self.sim.command_group("rudder", out.rudder_rad);
        }
        if self.holds.depth_m.is_some() {
            self.sim.command_group("stern_plane", out.stern_plane_rad);
        }
        if self.holds.speed_mps.is_some() {
            self.sim.command_group("main", out.rpm);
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
        self.sim.command_group("rudder", out.rudder_rad);
        self.sim.command_group("stern_plane", out.stern_plane_rad);
        self.sim.command_group("main", out.rpm);
    }
}
