//! The cost of one RK4 step of a built-in vehicle, as a count a profiler can read: runs `N`
//! steps of `dynamics::benchmark_case` (the `rk4_step` bench's: in a turn, every term active) and prints
//! the wall time per step. Under `valgrind --tool=cachegrind` two runs of different `N` give the
//! instructions per step, a figure the machine's load does not move:
//!
//! ```text
//! cargo build --release -p dynasim-sim --example step_cost
//! target/release/examples/step_cost nps-auv-iii 2000000
//! ```
#![allow(clippy::unwrap_used, clippy::expect_used)]

use dynasim_sim::catalog::builtin_text;
use dynasim_sim::dynamics::benchmark_case;
use dynasim_sim::environment::Water;
use dynasim_sim::VehicleModel;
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
    let (state, act, current) = benchmark_case(&model);
    let start = std::time::Instant::now();
    let mut sum = 0.0;
    for _ in 0..n {
        let next = model.rk4_step(black_box(&state), black_box(current), &act, black_box(0.01));
        sum += next.nu[0];
    }
    let ns = start.elapsed().as_secs_f64() * 1e9 / n as f64;
    println!("{name}: {ns:.1} ns a step ({n} steps; checksum {sum:.6})");
}
