//! Limits that inputs of every kind share (scenarios, missions, obstacles, platforms), so a
//! position one accepts is one every other accepts.

/// How far from the origin a start may be (m): 1000 km, a local frame (a terrain's own
/// extent is checked where the terrain is known).
pub const MAX_START_M: f64 = 1.0e6;

/// The most waypoints a mission may have: a survey of a few thousand legs fits; past this the
/// path generators' samples (and the Mission Planner's lists) grow past what a session holds.
pub const MAX_WAYPOINTS: usize = 10_000;

/// The most `[[obstacles]]` a scenario may have (each a collider and a mesh).
pub const MAX_OBSTACLES: usize = 1_000;

/// The most `[[commands]]` a scenario may have (a recording of a long session writes one per
/// operator action).
pub const MAX_COMMANDS: usize = 1_000_000;

/// The most `[[casualties]]` a scenario may have.
pub const MAX_CASUALTIES: usize = 1_000;

/// An error message if `count` items of `what` are more than `max`, naming both.
pub fn count_within(what: &str, count: usize, max: usize) -> Result<(), String> {
    if count > max {
        return Err(format!("{count} {what}, more than the limit of {max}"));
    }
    Ok(())
}

/// The longest name of a sonar (it becomes a CSV column `sonar_<name>_m` and a rerun entity).
pub const MAX_LABEL_CHARS: usize = 32;

/// The longest vehicle name (shown in summaries, looked up by `dynasim vehicles`).
pub const MAX_VEHICLE_NAME_CHARS: usize = 64;

/// The longest title (a study's `name`: shown on the progress line and in `dynasim check`).
pub const MAX_TITLE_CHARS: usize = 200;
