//! The step guard: every physics step checks what it made before it keeps it. A non-finite
//! actuator value, position, attitude or body velocity, or a body velocity beyond what these
//! vehicles can physically reach, refuses the step: the simulation stays at its last good state
//! and reports a [`StepError`] naming the simulated time, the step and the first quantity that
//! went bad, in the order the step computes them (the state it started from, the actuators,
//! the forces, the state it made).
//!
//! The bounds are generous on purpose, so that they catch a diverging model and never a real
//! manoeuvre:
//!
//! - each body velocity `u`, `v`, `w` over ground within ±[`SPEED_LIMIT_MPS`] plus the current's
//!   speed at that step (the fastest built-in vehicle, the REMUS 100, tops out near 2.5 m/s:
//!   the bound is twenty times that, and a current carries the vehicle on top of it);
//! - each body rate `p`, `q`, `r` within ±[`RATE_LIMIT_RADPS`] (about 1150 deg/s, three turns
//!   a second; the built-in vehicles turn at a few tens of deg/s).
//!
//! The check on the fast path is 13 finiteness tests and 6 comparisons for the state plus one
//! test per actuator; the slow path, which names the culprit, runs only when a step is refused.
//! It depends on nothing but the numbers, so it is as deterministic as the step.

use crate::actuators::ActuatorBank;
use crate::dynamics::{ActuatorValues, VehicleState};
use crate::vehicle::ActuatorKind;

/// Bound on each body velocity `u`, `v`, `w` over ground, beyond the current's speed (m/s).
pub const SPEED_LIMIT_MPS: f64 = 50.0;
/// Bound on each body rate `p`, `q`, `r` (rad/s).
pub const RATE_LIMIT_RADPS: f64 = 20.0;

/// Where in a step a quantity went bad.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Already bad in the state the step started from (set from outside the step).
    Start,
    /// An actuator's command or actual value.
    Actuators,
    /// The accelerations the forces give at the step's start.
    Forces,
    /// The state the step made.
    AfterStep,
    /// The state after the world resolved a contact.
    AfterContact,
    /// Before the first step: the run could not be set up as its scenario says (`quantity`
    /// says why).
    Setup,
}

impl Phase {
    fn words(self) -> &'static str {
        match self {
            Phase::Start => "at the step's start (the state was set so before the step)",
            Phase::Actuators => "at the step",
            Phase::Forces => "from the forces at the step's start",
            Phase::AfterStep => "after the step",
            Phase::AfterContact => "after the contact was resolved",
            Phase::Setup => "when the run was set up",
        }
    }
}

/// A step the guard refused.
#[derive(Debug, Clone, PartialEq)]
pub struct StepError {
    /// Simulated time of the refused state (s).
    pub t_s: f64,
    /// Index of the refused state (the step that would have made it).
    pub step: u64,
    /// The physics step (s).
    pub dt_s: f64,
    /// What went bad, named as the CSV column is where there is one (`w_mps`,
    /// `fin_rudder_rad`), with what it is (`body velocity w_mps`).
    pub quantity: String,
    /// Its value.
    pub value: f64,
    /// Its unit.
    pub unit: &'static str,
    /// Where in the step.
    pub phase: Phase,
    /// The bound it broke, for a finite value beyond it.
    pub limit: Option<f64>,
}

impl std::fmt::Display for StepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.phase == Phase::Setup {
            return write!(
                f,
                "t = {:.2} s (step {}): {} {}; the run does not step",
                self.t_s,
                self.step,
                self.quantity,
                self.phase.words()
            );
        }
        write!(
            f,
            "t = {:.2} s (step {}): {} = {}",
            self.t_s,
            self.step,
            self.quantity,
            number(self.value)
        )?;
        if !self.unit.is_empty() && self.value.is_finite() {
            write!(f, " {}", self.unit)?;
        }
        write!(f, " {}", self.phase.words())?;
        if let Some(limit) = self.limit {
            write!(
                f,
                ", beyond the step guard's bound of ±{} {}",
                number(limit),
                self.unit
            )?;
        }
        let last = self.step.saturating_sub(1);
        write!(
            f,
            "; the run stopped: its last good state is t = {:.2} s (step {last})",
            last as f64 * self.dt_s
        )
    }
}

impl std::error::Error for StepError {}

/// A value for a message: NaN and the infinities by name, finite values to 4 significant
/// decimals.
fn number(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "+inf" } else { "-inf" }.into()
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    }
}

/// The speed bound at a step with the current at `current_speed_mps` (m/s).
pub fn speed_limit_mps(current_speed_mps: f64) -> f64 {
    SPEED_LIMIT_MPS + current_speed_mps
}

/// The fast check: the state is finite and its body velocities within the bounds.
pub fn state_ok(s: &VehicleState, speed_limit_mps: f64) -> bool {
    let nu = &s.nu;
    s.position_ned_m.is_finite()
        && s.world_from_body.is_finite()
        && nu[0].abs() <= speed_limit_mps
        && nu[1].abs() <= speed_limit_mps
        && nu[2].abs() <= speed_limit_mps
        && nu[3].abs() <= RATE_LIMIT_RADPS
        && nu[4].abs() <= RATE_LIMIT_RADPS
        && nu[5].abs() <= RATE_LIMIT_RADPS
}

/// The fast check of what the actuators hold over a step: every value finite (`n_fins` fins,
/// `n_props` propellers).
pub fn values_ok(v: &ActuatorValues, n_fins: usize, n_props: usize) -> bool {
    v.fin_rad[..n_fins].iter().all(|x| x.is_finite())
        && v.rpm[..n_props].iter().all(|x| x.is_finite())
}

