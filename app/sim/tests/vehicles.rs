//! The three built-in vehicles: turning circles against the stated figures, trimmed
//! equilibrium, actuator limits and rates, and the kinematic mode.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;
use common::{compile, rel, spec, vehicle};
use dynasim_sim::catalog::BUILTIN;
use dynasim_sim::environment::Current;
use dynasim_sim::manoeuvres::{steady_speed, turning_circle};
use dynasim_sim::math::euler_zyx_from_quat;
use dynasim_sim::trim::trim;
use dynasim_sim::vehicle::ActuatorKind;
use dynasim_sim::{Mode, Simulation};

#[test]
fn every_builtin_vehicle_loads_with_its_groups() {
    for (name, _) in BUILTIN {
        let m = vehicle(name);
        assert_eq!(m.spec.name, name);
        for g in ["rudder", "stern_plane", "main"] {
            assert!(m.group(g).is_some(), "{name} lacks group {g}");
        }
        assert!(m.kinematic.is_some(), "{name} lacks [kinematic]");
    }
}

/// The thesis (Magrino 1991 §VI.A.1): "at maximum fin deflection, the NPS AUV is capable of
/// turning for 360 degrees with a resulting radius of approximately ten feet".
///
/// Calibration, not validation: the NPS AUV III's fin area (`assets/vehicles/nps-auv-iii.toml`,
/// note 3) was tuned until this very test gave ten feet, so it passing says the tuned model
/// still does what it was tuned to, not that the model was checked against the thesis. (The
/// thesis gives the figure only as "approximately".)
#[test]
fn nps_auv_iii_full_rudder_turns_on_a_ten_foot_radius() {
    let m = vehicle("nps-auv-iii");
    let u0 = steady_speed(&m, 600.0, 0.6, 60.0).unwrap();
    assert!(rel(u0, 0.6) < 0.01, "pool cruise speed at 600 rpm: {u0}");
    let t = turning_circle(&m, 600.0, u0, 40f64.to_radians(), 120.0, 30.0).unwrap();
    let ten_feet_m = 3.048;
    assert!(
        rel(t.radius_fit_m, ten_feet_m) < 0.02,
        "radius {} m",
        t.radius_fit_m
    );
    assert!(t.yaw_rate_radps < 0.0, "positive rudder turns to port");
}

/// The REMUS 100 recovery paper (trajectory planning and control for the underwater recovery
/// of an AUV, REMUS 100, onto a moving platform) reports a 6 m minimum turning radius from its
/// REMUS 100 simulation. Ours, made neutrally buoyant so that the turn stays level, gives
/// 6.0 m with the rudder at Prestero's 13.6° fin limit and 5.2 m at the ±20° limit of that
/// paper's controllers.
#[test]
fn remus100_turning_radius_is_six_metres_at_prestero_fin_limit() {
    let mut s = spec("remus100");
    s.mass.buoyancy_n = s.mass.weight_n.unwrap();
    let m = compile(s);
    let u0 = steady_speed(&m, 1500.0, 1.5, 60.0).unwrap();
    let at_prestero_limit =
        turning_circle(&m, 1500.0, u0, 13.6f64.to_radians(), 200.0, 50.0).unwrap();
    assert!(
        rel(at_prestero_limit.radius_m, 6.0) < 0.03,
        "radius {} m",
        at_prestero_limit.radius_m
    );
    let at_20 = turning_circle(&m, 1500.0, u0, 20f64.to_radians(), 200.0, 50.0).unwrap();
    assert!(
        (5.0..=5.5).contains(&at_20.radius_m),
        "radius {} m",
        at_20.radius_m
    );
}

#[test]
fn trimmed_vehicles_hold_speed_depth_and_heading_for_a_minute() {
    // REMUS 100's heading is held less tightly: Prestero's coefficients make it straight-line
    // unstable in yaw (Yuv·Nur − Nuv·(Yur − m) < 0), so rounding grows (0.03° in a minute).
    for (name, rpm, heading_tol) in [
        ("nps-auv-iii", 600.0, 1e-5),
        ("nps-auv", 1500.0, 1e-5),
        ("remus100", 1500.0, 1e-3),
    ] {
        let m = vehicle(name);
        let tr = trim(&m, rpm, 1.0).unwrap_or_else(|| panic!("{name} trims"));
        let mut sim = Simulation::new(
            m.clone(),
            tr.state(5.0, 0.3),
            Current::none(),
            Mode::Dynamic,
            0.01,
        );
        sim.start_group_at("main", rpm);
        sim.start_group_at("rudder", tr.rudder_rad);
        sim.start_group_at("stern_plane", tr.stern_plane_rad);
        for _ in 0..6000 {
            sim.step().unwrap();
        }
        let (_, _, yaw) = euler_zyx_from_quat(sim.state.world_from_body);
        assert!(
            (sim.state.nu[0] - tr.velocity_mps[0]).abs() < 1e-6,
            "{name} speed {}",
            sim.state.nu[0]
        );
        assert!(
            (sim.state.position_ned_m.z - 5.0).abs() < 1e-3,
            "{name} depth {}",
            sim.state.position_ned_m.z
        );
        assert!((yaw - 0.3).abs() < heading_tol, "{name} heading {yaw}");
    }
}

