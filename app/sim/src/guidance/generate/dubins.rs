//! Dubins paths through the waypoints: each waypoint passed with the bisector heading, the
//! shortest of the six Dubins words between consecutive poses (Shkel & Lumelsky; LaValle
//! §15.3.1).

#[allow(unused_imports)]
use super::*;

/// A Dubins word: three pieces, each with a turn sign (+1 course increasing = starboard,
/// −1 port, 0 straight) and a length normalised by the radius.
#[derive(Debug, Clone, Copy)]
pub(super) struct Word {
    pub(super) turns: [f64; 3],
    pub(super) lengths: [f64; 3],
}

impl Word {
    pub(super) fn total(&self) -> f64 {
        self.lengths.iter().sum()
    }
}

/// `a` mod 2π in [0, 2π), with values within 1e-10 of 2π taken as 0 (so that a zero-length
/// turn does not become a full circle through rounding).
pub(super) fn mod2pi(a: f64) -> f64 {
    let m = a.rem_euclid(TAU);
    if TAU - m < 1e-10 {
        0.0
    } else {
        m
    }
}

/// Headings at the waypoints: the bisector of the two legs; the first and last along their leg.
pub(super) fn waypoint_headings(w: &[DVec3]) -> Vec<f64> {
    let legs: Vec<f64> = w.windows(2).map(|p| leg_course(p[0], p[1])).collect();
    let n = w.len();
    (0..n)
        .map(|i| {
            if i == 0 {
                legs[0]
            } else if i == n - 1 {
                legs[n - 2]
            } else {
                legs[i - 1] + 0.5 * wrap_pi(legs[i] - legs[i - 1])
            }
        })
        .collect()
}

/// The six Dubins words in normalised form (Shkel & Lumelsky; LaValle §15.3.1), for start and
/// end headings `alpha`, `beta` relative to the line joining the poses and distance `d` in
/// radii. The textbook formulas are written in a frame where "L" increases the heading; with x
/// north and y east the same algebra holds for the course, and increasing course is a
/// starboard turn, so the textbook L is our +1 (starboard) and R our −1 (port).
pub(super) fn dubins_words(alpha: f64, beta: f64, d: f64) -> [Option<Word>; 6] {
    let (sa, ca, sb, cb) = (alpha.sin(), alpha.cos(), beta.sin(), beta.cos());
    let c_ab = (alpha - beta).cos();
    let word = |turns: [f64; 3], t: f64, p: f64, q: f64| {
        Some(Word {
            turns,
            lengths: [t, p, q],
        })
    };
    // Textbook LSL: starboard, straight, starboard.
    let p2 = 2.0 + d * d - 2.0 * c_ab + 2.0 * d * (sa - sb);
    let lsl = if p2 >= 0.0 {
        let t1 = (cb - ca).atan2(d + sa - sb);
        word(
            [1.0, 0.0, 1.0],
            mod2pi(t1 - alpha),
            p2.sqrt(),
            mod2pi(beta - t1),
        )
    } else {
        None
    };
    // Textbook RSR: port, straight, port.
    let p2 = 2.0 + d * d - 2.0 * c_ab + 2.0 * d * (sb - sa);
    let rsr = if p2 >= 0.0 {
        let t1 = (ca - cb).atan2(d - sa + sb);
        word(
            [-1.0, 0.0, -1.0],
            mod2pi(alpha - t1),
            p2.sqrt(),
            mod2pi(t1 - beta),
        )
    } else {
        None
    };
    // Textbook LSR: starboard, straight, port.
    let p2 = -2.0 + d * d + 2.0 * c_ab + 2.0 * d * (sa + sb);
    let lsr = if p2 >= 0.0 {
        let p = p2.sqrt();
        let t0 = (-ca - cb).atan2(d + sa + sb) - (-2.0_f64).atan2(p);
        word([1.0, 0.0, -1.0], mod2pi(t0 - alpha), p, mod2pi(t0 - beta))
    } else {
        None
    };
    // Textbook RSL: port, straight, starboard.
    let p2 = -2.0 + d * d + 2.0 * c_ab - 2.0 * d * (sa + sb);
    let rsl = if p2 >= 0.0 {
        let p = p2.sqrt();
        let t0 = (ca + cb).atan2(d - sa - sb) - 2.0_f64.atan2(p);
        word([-1.0, 0.0, 1.0], mod2pi(alpha - t0), p, mod2pi(beta - t0))
    } else {
        None
    };
    // Textbook RLR: port, starboard, port.
    let c = (6.0 - d * d + 2.0 * c_ab + 2.0 * d * (sa - sb)) / 8.0;
    let rlr = if c.abs() <= 1.0 {
        let phi = (ca - cb).atan2(d - sa + sb);
        let p = mod2pi(TAU - c.acos());
        let t = mod2pi(alpha - phi + mod2pi(0.5 * p));
        word(
            [-1.0, 1.0, -1.0],
            t,
            p,
            mod2pi(alpha - beta - t + mod2pi(p)),
        )
    } else {
        None
    };
    // Textbook LRL: starboard, port, starboard.
    let c = (6.0 - d * d + 2.0 * c_ab + 2.0 * d * (sb - sa)) / 8.0;
    let lrl = if c.abs() <= 1.0 {
        let phi = (ca - cb).atan2(d + sa - sb);
        let p = mod2pi(TAU - c.acos());
        let t = mod2pi(-alpha - phi + 0.5 * p);
        word([1.0, -1.0, 1.0], t, p, mod2pi(beta - alpha - t + mod2pi(p)))
    } else {
        None
    };
    [lsl, rsr, lsr, rsl, rlr, lrl]
}

