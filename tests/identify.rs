//! Identification (`dynasim identify`), on logs we make: each built-in vehicle's turns, zig-zags and
//! dives flown by a "true" vehicle whose six coefficients differ from the file's, logged with
//! seeded sensor noise; the fit from the file's values finds them within their intervals and
//! leaves residuals at the noise level.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim::identify::identify;
use dynasim_sim::compare::log::{wanted, Log, CHANNELS};
use dynasim_sim::compare::table::read_csv_from;
use dynasim_sim::csv_log::CsvLog;
use dynasim_sim::environment::Water;
use dynasim_sim::scenario_run::ScenarioRun;
use dynasim_sim::tuning::Tuning;
use dynasim_sim::Scenario;
use std::path::Path;

/// One vehicle's identification problem: the coefficients, how far the truth is from the
/// file's values, where the runs start.
struct Case {
    vehicle: &'static str,
    keys: [&'static str; 6],
    truth: [f64; 6],
    initial: &'static str,
}

const NPS_AUV: Case = Case {
    vehicle: "nps-auv",
    keys: KEYS,
    truth: TRUTH,
    initial: "z_m = 20.0\nu_mps = 1.5\nrpm = 1200.0\n",
};

/// The NPS AUV III: its rudders and planes are lifting surfaces (their lift slopes the fin
/// coefficients), at 0.8 m/s.
const NPS_AUV_III: Case = Case {
    vehicle: "nps-auv-iii",
    keys: [
        "hydro.N.\"u*r\"",
        "fins[2].lift.lift_slope_per_rad",
        "hydro.Y.\"u*v\"",
        "hydro.M.\"|u|*q\"",
        "hydro.Z.\"|u|*w\"",
        "fins[6].lift.lift_slope_per_rad",
    ],
    truth: TRUTH,
    initial: "z_m = 20.0\nu_mps = 0.8\nrpm = 800.0\n",
};

/// The REMUS 100 at 1.5 m/s: unstable at fixed fins in both planes, its runs open loop.
const REMUS_100: Case = Case {
    vehicle: "remus100",
    keys: [
        "hydro.N.\"u*r\"",
        "hydro.N.\"u*u*rudder_top\"",
        "hydro.Y.\"u*v\"",
        "hydro.M.\"u*q\"",
        "hydro.Z.\"u*w\"",
        "hydro.M.\"u*u*stern_plane_port\"",
    ],
    truth: TRUTH,
    initial: "z_m = 20.0\nu_mps = 1.5\nrpm = 1500.0\n",
};

const KEYS: [&str; 6] = [
    "hydro.N.\"u*r\"",
    "hydro.N.\"u*u*rudder\"",
    "hydro.Y.\"u*v\"",
    "hydro.M.\"|u|*q\"",
    "hydro.Z.\"|u|*w\"",
    "hydro.M.\"u*u*stern_plane\"",
];

/// The truth: each coefficient off the file's by these factors.
const TRUTH: [f64; 6] = [1.25, 0.85, 1.2, 0.8, 1.15, 1.2];

/// Each channel's noise (SI): 5 cm, 0.2°, 1 cm/s, 0.2°/s.
const SIGMA: [f64; 12] = [
    0.05, 0.05, 0.05, 0.0035, 0.0035, 0.0035, 0.01, 0.01, 0.01, 0.0035, 0.0035, 0.0035,
];

/// A splitmix64 stream turned Gaussian (Box–Muller): the tests' seeded noise.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn gaussian(&mut self) -> f64 {
        let (a, b) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

/// The manoeuvres: a turn, a zig-zag, a dive and climb, 40 s each from 1.5 m/s.
fn manoeuvres() -> [&'static str; 3] {
    [
        "[[commands]]\nat_s = 2.0\nrudder_deg = 15.0\n",
        "[[commands]]\nat_s = 2.0\nrudder_deg = 15.0\n[[commands]]\nat_s = 12.0\nrudder_deg = -15.0\n\
         [[commands]]\nat_s = 24.0\nrudder_deg = 15.0\n[[commands]]\nat_s = 34.0\nrudder_deg = 0.0\n",
        "[[commands]]\nat_s = 2.0\nstern_plane_deg = 8.0\n[[commands]]\nat_s = 15.0\nstern_plane_deg = -8.0\n\
         [[commands]]\nat_s = 28.0\nstern_plane_deg = 0.0\n",
    ]
}

/// The truth's run of manoeuvre `text`, logged at 10 Hz with noise from `seed`, and the same
/// log without the noise.
fn measured(case: &Case, base: &Tuning, text: &str, seed: u64) -> (Log, Log) {
    let coefficients: Vec<String> = case
        .keys
        .iter()
        .zip(case.truth)
        .map(|(k, f)| format!("'{k}' = {}", f * base.get(k).unwrap().base))
        .collect();
    let scenario = format!(
        "vehicle = \"{}\"\nduration_s = 40.0\ndt_s = 0.02\n[initial]\n{}\
         [[commands]]\nat_s = 0.0\ncoefficients = {{ {} }}\n{text}",
        case.vehicle,
        case.initial,
        coefficients.join(", ")
    );
    let s = Scenario::from_toml(Path::new("truth.toml"), &scenario).unwrap();
    let mut run = ScenarioRun::new(&s);
    let mut csv = CsvLog::new(Vec::new(), &run).unwrap();
    loop {
        if run.sim.step_index() % 5 == 0 {
            csv.record(&run).unwrap();
        }
        if run.finished() {
            break;
        }
        run.step().unwrap();
    }
    let text = String::from_utf8(csv.into_inner()).unwrap();
    let cols = read_csv_from(
        Path::new("truth.csv"),
        text.as_bytes(),
        &wanted(&s.model, None),
    )
    .unwrap();
    let mut log = Log::build(&cols, &s.model, None, None).unwrap();
    let clean = log.clone();
    let mut noise = Noise(seed);
    for (k, sigma) in SIGMA.iter().enumerate() {
        for v in log.channels[k].as_mut().unwrap() {
            *v += sigma * noise.gaussian();
        }
        log.initial[k] = log.channels[k].as_ref().unwrap()[0];
    }
    (log, clean)
}

fn base(vehicle: &str) -> Tuning {
    let text = dynasim_sim::catalog::builtin_text(vehicle).unwrap();
    Tuning::from_text(
        Path::new(&format!("{vehicle}.toml")),
        text,
        Water::default(),
    )
    .unwrap()
}

/// Twenty seeds of noise for `case`, on both cores: each coefficient's true value inside its
/// 95 % interval in at least 17 of them (a 95 % interval misses one in twenty), the refit's
/// residuals at the noise level in every channel (within 15 %), the refit's trajectory closer to
/// the truth's than the noise in every channel, and the start's far above it
/// (some channel of some log ten times the noise).
fn coverage(case: &Case) {
    let base = base(case.vehicle);
    let keys: Vec<String> = case.keys.iter().map(|k| k.to_string()).collect();
    let seeds: Vec<u64> = (1..=20).collect();
    let results: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = seeds
            .chunks(10)
            .map(|chunk| {
                let (base, keys) = (&base, &keys);
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|&seed| {
                            let (logs, clean): (Vec<Log>, Vec<Log>) = manoeuvres()
                                .iter()
                                .enumerate()
                                .map(|(i, m)| measured(case, base, m, 1000 * seed + i as u64))
                                .unzip();
                            (seed, identify(base, &logs, keys, 0.02).unwrap(), clean)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    let mut inside = [0; 6];
    for (seed, id, clean) in &results {
        let v = case.vehicle;
        assert!(id.converged, "{v} seed {seed}");
        for (i, (e, f)) in id.estimates.iter().zip(case.truth).enumerate() {
            let truth = f * e.initial;
            if e.interval_95.0 <= truth && truth <= e.interval_95.1 {
                inside[i] += 1;
            }
        }
        for (k, (name, sigma)) in id.noise.iter().enumerate() {
            assert!(
                (sigma / SIGMA[k] - 1.0).abs() < 0.15,
                "{v} seed {seed}, {name}: residual {sigma} against noise {}",
                SIGMA[k]
            );
        }
        // The refit's trajectory against the truth's (the run without the noise): below the
        // noise level in every channel of every log.
        for (c, truth) in id.after.iter().zip(clean) {
            for k in 0..12 {
                let t = truth.channels[k].as_ref().unwrap();
                let n = c.rows.min(t.len());
                let ms = (0..n)
                    .map(|j| {
                        let d = c.simulated[k][j] - t[j];
                        let d = if (3..6).contains(&k) {
                            dynasim_sim::math::wrap_pi(d)
                        } else {
                            d
                        };
                        d * d
                    })
                    .sum::<f64>()
                    / n as f64;
                assert!(
                    ms.sqrt() < SIGMA[k],
                    "{v} seed {seed}, {}: the refit is {} from the truth, the noise {}",
                    CHANNELS[k].0,
                    ms.sqrt(),
                    SIGMA[k]
                );
            }
        }
        // The start (the file's values) was far off: some channel of some log ten times the
        // noise.
        let worst = id
            .before
            .iter()
            .flat_map(|c| c.channels.iter())
            .map(|f| f.rms / SIGMA[CHANNELS.iter().position(|c| c.0 == f.name).unwrap()])
            .fold(0.0, f64::max);
        assert!(
            worst > 10.0,
            "{v} seed {seed}: the start within {worst} noise levels"
        );
    }
    eprintln!(
        "{}: inside the 95 % intervals, of 20 seeds: {inside:?}",
        case.vehicle
    );
    for (i, n) in inside.iter().enumerate() {
        assert!(
            *n >= 17,
            "{} {}: the truth inside the 95 % interval in {n} of 20 seeds",
            case.vehicle,
            case.keys[i]
        );
    }
}

#[test]
fn six_coefficients_of_the_nps_auv_from_noisy_manoeuvres_land_in_their_intervals() {
    coverage(&NPS_AUV);
}

#[test]
fn six_coefficients_of_the_nps_auv_iii_from_noisy_manoeuvres_land_in_their_intervals() {
    coverage(&NPS_AUV_III);
}

#[test]
fn six_coefficients_of_the_remus_100_from_noisy_manoeuvres_land_in_their_intervals() {
    coverage(&REMUS_100);
}