#[test]
fn remus100_trim_needs_prestero_roll_from_screw_torque() {
    // Prestero (2001) observed a steady roll of about −5.3° at 1500 rpm from the screw torque.
    let m = vehicle("remus100");
    let tr = trim(&m, 1500.0, 1.5).expect("REMUS trims");
    assert!(
        (tr.roll_rad.to_degrees() + 5.3).abs() < 0.5,
        "roll {}",
        tr.roll_rad.to_degrees()
    );
    assert!(tr.stern_plane_rad.abs() < 20f64.to_radians());
}

#[test]
fn every_actuator_respects_its_limit_and_rate() {
    for (name, _) in BUILTIN {
        let m = vehicle(name);
        let mut sim = Simulation::new(
            m.clone(),
            Default::default(),
            Current::none(),
            Mode::Dynamic,
            0.01,
        );
        for (i, a) in m.actuators.iter().enumerate() {
            sim.actuators.command(i, 10.0 * a.limit);
        }
        let mut prev: Vec<f64> = sim.actuators.actuators.iter().map(|a| a.actual).collect();
        for _ in 0..300 {
            sim.actuators.advance(0.01);
            for (k, a) in sim.actuators.actuators.iter().enumerate() {
                assert!(
                    a.actual.abs() <= a.spec.limit + 1e-12,
                    "{name}/{} beyond limit",
                    a.spec.name
                );
                assert!(
                    (a.actual - prev[k]).abs() <= a.spec.rate_limit * 0.01 + 1e-12,
                    "{name}/{} beyond rate",
                    a.spec.name
                );
                prev[k] = a.actual;
            }
        }
        for a in &sim.actuators.actuators {
            assert!(
                (a.actual - a.spec.limit).abs() < 1e-3 * a.spec.limit,
                "{name}/{} reaches its limit: {}",
                a.spec.name,
                a.actual
            );
        }
    }
}

/// Magrino 1991 §VI.A.1.b: "the vehicle's control surfaces may complete a full traversal from
/// full positive angle to full negative angle in one second".
#[test]
fn nps_auv_iii_fins_traverse_full_scale_in_about_a_second() {
    let m = vehicle("nps-auv-iii");
    let mut sim = Simulation::new(
        m.clone(),
        Default::default(),
        Current::none(),
        Mode::Dynamic,
        0.01,
    );
    let fins: Vec<usize> = (0..m.actuators.len())
        .filter(|&i| m.actuators[i].kind == ActuatorKind::Fin)
        .collect();
    assert_eq!(fins.len(), 8);
    for &i in &fins {
        sim.actuators.actuators[i].actual = m.actuators[i].limit;
        sim.actuators.command(i, -m.actuators[i].limit);
    }
    let mut t = 0.0;
    while sim.actuators.actuators[fins[0]].actual > -0.95 * m.actuators[fins[0]].limit {
        sim.actuators.advance(0.01);
        t += 0.01;
    }
    assert!((0.9..=1.2).contains(&t), "95 % of the traverse took {t} s");
}

#[test]
fn kinematic_mode_flies_the_commanded_circle_without_dynamics() {
    let m = vehicle("nps-auv-iii");
    let k = m.kinematic.unwrap();
    let mut sim = Simulation::new(
        m.clone(),
        Default::default(),
        Current::none(),
        Mode::Kinematic,
        0.01,
    );
    sim.start_group_at("main", 500.0);
    let rudder_limit = m.actuators[m.group("rudder").unwrap()[0]].limit;
    sim.start_group_at("rudder", rudder_limit);
    let mut pts = Vec::new();
    for _ in 0..6000 {
        sim.step().unwrap();
        let p = sim.state.position_ned_m;
        pts.push((p.x, p.y, p.z));
    }
    let r = dynasim_sim::manoeuvres::fit_circle(&pts);
    assert!(
        rel(r, 1.0 / k.curvature_per_m_at_full_rudder) < 1e-4,
        "radius {r}"
    );
    assert!(rel(sim.state.nu[0], 500.0 * k.speed_mps_per_rpm) < 1e-12);
    assert!(
        sim.state.nu[5] < 0.0,
        "positive rudder turns to port in kinematic mode too"
    );
    assert_eq!(sim.acceleration(), [0.0; 6]);
}

