//! Kanayama's laws as the thesis runs them (Magrino 1991, ch. V and VI): point masses, no dynamics.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::guidance::cross_track::{point_mass_run as cross_track_run, CrossTrackGains};
use dynasim_sim::guidance::spatial::{point_mass_run, Limiter, SpatialTracking};
use dynasim_sim::math::wrap_pi;
use glam::DVec3;
use std::f64::consts::FRAC_PI_4;

/// Distance along the path at which |y| first drops below `tol`.
fn converged_at(run: &[(f64, f64, f64, f64)], tol: f64) -> f64 {
    run.iter()
        .find(|p| p.1.abs() < tol)
        .map(|p| p.0)
        .expect("converges")
}

/// Figs 5-11 and 5-14/5-15: from 1 m off the path, heading along it, spatial tracking
/// converges without crossing the path in a distance proportional to s0, and the peak
/// curvature falls as s0 grows (case I's first command is −2/(s0² + 1)).
///
/// The proportionality, the no-crossing and the peak curvature are the thesis's; the constant
/// 2.6 (distance to |y| < 1 cm over s0) and its ±0.25 band are not: they were read off this
/// program's own output, so they guard against a change in the law, they do not validate it.
#[test]
fn spatial_tracking_converges_in_a_distance_proportional_to_s0() {
    let mut last = (0.0, f64::INFINITY);
    for s0 in [1.0, 2.0, 4.0, 8.0] {
        let mut law = SpatialTracking::new(s0, None, None);
        let run = point_mass_run(&mut law, (0.0, 1.0, 0.0), (0.0, 0.0), 0.0, 2.0, 0.1, 400);
        let x = converged_at(&run, 0.01);
        let peak = run.iter().fold(0.0_f64, |m, p| m.max(p.3.abs()));
        assert!((x / s0 - 2.6).abs() < 0.25, "s0 {s0}: converged at {x} m");
        assert!(
            (peak - 2.0 / (s0 * s0 + 1.0)).abs() < 1e-9,
            "s0 {s0}: peak κ {peak}"
        );
        assert!(
            run.iter().all(|p| p.1 >= -1e-4),
            "s0 {s0}: crossed the path"
        );
        assert!(x > last.0 && peak < last.1);
        last = (x, peak);
    }
}

/// Fig 5-13: convergence from any initial heading.
#[test]
fn spatial_tracking_converges_from_any_initial_heading() {
    for k in 0..8 {
        let psi0 = k as f64 * FRAC_PI_4;
        let mut law = SpatialTracking::new(4.0, None, None);
        let run = point_mass_run(&mut law, (0.0, 1.0, psi0), (0.0, 0.0), 0.0, 2.0, 0.1, 400);
        let (_, y, psi, _) = *run.last().unwrap();
        assert!(
            y.abs() < 1e-3 && wrap_pi(psi).abs() < 1e-3,
            "from {} deg: y {y}, psi {psi}",
            psi0.to_degrees()
        );
    }
}

/// Fig 6-1: with the limiters the commanded curvature ramps to the limit instead of jumping;
/// it never exceeds either limit.
#[test]
fn limiters_bound_curvature_and_its_rate() {
    let lim = Limiter {
        max_per_m: 0.1 / 0.3048,
        max_rate_per_m_s: 2.0 * 0.1 / 0.3048,
    };
    let mut law = SpatialTracking::new(1.0, Some(lim), None);
    let run = point_mass_run(&mut law, (0.0, 1.0, 0.0), (0.0, 0.0), 0.0, 0.6, 0.1, 600);
    let mut prev = 0.0;
    for p in &run {
        assert!(p.3.abs() <= lim.max_per_m + 1e-12);
        assert!((p.3 - prev).abs() <= lim.max_rate_per_m_s * 0.1 + 1e-12);
        prev = p.3;
    }
    // The first command is the rate limit's step, not the unlimited −1.
    assert!(
        (run[0].3 + lim.max_rate_per_m_s * 0.1).abs() < 1e-12,
        "{}",
        run[0].3
    );
    let mut unlimited = SpatialTracking::new(1.0, None, None);
    let free = point_mass_run(
        &mut unlimited,
        (0.0, 1.0, 0.0),
        (0.0, 0.0),
        0.0,
        0.6,
        0.1,
        1,
    );
    assert!((free[0].3 + 1.0).abs() < 1e-12);
}

