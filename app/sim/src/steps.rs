//! Time on a fixed step: when something timed is due, and a period as a whole number of
//! steps. The schedule, the sensors, the recorder, the missions, the recovery approach and the
//! console's script all use these rules, so a time or a period means the same steps to each.

/// Whether something timed `at_s` is due at the step that starts at `time_s` (steps of
/// `dt_s`): at or before it, within half a step. The schedule, the sensors and the console's
/// script all use this rule, so a time that is a step's [`crate::Simulation::time_s`] falls on
/// that step.
pub fn is_due(at_s: f64, time_s: f64, dt_s: f64) -> bool {
    at_s <= time_s + 0.5 * dt_s
}

/// The index of the first step (starting at `k · dt_s`) at which something timed `at_s` is
/// due ([`is_due`]); 0 for times before the first step.
pub fn due_step(at_s: f64, dt_s: f64) -> u64 {
    // A guess from the division, then moved by the rule itself so rounding cannot misplace it.
    let mut k = (at_s / dt_s - 0.5).ceil().max(0.0) as u64;
    while k > 0 && is_due(at_s, (k - 1) as f64 * dt_s, dt_s) {
        k -= 1;
    }
    while !is_due(at_s, k as f64 * dt_s, dt_s) {
        k += 1;
    }
    k
}

/// A period of `period_s` as a whole number of steps of `dt_s`, at least one: something done
/// every `period_s` acts at each step whose index is a multiple of it.
pub fn period_steps(period_s: f64, dt_s: f64) -> u64 {
    ((period_s / dt_s).round() as u64).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_time_on_a_step_is_due_on_that_step() {
        for k in [0_u64, 1, 7, 100, 12_345] {
            let dt = 0.01;
            assert_eq!(due_step(k as f64 * dt, dt), k);
            assert!(is_due(k as f64 * dt, k as f64 * dt, dt));
        }
        assert_eq!(due_step(-3.0, 0.01), 0);
    }

    #[test]
    fn a_period_is_a_whole_number_of_steps_and_at_least_one() {
        assert_eq!(period_steps(0.1, 0.01), 10);
        assert_eq!(period_steps(0.104, 0.01), 10);
        assert_eq!(period_steps(0.001, 0.01), 1);
        assert_eq!(period_steps(1.0, 0.02), 50);
    }
}
