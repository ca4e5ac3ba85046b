//! One vehicle in the water, stepped at a fixed dt: actuators → current → hydrodynamic (or
//! kinematic) step. [`ScenarioRun`] adds a scenario's command and casualty schedule.

use crate::actuators::ActuatorBank;
use crate::autopilot::Measured;
use crate::dynamics::{kinematic_step, ActuatorValues, VehicleState};
use crate::environment::Current;
use crate::guard::{self, Phase, StepError};
use crate::math::{euler_zyx_from_quat, Vec6};
use crate::vehicle::groups;
use crate::vehicle::VehicleModel;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Dynamic (the 6-DOF model) or kinematic (commands move the vehicle directly).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Full hydrodynamics.
    #[default]
    Dynamic,
    /// Commanded motion, no dynamics (DYNASIM's "Dynamics" toggle off).
    Kinematic,
}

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
    /// A push acting on the body: its force and moment (N, N·m, body frame) and the time it
    /// ends (s); added to the dynamic model's forces, ignored in kinematic mode.
    pub push: Option<(Vec6, f64)>,
    step_index: u64,
    last_values: ActuatorValues,
    step_acceleration: Vec6,
    /// The step the guard refused; once set, every step is refused with it.
    pub(crate) fault: Option<StepError>,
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
            push: None,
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
        if self
            .push
            .is_some_and(|(_, until_s)| self.time_s() >= until_s - 0.5 * dt)
        {
            self.push = None;
        }
        let push = self.push.as_ref().map(|(w, _)| w);
        let next = match self.mode {
            Mode::Dynamic => self
                .model
                .rk4_step_pushed(&self.state, current, &values, dt, push),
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
        let (rpm, _) = mean(groups::MAIN);
        let (rudder, rudder_limit) = mean(groups::RUDDER);
        let (stern, stern_limit) = mean(groups::STERN_PLANE);
        let (bow, bow_limit) = mean(groups::BOW_PLANE);
        let (lat, _) = mean(groups::LATERAL);
        let (vert, _) = mean(groups::VERTICAL);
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

    /// The true state as the autopilot reads it (no navigation: what a perfect sensor suite
    /// would measure), for autopilots flown on the truth (manoeuvres, tests).
    pub fn measured_truth(&self) -> Measured {
        let (_, pitch, yaw) = self.euler_rad();
        let nu = self.state.nu;
        Measured {
            yaw_rad: yaw,
            pitch_rad: pitch,
            depth_m: self.state.position_ned_m.z,
            u_mps: nu[0],
            w_mps: nu[2],
            q_radps: nu[4],
            r_radps: nu[5],
            depth_rate_mps: (self.state.world_from_body * DVec3::new(nu[0], nu[1], nu[2])).z,
        }
    }
}
