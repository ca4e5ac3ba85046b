//! The vehicle against the pool: swept contacts keep it inside at 5 m/s from any heading, on
//! the floor, and under the surface.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::catalog::builtin_text;
use dynasim_sim::environment::{Current, Water};
use dynasim_sim::math::quat_from_euler_zyx;
use dynasim_sim::{Mode, Simulation, VehicleModel, VehicleState};
use dynasim_world::collision::{CollisionWorld, Hull, Surface};
use dynasim_world::pool::POOL_DEEP_M;
use dynasim_world::Terrain;
use glam::DVec3;
use std::path::Path;

fn auv3() -> (VehicleModel, DVec3) {
    let m = VehicleModel::from_toml(
        Path::new("nps-auv-iii"),
        builtin_text("nps-auv-iii").unwrap(),
        Water::default(),
    )
    .unwrap();
    let half = DVec3::new(
        0.5 * m.spec.length_m,
        0.5 * m.spec.beam_m,
        0.5 * m.spec.height_m,
    );
    (m, half)
}

/// Steps `sim` for `seconds`, resolving contacts; returns the contacts and every position.
fn run(
    sim: &mut Simulation,
    world: &CollisionWorld,
    half: DVec3,
    seconds: f64,
) -> (Vec<(Surface, f64)>, Vec<DVec3>) {
    let mut contacts = Vec::new();
    let mut track = Vec::new();
    let hull = Hull {
        half_extents_m: half,
        m_inv: sim.model.m_inv,
    };
    for _ in 0..(seconds / sim.dt_s).round() as usize {
        let before = sim.state.position_ned_m;
        sim.step().unwrap();
        let contact = world.respond(&hull, before, &mut sim.state);
        if let Some(c) = contact {
            contacts.push((c.surface, c.normal_speed_mps));
        }
        track.push(sim.state.position_ned_m);
    }
    (contacts, track)
}

#[test]
fn driven_at_the_walls_at_5_mps_from_every_heading_it_stays_in_the_pool() {
    let world = CollisionWorld::for_terrain(&Terrain::load("pool").unwrap());
    let (model, half) = auv3();
    for k in 0..24 {
        let yaw = f64::from(k) * 15f64.to_radians();
        let state = VehicleState {
            position_ned_m: DVec3::new(9.2, 17.92, 1.0),
            world_from_body: quat_from_euler_zyx(0.0, 0.0, yaw),
            nu: [5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        };
        let mut sim = Simulation::new(model.clone(), state, Current::none(), Mode::Dynamic, 0.01);
        let (contacts, track) = run(&mut sim, &world, half, 12.0);
        assert!(
            contacts.iter().any(|c| c.0 == Surface::Wall),
            "heading {} deg: never reached a wall; contacts {:?}, end {:?}",
            k * 15,
            &contacts[..contacts.len().min(5)],
            track.last()
        );
        let fastest = contacts.iter().fold(0.0_f64, |m, c| m.max(c.1));
        assert!(
            fastest > 0.3,
            "heading {} deg: struck at only {fastest} m/s into the wall",
            k * 15
        );
        for p in &track {
            assert!(
                p.x > 0.1 && p.x < 18.3 && p.y > 0.1 && p.y < 35.74,
                "heading {} deg: left the pool at {p}",
                k * 15
            );
        }
        // No energy gained: the speed after the impacts is below the speed before.
        let speed =
            (sim.state.nu[0].powi(2) + sim.state.nu[1].powi(2) + sim.state.nu[2].powi(2)).sqrt();
        assert!(speed < 5.0);
    }
}

#[test]
fn a_vehicle_driven_onto_the_floor_stays_on_it_and_one_rising_stops_at_the_surface() {
    let world = CollisionWorld::for_terrain(&Terrain::load("pool").unwrap());
    let (model, half) = auv3();
    let down = VehicleState {
        position_ned_m: DVec3::new(9.2, 8.0, 1.0),
        world_from_body: quat_from_euler_zyx(0.0, 0.0, 0.3),
        nu: [0.0, 0.0, 2.0, 0.0, 0.0, 0.0],
    };
    let mut sim = Simulation::new(model.clone(), down, Current::none(), Mode::Dynamic, 0.01);
    let (contacts, track) = run(&mut sim, &world, half, 5.0);
    assert!(contacts.iter().any(|c| c.0 == Surface::Floor));
    for p in &track {
        assert!(p.z + half.z <= POOL_DEEP_M + 1e-3, "through the floor: {p}");
    }
    let up = VehicleState {
        position_ned_m: DVec3::new(9.2, 8.0, 1.0),
        world_from_body: quat_from_euler_zyx(0.0, 0.0, 0.3),
        nu: [0.0, 0.0, -2.0, 0.0, 0.0, 0.0],
    };
    let mut sim = Simulation::new(model, up, Current::none(), Mode::Dynamic, 0.01);
    let (contacts, track) = run(&mut sim, &world, half, 5.0);
    assert!(contacts.iter().any(|c| c.0 == Surface::WaterSurface));
    for p in &track {
        assert!(p.z - half.z >= -1e-3, "out of the water: {p}");
    }
}
