//! Linearisation (`dynasim linearize`): the linear model against the nonlinear one after
//! small rudder and plane steps, its eigenvalues after a coefficient edit, its loop margins
//! against closed-loop runs of the nonlinear model.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::vehicle;
use dynasim_sim::autopilot::{Autopilot, AutopilotOutput, Setpoints};
use dynasim_sim::environment::Current;
use dynasim_sim::linear::{
    ix, linearize, loops::closed_loop, loops::closed_loop_with, simulate, OperatingPoint, N,
};
use dynasim_sim::scenario::Mode;
use dynasim_sim::trim::{trim, Trim};
use dynasim_sim::vehicle::groups;
use dynasim_sim::{Simulation, VehicleModel};

/// Each built-in vehicle at a speed it trims at.
const VEHICLES: [(&str, f64); 3] = [("remus100", 1.5), ("nps-auv", 1.5), ("nps-auv-iii", 0.8)];

const DT_S: f64 = 0.01;

/// The nonlinear model at its trim at `speed_mps` and 10 m: the simulation, the operating
/// point and the trim.
fn trimmed(model: &VehicleModel, speed_mps: f64) -> (Simulation, OperatingPoint, Trim) {
    let lin = linearize(model, speed_mps, 10.0).unwrap();
    let p = lin.point;
    let tr = trim(model, p.rpm, speed_mps).unwrap();
    let mut sim = Simulation::new(
        model.clone(),
        tr.state(10.0, 0.0),
        Current::none(),
        Mode::Dynamic,
        DT_S,
    );
    sim.start_group_at(groups::MAIN, p.rpm);
    sim.start_group_at(groups::RUDDER, tr.rudder_rad);
    sim.start_group_at(groups::STERN_PLANE, tr.stern_plane_rad);
    (sim, p, tr)
}

/// The nonlinear model from its trim at `speed_mps` with `group` stepped by `step_rad` at
/// t = 0, over `seconds`: its state every step.
fn nonlinear_run(
    model: &VehicleModel,
    speed_mps: f64,
    group: &str,
    step_rad: f64,
    seconds: f64,
) -> Vec<[f64; N]> {
    let (mut sim, _, _) = trimmed(model, speed_mps);
    let trimmed = sim.actuators.actuators[model.group(group).unwrap()[0]].actual;
    sim.start_group_at(group, trimmed + step_rad);
    let state = |sim: &Simulation| {
        let (roll, pitch, yaw) = sim.euler_rad();
        let mut x = [0.0; N];
        x[..6].copy_from_slice(&sim.state.nu);
        x[ix::ROLL] = roll;
        x[ix::PITCH] = pitch;
        x[ix::YAW] = yaw;
        x[ix::DEPTH] = sim.state.position_ned_m.z;
        x
    };
    let steps = (seconds / DT_S).round() as usize;
    let mut out = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        if k > 0 {
            sim.step().unwrap();
        }
        out.push(state(&sim));
    }
    out
}

/// The nonlinear model's response to `group` stepped by `step_rad` from its trim: the run
/// with the step less the run without it (the trim's own residual drift, which an unstable
/// vehicle amplifies as it would a step, taken out).
fn nonlinear_step(
    model: &VehicleModel,
    speed_mps: f64,
    group: &str,
    step_rad: f64,
    seconds: f64,
) -> Vec<[f64; N]> {
    let stepped = nonlinear_run(model, speed_mps, group, step_rad, seconds);
    let unforced = nonlinear_run(model, speed_mps, group, 0.0, seconds);
    stepped
        .iter()
        .zip(&unforced)
        .map(|(s, u)| std::array::from_fn(|i| s[i] - u[i]))
        .collect()
}

