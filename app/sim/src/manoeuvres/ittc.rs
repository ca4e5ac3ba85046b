//! The ITTC definitions of the turning-circle and zig-zag figures, applied to a track sample
//! by sample (ITTC, *Full Scale Manoeuvring Trials*, Recommended Procedure 7.5-04-02-01; the
//! same definitions MSS's reference runs of Healey & Lienard's NPS AUV use, see
//! `tests/data/mss_npsauv/README.md`). Kept apart from the simulation so that each definition
//! is tested on a track whose figures are known.
//!
//! The heading change is measured from the heading at the moment the rudder is commanded
//! (t = 0), unwrapped through ±180°; distances are of the body origin, along and across the
//! initial heading, from where it was at t = 0.

use crate::math::wrap_pi;

/// One sample of the horizontal track: time, position (NED) and heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    /// Time since the rudder was commanded (s).
    pub t_s: f64,
    /// North (m).
    pub north_m: f64,
    /// East (m).
    pub east_m: f64,
    /// Heading, the Euler yaw (rad).
    pub yaw_rad: f64,
}

/// Where the track first reached a heading change: interpolated linearly between samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reached {
    /// Time (s).
    pub t_s: f64,
    /// Distance along the initial heading from the start (m).
    pub along_m: f64,
    /// Distance across the initial heading from the start, positive to starboard (m).
    pub across_m: f64,
}

/// The turning-circle figures of a track: advance and transfer where the heading has changed by
/// 90°, tactical diameter (the transfer) where it has changed by 180°.
#[derive(Debug, Clone)]
pub struct TurnTracker {
    start: TrackPoint,
    last: TrackPoint,
    heading_change_rad: f64,
    at_90: Option<Reached>,
    at_180: Option<Reached>,
}

impl TurnTracker {
    /// A track starting (t = 0, the rudder commanded) at `start`.
    pub fn new(start: TrackPoint) -> TurnTracker {
        TurnTracker {
            start,
            last: start,
            heading_change_rad: 0.0,
            at_90: None,
            at_180: None,
        }
    }

