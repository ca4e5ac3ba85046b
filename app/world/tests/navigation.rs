//! Navigation in a world: terrain-aided navigation in Monterey Bay
//! (`assets/scenarios/nav-terrain.toml`, Magrino 1991's position updates from ranges matched to
//! the environment model).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::Scenario;
use dynasim_world::{prepare, WorldRun};
use std::path::Path;

/// The horizontal navigation error (m) at every 100 s of the bay scenario, with the terrain
/// matcher or (`matching` false) without it.
fn errors(matching: bool) -> Vec<(f64, f64)> {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/nav-terrain.toml");
    let mut text = std::fs::read_to_string(&path).unwrap();
    if !matching {
        text = text.replace("[navigation.terrain_matching]\n", "");
    }
    let mut s = Scenario::from_toml(&path, &text).unwrap();
    assert_eq!(
        s.spec
            .navigation
            .as_ref()
            .unwrap()
            .terrain_matching
            .is_some(),
        matching
    );
    let t = prepare(&mut s).unwrap();
    let mut w = WorldRun::new(&s, t);
    let mut out = Vec::new();
    while !w.finished() {
        w.step().unwrap();
        if w.run.sim.step_index() % 5000 == 0 {
            let n = w.run.navigation.as_ref().unwrap();
            let d = w.run.sim.state.position_ned_m - n.filter.position_ned_m;
            let sigma = n.filter.sigma(0).hypot(n.filter.sigma(1));
            out.push((d.x.hypot(d.y), 3.0 * sigma));
        }
    }
    out
}

/// Started 109 m off, dead reckoning keeps the error (the DVL's velocity cannot find a
/// position); the terrain matcher brings it within 15 m by 400 s (two grid cells are 400 m)
/// and keeps it there, and the filter's own 3σ then covers it.
#[test]
fn terrain_matching_finds_a_vehicle_started_a_hundred_metres_off() {
    let with_sigma = errors(true);
    let with: Vec<f64> = with_sigma.iter().map(|e| e.0).collect();
    let without: Vec<f64> = errors(false).iter().map(|e| e.0).collect();
    eprintln!("horizontal error every 100 s, matching: {with:.1?}");
    eprintln!("dead reckoning: {without:.1?}");
    assert!(with[0] > 80.0 && without[0] > 80.0, "starts off: {with:?}");
    assert!(
        with[3..].iter().all(|&e| e < 15.0),
        "not found by 400 s: {with:.1?}"
    );
    assert!(
        with_sigma[3..].iter().all(|&(e, s)| e <= s),
        "the filter's 3σ does not cover its error: {with_sigma:.1?}"
    );
    assert!(
        without.iter().all(|&e| e > 80.0),
        "dead reckoning alone should not find it: {without:.1?}"
    );
}
