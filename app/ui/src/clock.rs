//! The session's clock: how many fixed physics steps each displayed frame runs. Wall time ×
//! the time warp decides only that number; the run itself never sees wall time (simulated time
//! is steps × dt), so a scripted session is as deterministic as a headless run.

/// The time warps the `+` and `-` keys step through.
/// The slowest warp (×): what the Recorder's Speed and a script's `Warp` may set below the
/// ladder (a playback at a tenth of real time plays at a tenth).
pub const MIN_WARP: f64 = 0.01;

/// The warp ladder the + and − keys step along (×).
pub const WARPS: [f64; 10] = [0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0];

/// A frame never owes more than this much wall time (s): after a stall (a dragged window, a
/// slow first frame) the session goes on from where it was instead of racing to catch up.
pub const MAX_FRAME_WALL_S: f64 = 0.25;

/// How long the real-time factor is averaged over (s of wall time).
const RATE_WINDOW_S: f64 = 1.0;

/// The clock of a live session.
#[derive(Debug, Clone, PartialEq)]
pub struct Clock {
    /// The physics step (s).
    pub dt_s: f64,
    /// The time warp asked for: simulated seconds per wall second.
    pub warp: f64,
    /// Paused: frames run no steps.
    pub paused: bool,
    /// The most wall time one frame may spend stepping (s); what does not fit is dropped and
    /// the session falls behind the warp (the status line says so).
    pub budget_s: f64,
    /// Whether the last frame could not run all the steps it owed.
    pub lagging: bool,
    /// Simulated time owed to the wall clock, not yet stepped (s).
    owed_s: f64,
    /// Wall and simulated time since the rate was last measured (s).
    window: (f64, f64),
    /// Simulated seconds per wall second over the last window.
    rate: Option<f64>,
}

impl Clock {
    /// A clock for steps of `dt_s` at 1×, running.
    pub fn new(dt_s: f64) -> Clock {
        Clock {
            dt_s,
            warp: 1.0,
            paused: false,
            budget_s: 0.030,
            lagging: false,
            owed_s: 0.0,
            window: (0.0, 0.0),
            rate: None,
        }
    }

    /// The steps a frame `wall_dt_s` after the last one owes (none while paused).
    pub fn owed_steps(&mut self, wall_dt_s: f64) -> u64 {
        if self.paused {
            self.owed_s = 0.0;
            return 0;
        }
        self.owed_s += wall_dt_s.clamp(0.0, MAX_FRAME_WALL_S) * self.warp;
        (self.owed_s / self.dt_s + 1e-9).floor() as u64
    }

    /// Takes note that a frame `wall_dt_s` after the last ran `done` of the `owed` steps.
    /// Steps that did not fit in the frame's budget are dropped, not carried over.
    pub fn stepped(&mut self, wall_dt_s: f64, done: u64, owed: u64) {
        self.lagging = done < owed;
        self.owed_s = if self.lagging {
            0.0
        } else {
            (self.owed_s - done as f64 * self.dt_s).max(0.0)
        };
        self.window.0 += wall_dt_s;
        self.window.1 += done as f64 * self.dt_s;
        if self.window.0 >= RATE_WINDOW_S - 1e-9 {
            self.rate = Some(self.window.1 / self.window.0);
            self.window = (0.0, 0.0);
        }
    }

    /// Simulated seconds per wall second over the last second (the real-time factor), once
    /// a second has passed.
    pub fn real_time_factor(&self) -> Option<f64> {
        self.rate
    }

    /// The next warp up (`up`) or down from the present one.
    pub fn step_warp(&mut self, up: bool) {
        let next = if up {
            WARPS.iter().copied().find(|&w| w > self.warp + 1e-9)
        } else {
            WARPS.iter().rev().copied().find(|&w| w < self.warp - 1e-9)
        };
        if let Some(w) = next {
            self.set_warp(w);
        }
    }

    /// Sets the warp (clamped to [`MIN_WARP`] and the ladder's top).
    pub fn set_warp(&mut self, warp: f64) {
        self.warp = warp.clamp(MIN_WARP, WARPS[WARPS.len() - 1]);
        self.owed_s = 0.0;
        self.window = (0.0, 0.0);
    }

    /// Pauses or resumes.
    pub fn set_paused(&mut self, paused: bool) {
        self.paused = paused;
        self.owed_s = 0.0;
        self.window = (0.0, 0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_owes_wall_time_times_warp_in_whole_steps_and_keeps_the_rest() {
        let mut c = Clock::new(0.01);
        assert_eq!(c.owed_steps(0.025), 2);
        c.stepped(0.025, 2, 2);
        // 0.005 s carried over: the next 0.025 s frame owes 3.
        assert_eq!(c.owed_steps(0.025), 3);
        c.stepped(0.025, 3, 3);
        c.set_warp(10.0);
        assert_eq!(c.owed_steps(0.02), 20);
    }

    #[test]
    fn paused_frames_owe_nothing_and_a_stall_owes_at_most_a_quarter_second() {
        let mut c = Clock::new(0.01);
        c.set_paused(true);
        assert_eq!(c.owed_steps(1.0), 0);
        c.set_paused(false);
        assert_eq!(c.owed_steps(5.0), 25);
    }

    #[test]
    fn steps_that_did_not_fit_are_dropped_and_the_rate_shows_it() {
        let mut c = Clock::new(0.01);
        c.set_warp(100.0);
        for _ in 0..10 {
            let owed = c.owed_steps(0.1);
            assert_eq!(owed, 1000);
            c.stepped(0.1, 300, owed);
            assert!(c.lagging);
        }
        let rtf = c.real_time_factor().expect("a second has passed");
        assert!((rtf - 30.0).abs() < 1e-9, "{rtf}");
    }

    #[test]
    fn a_warp_below_the_ladder_plays_at_that_warp() {
        let mut c = Clock::new(0.01);
        c.set_warp(0.1);
        assert_eq!(c.warp, 0.1);
        // A tenth of real time: a second of wall time owes ten steps of 0.01 s.
        let mut owed = 0;
        for _ in 0..10 {
            let n = c.owed_steps(0.1);
            c.stepped(0.1, n, n);
            owed += n;
        }
        assert_eq!(owed, 10);
        c.set_warp(0.0);
        assert_eq!(
            c.warp, MIN_WARP,
            "0 is a pause, not a warp: the clock stays running"
        );
        c.step_warp(true);
        assert_eq!(c.warp, 0.25, "the + key goes back onto the ladder");
    }

    #[test]
    fn the_warp_ladder_runs_from_a_quarter_to_two_hundred() {
        let mut c = Clock::new(0.01);
        for _ in 0..20 {
            c.step_warp(false);
        }
        assert_eq!(c.warp, 0.25, "the − key stops at the ladder's bottom");
        for _ in 0..20 {
            c.step_warp(true);
        }
        assert_eq!(c.warp, 200.0);
    }
}
