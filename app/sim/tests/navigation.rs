//! Navigation: the filter is consistent (its errors as large as its covariance says, its
//! innovations as large as their predicted covariance), dead reckoning drifts as the sensor
//! figures predict, a late fix is put where it was measured, and a mission flown on the
//! estimate differs from the truth by the navigation error. Each run is a `ScenarioRun` in open
//! water (no world), the DVL locked on a floor 30 m down where a test says so.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::navigation::eskf::idx;
use dynasim_sim::scenario_run::ScenarioRun;
use dynasim_sim::Scenario;
use nalgebra::SMatrix;
use std::path::Path;

/// A REMUS 100 at 10 m flying a 200 m × 100 m box at 1.5 m/s, with `navigation` (the TOML of
/// `[navigation]`'s tables) and `seed`.
fn scenario(navigation: &str, seed: u64, duration_s: f64) -> Scenario {
    let text = format!(
        "vehicle = \"remus100\"\nduration_s = {duration_s}\ndt_s = 0.02\nseed = {seed}\n\
         [initial]\nz_m = 10.0\nu_mps = 1.5\nrpm = 1500.0\n\
         [mission]\nkind = \"waypoints\"\nlaw = \"los\"\nspeed_mps = 1.5\nlookahead_m = 10.0\n\
         [[mission.waypoints]]\nx_m = 0.0\ny_m = 0.0\nz_m = 10.0\n\
         [[mission.waypoints]]\nx_m = 200.0\ny_m = 0.0\nz_m = 10.0\n\
         [[mission.waypoints]]\nx_m = 200.0\ny_m = 100.0\nz_m = 10.0\n\
         [[mission.waypoints]]\nx_m = 0.0\ny_m = 100.0\nz_m = 10.0\n\
         [[mission.waypoints]]\nx_m = 0.0\ny_m = 0.0\nz_m = 10.0\n\
         {navigation}"
    );
    Scenario::from_toml(Path::new("nav.toml"), &text).unwrap()
}

const SUITE: &str = "[navigation.imu]\n[navigation.dvl]\n[navigation.usbl]\nrefresh_s = 1.0\n\
                     transceiver_ned_m = [100.0, 50.0, 0.0]\n[navigation.depth]\n\
                     [navigation.compass]\n";

/// Steps `run` to its end (the DVL over a floor 30 m below when `floor`), calling `look`
/// after every step.
fn fly(run: &mut ScenarioRun, floor: bool, mut look: impl FnMut(&ScenarioRun)) {
    while !run.finished() {
        if floor {
            run.bottom_altitude_m = Some(30.0);
        }
        run.step().unwrap();
        run.navigate();
        look(run);
    }
}

/// The normalised estimation error squared of position, velocity and attitude (9 degrees of
/// freedom) against the truth.
fn nees(run: &ScenarioRun) -> f64 {
    let n = run.navigation.as_ref().unwrap();
    let s = &run.sim.state;
    let v = s.world_from_body * glam::DVec3::new(s.nu[0], s.nu[1], s.nu[2]);
    let e = n
        .filter
        .error_against(s.position_ned_m, v, s.world_from_body, n.true_errors());
    let e9 = e.fixed_rows::<9>(0).into_owned();
    let p9: SMatrix<f64, 9, 9> = n.filter.cov.fixed_view::<9, 9>(0, 0).into_owned();
    (e9.transpose() * p9.try_inverse().unwrap() * e9)[(0, 0)]
}

/// The 2.5 % and 97.5 % points of the chi-square distribution with `k` degrees of freedom
/// (Wilson–Hilferty; within a fraction of a percent for k ≥ 30).
fn chi2_bounds(k: f64) -> (f64, f64) {
    let z = 1.959_964;
    let a = 2.0 / (9.0 * k);
    let q = |z: f64| k * (1.0 - a + z * a.sqrt()).powi(3);
    (q(-z), q(z))
}

