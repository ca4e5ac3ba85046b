//! Limits that inputs of every kind share (scenarios, missions, obstacles, platforms), so a
//! position one accepts is one every other accepts.

/// How far from the origin a start may be (m): 1000 km, a local frame (a terrain's own
/// extent is checked where the terrain is known).
pub const MAX_START_M: f64 = 1.0e6;