/// The linear model's response to a small rudder step and a small plane step matches the
/// nonlinear run within 2 % of each channel's peak over 10 s, for every built-in vehicle, in
/// the channels the step drives (the rudder: sway, roll and yaw; the planes: heave, pitch and
/// depth). The REMUS 100 is unstable at fixed fins in both planes (its sway–yaw mode doubles
/// in 0.75 s) and its cross-flow drag is large (`Y_v|v|`): a 1e-6 rad step grows to 4 mm/s of
/// sway in 10 s, where the quadratic drag already changes the sway damping by a fifth, so its
/// steps are 1e-7 rad, and its trim's residual drift is taken out by differencing with the
/// unforced run.
#[test]
fn the_linear_model_follows_the_nonlinear_one_after_small_steps() {
    let lateral = [ix::V, ix::P, ix::R, ix::ROLL, ix::YAW];
    let vertical = [ix::W, ix::Q, ix::PITCH, ix::DEPTH];
    for (name, speed) in VEHICLES {
        let model = vehicle(name);
        let lin = linearize(&model, speed, 10.0).unwrap();
        let step_rad = if lin.stable() { 1e-3 } else { 1e-7 };
        for (group, channels) in [
            (groups::RUDDER, &lateral[..]),
            (groups::STERN_PLANE, &vertical[..]),
        ] {
            let b = lin.input(&format!("group:{group}")).unwrap() * step_rad;
            let linear = simulate(&lin, &b, DT_S, 1000);
            let nonlinear = nonlinear_step(&model, speed, group, step_rad, 10.0);
            for &k in channels {
                let peak = nonlinear.iter().map(|x| x[k].abs()).fold(0.0, f64::max);
                let err = linear
                    .iter()
                    .zip(&nonlinear)
                    .map(|(l, n)| (l[k] - n[k]).abs())
                    .fold(0.0, f64::max);
                assert!(
                    peak > 0.0,
                    "{name} {group}: no response in {}",
                    lin.states[k]
                );
                assert!(
                    err <= 0.02 * peak,
                    "{name} {group}: {} differs by {err:e} against a peak of {peak:e} ({:.2} %)",
                    lin.states[k],
                    100.0 * err / peak
                );
            }
        }
    }
}

/// Healey & Lienard's NPS AUV is straight-line stable at 1.5 m/s; with its yaw damping
/// `N_r` made positive it turns away from any disturbance: a sway–yaw eigenvalue in the right
/// half plane and the stability index negative.
#[test]
fn removing_the_yaw_damping_puts_an_eigenvalue_in_the_right_half_plane() {
    use dynasim_sim::environment::Water;
    use dynasim_sim::tuning::Tuning;
    let text = dynasim_sim::catalog::builtin_text("nps-auv").unwrap();
    let mut t =
        Tuning::from_text(std::path::Path::new("nps-auv.toml"), text, Water::default()).unwrap();
    let base = linearize(t.model(), 1.5, 10.0).unwrap();
    assert!(base.stable(), "{:?}", base.modes);
    assert!(base.stability.directionally_stable && base.stability.directional_index > 0.0);
    let edited = t.set("hydro.N.\"u*r\"", 0.016).unwrap();
    let lin = linearize(&edited, 1.5, 10.0).unwrap();
    assert!(!lin.stability.directionally_stable, "{:?}", lin.stability);
    assert!(lin.stability.directional_index < 0.0, "{:?}", lin.stability);
    let unstable: Vec<_> = lin.modes.iter().filter(|m| m.re > 0.0).collect();
    assert!(
        unstable.iter().any(|m| m.name.starts_with("sway–yaw")),
        "{:?}",
        lin.modes
    );
    // The yaw damping does not enter the vertical plane or the surge: those modes are the
    // same (to the eigen-solver's rounding).
    for m in lin
        .modes
        .iter()
        .filter(|m| m.name.starts_with("heave–pitch") || m.name == "surge")
    {
        assert!(
            base.modes
                .iter()
                .any(|b| (b.re - m.re).abs() < 1e-4 * b.re.abs()
                    && (b.im - m.im).abs() < 1e-4 * b.re.abs()),
            "{m:?}"
        );
    }
}

/// The autopilot holding heading, depth and speed, flown on the nonlinear model from the trim
/// after a 5 cm depth step, with the depth PID's gains multiplied by `k`: the depth error every
/// step for `seconds`.
fn depth_step_run(model: &VehicleModel, speed_mps: f64, k: f64, seconds: f64) -> Vec<f64> {
    let (mut sim, p, tr) = trimmed(model, speed_mps);
    let g = model.spec.autopilot.unwrap();
    let gains = dynasim_sim::vehicle::spec::AutopilotGains {
        depth_kp: k * g.depth_kp,
        depth_ki: k * g.depth_ki,
        depth_kd: k * g.depth_kd,
        ..g
    };
    let mut ap = Autopilot::for_vehicle(model, gains).unwrap();
    let target_m = 10.05;
    let mut out = Vec::new();
    for _ in 0..(seconds / DT_S).round() as usize {
        let m = sim.measured_truth();
        let sp = Setpoints {
            heading_rad: Some(0.0),
            curvature_per_m: None,
            pitch_rad: None,
            depth_m: Some(target_m),
            speed_mps: Some(speed_mps),
        };
        let hold = AutopilotOutput {
            rudder_rad: tr.rudder_rad,
            stern_plane_rad: tr.stern_plane_rad,
            rpm: p.rpm,
            pitch_cmd_rad: None,
        };
        let o = ap.update(&m, &sp, &hold, DT_S);
        sim.command_group(groups::RUDDER, o.rudder_rad);
        sim.command_group(groups::STERN_PLANE, o.stern_plane_rad);
        sim.command_group(groups::MAIN, o.rpm);
        sim.step().unwrap();
        out.push(sim.state.position_ned_m.z - target_m);
    }
    out
}

