//! Frames of a run: [`SceneRenderer`] holds a terrain's [`Scenery`] on the GPU and draws any
//! moment of a run (its [`Overlay`]) from any camera, into a picture or into a texture.

use crate::gpu::{Picture, RenderError, Renderer};
use dynasim_scene::camera::{Camera, ExternalView};
use dynasim_scene::scene::Overlay;
use dynasim_scene::{CameraKind, Scenery};
use dynasim_world::Terrain;
use glam::DVec3;

/// A terrain's scenery on the GPU, ready to draw frames.
pub struct SceneRenderer {
    renderer: Renderer,
    /// What is drawn in every frame (terrain, water, obstacles) and how frames are framed.
    pub scenery: Scenery,
}

impl std::fmt::Debug for SceneRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SceneRenderer")
            .field("renderer", &self.renderer)
            .field("scenery", &self.scenery)
            .finish()
    }
}

impl SceneRenderer {
    /// An offscreen renderer for `terrain` (open water round `start` when `None`).
    pub fn new(terrain: Option<&Terrain>, start: DVec3) -> Result<SceneRenderer, RenderError> {
        Ok(SceneRenderer::with_renderer(
            Renderer::new()?,
            Scenery::new(terrain, start),
        ))
    }

    /// `scenery` drawn by `renderer` (the window's, on its device and surface format).
    pub fn with_renderer(mut renderer: Renderer, scenery: Scenery) -> SceneRenderer {
        renderer.set_scenery(&scenery.terrain.mesh, &scenery.water);
        SceneRenderer { renderer, scenery }
    }

    /// Another terrain's scenery (the window's terrain switch).
    pub fn set_scenery(&mut self, scenery: Scenery) {
        self.renderer
            .set_scenery(&scenery.terrain.mesh, &scenery.water);
        self.scenery = scenery;
    }

    /// The renderer (its device, format and sample count).
    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }

    /// The adapter drawing the frames.
    pub fn adapter_name(&self) -> &str {
        &self.renderer.adapter_name
    }

    /// DYNASIM's start-up dials for this terrain (external) or this vehicle (follow).
    pub fn default_view(&self, kind: CameraKind, vehicle_length_m: f64) -> ExternalView {
        self.scenery.default_view(kind, vehicle_length_m)
    }

    /// The camera for `kind` and `view` looking at `overlay`'s vehicle.
    pub fn camera(&self, kind: CameraKind, view: ExternalView, overlay: &Overlay) -> Camera {
        self.scenery.camera(kind, view, overlay)
    }

    /// Draws `overlay` from `camera` into a `width` × `height` picture.
    pub fn render(
        &mut self,
        overlay: &Overlay,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<Picture, RenderError> {
        let f = self.scenery.frame(overlay, camera);
        self.renderer
            .render(camera, &f.style, &f.opaque, &f.translucent, width, height)
    }

    /// Draws `overlay` from `camera` into `target` (a view of a `size` texture of the
    /// renderer's format) with `encoder`.
    pub fn draw(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: (u32, u32),
        overlay: &Overlay,
        camera: &Camera,
    ) {
        let f = self.scenery.frame(overlay, camera);
        self.renderer.draw(
            encoder,
            target,
            size,
            camera,
            &f.style,
            &f.opaque,
            &f.translucent,
        );
    }
}
