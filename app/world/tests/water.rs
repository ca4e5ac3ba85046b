//! A scenario must start in its terrain's water and fly its mission inside the terrain: each
//! miss is a one-line error naming the file, the field and the terrain's extent.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::Scenario;
use dynasim_world::prepare;
use std::path::{Path, PathBuf};

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios")
}

/// The error of loading and preparing `text`, or "ok".
fn outcome(text: &str) -> String {
    let mut s = match Scenario::from_toml(Path::new("w.toml"), text) {
        Ok(s) => s,
        Err(e) => return e.to_string(),
    };
    match prepare(&mut s) {
        Ok(_) => "ok".to_string(),
        Err(e) => e.to_string(),
    }
}

fn dubins() -> String {
    std::fs::read_to_string(assets().join("pool-waypoints-dubins.toml")).unwrap()
}

/// The Dubins pool survey with its start's `field` (in `[initial]`) set to `value`.
fn dubins_start(field: &str, value: &str) -> String {
    let text = dubins();
    let (head, rest) = text.split_once("[initial]\n").unwrap();
    let (initial, tail) = rest.split_once("\n\n").unwrap();
    let initial: Vec<String> = initial
        .lines()
        .map(|l| {
            if l.starts_with(&format!("{field} =")) {
                format!("{field} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect();
    format!("{head}[initial]\n{}\n\n{tail}", initial.join("\n"))
}

#[test]
fn every_shipped_scenario_starts_in_its_water() {
    for entry in std::fs::read_dir(assets()).unwrap() {
        let path = entry.unwrap().path();
        let mut s = Scenario::load(&path).unwrap();
        prepare(&mut s).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
    assert_eq!(outcome(&dubins()), "ok");
}

#[test]
fn a_start_outside_the_pool_water_names_the_field_and_the_pool() {
    // The held-out fuzz finding: 31 536 km down. The path from there is refused first, by its
    // sample limit, before anything is allocated (it was 13.8 GB).
    let e = outcome(&dubins_start("z_m", "31536000"));
    assert!(
        e.starts_with("w.toml: mission.path: the path is ")
            && e.contains("its longest leg, from (9, 4, 31536000) to (9, 12, 1.2)")
            && e.contains("more than the 1000000 allowed"),
        "{e}"
    );
    assert_eq!(
        outcome(&dubins_start("z_m", "1000.0")),
        "w.toml: initial.z_m: 1000 m is below the floor of the NPS pool, 2.29 m deep at x 9 m, y 4 m"
    );
    assert_eq!(
        outcome(&dubins_start("y_m", "39.99")),
        "w.toml: initial.y_m: 39.99 m is outside the NPS pool (y from 0 to 35.84 m)"
    );
    assert_eq!(
        outcome(&dubins_start("x_m", "-0.5")),
        "w.toml: initial.x_m: -0.5 m is outside the NPS pool (x from 0 to 18.4 m)"
    );
    assert_eq!(
        outcome(&dubins_start("z_m", "-0.3")),
        "w.toml: initial.z_m: -0.3 m is above the water surface of the NPS pool (z is depth: 0 at the surface, positive down)"
    );
    // Over the slope the floor is shallower: 1.07 m at the far wall.
    let e = outcome(&dubins_start("y_m", "35.0").replace("z_m = 1.2\nyaw", "z_m = 1.5\nyaw"));
    assert!(
        e.starts_with("w.toml: initial.z_m: 1.5 m is below the floor of the NPS pool, 1.13 m deep"),
        "{e}"
    );
}

#[test]
fn a_start_on_land_or_off_a_grid_is_refused() {
    let base = "vehicle = \"nps-auv-iii\"\nduration_s = 1.0\nterrain = \"harbor\"\n[initial]\n";
    // The harbor's south-west corner is land.
    let e = outcome(&format!("{base}x_m = 5.0\ny_m = 5.0\nz_m = 1.0\n"));
    assert!(
        e.starts_with("w.toml: initial: x_m = 5, y_m = 5 is on land in the harbor grid (terrains/harbor.asc) (the ground stands"),
        "{e}"
    );
    let e = outcome(&format!("{base}x_m = 500.0\ny_m = 200.0\nz_m = 1.0\n"));
    assert!(
        e.starts_with("w.toml: initial.x_m: 500 m is outside the harbor grid (terrains/harbor.asc) (x from 0 to 438.9"),
        "{e}"
    );
    let base = base.replace("harbor", "bay");
    let e = outcome(&format!(
        "{base}x_m = 17250.0\ny_m = 12300.0\nz_m = 5000.0\n"
    ));
    assert!(
        e.starts_with("w.toml: initial.z_m: 5000 m is below the floor of the bay grid (terrains/bay.asc), 947.85 m deep at x 17250 m, y 12300 m"),
        "{e}"
    );
    assert_eq!(
        outcome(&format!(
            "{base}x_m = 17250.0\ny_m = 12300.0\nz_m = 400.0\n"
        )),
        "ok"
    );
}

#[test]
fn a_mission_outside_the_terrain_is_refused() {
    let dubins = dubins();
    let e = outcome(&dubins.replace("x_m = 5.0\ny_m = 24.0", "x_m = 5.0\ny_m = 40.0"));
    assert_eq!(
        e,
        "w.toml: mission.waypoints[2].y_m: 40 m is outside the NPS pool (y from 0 to 35.84 m)"
    );
    let e = outcome(&dubins.replace("z_m = 1.4", "z_m = 3.0"));
    assert_eq!(
        e,
        "w.toml: mission.waypoints[1].z_m: 3 m is below the deepest water of the NPS pool (2.29 m), out of the vehicle's reach"
    );
    let e = outcome(&dubins.replace("z_m = 1.3", "z_m = -1.0"));
    assert!(
        e.starts_with("w.toml: mission.waypoints[2].z_m: -1 m is above the water surface"),
        "{e}"
    );
    let pool_box = std::fs::read_to_string(assets().join("pool-box.toml")).unwrap();
    assert_eq!(outcome(&pool_box), "ok");
    let e = outcome(&pool_box.replace("s0_m = 4.0", "s0_m = 4.0\npattern_scale = 2.0"));
    assert!(
        e.starts_with("w.toml: mission.pattern_scale: the Box pattern at scale 2 reaches (")
            && e.ends_with("outside the NPS pool (x from 0 to 18.4 m, y from 0 to 35.84 m)"),
        "{e}"
    );
    let e = outcome(&pool_box.replace("depth_m = 0.8", "depth_m = 2.5"));
    assert!(
        e.starts_with("w.toml: mission.depth_m: 2.5 m is below the deepest water of the NPS pool"),
        "{e}"
    );
    // A mission started by a command is held to the terrain too.
    let e = outcome(
        "vehicle = \"nps-auv-iii\"\nduration_s = 10.0\nterrain = \"pool\"\n\
         [[commands]]\nat_s = 1.0\nmission_start = { kind = \"waypoints\", speed_mps = 0.5, lookahead_m = 2.0, \
         waypoints = [{ x_m = 9.0, y_m = 10.0, z_m = 1.0 }, { x_m = 30.0, y_m = 10.0, z_m = 1.0 }] }\n",
    );
    assert_eq!(
        e,
        "w.toml: commands[0].mission_start.waypoints[1].x_m: 30 m is outside the NPS pool (x from 0 to 18.4 m)"
    );
}
