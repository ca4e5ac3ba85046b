//! The console's painter: egui's triangles drawn over the 3-D view with `shaders/console.wgsl`.
//!
//! Why not egui-wgpu's own renderer: on a software rasterizer (lavapipe, llvmpipe) its shader
//! costs most of a frame. Its fragment shader branches on a uniform to a manual four-tap
//! bilinear filter that llvmpipe evaluates alongside the hardware sample, and into an sRGB
//! target every pixel is converted to linear, encoded back and decoded again to blend. With
//! the Control Panel, Velocities and Sonar open at 1280×720 its pass took 48 ms of an 80 ms
//! frame on this project's 2-core machine. This painter has one pipeline with the same colour
//! arithmetic as egui-wgpu (premultiplied vertex colours times the texture, in gamma space),
//! and the window gives it, on a software rasterizer, a view of the surface without the sRGB
//! encoding (egui's preferred gamma-space target, no dithering), which brings that pass to
//! about 17 ms; on a GPU it draws through the sRGB view with dithering, pixel for pixel as
//! egui-wgpu does. (Splitting flat fills into a pipeline without the texture fetch paid only
//! while the target was sRGB; in gamma space the extra draw calls cost more than it saves.)
//!
//! egui-wgpu's [`egui_wgpu::Renderer`] still owns the textures (uploads, frees, bind groups):
//! this painter's pipeline declares the same bind group layout, which wgpu deduplicates, so
//! egui-wgpu's bind groups bind to it.

use dynasim_render::wgpu;
use egui::epaint::{Primitive, Vertex};
use egui::{ClippedPrimitive, TextureId};
use std::num::NonZeroU64;
use std::ops::Range;

/// One draw: a run of triangles of one kind under one clip rectangle.
#[derive(Debug, Clone, PartialEq)]
struct Draw {
    /// x, y, width, height in pixels.
    scissor: [u32; 4],
    /// The texture.
    texture: TextureId,
    /// Into the frame's index buffer.
    indices: Range<u32>,
}

/// The uniform block of `console.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Locals {
    screen_size_points: [f32; 2],
    dithering: u32,
    unused: u32,
}

/// Draws egui's output with two pipelines (flat and textured).
pub struct Painter {
    pipeline: wgpu::RenderPipeline,
    locals: wgpu::Buffer,
    locals_group: wgpu::BindGroup,
    vertices: Option<wgpu::Buffer>,
    indices: Option<wgpu::Buffer>,
    draws: Vec<Draw>,
    /// Dither to eight bits (egui-wgpu's default); off on a software rasterizer, where it is
    /// a per-pixel cost that moves a colour by at most one level.
    pub dithering: bool,
    /// The frame's vertices and indices, kept to reuse their allocations.
    vertex_data: Vec<Vertex>,
    index_data: Vec<u32>,
}

impl Painter {
    /// A painter drawing into textures of `format`.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Painter {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("console.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../../shaders/console.wgsl").into()),
        });
        let locals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("console locals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    has_dynamic_offset: false,
                    min_binding_size: NonZeroU64::new(std::mem::size_of::<Locals>() as u64),
                    ty: wgpu::BufferBindingType::Uniform,
                },
                count: None,
            }],
        });
        // egui-wgpu's texture bind group layout, entry for entry (texture, sampler, flags).
        let texture_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("console texture"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        multisampled: false,
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        has_dynamic_offset: false,
                        min_binding_size: NonZeroU64::new(16),
                        ty: wgpu::BufferBindingType::Uniform,
                    },
                    count: None,
                },
            ],
        });
        let locals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("console locals"),
            size: std::mem::size_of::<Locals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let locals_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("console locals"),
            layout: &locals_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: locals.as_entire_binding(),
            }],
        });
        let linear = if format.is_srgb() { "linear" } else { "gamma" };
        // Premultiplied alpha, as egui paints.
        let blend = wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::OneMinusDstAlpha,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
        };
        let pipeline = |label: &str,
                        groups: &[Option<&wgpu::BindGroupLayout>],
                        vs: String,
                        fs: String,
                        blend: Option<wgpu::BlendState>| {
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: groups,
                immediate_size: 0,
            });
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some(&vs),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<Vertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Uint32],
                    })],
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: None,
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(&fs),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        Painter {
            pipeline: pipeline(
                "console",
                &[Some(&locals_layout), Some(&texture_layout)],
                "vs_main".into(),
                format!("fs_textured_{linear}"),
                Some(blend),
            ),
            locals,
            locals_group,
            vertices: None,
            indices: None,
            draws: Vec::new(),
            dithering: true,
            vertex_data: Vec::new(),
            index_data: Vec::new(),
        }
    }

    /// Uploads `jobs` for the next [`Painter::paint`] into a target of `size_px`.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        jobs: &[ClippedPrimitive],
        size_px: [u32; 2],
        pixels_per_point: f32,
    ) {
        let locals = Locals {
            screen_size_points: [
                size_px[0] as f32 / pixels_per_point,
                size_px[1] as f32 / pixels_per_point,
            ],
            dithering: u32::from(self.dithering),
            unused: 0,
        };
        queue.write_buffer(&self.locals, 0, bytemuck::bytes_of(&locals));
        let (draws, vertices, indices) =
            (&mut self.draws, &mut self.vertex_data, &mut self.index_data);
        split(jobs, size_px, pixels_per_point, draws, vertices, indices);

        upload(
            device,
            queue,
            &mut self.vertices,
            bytemuck::cast_slice(vertices),
            wgpu::BufferUsages::VERTEX,
        );
        upload(
            device,
            queue,
            &mut self.indices,
            bytemuck::cast_slice(indices),
            wgpu::BufferUsages::INDEX,
        );
    }

    /// Draws what [`Painter::prepare`] uploaded, with the textures `egui` holds.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>, egui: &egui_wgpu::Renderer) {
        let (Some(vertices), Some(indices)) = (&self.vertices, &self.indices) else {
            return;
        };
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.locals_group, &[]);
        for d in &self.draws {
            let Some(t) = egui.texture(&d.texture) else {
                continue;
            };
            pass.set_bind_group(1, &t.bind_group, &[]);
            let [x, y, w, h] = d.scissor;
            pass.set_scissor_rect(x, y, w, h);
            pass.draw_indexed(d.indices.clone(), 0, 0..1);
        }
    }
}

