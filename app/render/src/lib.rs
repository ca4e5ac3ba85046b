//! dynasim's renderer: the 3-D scene in wgpu, drawn offscreen into pictures (the interactive
//! window draws the same scene into its surface). The terrain lit and tinted by depth with
//! contour lines, the pool's tiled walls and floor, the water surface from above and below,
//! underwater attenuation, the sky; the vehicle built from its vehicle file with its fins
//! deflected and screws turned; the reference path, waypoints and trail as tubes; obstacles,
//! collision markers and sonar beams. DYNASIM's cameras ([`camera`]). Shaders in `/shaders`.
//!
//! Depends on wgpu, glam and the sim and world crates; not on winit or egui.

pub mod camera;
pub mod frame;
pub mod gpu;
pub mod mesh;
pub mod scene;

pub use camera::{Camera, CameraMode, ExternalView};
pub use frame::{overlay, CameraKind, SceneRenderer, Tracker};
pub use gpu::{Picture, RenderError, Renderer};
