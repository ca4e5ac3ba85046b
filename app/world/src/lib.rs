//! dynasim's world: the terrains the vehicle swims in. Elevation grids (read from and written to
//! ESRI ASCII grids), the analytic NPS pool, and the built-in synthetic Monterey Harbor and Bay.
//! The collision world (rapier3d) holds their surfaces and the user's obstacles; [`WorldRun`]
//! steps a scenario in it: contacts, sonar ray casts, the obstacle avoider.
//!
//! Frames: a grid is in its own local frame, x east and y north from its lower-left corner,
//! elevation positive up with the water surface at 0. The simulation works in NED; a point
//! `(north, east)` of the world is `(y, x)` of the grid, and depth is minus elevation.

pub mod collision;
pub mod esri;
pub mod geotiff;
pub mod grid;
pub mod patterns;
pub mod pool;
pub mod run;
pub mod terrain;
pub mod water;

pub use grid::ElevationGrid;
pub use run::{prepare, WorldRun, WorldSnapshot};
pub use terrain::Terrain;