/// The rectangles (pixels: x0, y0, x1, y1) that `shapes` paint in an opaque flat colour: the
/// console's panel and status-line fills, whose interiors hide the 3-D view completely. Only
/// the interior is counted (inside the rounded corners and the anti-aliased edge), and only
/// where the fill is fully opaque now (a panel fading in or out is not), so the 3-D pass may
/// leave these pixels unshaded without changing the picture. Small rectangles are left out.
pub fn opaque_rects(shapes: &[egui::epaint::ClippedShape], ppp: f32) -> Vec<[f32; 4]> {
    const MAX_RECTS: usize = 64;
    let mut out = Vec::new();
    let mut stack: Vec<(&egui::Shape, egui::Rect)> = shapes
        .iter()
        .filter(|s| s.transform_after_tessellation == egui::emath::TSTransform::IDENTITY)
        .map(|s| (&s.shape, s.clip_rect))
        .collect();
    stack.reverse();
    while let Some((shape, clip)) = stack.pop() {
        match shape {
            egui::Shape::Vec(v) => stack.extend(v.iter().rev().map(|s| (s, clip))),
            egui::Shape::Rect(r) => {
                if let Some(inner) = interior(r, clip).filter(|_| out.len() < MAX_RECTS) {
                    out.push([
                        (inner.min.x * ppp).ceil(),
                        (inner.min.y * ppp).ceil(),
                        (inner.max.x * ppp).floor(),
                        (inner.max.y * ppp).floor(),
                    ]);
                }
            }
            _ => {}
        }
    }
    out
}

/// The interior of `r` within `clip` if it is an opaque flat fill (points): inside its
/// rounded corners and its anti-aliased edge; at least [`MIN_COVER_AREA`].
fn interior(r: &egui::epaint::RectShape, clip: egui::Rect) -> Option<egui::Rect> {
    let flat = r.fill.a() == 255 && r.brush.is_none() && r.blur_width == 0.0 && r.angle == 0.0;
    if !flat {
        return None;
    }
    let corner = [
        r.corner_radius.nw,
        r.corner_radius.ne,
        r.corner_radius.sw,
        r.corner_radius.se,
    ]
    .into_iter()
    .map(f32::from)
    .fold(0.0, f32::max);
    let inner = r.rect.shrink(corner + 1.0).intersect(clip);
    (inner.is_positive() && inner.area() >= MIN_COVER_AREA).then_some(inner)
}

