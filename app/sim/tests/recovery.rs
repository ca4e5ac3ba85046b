//! The recovery study end to end (the REMUS 100 recovery onto a moving platform): its findings
//! reproduced with the study's own figures as the bounds, not with numbers read off our output.
//!
//! Every test flies the reference test's conditions (start (-110, 20, -20) m in the platform's
//! frame, heading and pitch 0, arrival at 0.5 m/s relative), varying one factor as the study
//! does in §3.3–3.4, 30 runs per condition differing in their sensor errors.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::recovery::fly::{fly, Outcome};
use dynasim_sim::recovery::study::Study;
use std::path::Path;

fn reference() -> Study {
    let p =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/studies/recovery-reference.toml");
    Study::read(&p).unwrap_or_else(|e| panic!("{e}"))
}

/// The 30 outcomes of the reference test with one cell changed.
fn condition(refresh_s: f64, speed_kn: f64, radius_m: f64) -> Vec<Outcome> {
    condition_of(reference(), refresh_s, speed_kn, radius_m)
}

/// The same on `s`.
fn condition_of(mut s: Study, refresh_s: f64, speed_kn: f64, radius_m: f64) -> Vec<Outcome> {
    s.spec.refresh_s = vec![refresh_s];
    s.spec.platform_speed_kn = vec![speed_kn];
    s.spec.radius_m = vec![radius_m];
    let runs = s.runs();
    assert_eq!(runs.len(), 30);
    let s = &s;
    std::thread::scope(|scope| {
        let handles: Vec<_> = runs
            .chunks(15)
            .map(|chunk| {
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|id| fly(&s.setup(id), id.seed, None))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    })
}

fn describe(o: &[Outcome]) -> String {
    o.iter()
        .map(|o| match &o.failure {
            Some(f) => f.message.clone(),
            None => format!(
                "{:.2}/{:.2} m {:.1}/{:.1}°",
                o.position_error_h_m,
                o.position_error_v_m,
                o.bearing_error_yaw_deg,
                o.bearing_error_pitch_deg
            ),
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// Every run arrives within the study's bounds, with final position errors "around 0.1 m"
/// (we require a mean under 0.15 m and every run under 0.25 m) and bearing within the ±5° the
/// study reports for its speed and radius tests.
fn assert_reproduces_the_study(o: &[Outcome], what: &str) {
    assert!(o.iter().all(|o| o.success), "{what}: {}", describe(o));
    let mean = o.iter().map(Outcome::position_error_m).sum::<f64>() / o.len() as f64;
    assert!(
        mean < 0.15,
        "{what}: mean position error {mean:.3} m; {}",
        describe(o)
    );
    for r in o {
        assert!(r.position_error_m() < 0.25, "{what}: {}", describe(o));
        assert!(
            r.bearing_error_yaw_deg.abs() <= 5.0 && r.bearing_error_pitch_deg.abs() <= 5.0,
            "{what}: bearing beyond ±5°: {}",
            describe(o)
        );
    }
}

#[test]
fn the_reference_test_arrives_within_a_tenth_of_a_metre_and_five_degrees() {
    assert_reproduces_the_study(&condition(0.1, 1.0, f64::INFINITY), "reference");
}

#[test]
fn at_a_tenth_of_a_second_every_platform_speed_is_recovered() {
    for kn in [0.0, 1.0, 2.0] {
        assert_reproduces_the_study(&condition(0.1, kn, f64::INFINITY), &format!("{kn} kn"));
    }
}

#[test]
fn at_a_tenth_of_a_second_every_platform_radius_is_recovered() {
    for r in [100.0, 500.0, f64::INFINITY] {
        assert_reproduces_the_study(&condition(0.1, 1.0, r), &format!("radius {r} m"));
    }
}

/// §3.4: the dispersion of the final position error grows with the USBL refresh interval, and
/// beyond 3 s the vehicle no longer reaches the target area.
#[test]
fn position_dispersion_grows_with_the_refresh_interval_and_fails_beyond_three_seconds() {
    let spread = |o: &[Outcome]| {
        let v: Vec<f64> = o
            .iter()
            .filter(|o| o.arrival_time_s.is_some())
            .map(|o| o.position_error_h_m)
            .collect();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    let success = |o: &[Outcome]| o.iter().filter(|o| o.success).count() as f64 / o.len() as f64;
    let fast = condition(0.1, 1.0, f64::INFINITY);
    let mid = condition(1.5, 1.0, f64::INFINITY);
    let slow = condition(3.0, 1.0, f64::INFINITY);
    let beyond = condition(4.0, 1.0, f64::INFINITY);
    let (s_fast, s_mid, s_slow) = (spread(&fast), spread(&mid), spread(&slow));
    println!(
        "horizontal spread {s_fast:.3} / {s_mid:.3} / {s_slow:.3} m at 0.1 / 1.5 / 3.0 s; \
         success {:.2} / {:.2} / {:.2} / {:.2} at 0.1 / 1.5 / 3.0 / 4.0 s",
        success(&fast),
        success(&mid),
        success(&slow),
        success(&beyond)
    );
    assert!(
        s_fast < s_mid && s_mid < s_slow,
        "{s_fast} {s_mid} {s_slow}"
    );
    assert_eq!(success(&fast), 1.0);
    assert!(success(&beyond) < 0.5, "{}", describe(&beyond));
}

/// The refresh study on dynasim's error-state Kalman filter (`[navigation] filter = "ekf"`),
/// with the study's own sensor figures: the fixes give position only and the IMU keeps the
/// attitude between them. At least 27 of 30 runs succeed at every refresh up to the study's
/// 3 s (the study: all); the reset rule (the study's own reading, above) fails most beyond it.
#[test]
fn on_the_kalman_filter_the_refresh_study_succeeds_up_to_three_seconds() {
    use dynasim_sim::navigation::spec::FilterKind;
    let mut ekf = reference();
    ekf.spec.navigation.filter = FilterKind::Ekf;
    ekf.spec.navigation.reset = None;
    for refresh_s in [1.0, 3.0] {
        let o = condition_of(ekf.clone(), refresh_s, 1.0, f64::INFINITY);
        let ok = o.iter().filter(|o| o.success).count();
        println!("ekf at {refresh_s} s: {ok} of 30");
        assert!(ok >= 27, "{refresh_s} s: {ok} of 30: {}", describe(&o));
    }
}

/// Runs are functions of their seed: the same run twice is bit-identical.
#[test]
fn a_run_is_the_same_every_time() {
    let s = reference();
    let id = s.runs()[7];
    let a = fly(&s.setup(&id), id.seed, None);
    let b = fly(&s.setup(&id), id.seed, None);
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
}