/// The peaks of `|e|` between its zero crossings, and the times of the crossings (s).
fn swings(e: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (mut peaks, mut crossings) = (Vec::new(), Vec::new());
    let mut peak: f64 = 0.0;
    for k in 1..e.len() {
        peak = peak.max(e[k].abs());
        if (e[k - 1] > 0.0) != (e[k] > 0.0) {
            crossings.push(k as f64 * DT_S);
            peaks.push(peak);
            peak = 0.0;
        }
    }
    (peaks, crossings)
}

/// The NPS AUV's depth loop: with its gains raised to 0.7 of the reported gain margin the
/// nonlinear closed loop's swings die away; raised to 1.3 of it they grow, at the reported
/// phase crossover's frequency within 10 %.
#[test]
fn a_loop_raised_past_its_gain_margin_oscillates_at_the_phase_crossover() {
    let model = vehicle("nps-auv");
    let lin = linearize(&model, 1.5, 10.0).unwrap();
    let cl = closed_loop(&model, &lin).unwrap();
    assert!(cl.stable, "{:?}", cl.eigenvalues);
    let depth = cl.loops.iter().find(|l| l.name == "depth").unwrap();
    let gm = depth.gain_margin.expect("a finite gain margin");
    let w = depth.gain_margin_radps.unwrap();
    assert!(
        gm > 2.0 && depth.phase_margin_deg.unwrap() > 30.0,
        "{depth:?}"
    );
    // Its linear closed loop agrees: stable below the margin, unstable above it.
    for (k, stable) in [(0.9, true), (1.1, false)] {
        let g = model.spec.autopilot.unwrap();
        let raised = dynasim_sim::vehicle::spec::AutopilotGains {
            depth_kp: k * gm * g.depth_kp,
            depth_ki: k * gm * g.depth_ki,
            depth_kd: k * gm * g.depth_kd,
            ..g
        };
        assert_eq!(closed_loop_with(&model, &lin, raised).stable, stable, "{k}");
    }
    let below = depth_step_run(&model, 1.5, 0.7 * gm, 300.0);
    let above = depth_step_run(&model, 1.5, 1.3 * gm, 300.0);
    let (pb, _) = swings(&below);
    let (pa, ca) = swings(&above);
    assert!(pb.len() >= 4 && pa.len() >= 6, "{pb:?} {pa:?}");
    // Past the first swing (the step itself): decaying below, growing above.
    assert!(pb[3] < 0.7 * pb[1], "below the margin: {pb:?}");
    assert!(pa[4] > 1.2 * pa[2], "above the margin: {pa:?}");
    // Half a period between crossings.
    let half: Vec<f64> = ca.windows(2).skip(1).take(4).map(|c| c[1] - c[0]).collect();
    let period = 2.0 * half.iter().sum::<f64>() / half.len() as f64;
    let expected = std::f64::consts::TAU / w;
    assert!(
        (period / expected - 1.0).abs() < 0.1,
        "period {period:.2} s against {expected:.2} s from the phase crossover"
    );
}