    /// Adds the next sample.
    pub fn push(&mut self, p: TrackPoint) {
        let before = self.heading_change_rad.abs();
        self.heading_change_rad += wrap_pi(p.yaw_rad - self.last.yaw_rad);
        let after = self.heading_change_rad.abs();
        for (slot, target) in [
            (&mut self.at_90, std::f64::consts::FRAC_PI_2),
            (&mut self.at_180, std::f64::consts::PI),
        ] {
            if slot.is_none() && after >= target {
                let f = if after > before {
                    ((target - before) / (after - before)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                let (a0, c0) = along_across(&self.start, &self.last);
                let (a1, c1) = along_across(&self.start, &p);
                *slot = Some(Reached {
                    t_s: self.last.t_s + f * (p.t_s - self.last.t_s),
                    along_m: a0 + f * (a1 - a0),
                    across_m: c0 + f * (c1 - c0),
                });
            }
        }
        self.last = p;
    }

    /// Heading change since the start (rad), unwrapped; negative for a turn to port.
    pub fn heading_change_rad(&self) -> f64 {
        self.heading_change_rad
    }

    /// Where the heading had changed by 90°.
    pub fn at_90(&self) -> Option<Reached> {
        self.at_90
    }

    /// Where the heading had changed by 180°.
    pub fn at_180(&self) -> Option<Reached> {
        self.at_180
    }

    /// Advance: distance along the initial heading at 90° of heading change (m).
    pub fn advance_m(&self) -> Option<f64> {
        self.at_90.map(|r| r.along_m)
    }

    /// Transfer: distance across the initial heading at 90° of heading change (m, unsigned).
    pub fn transfer_m(&self) -> Option<f64> {
        self.at_90.map(|r| r.across_m.abs())
    }

    /// Tactical diameter: the transfer at 180° of heading change (m, unsigned).
    pub fn tactical_diameter_m(&self) -> Option<f64> {
        self.at_180.map(|r| r.across_m.abs())
    }
}

/// `p` from `start` along and across (to starboard of) the initial heading.
fn along_across(start: &TrackPoint, p: &TrackPoint) -> (f64, f64) {
    let (dn, de) = (p.north_m - start.north_m, p.east_m - start.east_m);
    let (s, c) = start.yaw_rad.sin_cos();
    (dn * c + de * s, -dn * s + de * c)
}

/// The rudder logic and overshoots of a zig-zag manoeuvre (ITTC's δ/ψ zig-zag, e.g. 20/20):
/// the rudder starts at +δ (Fossen's sign: a turn to port, the heading decreasing); when the
/// heading change passes −ψ the rudder reverses to −δ, when it then passes +ψ it reverses to
/// +δ, and so on. The overshoot of a reversal is how far the heading goes on beyond ±ψ after
/// it, known once the heading is back inside ±ψ.
#[derive(Debug, Clone)]
pub struct ZigZagLogic {
    switch_rad: f64,
    rudder_sign: f64,
    reversal_times_s: Vec<f64>,
    overshoots_rad: Vec<f64>,
    /// The side (−1 or +1) of the last reversal and the largest excursion beyond it so far,
    /// until its overshoot is known.
    pending: Option<(f64, f64)>,
}

impl ZigZagLogic {
    /// A zig-zag that reverses the rudder at heading changes of ±`switch_rad`.
    pub fn new(switch_rad: f64) -> ZigZagLogic {
        ZigZagLogic {
            switch_rad,
            rudder_sign: 1.0,
            reversal_times_s: Vec::new(),
            overshoots_rad: Vec::new(),
            pending: None,
        }
    }

    /// The rudder's sign now: +1 for +δ, −1 for −δ.
    pub fn rudder_sign(&self) -> f64 {
        self.rudder_sign
    }

    /// Takes the heading change at `t_s` (rad, from the start heading); returns the new rudder
    /// sign when the rudder must reverse.
    pub fn update(&mut self, t_s: f64, heading_change_rad: f64) -> Option<f64> {
        if let Some((side, extreme)) = self.pending {
            let excursion = side * heading_change_rad;
            if excursion < self.switch_rad {
                self.overshoots_rad.push(extreme - self.switch_rad);
                self.pending = None;
            } else {
                self.pending = Some((side, extreme.max(excursion)));
            }
        }
        // Positive rudder drives the heading negative.
        let side = -self.rudder_sign;
        if side * heading_change_rad >= self.switch_rad {
            self.rudder_sign = -self.rudder_sign;
            self.reversal_times_s.push(t_s);
            self.pending = Some((side, side * heading_change_rad));
            return Some(self.rudder_sign);
        }
        None
    }

    /// Times of the rudder reversals (s).
    pub fn reversal_times_s(&self) -> &[f64] {
        &self.reversal_times_s
    }

    /// The overshoots known so far (rad), the first reversal's first.
    pub fn overshoots_rad(&self) -> &[f64] {
        &self.overshoots_rad
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI, TAU};

    /// A circle of radius R entered at t = 0 heading `yaw0`: at 90° of heading change the
    /// advance and the transfer are both R, at 180° the tactical diameter is 2R.
    #[test]
    fn turning_figures_of_a_circle_from_any_start() {
        let r = 12.5;
        for (yaw0, turn) in [(0.0, -1.0), (0.7, 1.0), (3.0, -1.0)] {
            let (n0, e0) = (100.0, -40.0);
            let at = |t: f64| {
                // Heading yaw0 + turn·t (rad/s) on a circle through (n0, e0).
                let yaw = yaw0 + turn * t;
                let (cx, cy) = (n0 - turn * r * yaw0.sin(), e0 + turn * r * yaw0.cos());
                TrackPoint {
                    t_s: t,
                    north_m: cx + turn * r * yaw.sin(),
                    east_m: cy - turn * r * yaw.cos(),
                    yaw_rad: wrap_pi(yaw),
                }
            };
            let mut tr = TurnTracker::new(at(0.0));
            let dt = 0.013;
            let mut t = 0.0;
            while t < TAU {
                t += dt;
                tr.push(at(t));
            }
            // Linear interpolation on a chord of 0.013 rad: errors of order R·dt²/8.
            let tol = r * dt * dt;
            assert!((tr.advance_m().unwrap() - r).abs() < tol, "{yaw0}");
            assert!((tr.transfer_m().unwrap() - r).abs() < tol, "{yaw0}");
            assert!((tr.tactical_diameter_m().unwrap() - 2.0 * r).abs() < tol);
            assert!((tr.at_90().unwrap().t_s - FRAC_PI_2).abs() < 1e-9);
            assert!((tr.at_180().unwrap().t_s - PI).abs() < 1e-9);
            assert_eq!(
                tr.at_90().unwrap().across_m.signum(),
                turn,
                "side of the turn"
            );
            assert!(
                (tr.heading_change_rad() - turn * t).abs() < 1e-9,
                "unwrapped"
            );
        }
    }

    #[test]
    fn a_turn_that_stops_short_has_no_tactical_diameter() {
        let mut tr = TurnTracker::new(TrackPoint {
            t_s: 0.0,
            north_m: 0.0,
            east_m: 0.0,
            yaw_rad: 0.0,
        });
        for k in 1..=100 {
            let yaw = -2.0 * (k as f64 / 100.0); // 115°, to port
            tr.push(TrackPoint {
                t_s: k as f64,
                north_m: k as f64,
                east_m: 0.0,
                yaw_rad: yaw,
            });
        }
        assert!(tr.advance_m().is_some());
        assert_eq!(tr.tactical_diameter_m(), None);
        // 90° reached between samples 78 (−1.56 rad) and 79 (−1.58 rad).
        let t90 = tr.at_90().unwrap().t_s;
        assert!((t90 - 100.0 * FRAC_PI_2 / 2.0).abs() < 1e-9, "{t90}");
        assert!((tr.advance_m().unwrap() - t90).abs() < 1e-9);
    }

    /// A heading history with known peaks: −25°, +27°, −23°, +20.5°; switch at ±20°.
    #[test]
    fn zigzag_reverses_at_the_switch_heading_and_measures_each_overshoot() {
        let peaks = [0.0, -25.0, 27.0, -23.0, 20.5, 0.0];
        let mut history = Vec::new();
        for w in peaks.windows(2) {
            for k in 0..1000 {
                history.push(w[0] + (w[1] - w[0]) * k as f64 / 1000.0);
            }
        }
        let mut z = ZigZagLogic::new(20f64.to_radians());
        let mut reversals = Vec::new();
        for (i, h) in history.iter().enumerate() {
            let t = i as f64 * 0.01;
            if let Some(sign) = z.update(t, h.to_radians()) {
                reversals.push((sign, h.round()));
            }
        }
        assert_eq!(
            reversals,
            [(-1.0, -20.0), (1.0, 20.0), (-1.0, -20.0), (1.0, 20.0)]
        );
        let over: Vec<f64> = z.overshoots_rad().iter().map(|o| o.to_degrees()).collect();
        let expect = [5.0, 7.0, 3.0, 0.5];
        assert_eq!(over.len(), expect.len());
        for (o, e) in over.iter().zip(expect) {
            assert!((o - e).abs() < 1e-9, "{over:?}");
        }
        // First reversal at the step reaching −20°: 800 steps into the first ramp (one step of
        // slack for the rounding of −25 · 0.8).
        assert!((z.reversal_times_s()[0] - 8.0).abs() <= 0.011);
    }

    #[test]
    fn zigzag_without_reaching_the_switch_heading_never_reverses() {
        let mut z = ZigZagLogic::new(20f64.to_radians());
        for i in 0..1000 {
            assert_eq!(z.update(i as f64, -(19.9f64).to_radians()), None);
        }
        assert!(z.overshoots_rad().is_empty());
        assert_eq!(z.rudder_sign(), 1.0);
    }
}
