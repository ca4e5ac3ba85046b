//! The example scenarios of `assets/scenarios`, embedded in the module so that an installed
//! wheel has them (`dynasim.examples`).

use pyo3::prelude::*;

/// Each example's name (its file's stem) and text.
const EXAMPLES: [(&str, &str); 13] = [
    (
        "casualty-hardover",
        include_str!("../../../assets/scenarios/casualty-hardover.toml"),
    ),
    (
        "default",
        include_str!("../../../assets/scenarios/default.toml"),
    ),
    (
        "drift-in-current",
        include_str!("../../../assets/scenarios/drift-in-current.toml"),
    ),
    (
        "nav-survey",
        include_str!("../../../assets/scenarios/nav-survey.toml"),
    ),
    (
        "nav-terrain",
        include_str!("../../../assets/scenarios/nav-terrain.toml"),
    ),
    (
        "one-hour",
        include_str!("../../../assets/scenarios/one-hour.toml"),
    ),
    (
        "platform-cage",
        include_str!("../../../assets/scenarios/platform-cage.toml"),
    ),
    (
        "platform-recovery",
        include_str!("../../../assets/scenarios/platform-recovery.toml"),
    ),
    (
        "pool-box",
        include_str!("../../../assets/scenarios/pool-box.toml"),
    ),
    (
        "pool-obstacle",
        include_str!("../../../assets/scenarios/pool-obstacle.toml"),
    ),
    (
        "pool-waypoints-dubins",
        include_str!("../../../assets/scenarios/pool-waypoints-dubins.toml"),
    ),
    (
        "session",
        include_str!("../../../assets/scenarios/session.toml"),
    ),
    (
        "turning-circle-nps-auv",
        include_str!("../../../assets/scenarios/turning-circle-nps-auv.toml"),
    ),
];

/// The example scenarios: (name, TOML text), in name order.
#[pyfunction]
pub fn example_scenarios() -> Vec<(&'static str, &'static str)> {
    EXAMPLES.to_vec()
}