/// Drops from `shapes` every shape that an opaque fill painted after it covers completely (a
/// panel's contents under another panel): its pixels would all be painted over, so the picture
/// is the same with less to draw when windows overlap. Returns how many were dropped.
pub fn cull_covered(shapes: &mut Vec<egui::epaint::ClippedShape>) -> usize {
    // The opaque interiors, each with the index of the shape that paints it.
    let mut covers: Vec<(usize, egui::Rect)> = Vec::new();
    for (k, s) in shapes.iter().enumerate() {
        if let Some(r) = opaque_interior(s) {
            covers.push((k, r));
        }
    }
    if covers.is_empty() {
        return 0;
    }
    let before = shapes.len();
    let mut k = 0;
    shapes.retain(|s| {
        let index = k;
        k += 1;
        let seen = s.shape.visual_bounding_rect().intersect(s.clip_rect);
        // Nothing of it shows anyway, or a later opaque interior hides all of it.
        let hidden = covers
            .iter()
            .any(|&(j, r)| j > index && seen.is_positive() && r.contains_rect(seen));
        !hidden
    });
    before - shapes.len()
}

/// The interior of `s` if it is an opaque flat rectangle drawn as it is (points).
fn opaque_interior(s: &egui::epaint::ClippedShape) -> Option<egui::Rect> {
    match &s.shape {
        egui::Shape::Rect(r)
            if s.transform_after_tessellation == egui::emath::TSTransform::IDENTITY =>
        {
            interior(r, s.clip_rect)
        }
        _ => None,
    }
}

/// Smaller opaque fills (points²) are not counted as covering anything.
const MIN_COVER_AREA: f32 = 2000.0;

/// Writes `data` into `buffer`, growing it (to a power of two) when it is too small.
fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    buffer: &mut Option<wgpu::Buffer>,
    data: &[u8],
    usage: wgpu::BufferUsages,
) {
    if data.is_empty() {
        return;
    }
    let size = (data.len() as u64).next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT);
    if buffer.as_ref().is_none_or(|b| b.size() < size) {
        *buffer = Some(device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("console mesh"),
            size: size.next_power_of_two(),
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        }));
    }
    if let Some(b) = buffer {
        if data.len() as u64 == size {
            queue.write_buffer(b, 0, data);
        } else {
            let mut padded = data.to_vec();
            padded.resize(size as usize, 0);
            queue.write_buffer(b, 0, &padded);
        }
    }
}

/// A clip rectangle in points as a scissor in pixels (x, y, width, height), clamped to the
/// target.
fn scissor(clip: egui::Rect, ppp: f32, size_px: [u32; 2]) -> [u32; 4] {
    let px = |v: f32, max: u32| ((v * ppp).round().max(0.0) as u32).min(max);
    let x0 = px(clip.min.x, size_px[0]);
    let y0 = px(clip.min.y, size_px[1]);
    let x1 = px(clip.max.x, size_px[0]).max(x0);
    let y1 = px(clip.max.y, size_px[1]).max(y0);
    [x0, y0, x1 - x0, y1 - y0]
}