/// The margins are where the response says: at each reported gain crossover `|L| = 1` and
/// `∠L + 180°` is the phase margin, at each phase crossover `L` is on the negative real axis
/// and `1/|L|` is the gain margin; the table follows the phase closely enough that no
/// crossing falls unseen between two samples; and where the closed loop is stable, the loop's
/// gains raised to 0.95 of its gain margin keep it stable and to 1.05 of it do not (and
/// likewise about a lower margin).
#[test]
fn the_reported_crossovers_lie_on_the_response() {
    use dynasim_sim::linear::loops::loop_transfer;
    use dynasim_sim::vehicle::spec::AutopilotGains;
    let scaled = |g: AutopilotGains, name: &str, k: f64| match name {
        "heading" => AutopilotGains {
            heading_kp: k * g.heading_kp,
            heading_ki: k * g.heading_ki,
            heading_kd: k * g.heading_kd,
            ..g
        },
        "planes" => AutopilotGains {
            pitch_kp: k * g.pitch_kp,
            pitch_ki: k * g.pitch_ki,
            pitch_kd: k * g.pitch_kd,
            ..g
        },
        "depth" => AutopilotGains {
            depth_kp: k * g.depth_kp,
            depth_ki: k * g.depth_ki,
            depth_kd: k * g.depth_kd,
            ..g
        },
        _ => AutopilotGains {
            speed_kp: k * g.speed_kp,
            speed_ki: k * g.speed_ki,
            ..g
        },
    };
    let mut margins_checked = 0;
    for (name, speed) in VEHICLES {
        let model = vehicle(name);
        let gains = model.spec.autopilot.unwrap();
        let lin = linearize(&model, speed, 10.0).unwrap();
        let cl = closed_loop(&model, &lin).unwrap();
        assert_eq!(cl.loops.len(), 4, "{name}");
        for l in &cl.loops {
            let at = loop_transfer(&model, &lin, gains, l.name).unwrap();
            for (&wc, &pm) in l.gain_crossovers_radps.iter().zip(&l.phase_margins_deg) {
                let v = at(wc);
                assert!(
                    (v.norm() - 1.0).abs() < 1e-6,
                    "{name} {}: |L| {v} at {wc}",
                    l.name
                );
                let off = (v.arg().to_degrees() + 180.0 - pm).rem_euclid(360.0);
                assert!(
                    off.min(360.0 - off) < 1e-6,
                    "{name} {}: {v} vs {pm}°",
                    l.name
                );
            }
            for (&wp, &gm) in l.phase_crossovers_radps.iter().zip(&l.gain_margins) {
                let v = at(wp);
                assert!(
                    v.re < 0.0 && v.im.abs() < 1e-6 * v.norm(),
                    "{name} {}: {v}",
                    l.name
                );
                assert!(
                    (gm * v.norm() - 1.0).abs() < 1e-9,
                    "{name} {}: {gm}",
                    l.name
                );
            }
            // No step of the table turns the phase by more than 15° (the sampling halves the
            // step where it would), so each crossing shows as a sign change between samples.
            for k in 1..l.phase_deg.len() {
                let turn = (l.phase_deg[k] - l.phase_deg[k - 1]).abs();
                assert!(
                    turn <= 15.0 + 1e-9 || l.frequency_radps[k] / l.frequency_radps[k - 1] < 1.0001,
                    "{name} {}: {turn}° between {} and {} rad/s",
                    l.name,
                    l.frequency_radps[k - 1],
                    l.frequency_radps[k]
                );
            }
            let sign_changes = l
                .magnitude_db
                .windows(2)
                .filter(|p| (p[0] > 0.0) != (p[1] > 0.0))
                .count();
            assert_eq!(
                sign_changes,
                l.gain_crossovers_radps.len(),
                "{name} {}",
                l.name
            );
            if let (true, Some(gm)) = (cl.stable, l.gain_margin) {
                let stable_at =
                    |k: f64| closed_loop_with(&model, &lin, scaled(gains, l.name, k * gm)).stable;
                assert!(
                    stable_at(0.95),
                    "{name} {}: unstable below its margin {gm}",
                    l.name
                );
                assert!(
                    !stable_at(1.05),
                    "{name} {}: stable above its margin {gm}",
                    l.name
                );
                margins_checked += 1;
            }
            // A lower margin: the loop goes unstable with its gains dropped below it.
            if let (true, Some(lower)) = (cl.stable, l.lower_gain_margin) {
                let stable_at = |k: f64| {
                    closed_loop_with(&model, &lin, scaled(gains, l.name, k * lower)).stable
                };
                assert!(
                    stable_at(1.05),
                    "{name} {}: unstable above its lower margin {lower}",
                    l.name
                );
                assert!(
                    !stable_at(0.95),
                    "{name} {}: stable below its lower margin {lower}",
                    l.name
                );
                margins_checked += 1;
            }
        }
    }
    // The NPS AUV's and the NPS AUV III's depth loops (an upper margin) and planes loops (a
    // lower one: below the crossover the depth's integrator and the PIDs' integral actions
    // together lag by more than 180°, so the loop is stable only with enough gain).
    assert!(margins_checked >= 4, "{margins_checked}");
}

/// Every built-in vehicle's own autopilot is stable on its linear model at its cruise speeds,
/// with at least 35° of phase margin in every loop and a gain margin of at least 2 where it
/// has one (the REMUS 100's first gains, with 0.5 s of rate damping, failed this: heading
/// −5°, planes −16°, and its heading hold limit-cycled at ±7° of rudder).
#[test]
fn every_built_in_autopilot_is_stable_with_margins() {
    for (name, speeds) in [
        ("remus100", &[1.3, 1.5][..]),
        ("nps-auv", &[1.0, 1.5, 1.8][..]),
        ("nps-auv-iii", &[0.6, 0.8][..]),
    ] {
        let model = vehicle(name);
        for &speed in speeds {
            let lin = linearize(&model, speed, 10.0).unwrap();
            let cl = closed_loop(&model, &lin).unwrap();
            assert!(cl.stable, "{name} at {speed} m/s: {:?}", cl.eigenvalues);
            for l in &cl.loops {
                let pm = l.phase_margin_deg.unwrap();
                assert!(pm >= 35.0, "{name} at {speed} m/s, {}: PM {pm}°", l.name);
                if let Some(gm) = l.gain_margin {
                    assert!(gm >= 2.0, "{name} at {speed} m/s, {}: GM {gm}", l.name);
                }
            }
        }
    }
}