/// Over 50 seeded runs (IMU, bottom-tracking DVL, USBL every second, depth, compass), the
/// average NEES at each of 12 times lies within its 95 % chi-square bounds at all but one of
/// them, and the average NIS of the USBL and of the DVL within theirs: the filter's
/// covariance says how wrong it is.
#[test]
fn the_filter_is_consistent_over_fifty_seeded_runs() {
    const RUNS: usize = 50;
    const TIMES: usize = 12;
    let mut nees_at = [0.0; TIMES];
    let (mut usbl_nis, mut usbl_n, mut dvl_nis, mut dvl_n) = (0.0, 0usize, 0.0, 0usize);
    for seed in 0..RUNS as u64 {
        let mut run = ScenarioRun::new(&scenario(SUITE, seed, 240.0));
        let mut last_usbl = None;
        let mut last_dvl = None;
        fly(&mut run, true, |r| {
            let step = r.sim.step_index();
            if step % 1000 == 0 && step > 0 {
                nees_at[(step / 1000 - 1) as usize] += nees(r) / RUNS as f64;
            }
            let inn = r.navigation.as_ref().unwrap().innovations;
            if inn.usbl != last_usbl {
                usbl_nis += inn.usbl.unwrap().1;
                usbl_n += 1;
                last_usbl = inn.usbl;
            }
            if inn.dvl != last_dvl {
                dvl_nis += inn.dvl.unwrap().1;
                dvl_n += 1;
                last_dvl = inn.dvl;
            }
        });
    }
    let (lo, hi) = chi2_bounds(9.0 * RUNS as f64);
    let (lo, hi) = (lo / RUNS as f64, hi / RUNS as f64);
    let outside = nees_at.iter().filter(|&&a| !(lo..=hi).contains(&a)).count();
    eprintln!("average NEES at 20 s … 240 s: {nees_at:.2?} (95 % bounds {lo:.2}–{hi:.2})");
    assert!(
        outside <= 1,
        "{outside} of {TIMES} outside {lo:.2}–{hi:.2}: {nees_at:.2?}"
    );
    for (name, sum, n) in [("USBL", usbl_nis, usbl_n), ("DVL", dvl_nis, dvl_n)] {
        let (lo, hi) = chi2_bounds(3.0 * n as f64);
        let (lo, hi) = (lo / n as f64, hi / n as f64);
        let mean = sum / n as f64;
        eprintln!("{name}: average NIS {mean:.3} over {n} updates (95 % bounds {lo:.3}–{hi:.3})");
        assert!(
            (lo..=hi).contains(&mean),
            "{name}: {mean} outside {lo}–{hi}"
        );
    }
}

/// Dead reckoning on the IMU and a bottom-tracking DVL alone (no fixes, no compass) drifts, at
/// the rate the figures predict: over 600 s (about 900 m) the horizontal error stays within
/// the bound of the heading drifting at the gyro bias (2 °/h) plus the DVL's scale error
/// (0.2 %) over the distance, and the filter's own 3σ covers it.
#[test]
fn dead_reckoning_drifts_as_the_sensor_figures_predict() {
    let dr = "[navigation.imu]\n[navigation.dvl]\n[navigation.initial]\nposition_m = 0.1\n\
              attitude_deg = 0.05\n";
    let mut worst_ratio: f64 = 0.0;
    let mut errors = Vec::new();
    for seed in 0..8 {
        let mut run = ScenarioRun::new(&scenario(dr, seed, 600.0));
        let mut distance_m = 0.0;
        let mut last = run.sim.state.position_ned_m;
        fly(&mut run, true, |r| {
            let p = r.sim.state.position_ned_m;
            distance_m += (p - last).length();
            last = p;
        });
        let n = run.navigation.as_ref().unwrap();
        let d = run.sim.state.position_ned_m - n.filter.position_ned_m;
        let horizontal = d.x.hypot(d.y);
        // Heading error from 3σ of the gyro bias over the run, and 3σ of the DVL's scale,
        // each over the distance; the initial errors on top.
        let heading_rad =
            3.0 * (2.0_f64.to_radians() / 3600.0) * 600.0 + 3.0 * 0.05_f64.to_radians();
        let bound = distance_m * (heading_rad + 3.0 * 0.002) + 3.0 * 0.1;
        let three_sigma = 3.0 * n.filter.sigma(idx::P).hypot(n.filter.sigma(idx::P + 1));
        eprintln!(
            "seed {seed}: {distance_m:.0} m flown, horizontal error {horizontal:.2} m \
             (bound {bound:.2} m, filter 3σ {three_sigma:.2} m)"
        );
        assert!(
            horizontal < bound,
            "{horizontal} m past the bound {bound} m"
        );
        worst_ratio = worst_ratio.max(horizontal / three_sigma);
        errors.push(horizontal);
    }
    // It drifts: not the truth in disguise.
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    assert!(mean > 0.05, "a mean error of {mean} m: no drift at all?");
    assert!(
        worst_ratio < 1.5,
        "the filter's 3σ understates the drift ({worst_ratio})"
    );
}

