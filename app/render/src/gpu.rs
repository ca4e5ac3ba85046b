//! The wgpu side: an adapter (Mesa's lavapipe or llvmpipe on a machine without a GPU), the
//! pipelines of `shaders/scene.wgsl`, frames drawn into any texture view of the renderer's
//! format (the window's surface), and offscreen frames read back as RGBA images. Offscreen
//! pictures are anti-aliased with 4× multisampling; the window chooses its own sample count.

use dynasim_scene::camera::Camera;
use dynasim_scene::mesh::{Mesh, Vertex};
use dynasim_scene::scene::Style;
use wgpu::util::DeviceExt;

/// Why nothing could be drawn.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter at all.
    #[error(
        "no graphics adapter: wgpu found no GPU and no software rasterizer ({0}). On Debian or \
         Ubuntu install Mesa's: `apt-get install mesa-vulkan-drivers` (lavapipe, Vulkan) or \
         `apt-get install libegl-mesa0 libgl1-mesa-dri` (llvmpipe, GL/EGL)"
    )]
    NoAdapter(String),
    /// The adapter would not give a device.
    #[error("the adapter `{adapter}` gave no device: {message}")]
    NoDevice {
        /// Which adapter.
        adapter: String,
        /// Why.
        message: String,
    },
    /// Reading the frame back failed.
    #[error("reading the frame back from the GPU failed: {0}")]
    Readback(String),
    /// A picture size out of range.
    #[error("picture size {0}×{1}: expected 16..=8192 pixels on each side")]
    Size(u32, u32),
    /// A picture larger than the device takes.
    #[error("picture size {width}×{height}: the adapter takes at most {max} pixels a side")]
    DeviceLimit {
        /// Asked for.
        width: u32,
        /// Asked for.
        height: u32,
        /// The device's `max_texture_dimension_2d`.
        max: u32,
    },
    /// The GPU (or the host, for the picture read back) had not the memory, or refused what
    /// was asked of it.
    #[error("a {width}×{height} picture: {message}; ask for a smaller --size")]
    Memory {
        /// Asked for.
        width: u32,
        /// Asked for.
        height: u32,
        /// What failed.
        message: String,
    },
}

/// Scopes that catch a GPU allocation that fails and a request the device refuses (which
/// wgpu otherwise reports by panicking), popped by [`gpu_failure`].
fn catch_gpu_errors(device: &wgpu::Device) -> [wgpu::ErrorScopeGuard; 2] {
    [
        device.push_error_scope(wgpu::ErrorFilter::Validation),
        device.push_error_scope(wgpu::ErrorFilter::OutOfMemory),
    ]
}

/// The first error the scopes of [`catch_gpu_errors`] caught, if any.
fn gpu_failure(scopes: [wgpu::ErrorScopeGuard; 2]) -> Option<String> {
    let [validation, memory] = scopes;
    // Popped innermost first.
    let oom = pollster::block_on(memory.pop());
    let invalid = pollster::block_on(validation.pop());
    oom.or(invalid).map(|e| e.to_string())
}

/// Per-frame constants, as `Frame` in the shader.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct FrameUniform {
    view_proj: [[f32; 4]; 4],
    inv_view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    sun: [f32; 4],
    water: [f32; 4],
    params: [f32; 4],
}

/// The offscreen pictures' format.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Offscreen pictures' multisampling.
const SAMPLES: u32 = 4;

/// A mesh on the GPU.
struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

/// A device to draw with and what it is.
#[derive(Debug, Clone)]
pub struct Gpu {
    /// The adapter the device is on.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What wgpu drew with, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan)".
    pub adapter_name: String,
    /// Whether the adapter is a software rasterizer (lavapipe, llvmpipe): the window then
    /// spares multisampling.
    pub software: bool,
}

