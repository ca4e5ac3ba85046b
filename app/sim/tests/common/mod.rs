//! Helpers shared by the simulation tests.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
#![allow(dead_code)]

use dynasim_sim::catalog::builtin_text;
use dynasim_sim::environment::Current;
use dynasim_sim::environment::Water;
use dynasim_sim::vehicle::spec::VehicleSpec;
use dynasim_sim::{Mode, Scenario, Simulation, VehicleModel};
use std::path::Path;

/// A built-in vehicle.
pub fn vehicle(name: &str) -> VehicleModel {
    let text = builtin_text(name).unwrap_or_else(|| panic!("no built-in {name}"));
    VehicleModel::from_toml(Path::new(name), text, Water::default())
        .unwrap_or_else(|e| panic!("{e}"))
}

/// A built-in vehicle's spec, for tests that change it.
pub fn spec(name: &str) -> VehicleSpec {
    toml::from_str(builtin_text(name).expect("built-in")).expect("parses")
}

/// Compiles a changed spec.
pub fn compile(spec: VehicleSpec) -> VehicleModel {
    VehicleModel::compile(Path::new("test"), spec, Water::default())
        .unwrap_or_else(|e| panic!("{e}"))
}

/// `|a - b| / |b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The error a bad scenario `text` (read as `bad.toml`) gives: one line, naming the file.
pub fn scenario_error(text: &str) -> String {
    let e = Scenario::from_toml(Path::new("bad.toml"), text)
        .expect_err("must be rejected")
        .to_string();
    assert!(!e.contains('\n'), "one line: {e}");
    assert!(e.starts_with("bad.toml"), "names the file: {e}");
    e
}

/// `model` in still water at `u_mps`, the main screws at `rpm` and the rudders at
/// `rudder_rad`, stepped at 0.01 s.
pub fn underway(model: VehicleModel, u_mps: f64, rpm: f64, rudder_rad: f64) -> Simulation {
    let mut sim = Simulation::new(
        model,
        Default::default(),
        Current::none(),
        Mode::Dynamic,
        0.01,
    );
    sim.state.nu[0] = u_mps;
    sim.start_group_at("main", rpm);
    sim.command_group("rudder", rudder_rad);
    sim
}