/// The shortest Dubins word from pose `(a, ha)` to pose `(b, hb)` with radius `r`.
pub(super) fn shortest_word(a: DVec3, ha: f64, b: DVec3, hb: f64, r: f64) -> Word {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let d = dx.hypot(dy) / r;
    let theta = mod2pi(dy.atan2(dx));
    let (alpha, beta) = (mod2pi(ha - theta), mod2pi(hb - theta));
    dubins_words(alpha, beta, d)
        .into_iter()
        .flatten()
        .min_by(|x, y| x.total().total_cmp(&y.total()))
        .unwrap_or(Word {
            turns: [0.0; 3],
            lengths: [d, 0.0, 0.0],
        })
}

pub(super) fn dubins_pieces(w: &[DVec3], r: f64) -> Result<Vec<Piece>, GenerateError> {
    require_horizontal_legs(w, "Dubins")?;
    let headings = waypoint_headings(w);
    let mut pieces = Vec::new();
    for i in 0..w.len() - 1 {
        let word = shortest_word(w[i], headings[i], w[i + 1], headings[i + 1], r);
        push_word(&mut pieces, w[i], headings[i], w[i + 1].z, r, &word);
    }
    Ok(pieces)
}

/// Appends the pieces of `word` from pose `(start, course)`, depth running linearly with arc
/// length to `z_end`.
pub(super) fn push_word(
    pieces: &mut Vec<Piece>,
    start: DVec3,
    course: f64,
    z_end: f64,
    r: f64,
    word: &Word,
) {
    let total = word.total() * r;
    let (mut pos, mut course, mut done) = (start, course, 0.0);
    for (turn, len) in word.turns.iter().zip(word.lengths) {
        let length_m = len * r;
        if length_m < MIN_PIECE_M {
            continue;
        }
        done += length_m;
        let spiral = Spiral {
            start: pos,
            course0: course,
            k0: turn / r,
            dk: 0.0,
            length_m,
            z_end: start.z + (z_end - start.z) * (done / total).min(1.0),
        };
        pos = spiral.point(1.0);
        course = spiral.course(length_m);
        pieces.push(Piece::Spiral(spiral));
    }
}

// ---------------------------------------------------------------------------------------------
// Clothoids.