impl Gpu {
    /// The first adapter wgpu offers, with no surface: Vulkan first (lavapipe), then GL
    /// (llvmpipe through EGL). `WGPU_BACKEND` (vulkan, gl) overrides the choice.
    pub fn offscreen() -> Result<Gpu, RenderError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        if std::env::var_os("WGPU_BACKEND").is_none() {
            desc.backends = wgpu::Backends::VULKAN | wgpu::Backends::GL;
        }
        let instance = wgpu::Instance::new(desc);
        pollster::block_on(Gpu::request(&instance, None))
    }

    /// A device on an adapter of `instance` that can present to `surface`, if given.
    pub async fn request(
        instance: &wgpu::Instance,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Gpu, RenderError> {
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: surface,
                apply_limit_buckets: false,
            })
            .await
            .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let adapter_name = format!("{} ({:?})", info.name, info.backend);
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("dynasim"),
                required_limits: wgpu::Limits::downlevel_defaults()
                    .using_resolution(adapter.limits()),
                ..Default::default()
            })
            .await
            .map_err(|e| RenderError::NoDevice {
                adapter: adapter_name.clone(),
                message: e.to_string(),
            })?;
        Ok(Gpu {
            adapter,
            device,
            queue,
            adapter_name,
            software: info.device_type == wgpu::DeviceType::Cpu,
        })
    }
}

/// The multisampled colour and the depth targets of one frame size.
struct Targets {
    size: (u32, u32),
    msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
}

/// The renderer: pipelines for one target format and sample count, and the static meshes
/// (terrain, water) once uploaded.
pub struct Renderer {
    gpu: Gpu,
    /// What wgpu drew with, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan)".
    pub adapter_name: String,
    format: wgpu::TextureFormat,
    samples: u32,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    opaque: wgpu::RenderPipeline,
    water_pipeline: wgpu::RenderPipeline,
    glass: wgpu::RenderPipeline,
    sky: wgpu::RenderPipeline,
    cover_pipeline: wgpu::RenderPipeline,
    terrain: Option<GpuMesh>,
    water: Option<GpuMesh>,
    targets: Option<Targets>,
    /// Rectangles of the target that something opaque will cover (pixels: x0, y0, x1, y1).
    covered_px: Vec<[f32; 4]>,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("adapter", &self.adapter_name)
            .finish()
    }
}

/// An RGBA8 picture (sRGB), rows top to bottom.
pub type Picture = image::RgbaImage;

impl Renderer {
    /// An offscreen renderer on the first adapter wgpu offers ([`Gpu::offscreen`]), drawing
    /// 4× multisampled pictures.
    pub fn new() -> Result<Renderer, RenderError> {
        Ok(Renderer::on_device(
            Gpu::offscreen()?,
            COLOR_FORMAT,
            SAMPLES,
        ))
    }

