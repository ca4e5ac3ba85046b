//! dynasim's renderer: the scene of [`dynasim_scene`] drawn with wgpu, offscreen into pictures
//! or into a texture the window presents. The terrain lit and tinted by depth with contour
//! lines, the pool's tiled walls and floor, the water surface from above and below, underwater
//! attenuation, the sky; the vehicle with its fins deflected and screws turned; the reference
//! path, waypoints and trail as tubes; obstacles, collision markers and sonar beams. Shaders in
//! `/shaders`.
//!
//! Depends on wgpu, glam and the sim, world and scene crates; not on winit or egui.

pub mod frame;
pub mod gpu;

pub use frame::SceneRenderer;
pub use gpu::{quiet_instance_env, read_back, Gpu, Picture, RenderError, Renderer};
pub use wgpu;