/// The acceleration over a step (what the rerun stream plots) is the velocity change over dt,
/// and lies between the instantaneous accelerations at the step's two ends.
#[test]
fn step_acceleration_is_the_velocity_change_over_the_step() {
    let m = vehicle("nps-auv");
    let mut sim = Simulation::new(
        m.clone(),
        Default::default(),
        Current::none(),
        Mode::Dynamic,
        0.01,
    );
    assert_eq!(sim.step_acceleration(), [0.0; 6], "nothing before a step");
    sim.start_group_at("main", 1500.0);
    let rudder = m.group("rudder").unwrap()[0];
    sim.actuators.command(rudder, m.actuators[rudder].limit);
    for _ in 0..200 {
        sim.step().unwrap();
    }
    let (before, a0) = (sim.state.nu, sim.acceleration());
    sim.step().unwrap();
    let (after, a1, mean) = (sim.state.nu, sim.acceleration(), sim.step_acceleration());
    for i in 0..6 {
        assert_eq!(mean[i], (after[i] - before[i]) / 0.01, "dof {i}");
        let (lo, hi) = (a0[i].min(a1[i]), a0[i].max(a1[i]));
        let slack = 1e-6 + 0.05 * (hi - lo).abs().max(a0[i].abs());
        assert!(
            mean[i] >= lo - slack && mean[i] <= hi + slack,
            "dof {i}: {} not between {lo} and {hi}",
            mean[i]
        );
    }
    assert!(mean[0].abs() > 1e-4, "the vehicle speeds up: {mean:?}");
}

/// `m` coasting at `u_mps` (negative: astern) through still water, screws stopped.
fn coasting(m: &dynasim_sim::VehicleModel, u_mps: f64) -> Simulation {
    let mut sim = Simulation::new(
        m.clone(),
        Default::default(),
        Current::none(),
        Mode::Dynamic,
        0.01,
    );
    sim.state.nu[0] = u_mps;
    sim
}

/// Rolling is damped whichever way the water passes the hull. Written as `u*p`, a linear roll
/// damping derivative turns into a driving moment going astern: the soak found the NPS AUV III
/// pressed nose-first against the pool wall by a current from astern spinning up past 20 rad/s.
/// Each built-in vehicle, coasting ahead or astern and rolled at 0.5 rad/s, must never gain
/// roll energy (rotation plus the righting moment's potential) and must lose half of it within
/// fifteen seconds.
#[test]
fn rolling_is_damped_ahead_and_astern() {
    for (name, _) in BUILTIN {
        let m = vehicle(name);
        for u_mps in [0.8, -0.5] {
            let mut sim = coasting(&m, u_mps);
            sim.state.nu[3] = 0.5;
            let ixx = m.m_rb[3][3] + m.m_a[3][3];
            let righting_nm = m.weight_n * m.cg_m.z - m.buoyancy_n * m.cb_m.z;
            let energy = |s: &Simulation| {
                let (roll, _, _) = euler_zyx_from_quat(s.state.world_from_body);
                0.5 * ixx * s.state.nu[3].powi(2) + righting_nm * (1.0 - roll.cos())
            };
            let e0 = energy(&sim);
            let (mut u_end, mut e_max) = (0.0, e0);
            for _ in 0..1500 {
                sim.step().unwrap();
                u_end = sim.state.nu[0];
                e_max = e_max.max(energy(&sim));
            }
            let e1 = energy(&sim);
            assert!(
                e_max < 1.01 * e0,
                "{name} from {u_mps} m/s: roll energy grew from {e0:.3} J to {e_max:.3} J"
            );
            assert!(
                e1 < 0.5 * e0,
                "{name} at {u_end:.2} m/s: roll energy {e0:.2} J -> {e1:.2} J"
            );
            assert!(
                u_end.signum() == u_mps.signum(),
                "{name}: no longer going {} at the end ({u_end} m/s)",
                if u_mps > 0.0 { "ahead" } else { "astern" }
            );
        }
    }
}

/// Pitching and heaving are damped whichever way the water passes the hull: written `u·q` and
/// `u·w`, the pitch and heave damping derivatives drive the motion going astern (the soak found
/// the NPS AUV III, struck astern by a moving platform's cage, running away in pitch and surge
/// to −59 m/s). Each built-in vehicle, coasting ahead or astern and pitched at 0.3 rad/s, must
/// keep its pitch rate bounded and lose most of it within fifteen seconds.
#[test]
fn pitching_is_damped_ahead_and_astern() {
    for (name, _) in BUILTIN {
        let m = vehicle(name);
        for u_mps in [0.8, -0.5] {
            let mut sim = coasting(&m, u_mps);
            sim.state.nu[4] = 0.3;
            let mut q_max: f64 = 0.3;
            for _ in 0..1500 {
                sim.step().unwrap();
                q_max = q_max.max(sim.state.nu[4].abs());
            }
            let q_end = sim.state.nu[4].abs();
            assert!(
                q_max <= 0.31,
                "{name} from {u_mps} m/s: pitch rate grew to {q_max} rad/s"
            );
            assert!(
                q_end < 0.1,
                "{name} from {u_mps} m/s: pitch rate {q_end} rad/s after 15 s"
            );
        }
    }
}