    /// A renderer on `gpu` drawing into textures of `format` with `samples` per pixel (1 for
    /// none, 4).
    pub fn on_device(gpu: Gpu, format: wgpu::TextureFormat, samples: u32) -> Renderer {
        let device = &gpu.device;
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../../shaders/scene.wgsl").into()),
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame"),
            size: std::mem::size_of::<FrameUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("frame"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32x3, 2 => Float32x4, 3 => Float32x2
        ];
        let vertex_layout = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &attributes,
        })];
        let make = |label: &str,
                    vs: &str,
                    fs: &str,
                    buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                    blend: Option<wgpu::BlendState>,
                    depth_write: bool,
                    depth_compare: wgpu::CompareFunction,
                    writes: wgpu::ColorWrites| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(vs),
                    buffers,
                    compilation_options: Default::default(),
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(depth_compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(fs),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend,
                        write_mask: writes,
                    })],
                    compilation_options: Default::default(),
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let less = wgpu::CompareFunction::Less;
        let opaque = make(
            "opaque",
            "vs_main",
            "fs_main",
            &vertex_layout,
            None,
            true,
            less,
            wgpu::ColorWrites::ALL,
        );
        let water = make(
            "water",
            "vs_main",
            "fs_water",
            &vertex_layout,
            Some(wgpu::BlendState::ALPHA_BLENDING),
            false,
            less,
            wgpu::ColorWrites::ALL,
        );
        let glass = make(
            "glass",
            "vs_main",
            "fs_main",
            &vertex_layout,
            Some(wgpu::BlendState::ALPHA_BLENDING),
            false,
            less,
            wgpu::ColorWrites::ALL,
        );
        let sky = make(
            "sky",
            "vs_sky",
            "fs_sky",
            &[],
            None,
            false,
            wgpu::CompareFunction::LessEqual,
            wgpu::ColorWrites::ALL,
        );
        // Depth only, nearer than anything: what an opaque console panel will cover is not
        // shaded.
        let cover_layout = [Some(wgpu::VertexBufferLayout {
            array_stride: 8,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x2],
        })];
        let cover_pipeline = make(
            "cover",
            "vs_cover",
            "fs_cover",
            &cover_layout,
            None,
            true,
            wgpu::CompareFunction::Always,
            wgpu::ColorWrites::empty(),
        );
        Renderer {
            cover_pipeline,
            covered_px: Vec::new(),
            adapter_name: gpu.adapter_name.clone(),
            gpu,
            format,
            samples,
            uniform,
            bind_group,
            opaque,
            water_pipeline: water,
            glass,
            sky,
            terrain: None,
            water: None,
            targets: None,
        }
    }

    /// The device drawn with.
    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    /// Samples per pixel.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    fn upload(&self, mesh: &Mesh) -> Option<GpuMesh> {
        if mesh.indices.is_empty() {
            return None;
        }
        let vertices = self
            .gpu
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("vertices"),
                contents: bytemuck::cast_slice(&mesh.vertices),
                usage: wgpu::BufferUsages::VERTEX,
            });
        let indices = self
            .gpu
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("indices"),
                contents: bytemuck::cast_slice(&mesh.indices),
                usage: wgpu::BufferUsages::INDEX,
            });
        Some(GpuMesh {
            vertices,
            indices,
            count: mesh.indices.len() as u32,
        })
    }

    /// Says which rectangles of the next frames' target (pixels: x0, y0, x1, y1) something
    /// opaque drawn over the scene will cover (the console's panels): the scene is not shaded
    /// there. The picture is the same; on a software rasterizer the frame is cheaper.
    pub fn cover(&mut self, rects_px: &[[f32; 4]]) {
        self.covered_px.clear();
        self.covered_px.extend_from_slice(rects_px);
    }

    /// Uploads the static meshes drawn in every later frame: the terrain (opaque) and the
    /// water (translucent).
    pub fn set_scenery(&mut self, terrain: &Mesh, water: &Mesh) {
        self.terrain = self.upload(terrain);
        self.water = self.upload(water);
    }

    /// Draws the scenery and `overlay` (opaque) and `translucent` (blended, after the sky)
    /// seen by `camera` into `target`, a view of a `size` texture of the renderer's format,
    /// with `encoder`.
    #[allow(clippy::too_many_arguments)]
    pub fn draw(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: (u32, u32),
        camera: &Camera,
        style: &Style,
        overlay: &Mesh,
        translucent: &Mesh,
    ) {
        let (width, height) = size;
        let vp = camera.view_proj(f64::from(width.max(1)) / f64::from(height.max(1)));
        let sun = glam::DVec3::new(-0.3, 0.4, -1.0).normalize();
        let water_rgb = dynasim_scene::mesh::srgb(20, 90, 110);
        let u = FrameUniform {
            view_proj: vp.as_mat4().to_cols_array_2d(),
            inv_view_proj: vp.inverse().as_mat4().to_cols_array_2d(),
            eye: camera.eye.extend(1.0).as_vec4().to_array(),
            sun: sun.extend(0.0).as_vec4().to_array(),
            water: [
                water_rgb[0],
                water_rgb[1],
                water_rgb[2],
                style.attenuation_per_m as f32,
            ],
            params: [style.contour_m as f32, 1.0, 0.0, 0.0],
        };
        self.gpu
            .queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&u));
        self.ensure_targets(size);
        let overlay = self.upload(overlay);
        let translucent = self.upload(translucent);
        let cover = self.cover_mesh(size);
        let Some(t) = self.targets.as_ref() else {
            return;
        };
        let (view, resolve_target) = match &t.msaa {
            Some(msaa) => (msaa, Some(target)),
            None => (target, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: match t.msaa {
                        Some(_) => wgpu::StoreOp::Discard,
                        None => wgpu::StoreOp::Store,
                    },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &t.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        pass.set_bind_group(0, &self.bind_group, &[]);
        if let Some((buffer, count)) = &cover {
            pass.set_pipeline(&self.cover_pipeline);
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.draw(0..*count, 0..1);
        }
        pass.set_pipeline(&self.opaque);
        for m in [self.terrain.as_ref(), overlay.as_ref()]
            .into_iter()
            .flatten()
        {
            pass.set_vertex_buffer(0, m.vertices.slice(..));
            pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..m.count, 0, 0..1);
        }
        pass.set_pipeline(&self.sky);
        pass.draw(0..3, 0..1);
        if let Some(m) = translucent.as_ref() {
            pass.set_pipeline(&self.glass);
            pass.set_vertex_buffer(0, m.vertices.slice(..));
            pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..m.count, 0, 0..1);
        }
        if let Some(m) = self.water.as_ref() {
            pass.set_pipeline(&self.water_pipeline);
            pass.set_vertex_buffer(0, m.vertices.slice(..));
            pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..m.count, 0, 0..1);
        }
    }

    /// The covered rectangles as two triangles each in clip space, for a target of `size`.
    fn cover_mesh(&self, size: (u32, u32)) -> Option<(wgpu::Buffer, u32)> {
        let (w, h) = (size.0.max(1) as f32, size.1.max(1) as f32);
        let mut v: Vec<[f32; 2]> = Vec::with_capacity(self.covered_px.len() * 6);
        for &[x0, y0, x1, y1] in &self.covered_px {
            let (x0, x1) = (x0.clamp(0.0, w), x1.clamp(0.0, w));
            let (y0, y1) = (y0.clamp(0.0, h), y1.clamp(0.0, h));
            if x1 <= x0 || y1 <= y0 {
                continue;
            }
            let ndc = |x: f32, y: f32| [2.0 * x / w - 1.0, 1.0 - 2.0 * y / h];
            let (a, b, c, d) = (ndc(x0, y0), ndc(x1, y0), ndc(x1, y1), ndc(x0, y1));
            v.extend([a, b, c, a, c, d]);
        }
        if v.is_empty() {
            return None;
        }
        let buffer = self
            .gpu
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("cover"),
                contents: bytemuck::cast_slice(&v),
                usage: wgpu::BufferUsages::VERTEX,
            });
        Some((buffer, v.len() as u32))
    }

    /// The multisampled colour and depth textures for frames of `size`, made when the size
    /// changes.
    fn ensure_targets(&mut self, size: (u32, u32)) {
        if self.targets.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let texture = |label: &str, format, usage| {
            self.gpu
                .device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: size.0.max(1),
                        height: size.1.max(1),
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: self.samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        self.targets = Some(Targets {
            size,
            msaa: (self.samples > 1).then(|| texture("msaa", self.format, attachment)),
            depth: texture("depth", DEPTH_FORMAT, attachment),
        });
    }

    /// Draws the scenery and `overlay` seen by `camera` into a `width` × `height` picture
    /// (an offscreen renderer's: its format must be [`COLOR_FORMAT`]).
    pub fn render(
        &mut self,
        camera: &Camera,
        style: &Style,
        overlay: &Mesh,
        translucent: &Mesh,
        width: u32,
        height: u32,
    ) -> Result<Picture, RenderError> {
        if !(16..=8192).contains(&width) || !(16..=8192).contains(&height) {
            return Err(RenderError::Size(width, height));
        }
        let max = self.gpu.device.limits().max_texture_dimension_2d;
        if width > max || height > max {
            return Err(RenderError::DeviceLimit { width, height, max });
        }
        let scopes = catch_gpu_errors(&self.gpu.device);
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let resolved = self.gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("frame"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: self.format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = resolved.create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        self.draw(
            &mut encoder,
            &view,
            (width, height),
            camera,
            style,
            overlay,
            translucent,
        );
        if let Some(message) = gpu_failure(scopes) {
            // Targets that could not be made are made anew next time.
            self.targets = None;
            return Err(RenderError::Memory {
                width,
                height,
                message,
            });
        }
        read_back(&self.gpu, encoder, &resolved)
    }
}

/// Copies `texture` (RGBA8 or BGRA8, one sample) into a picture, after `encoder`'s work.
pub fn read_back(
    gpu: &Gpu,
    mut encoder: wgpu::CommandEncoder,
    texture: &wgpu::Texture,
) -> Result<Picture, RenderError> {
    let (width, height) = (texture.width(), texture.height());
    let size = wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    };
    // Rows padded to 256 bytes for the copy.
    let row = 4 * width;
    let padded =
        row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let memory = |message: String| RenderError::Memory {
        width,
        height,
        message,
    };
    let scopes = catch_gpu_errors(&gpu.device);
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: u64::from(padded) * u64::from(height),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(height),
            },
        },
        size,
    );
    gpu.queue.submit([encoder.finish()]);
    if let Some(message) = gpu_failure(scopes) {
        return Err(memory(message));
    }
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    rx.recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let data = slice
        .get_mapped_range()
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let bytes = row as usize * height as usize;
    let mut pixels = Vec::new();
    pixels.try_reserve_exact(bytes).map_err(|_| {
        memory(format!(
            "the host has not the {} MiB to read it back",
            bytes >> 20
        ))
    })?;
    for r in 0..height as usize {
        let start = r * padded as usize;
        pixels.extend_from_slice(&data[start..start + row as usize]);
    }
    drop(data);
    buffer.unmap();
    if matches!(
        texture.format(),
        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
    ) {
        for px in pixels.chunks_exact_mut(4) {
            px.swap(0, 2);
        }
    }
    Picture::from_raw(width, height, pixels)
        .ok_or_else(|| RenderError::Readback("short frame buffer".into()))
}

