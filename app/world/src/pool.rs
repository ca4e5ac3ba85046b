//! The NPS pool (Magrino 1991 §III.C.2.a), analytic: 35.84 m × 18.40 m, 1.07 m to 2.29 m
//! deep, half of the floor flat at the full depth and half a slope up to the shallow end.
//!
//! Frame (the thesis's, and dynasim's pool frame): origin at the near left corner at the
//! surface; x along the near (short, 18.40 m) wall, y along the left (long, 35.84 m) wall, used
//! as NED north and east; depth positive down. The thesis does not say where the slope lies:
//! here the deep flat half is the near half (y from 0 to 17.92 m) and the floor rises from
//! 2.29 m at y = 17.92 m to 1.07 m at the far wall (y = 35.84 m).

use dynasim_sim::mission::{POOL_LENGTH_M, POOL_SHALLOW_M, POOL_WIDTH_M};

/// Deepest pool depth (m).
pub const POOL_DEEP_M: f64 = 2.29;

/// The pool.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pool;

impl Pool {
    /// Whether a horizontal position (pool frame) is inside the walls.
    pub fn contains(&self, x_m: f64, y_m: f64) -> bool {
        (0.0..=POOL_WIDTH_M).contains(&x_m) && (0.0..=POOL_LENGTH_M).contains(&y_m)
    }

    /// Depth of the floor below the surface at a horizontal position (m); outside the walls,
    /// the depth at the nearest point inside.
    pub fn floor_depth_m(&self, _x_m: f64, y_m: f64) -> f64 {
        let half = 0.5 * POOL_LENGTH_M;
        let y = y_m.clamp(0.0, POOL_LENGTH_M);
        if y <= half {
            POOL_DEEP_M
        } else {
            POOL_DEEP_M + (POOL_SHALLOW_M - POOL_DEEP_M) * (y - half) / half
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pool_depths_at_known_points() {
        let p = Pool;
        assert_eq!(p.floor_depth_m(9.2, 0.0), 2.29);
        assert_eq!(p.floor_depth_m(3.0, 17.92), 2.29);
        assert!((p.floor_depth_m(9.2, 35.84) - 1.07).abs() < 1e-12);
        assert!(
            (p.floor_depth_m(9.2, 26.88) - 1.68).abs() < 1e-12,
            "half way up the slope"
        );
        assert!(p.contains(18.4, 35.84) && !p.contains(18.5, 1.0) && !p.contains(1.0, -0.1));
    }
}
