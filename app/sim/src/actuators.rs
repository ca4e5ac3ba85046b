//! Actuator dynamics: each fin and each propeller or thruster follows its command through
//! saturation, a first-order lag (discretised exactly) and a slew-rate limit; casualties
//! override that (a fin jammed or hard over, a fin with reduced effectiveness, a failed screw).

use crate::dynamics::ActuatorValues;
use crate::vehicle::{ActuatorKind, ActuatorSpec, VehicleModel};

/// Something wrong with an actuator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Casualty {
    /// Stuck at this value (rad or rpm), whatever it is commanded; "hard over" is a jam at the
    /// limit.
    Jammed(f64),
    /// Moves as commanded but produces only this fraction (0..=1) of its force.
    Reduced(f64),
    /// Produces nothing: a failed screw stops, a lost fin has no effect.
    Failed,
}

/// One actuator's state.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    /// Limits and dynamics.
    pub spec: ActuatorSpec,
    /// Commanded value (rad or rpm), as given (before saturation).
    pub command: f64,
    /// Actual value (rad or rpm).
    pub actual: f64,
    /// Casualty, if any.
    pub casualty: Option<Casualty>,
    /// The step the lag factor was computed for, and `exp(−dt/τ)`.
    lag_dt_s: f64,
    lag_factor: f64,
}

impl Actuator {
    /// At zero, commanded zero.
    pub fn new(spec: ActuatorSpec) -> Actuator {
        Actuator {
            spec,
            command: 0.0,
            actual: 0.0,
            casualty: None,
            lag_dt_s: 0.0,
            lag_factor: 0.0,
        }
    }

    /// Takes new limits and dynamics (a recompiled vehicle) keeping the command, the actual
    /// value and any casualty; a new time constant's lag factor is computed at the next step.
    pub fn set_spec(&mut self, spec: ActuatorSpec) {
        if spec.time_constant_s != self.spec.time_constant_s {
            self.lag_dt_s = 0.0;
        }
        self.spec = spec;
    }

    /// Advances the actual value by `dt_s` towards the saturated command.
    pub fn advance(&mut self, dt_s: f64) {
        let limit = self.spec.limit;
        let target = match self.casualty {
            Some(Casualty::Jammed(v)) => {
                // A jam holds the surface where it is stuck, immediately.
                self.actual = v.clamp(-limit, limit);
                return;
            }
            Some(Casualty::Failed) if self.spec.kind == ActuatorKind::Propeller => 0.0,
            _ => self.command.clamp(-limit, limit),
        };
        let lagged = if self.spec.time_constant_s > 0.0 {
            if dt_s != self.lag_dt_s {
                self.lag_dt_s = dt_s;
                self.lag_factor = (-dt_s / self.spec.time_constant_s).exp();
            }
            let gap = (self.actual - target) * self.lag_factor;
            // Snap once the lag has closed to rounding level (no endless subnormal tails).
            if gap.abs() < 1e-12 * limit {
                target
            } else {
                target + gap
            }
        } else {
            target
        };
        let max_step = self.spec.rate_limit * dt_s;
        let step = (lagged - self.actual).clamp(-max_step, max_step);
        self.actual = (self.actual + step).clamp(-limit, limit);
    }

    /// The value the hydrodynamics sees: actual × effectiveness.
    pub fn effective(&self) -> f64 {
        match self.casualty {
            Some(Casualty::Reduced(k)) => self.actual * k,
            Some(Casualty::Failed) => 0.0,
            _ => self.actual,
        }
    }
}

/// All of a vehicle's actuators, fins first then propellers, in the vehicle file's order.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorBank {
    /// The actuators.
    pub actuators: Vec<Actuator>,
    n_fins: usize,
}

impl ActuatorBank {
    /// Every actuator at zero.
    pub fn new(model: &VehicleModel) -> ActuatorBank {
        ActuatorBank {
            actuators: model.actuators.iter().cloned().map(Actuator::new).collect(),
            n_fins: model.fin_count(),
        }
    }

    /// Advances every actuator by `dt_s`.
    pub fn advance(&mut self, dt_s: f64) {
        for a in &mut self.actuators {
            a.advance(dt_s);
        }
    }

    /// The values held over the next physics step.
    pub fn values(&self) -> ActuatorValues {
        let mut v = ActuatorValues::default();
        for (i, a) in self.actuators.iter().enumerate() {
            if i < self.n_fins {
                v.fin_rad[i] = a.effective();
            } else {
                v.rpm[i - self.n_fins] = a.effective();
            }
        }
        v
    }

    /// Sets the command of actuator `index`.
    pub fn command(&mut self, index: usize, value: f64) {
        if let Some(a) = self.actuators.get_mut(index) {
            a.command = value;
        }
    }

    /// Sets the command of every actuator in `indices`.
    pub fn command_all(&mut self, indices: &[usize], value: f64) {
        for &i in indices {
            self.command(i, value);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fin(rate: f64, tau: f64) -> Actuator {
        Actuator::new(ActuatorSpec {
            name: "rudder".into(),
            kind: ActuatorKind::Fin,
            limit: 0.7,
            rate_limit: rate,
            time_constant_s: tau,
        })
    }

    #[test]
    fn saturates_at_limit() {
        let mut a = fin(f64::INFINITY, 0.0);
        a.command = 2.0;
        a.advance(0.01);
        assert_eq!(a.actual, 0.7);
        a.command = -5.0;
        a.advance(0.01);
        assert_eq!(a.actual, -0.7);
    }

    #[test]
    fn rate_limit_bounds_each_step() {
        let mut a = fin(1.4, 0.0);
        a.command = 0.7;
        for k in 1..=50 {
            a.advance(0.01);
            assert!(
                (a.actual - (0.014 * k as f64).min(0.7)).abs() < 1e-12,
                "step {k}: {}",
                a.actual
            );
        }
        assert!((a.actual - 0.7).abs() < 1e-12);
    }

    #[test]
    fn first_order_lag_reaches_63_percent_at_tau() {
        let mut a = fin(f64::INFINITY, 0.1);
        a.command = 0.5;
        for _ in 0..10 {
            a.advance(0.01);
        }
        assert!(
            (a.actual - 0.5 * (1.0 - (-1.0f64).exp())).abs() < 1e-12,
            "{}",
            a.actual
        );
    }

    #[test]
    fn jammed_fin_ignores_commands() {
        let mut a = fin(f64::INFINITY, 0.0);
        a.casualty = Some(Casualty::Jammed(0.3));
        a.command = -0.7;
        a.advance(0.01);
        assert_eq!(a.actual, 0.3);
        assert_eq!(a.effective(), 0.3);
    }

    #[test]
    fn reduced_fin_moves_but_acts_less() {
        let mut a = fin(f64::INFINITY, 0.0);
        a.casualty = Some(Casualty::Reduced(0.25));
        a.command = 0.4;
        a.advance(0.01);
        assert_eq!(a.actual, 0.4);
        assert_eq!(a.effective(), 0.1);
    }

    #[test]
    fn failed_screw_spins_down() {
        let mut a = Actuator::new(ActuatorSpec {
            name: "screw".into(),
            kind: ActuatorKind::Propeller,
            limit: 1500.0,
            rate_limit: 1000.0,
            time_constant_s: 0.0,
        });
        a.actual = 1000.0;
        a.command = 1000.0;
        a.casualty = Some(Casualty::Failed);
        a.advance(0.5);
        assert_eq!(a.actual, 500.0);
        assert_eq!(a.effective(), 0.0);
    }
}
