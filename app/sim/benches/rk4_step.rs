//! One RK4 step (four evaluations of the full model) for each built-in vehicle, in a turn with
//! every term active (cross-flow drag, fins, propellers, slipstream); a whole guarded
//! `Simulation::step` (actuators, current, RK4, the step guard) and the step guard's check
//! alone, to set its cost against the step's.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use dynasim_sim::catalog::{builtin_text, BUILTIN};
use dynasim_sim::dynamics::benchmark_case;
use dynasim_sim::environment::{Current, Water};
use dynasim_sim::guard;
use dynasim_sim::{Mode, Simulation, VehicleModel};
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    for (name, _) in BUILTIN {
        let text = builtin_text(name).expect("built-in");
        let model = VehicleModel::from_toml(Path::new(name), text, Water::default())
            .expect("built-in vehicle loads");
        let (state, act, current) = benchmark_case(&model);
        c.bench_function(&format!("rk4_step/{name}"), |b| {
            b.iter(|| {
                model.rk4_step(
                    black_box(&state),
                    black_box(current),
                    black_box(&act),
                    black_box(0.01),
                )
            })
        });
        let (n_fins, n_props) = (model.fin_count(), model.propellers.len());
        c.bench_function(&format!("step_guard/{name}"), |b| {
            b.iter(|| {
                guard::values_ok(black_box(&act), n_fins, n_props)
                    && guard::state_ok(black_box(&state), black_box(50.2))
            })
        });
        let mut sim = Simulation::new(
            model.clone(),
            state,
            Current::new(0.2, 0.5, None, None, 0),
            Mode::Dynamic,
            0.01,
        );
        sim.start_group_at("main", 900.0);
        sim.command_group("rudder", 0.2);
        let start = sim.clone();
        c.bench_function(&format!("simulation_step/{name}"), |b| {
            b.iter(|| {
                if sim.step_index() >= 1000 {
                    sim = start.clone();
                }
                sim.step().unwrap();
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