/// What went bad, before it is placed in time.
#[derive(Debug, Clone, PartialEq)]
pub struct Culprit {
    /// See [`StepError::quantity`].
    pub quantity: String,
    /// Its value.
    pub value: f64,
    /// Its unit.
    pub unit: &'static str,
    /// Where in the step.
    pub phase: Phase,
    /// The bound it broke, if finite.
    pub limit: Option<f64>,
}

impl Culprit {
    /// Placed at state `step` of a run stepped at `dt_s`.
    pub fn at(self, step: u64, dt_s: f64) -> StepError {
        StepError {
            t_s: step as f64 * dt_s,
            step,
            dt_s,
            quantity: self.quantity,
            value: self.value,
            unit: self.unit,
            phase: self.phase,
            limit: self.limit,
        }
    }
}

const POSITION: [&str; 3] = ["x_m", "y_m", "z_m"];
const VELOCITY: [&str; 6] = ["u_mps", "v_mps", "w_mps", "p_radps", "q_radps", "r_radps"];
const ACCELERATION: [&str; 6] = ["du/dt", "dv/dt", "dw/dt", "dp/dt", "dq/dt", "dr/dt"];

/// The first bad quantity of state `s` (phase `phase`), if any.
pub fn state_culprit(s: &VehicleState, speed_limit_mps: f64, phase: Phase) -> Option<Culprit> {
    let culprit = |quantity: String, value: f64, unit: &'static str, limit: Option<f64>| Culprit {
        quantity,
        value,
        unit,
        phase,
        limit,
    };
    for (name, v) in POSITION.iter().zip(s.position_ned_m.to_array()) {
        if !v.is_finite() {
            return Some(culprit(format!("position {name}"), v, "m", None));
        }
    }
    for (name, v) in ["x", "y", "z", "w"]
        .iter()
        .zip(s.world_from_body.to_array())
    {
        if !v.is_finite() {
            return Some(culprit(format!("attitude quaternion {name}"), v, "", None));
        }
    }
    for (i, (name, &v)) in VELOCITY.iter().zip(&s.nu).enumerate() {
        let (what, unit, limit) = if i < 3 {
            ("body velocity", "m/s", speed_limit_mps)
        } else {
            ("body rate", "rad/s", RATE_LIMIT_RADPS)
        };
        if !v.is_finite() {
            return Some(culprit(format!("{what} {name}"), v, unit, None));
        }
        if v.abs() > limit {
            return Some(culprit(format!("{what} {name}"), v, unit, Some(limit)));
        }
    }
    None
}

/// The first bad actuator command or value, fins first, as the CSV orders them.
pub fn actuator_culprit(bank: &ActuatorBank) -> Option<Culprit> {
    for a in &bank.actuators {
        let (column, unit) = match a.spec.kind {
            ActuatorKind::Fin => (format!("fin_{}", a.spec.name), "rad"),
            ActuatorKind::Propeller => (a.spec.name.clone(), "rpm"),
        };
        let suffix = if unit == "rad" { "rad" } else { "rpm" };
        let bad = |quantity: String, value: f64| Culprit {
            quantity,
            value,
            unit,
            phase: Phase::Actuators,
            limit: None,
        };
        if !a.command.is_finite() {
            return Some(bad(
                format!("actuator command {column}_cmd_{suffix}"),
                a.command,
            ));
        }
        if !a.actual.is_finite() {
            return Some(bad(format!("actuator {column}_{suffix}"), a.actual));
        }
        if !a.effective().is_finite() {
            return Some(bad(
                format!("effective value of actuator {column}_{suffix}"),
                a.effective(),
            ));
        }
    }
    None
}

/// The first non-finite acceleration of `a` (the forces at a step's start over the mass).
pub fn force_culprit(a: &[f64; 6]) -> Option<Culprit> {
    for (i, (name, &v)) in ACCELERATION.iter().zip(a).enumerate() {
        if !v.is_finite() {
            return Some(Culprit {
                quantity: format!("acceleration {name} (forces over mass)"),
                value: v,
                unit: if i < 3 { "m/s²" } else { "rad/s²" },
                phase: Phase::Forces,
                limit: None,
            });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_plainly() {
        assert_eq!(number(f64::NAN), "NaN");
        assert_eq!(number(f64::NEG_INFINITY), "-inf");
        assert_eq!(number(50.0), "50");
        assert_eq!(number(61.23456), "61.2346");
    }

    #[test]
    fn the_bounds_catch_nan_infinity_and_excess_but_not_the_limit_itself() {
        let mut s = VehicleState::default();
        assert!(state_ok(&s, 50.0));
        s.nu[0] = 50.0;
        assert!(state_ok(&s, 50.0), "the bound itself is allowed");
        s.nu[0] = 50.000001;
        assert!(!state_ok(&s, 50.0));
        let c = state_culprit(&s, 50.0, Phase::AfterStep).unwrap();
        assert_eq!(c.quantity, "body velocity u_mps");
        assert_eq!(c.limit, Some(50.0));
        s.nu[0] = 0.0;
        s.nu[5] = f64::NAN;
        assert!(!state_ok(&s, 50.0));
        s.nu[5] = 0.0;
        s.position_ned_m.y = f64::INFINITY;
        let c = state_culprit(&s, 50.0, Phase::AfterStep).unwrap();
        assert_eq!(c.quantity, "position y_m");
    }

    #[test]
    fn the_message_names_time_step_quantity_and_the_last_good_state() {
        let e = Culprit {
            quantity: "body velocity w_mps".into(),
            value: f64::NAN,
            unit: "m/s",
            phase: Phase::AfterStep,
            limit: None,
        }
        .at(1234, 0.01);
        assert_eq!(
            e.to_string(),
            "t = 12.34 s (step 1234): body velocity w_mps = NaN after the step; the run \
             stopped: its last good state is t = 12.33 s (step 1233)"
        );
    }
}