/// USBL fixes from 320 m or more arrive 0.64 s late or more (three travel times of sound). Put
/// where they were measured (the history replayed), they give the estimate the error that
/// fixes from within 112 m give; taken as if new, a worse one (the vehicle has moved a metre
/// since).
#[test]
fn a_late_fix_put_where_it_was_measured_is_as_good_as_a_prompt_one() {
    let usbl = |transceiver: &str, compensate: bool| {
        format!(
            "[navigation.imu]\n[navigation.dvl]\n[navigation.usbl]\nrefresh_s = 1.0\n\
             range_fraction = 0.0\nmin_error_m = 0.3\ntransceiver_ned_m = {transceiver}\n\
             compensate_latency = {compensate}\n[navigation.depth]\n[navigation.compass]\n"
        )
    };
    let rms = |nav: &str| {
        let (mut sum, mut n) = (0.0, 0);
        for seed in 0..10 {
            let mut run = ScenarioRun::new(&scenario(nav, seed, 180.0));
            fly(&mut run, false, |r| {
                if r.sim.time_s() > 20.0 {
                    let d = r.sim.state.position_ned_m
                        - r.navigation.as_ref().unwrap().filter.position_ned_m;
                    sum += d.x * d.x + d.y * d.y;
                    n += 1;
                }
            });
        }
        (sum / n as f64).sqrt()
    };
    // The box spans 0–200 m by 0–100 m at 10 m depth. Far: a transceiver 320 m or more
    // off the box, its fixes 0.64 s late or more. Near: one at the box's centre at the
    // vehicle's depth, within 112 m (0.22 s). The fixes' error is the same 0.3 m for both.
    let far = rms(&usbl("[100.0, 370.0, 0.0]", true));
    let far_naive = rms(&usbl("[100.0, 370.0, 0.0]", false));
    let near = rms(&usbl("[100.0, 50.0, 10.0]", true));
    eprintln!("horizontal RMS error: late and put in place {far:.3} m, late and taken as new {far_naive:.3} m, prompt {near:.3} m");
    assert!(
        far_naive > 1.5 * far,
        "compensation gains little: {far_naive} vs {far}"
    );
    assert!(
        (far / near - 1.0).abs() < 0.25,
        "late {far} vs prompt {near}"
    );
}

/// A mission flown on the estimate: the guidance's cross-track error (on the estimate) and the
/// true one (the truth against the same leg) differ by no more than the navigation error, at
/// every step; and the true track is as good as the run on the truth's, give or take that
/// error.
#[test]
fn a_mission_on_the_estimate_differs_from_the_truth_by_the_navigation_error() {
    let straight = |nav: &str| {
        let text = format!(
            "vehicle = \"remus100\"\nduration_s = 240.0\ndt_s = 0.02\nseed = 5\n\
             [initial]\nz_m = 10.0\nu_mps = 1.5\nrpm = 1500.0\n\
             [mission]\nkind = \"waypoints\"\nlaw = \"los\"\nspeed_mps = 1.5\nlookahead_m = 10.0\n\
             [[mission.waypoints]]\nx_m = 0.0\ny_m = 0.0\nz_m = 10.0\n\
             [[mission.waypoints]]\nx_m = 1000.0\ny_m = 0.0\nz_m = 10.0\n{nav}"
        );
        Scenario::from_toml(Path::new("straight.toml"), &text).unwrap()
    };
    let mut on_estimate = ScenarioRun::new(&straight(SUITE));
    let (mut worst_gap, mut true_sq, mut nav_sq, mut n) = (0.0_f64, 0.0, 0.0, 0);
    // Guidance's last errors were worked out at the step's start, from the estimate then: the
    // truth and the estimate of the look before.
    let mut before: Option<(glam::DVec3, glam::DVec3)> = None;
    fly(&mut on_estimate, true, |r| {
        let now = (
            r.sim.state.position_ned_m,
            r.navigation.as_ref().unwrap().filter.position_ned_m,
        );
        let Some((truth, est)) = before.replace(now) else {
            return;
        };
        let Some(m) = r.mission.as_ref() else {
            return;
        };
        // Only where guidance has just run (every few steps), from the estimate of `before`.
        let fresh = (r.sim.step_index() - 1) % m.guidance_every_steps() == 0;
        let Some(g) = m.last.filter(|_| fresh) else {
            return;
        };
        if r.sim.time_s() < 30.0 {
            return;
        }
        // The leg runs along north at east = 0: the true cross-track error is the true east.
        let true_cross = truth.y;
        let gap = (true_cross.abs() - g.errors.cross_m.abs()).abs();
        let nav_err = (truth.y - est.y).abs();
        worst_gap = worst_gap.max(gap - nav_err);
        true_sq += true_cross * true_cross;
        nav_sq += nav_err * nav_err;
        n += 1;
    });
    assert!(n > 1000);
    assert!(worst_gap < 0.02, "the estimate's cross-track error and the truth's differ by {worst_gap} m more than the navigation error");
    let mut on_truth = ScenarioRun::new(&straight(""));
    let mut truth_sq = 0.0;
    let mut m = 0;
    fly(&mut on_truth, true, |r| {
        if r.sim.time_s() >= 30.0 {
            truth_sq += r.sim.state.position_ned_m.y.powi(2);
            m += 1;
        }
    });
    let (rms_est, rms_truth, rms_nav) = (
        (true_sq / n as f64).sqrt(),
        (truth_sq / m as f64).sqrt(),
        (nav_sq / n as f64).sqrt(),
    );
    eprintln!("true cross-track RMS: on the estimate {rms_est:.3} m, on the truth {rms_truth:.3} m; navigation error RMS {rms_nav:.3} m");
    assert!(
        rms_est <= rms_truth + 2.0 * rms_nav + 0.01,
        "{rms_est} vs {rms_truth} + 2 × {rms_nav}"
    );
    assert!(
        rms_est > rms_truth,
        "flying on the estimate costs something"
    );
}

