//! The cost of one RK4 step of a built-in vehicle, as a count a profiler can read: runs `N`
//! steps of the same state (in a turn, every term active, as the `rk4_step` bench) and prints
//! the wall time per step. Under `valgrind --tool=cachegrind` two runs of different `N` give the
//! instructions per step, a figure the machine's load does not move:
//!
//! ```text
//! cargo build --release -p dynasim-sim --example step_cost
//! target/release/examples/step_cost nps-auv-iii 2000000
//! ```
#![allow(clippy::unwrap_used, clippy::expect_used)]

use dynasim_sim::catalog::builtin_text;
use dynasim_sim::dynamics::{ActuatorValues, VehicleState};
use dynasim_sim::environment::Water;
use dynasim_sim::math::quat_from_euler_zyx;
use dynasim_sim::VehicleModel;
use glam::DVec3;
use std::hint::black_box;
use std::path::Path;

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(name), Some(n)) = (args.next(), args.next()) else {
        eprintln!("usage: step_cost VEHICLE STEPS (VEHICLE: nps-auv-iii, nps-auv, remus100)");
        std::process::exit(2);
    };
    let n: u64 = n.parse().expect("STEPS: a whole number");
    let text = builtin_text(&name).expect("a built-in vehicle");
    let model = VehicleModel::from_toml(Path::new(&name), text, Water::default()).unwrap();
    let state = VehicleState {
        position_ned_m: DVec3::new(0.0, 0.0, 10.0),
        world_from_body: quat_from_euler_zyx(0.05, 0.02, 0.3),
        nu: [1.5, 0.1, 0.05, 0.01, 0.02, 0.1],
    };
    let mut act = ActuatorValues::default();
    for v in act.fin_rad.iter_mut().take(model.fin_count()) {
        *v = 0.2;
    }
    for v in act.rpm.iter_mut().take(model.propellers.len()) {
        *v = 900.0;
    }
    let current = DVec3::new(0.2, 0.1, 0.0);
    let start = std::time::Instant::now();
    let mut sum = 0.0;
    for _ in 0..n {
        let next = model.rk4_step(black_box(&state), black_box(current), &act, black_box(0.01));
        sum += next.nu[0];
    }
    let ns = start.elapsed().as_secs_f64() * 1e9 / n as f64;
    println!("{name}: {ns:.1} ns a step ({n} steps; checksum {sum:.6})");
}