/// Case II (eqs. 5-44…5-49): from a steep approach the law flattens out onto the path
/// without overshooting it.
#[test]
fn case_two_does_not_overshoot_a_steep_approach() {
    for angle_deg in [30.0, 60.0, 89.0] {
        let mut law = SpatialTracking::new(4.0, None, None);
        // 3 m to starboard of a northbound path, heading towards it at angle_deg.
        let psi0 = -f64::to_radians(angle_deg);
        let run = point_mass_run(&mut law, (0.0, 3.0, psi0), (0.0, 0.0), 0.0, 1.0, 0.1, 600);
        assert!(
            run.iter().all(|p| p.1 > -1e-4),
            "{angle_deg} deg: crossed to {}",
            run.iter().fold(0.0_f64, |m, p| m.min(p.1))
        );
        assert!(run.last().unwrap().1.abs() < 1e-3);
    }
}

/// Figs 5-4/5-5: cross-track guidance from Pc = (0, 1, −1, 0, 0, 0) with App. A's gains
/// converges smoothly. The text holds the reference speed at 0.1 (App. A's code has 0.5): at
/// 0.1 the lateral convergence has no overshoot; at 0.5 it overshoots by under 10 %. The
/// vertical plane converges slowly (App. A's K2 = 5.07 gives it a time constant of about
/// 100 s at 0.5 m/s) and monotonically.
#[test]
fn cross_track_converges_from_the_thesis_start() {
    let g = CrossTrackGains::default();
    let slow = cross_track_run(&g, DVec3::new(0.0, 1.0, -1.0), 0.0, 0.0, 0.1, 0.1, 6000);
    assert!(
        slow.iter().all(|p| p.0.y >= 0.0),
        "no lateral overshoot at the text's 0.1"
    );
    let y_ok = slow.iter().find(|p| p.0.y.abs() < 0.01).unwrap().0.x;
    assert!(
        (20.0..30.0).contains(&y_ok),
        "lateral error below 1 cm at x = {y_ok}"
    );
    let run = cross_track_run(&g, DVec3::new(0.0, 1.0, -1.0), 0.0, 0.0, 0.5, 0.1, 3000);
    let (p, _, _) = run.last().unwrap();
    assert!(
        p.y.abs() < 1e-6 && p.z.abs() < 0.1,
        "after 300 s at 0.5: {p}"
    );
    assert!(run.iter().all(|p| p.0.y > -0.1), "overshoot under 10 %");
    assert!(
        run.windows(2).all(|w| w[1].0.z >= w[0].0.z - 1e-9),
        "the vertical error only shrinks"
    );
}

/// Fig 5-16: from the same start and at the text's reference speed, spatial tracking
/// (s0 = 4) regains the path in well under half the distance cross-track guidance needs.
#[test]
fn spatial_tracking_regains_the_path_sooner_than_cross_track() {
    let g = CrossTrackGains::default();
    let ct = cross_track_run(&g, DVec3::new(0.0, 1.0, -1.0), 0.0, 0.0, 0.1, 0.1, 6000);
    let ct_x = ct.iter().find(|p| p.0.y.abs() < 0.01).unwrap().0.x;
    let mut law = SpatialTracking::new(4.0, None, None);
    let st = point_mass_run(&mut law, (0.0, 1.0, 0.0), (0.0, 0.0), 0.0, 0.1, 0.1, 6000);
    let st_x = converged_at(&st, 0.01);
    assert!(
        st_x < 0.5 * ct_x,
        "spatial {st_x} m vs cross-track {ct_x} m"
    );
}
