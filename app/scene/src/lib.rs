//! What dynasim draws, as plain data and CPU meshes, with no GPU in it: the triangle meshes of
//! the terrain, the vehicle (hull, fins, screws), paths, trails, obstacles and sonar beams
//! ([`mesh`], [`scene`]); DYNASIM's cameras ([`camera`]); what a moment of a run shows
//! ([`track`]). The renderer uploads these meshes to wgpu; the rerun stream sends them to
//! rerun; the window's mouse picks through the cameras.
//!
//! Depends on glam, bytemuck and the sim and world crates only.

pub mod camera;
pub mod mesh;
pub mod scene;
pub mod scenery;
pub mod track;

pub use camera::{Camera, CameraMode, ExternalView};
pub use scenery::{FrameMeshes, Scenery};
pub use track::{overlay, CameraKind, Tracker};
