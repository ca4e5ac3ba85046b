//! Prints standard manoeuvre figures for a vehicle, and how long they and a coefficient edit
//! take: `cargo run -p dynasim-sim --example figures -- nps-auv 1500 20`.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
use dynasim_sim::catalog::builtin_text;
use dynasim_sim::environment::Water;
use dynasim_sim::manoeuvres::*;
use dynasim_sim::tuning::{CoefficientTable, Tuning};
use dynasim_sim::VehicleModel;
use std::path::Path;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("nps-auv", String::as_str);
    let rpm: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1500.0);
    let rudder: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(20.0);
    let text = builtin_text(name).ok_or("unknown")?;
    let m = VehicleModel::from_toml(Path::new(name), text, Water::default())
        .map_err(|e| e.to_string())?;
    let started = std::time::Instant::now();
    let f = standard_figures(&m, rudder, rpm)?;
    let took = started.elapsed();
    println!("standard figures (from trim) in {took:?}: {f:#?}");
    let mut tuning =
        Tuning::from_text(Path::new(name), text, Water::default()).map_err(|e| e.to_string())?;
    let c = tuning
        .table(CoefficientTable::Yaw)
        .next()
        .ok_or("no yaw terms")?
        .clone();
    let started = std::time::Instant::now();
    tuning
        .set(&c.key, 1.1 * c.base)
        .map_err(|e| e.to_string())?;
    println!("Tuning::set({}) in {:?}", c.key, started.elapsed());
    let u = steady_speed(&m, rpm, 1.0, 400.0)?;
    println!("steady speed at {rpm} rpm: {u:.5} m/s");
    let t = turning_circle(&m, rpm, u, rudder.to_radians(), 400.0, 100.0)?;
    println!("turn {rudder} deg: {t:#?}");
    let z = zigzag(&m, rpm, u, rudder.to_radians(), rudder.to_radians(), 200.0)?;
    println!(
        "zigzag: overshoots {:?} deg, switches {:?}",
        z.overshoots_rad
            .iter()
            .map(|x| x.to_degrees())
            .collect::<Vec<_>>(),
        z.switch_times_s
    );
    let d = dive_response(&m, rpm, u, "stern_plane", 5f64.to_radians(), 60.0)?;
    for t in [10.0, 20.0, 30.0, 60.0] {
        if let Some(s) = d.at(t) {
            println!(
                "dive t={t}: pitch {:.3} deg w {:.4} q {:.5} z {:.3}",
                s.1.to_degrees(),
                s.2,
                s.3,
                s.4
            );
        }
    }
    Ok(())
}