/// `jobs` as draws in paint order, one per texture and clip rectangle, with one vertex and
/// one index list for all of them (each mesh's indices moved to its place in the list).
fn split(
    jobs: &[ClippedPrimitive],
    size_px: [u32; 2],
    ppp: f32,
    draws: &mut Vec<Draw>,
    vertices: &mut Vec<Vertex>,
    indices: &mut Vec<u32>,
) {
    draws.clear();
    vertices.clear();
    indices.clear();
    for job in jobs {
        let Primitive::Mesh(mesh) = &job.primitive else {
            continue;
        };
        let rect = scissor(job.clip_rect, ppp, size_px);
        if rect[2] == 0 || rect[3] == 0 || mesh.indices.is_empty() {
            continue;
        }
        let base = vertices.len() as u32;
        let n = mesh.vertices.len() as u32;
        vertices.extend_from_slice(&mesh.vertices);
        let at = indices.len() as u32;
        // An index past the mesh's vertices would read another mesh's: such a triangle is
        // left out.
        for tri in mesh.indices.chunks_exact(3) {
            if tri.iter().all(|&i| i < n) {
                indices.extend(tri.iter().map(|&i| base + i));
            }
        }
        let end = indices.len() as u32;
        match draws.last_mut() {
            Some(d) if d.texture == mesh.texture_id && d.scissor == rect && d.indices.end == at => {
                d.indices.end = end;
            }
            _ if end > at => draws.push(Draw {
                scissor: rect,
                texture: mesh.texture_id,
                indices: at..end,
            }),
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::epaint::{Mesh, WHITE_UV};
    use egui::{pos2, Color32, Rect};

    fn mesh(texture: TextureId, corners: &[(egui::Pos2, Color32)]) -> Mesh {
        let mut m = Mesh::with_texture(texture);
        for (k, &(uv, color)) in corners.iter().enumerate() {
            m.vertices.push(Vertex {
                pos: pos2(1.0, 1.0),
                uv,
                color,
            });
            if k % 3 == 2 {
                let b = k as u32 - 2;
                m.indices.extend([b, b + 1, b + 2]);
            }
        }
        m
    }

    fn job(m: Mesh, clip: Rect) -> ClippedPrimitive {
        ClippedPrimitive {
            clip_rect: clip,
            primitive: Primitive::Mesh(m),
        }
    }

    #[test]
    fn meshes_join_into_one_draw_per_texture_and_clip_in_paint_order() {
        let w = (WHITE_UV, Color32::from_gray(27));
        let all = Rect::from_min_max(pos2(0.0, 0.0), pos2(100.0, 50.0));
        let font = TextureId::default();
        let picture = TextureId::User(7);
        let mut broken = mesh(font, &[w, w, w, w, w, w]);
        broken.indices[4] = 99;
        let jobs = [
            job(mesh(font, &[w, w, w, w, w, w]), all),
            // the same texture and clip: the same draw
            job(mesh(font, &[w, w, w]), all),
            job(mesh(picture, &[w, w, w]), all),
            // another clip rectangle starts another draw
            job(
                mesh(font, &[w, w, w]),
                Rect::from_min_max(pos2(10.0, 10.0), pos2(20.0, 20.0)),
            ),
            // an empty clip rectangle draws nothing
            job(
                mesh(font, &[w, w, w]),
                Rect::from_min_max(pos2(5.0, 5.0), pos2(5.0, 9.0)),
            ),
            // a triangle indexing past its mesh is left out, the rest drawn
            job(broken, all),
        ];
        let (mut d, mut v, mut i) = (Vec::new(), Vec::new(), Vec::new());
        split(&jobs, [200, 100], 2.0, &mut d, &mut v, &mut i);
        let kinds: Vec<_> = d.iter().map(|d| (d.texture, d.indices.clone())).collect();
        assert_eq!(
            kinds,
            [
                (font, 0..9),
                (picture, 9..12),
                (font, 12..15),
                (font, 15..18),
            ]
        );
        assert_eq!(d[0].scissor, [0, 0, 200, 100]);
        assert_eq!(d[2].scissor, [20, 20, 20, 20]);
        // Indices point at each mesh's own vertices in the joined list.
        assert_eq!(&i[9..12], &[9, 10, 11]);
        assert_eq!(&i[12..15], &[12, 13, 14]);
        assert_eq!(
            &i[15..18],
            &[15, 16, 17],
            "the broken mesh's first triangle"
        );
        assert_eq!(v.len(), 21, "the empty clip's vertices are left out");
    }

    #[test]
    fn shapes_hidden_under_a_later_opaque_fill_are_dropped_and_no_others() {
        use egui::epaint::{ClippedShape, CornerRadius, Shape};
        let screen = Rect::from_min_max(pos2(0.0, 0.0), pos2(800.0, 600.0));
        let at = |x0: f32, y0: f32, x1: f32, y1: f32, c: Color32| ClippedShape {
            clip_rect: screen,
            shape: Shape::rect_filled(
                Rect::from_min_max(pos2(x0, y0), pos2(x1, y1)),
                CornerRadius::same(6),
                c,
            ),
            transform_after_tessellation: egui::emath::TSTransform::IDENTITY,
        };
        let grey = Color32::from_gray(27);
        let half = Color32::from_rgba_premultiplied(10, 10, 10, 128);
        let mut shapes = vec![
            at(20.0, 20.0, 60.0, 40.0, grey), // a lower window's widget, hidden below
            at(150.0, 150.0, 260.0, 190.0, grey), // partly outside the upper window: kept
            at(0.0, 0.0, 200.0, 200.0, grey), // the upper window's opaque fill
            at(30.0, 30.0, 50.0, 50.0, grey), // its own contents, painted after: kept
            at(300.0, 300.0, 500.0, 500.0, half), // translucent: covers nothing
            at(320.0, 320.0, 330.0, 330.0, grey), // under a translucent fill: kept
        ];
        let keep: Vec<Rect> = [1, 2, 3, 4, 5]
            .iter()
            .map(|&k| shapes[k].shape.visual_bounding_rect())
            .collect();
        assert_eq!(cull_covered(&mut shapes), 1);
        let left: Vec<Rect> = shapes
            .iter()
            .map(|s| s.shape.visual_bounding_rect())
            .collect();
        assert_eq!(left, keep);
    }

    #[test]
    fn scissors_round_and_clamp_to_the_target() {
        let r = Rect::from_min_max(pos2(-5.0, 2.2), pos2(700.0, 10.4));
        assert_eq!(scissor(r, 1.0, [640, 480]), [0, 2, 640, 8]);
        let inverted = Rect::from_min_max(pos2(50.0, 50.0), pos2(40.0, 40.0));
        assert_eq!(scissor(inverted, 1.0, [640, 480])[2..], [0, 0]);
    }
}