/// A vertical gyro (Magrino 1991's navigator has one) holds the estimate's roll and pitch: over
/// 300 s of the box on the IMU and a DVL, its tilt error stays within a few tenths of a degree,
/// with a NIS averaging its two degrees of freedom, where without it the gyro biases tilt the
/// estimate further (2 °/h for 300 s).
#[test]
fn a_vertical_gyro_holds_roll_and_pitch() {
    let tilt_error = |nav: &str, seed: u64| {
        let mut run = ScenarioRun::new(&scenario(nav, seed, 300.0));
        let (mut worst, mut nis, mut n, mut last) = (0.0_f64, 0.0, 0usize, None);
        fly(&mut run, true, |r| {
            let est = r.navigation.as_ref().unwrap();
            let (er, ep, _) = est.filter.euler_rad();
            let (tr, tp, _) = r.sim.euler_rad();
            worst = worst.max((er - tr).abs().max((ep - tp).abs()));
            if est.innovations.tilt != last {
                last = est.innovations.tilt;
                nis += last.unwrap().1;
                n += 1;
            }
        });
        (
            worst.to_degrees(),
            if n > 0 { nis / n as f64 } else { f64::NAN },
        )
    };
    let with = "[navigation.imu]\n[navigation.dvl]\n[navigation.vertical_gyro]\nrate_hz = 1.0\n\
                noise_deg = 0.1\n[navigation.initial]\nattitude_deg = 0.5\n";
    let without = "[navigation.imu]\n[navigation.dvl]\n[navigation.initial]\nattitude_deg = 0.5\n";
    let (mut nis_sum, mut worst_with, mut worst_without) = (0.0, 0.0_f64, 0.0_f64);
    for seed in 0..6 {
        let (w, nis) = tilt_error(with, seed);
        let (wo, _) = tilt_error(without, seed);
        eprintln!("seed {seed}: worst tilt error {w:.3}° with the vertical gyro, {wo:.3}° without; NIS {nis:.2}");
        nis_sum += nis;
        // From the first readings on: the 0.5° start error is corrected within seconds.
        worst_with = worst_with.max(w);
        worst_without = worst_without.max(wo);
    }
    let nis = nis_sum / 6.0;
    assert!(
        (1.6..=2.4).contains(&nis),
        "average NIS {nis} for 2 degrees of freedom"
    );
    assert!(
        worst_without > worst_with,
        "{worst_without} vs {worst_with}"
    );
    assert!(
        worst_with < 0.5,
        "tilt error {worst_with}° with the vertical gyro"
    );
}