/// The environment variable to set, before any thread starts, so that making a graphics
/// instance prints nothing where nothing is wrong; `None` where none is needed.
///
/// wgpu enables `VK_KHR_wayland_surface` on every Vulkan instance. Mesa's device-select layer
/// (an implicit Vulkan layer, on wherever Mesa's drivers are installed) then connects to a
/// Wayland compositor to learn which GPU drives the display, and libwayland prints
/// `error: XDG_RUNTIME_DIR is invalid or not set in the environment.` when it cannot even look
/// for one: on a server, in CI, over ssh. Where no Wayland connection is possible (no
/// `XDG_RUNTIME_DIR`, no `WAYLAND_SOCKET`, no absolute `WAYLAND_DISPLAY`) the layer has nothing
/// to find, so it is switched off with Mesa's own `NODEVICE_SELECT=1`; wgpu then chooses the
/// adapter itself, as it does everywhere else. A user who asked Mesa for a device
/// (`MESA_VK_DEVICE_SELECT`, `DRI_PRIME`) or set `NODEVICE_SELECT` keeps the layer as set.
pub fn quiet_instance_env() -> Option<(&'static str, &'static str)> {
    let set = |k: &str| std::env::var_os(k).is_some_and(|v| !v.is_empty());
    let wayland_possible = set("XDG_RUNTIME_DIR")
        || set("WAYLAND_SOCKET")
        || std::env::var_os("WAYLAND_DISPLAY")
            .is_some_and(|d| std::path::Path::new(&d).is_absolute());
    let asked = ["NODEVICE_SELECT", "MESA_VK_DEVICE_SELECT", "DRI_PRIME"]
        .iter()
        .any(|k| std::env::var_os(k).is_some());
    (!wayland_possible && !asked).then_some(("NODEVICE_SELECT", "1"))
}
