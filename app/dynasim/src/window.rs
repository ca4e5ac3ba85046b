//! The interactive window: winit for the window and its events, egui-winit for egui's input,
//! one wgpu device for the scene (the renderer's pipelines, drawn straight into the surface's
//! texture) and for egui (egui-wgpu, drawn over it). The session itself is a
//! [`dynasim_ui::App`]: the window only feeds it wall time and input and draws what it says.

use crate::painter::Painter;
use anyhow::{anyhow, Result};
use dynasim_render::{read_back, wgpu, Gpu, Picture, Renderer};
use dynasim_ui::App;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::{Window, WindowId};

/// How the window runs.
#[derive(Debug, Clone, Default)]
pub struct WindowOptions {
    /// Inner size in physical pixels.
    pub size: dynasim_ops::render_cmd::Size,
    /// Write the last presented frame (console included) here when the session ends.
    pub screenshot: Option<PathBuf>,
    /// Measure this many frames at 1× (after a short warm-up), print the figures and end.
    pub bench_frames: Option<u32>,
    /// Samples per pixel of the 3-D view; by default 4, or 1 on a software rasterizer.
    pub msaa: Option<u32>,
    /// After the session ends, keep the window open this long (s of wall time), showing its
    /// last frame (for a capture of the screen).
    pub linger_s: f64,
}

/// What a benchmark measured.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchReport {
    /// Frames measured.
    pub frames: usize,
    /// Median and 95th percentile of the time between frames (ms).
    pub p50_ms: f64,
    /// 95th percentile (ms).
    pub p95_ms: f64,
    /// Simulated time over wall time across the measured frames.
    pub real_time_factor: f64,
    /// The window's size and what drew it.
    pub setup: String,
    /// Where a median frame's time goes.
    pub split: FrameSplit,
}

/// Where a frame's wall time goes (ms), each part the median over the measured frames. On a
/// software rasterizer the two passes are waited for one at a time, so that each one's cost is
/// its own; on a GPU they overlap the next frame's work and the figures are what the CPU waits.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrameSplit {
    /// The physics steps the frame owed, and the panels' sampling of the run.
    pub advance_ms: f64,
    /// egui's layout of the console (the panels' `ui`).
    pub layout_ms: f64,
    /// egui's tessellation of the console's shapes into triangles.
    pub tessellate_ms: f64,
    /// The 3-D pass: terrain, vehicle, trails (encoded, submitted and finished).
    pub scene_ms: f64,
    /// egui's paint pass over it, with its buffer and texture uploads.
    pub egui_ms: f64,
    /// Acquiring the surface's texture and presenting it.
    pub present_ms: f64,
}

impl FrameSplit {
    /// The median of each part over `frames`.
    fn median(frames: &[FrameSplit]) -> FrameSplit {
        let m = |f: fn(&FrameSplit) -> f64| {
            let mut v: Vec<f64> = frames.iter().map(f).collect();
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied().unwrap_or(0.0)
        };
        FrameSplit {
            advance_ms: m(|f| f.advance_ms),
            layout_ms: m(|f| f.layout_ms),
            tessellate_ms: m(|f| f.tessellate_ms),
            scene_ms: m(|f| f.scene_ms),
            egui_ms: m(|f| f.egui_ms),
            present_ms: m(|f| f.present_ms),
        }
    }
}

impl std::fmt::Display for BenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "frames    {} at 1x: p50 {:.1} ms, p95 {:.1} ms per frame; real-time factor {:.3}\n\
             split     median ms: physics {:.1}, layout {:.1}, tessellate {:.1}, 3-D pass {:.1}, \
             egui pass {:.1}, acquire+present {:.1}\nsetup     {}",
            self.frames,
            self.p50_ms,
            self.p95_ms,
            self.real_time_factor,
            self.split.advance_ms,
            self.split.layout_ms,
            self.split.tessellate_ms,
            self.split.scene_ms,
            self.split.egui_ms,
            self.split.present_ms,
            self.setup
        )
    }
}

/// Why there is no window here, if there is none: no X11 or Wayland display.
pub fn no_display() -> Option<String> {
    let set = |v: &str| std::env::var_os(v).is_some_and(|x| !x.is_empty());
    if cfg!(target_os = "linux") && !set("DISPLAY") && !set("WAYLAND_DISPLAY") {
        Some("no display: neither DISPLAY nor WAYLAND_DISPLAY is set".into())
    } else {
        None
    }
}

/// What to say when the window cannot open: the cause, what to install, what still works.
fn cannot_open(cause: &str) -> anyhow::Error {
    anyhow!(
        "the window cannot open: {cause}. It needs an X11 or Wayland display and a graphics \
         adapter (without a GPU: `apt-get install mesa-vulkan-drivers`, and `xvfb` for a \
         virtual display: `xvfb-run -s \"-screen 0 1920x1080x24\" dynasim window`); the \
         headless commands still work: `dynasim run`, `dynasim render`, `dynasim check`"
    )
}

/// Runs `app` in a window until the session ends; returns the benchmark's figures if
/// `opts.bench_frames` asked for them.
pub fn run(app: App, opts: WindowOptions) -> Result<Option<BenchReport>> {
    if let Some(why) = no_display() {
        return Err(cannot_open(&why));
    }
    let event_loop = EventLoop::new().map_err(|e| cannot_open(&e.to_string()))?;
    let mut host = Host {
        app,
        opts,
        live: None,
        failed: None,
        last_frame: None,
        bench: Bench::default(),
        report: None,
        ended: None,
    };
    event_loop
        .run_app(&mut host)
        .map_err(|e| cannot_open(&e.to_string()))?;
    let finished = host.app.finish();
    if let Some(e) = host.failed {
        return Err(e);
    }
    finished.map_err(|e| anyhow!("rerun stream: {e}"))?;
    if let (Some(end_s), Some(fault)) = (host.app.exit_after_s, host.app.world.run.sim.fault()) {
        return Err(anyhow!(
            "the run stopped: {fault}; the session ended there, before --exit-after's {end_s} s"
        ));
    }
    Ok(host.report)
}

/// Frame times for `--bench-frames`.
#[derive(Debug, Default)]
struct Bench {
    frames: u64,
    intervals_ms: Vec<f64>,
    /// Each measured frame's split.
    splits: Vec<FrameSplit>,
    /// When the measured frames began, and the simulated time then.
    started: Option<(Instant, f64)>,
    last: Option<Instant>,
}

/// Frames run before the benchmark measures (shader compilation, first uploads).
const BENCH_WARM_UP: u64 = 30;

/// The window's state between events.
struct Host {
    app: App,
    opts: WindowOptions,
    live: Option<Live>,
    failed: Option<anyhow::Error>,
    last_frame: Option<Instant>,
    bench: Bench,
    report: Option<BenchReport>,
    /// When the session ended, if it has (the window lingers after it).
    ended: Option<Instant>,
}

/// A window with its surface and the two renderers on one device.
struct Live {
    window: Arc<Window>,
    instance: wgpu::Instance,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    scene: Renderer,
    egui_state: egui_winit::State,
    /// egui's textures (uploads, bind groups).
    egui: egui_wgpu::Renderer,
    /// egui's triangles.
    painter: Painter,
    /// The format the console is drawn through (the surface's, or its non-sRGB twin).
    console_format: wgpu::TextureFormat,
    scenery_generation: u64,
    /// The last frame's picture, kept only when a screenshot at the end is asked for.
    last_picture: Option<Picture>,
}

impl Live {
    fn gpu(&self) -> &Gpu {
        self.scene.gpu()
    }

    /// Opens the window and sets up its surface and renderers.
    fn open(el: &ActiveEventLoop, app: &App, opts: &WindowOptions) -> Result<Live> {
        let s = &app.start.scenario;
        let attrs = Window::default_attributes()
            .with_title(format!("dynasim — {}", s.model.spec.name))
            .with_inner_size(PhysicalSize::new(
                opts.size.width_px(),
                opts.size.height_px(),
            ));
        let window = Arc::new(
            el.create_window(attrs)
                .map_err(|e| cannot_open(&e.to_string()))?,
        );
        let mut desc = wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(
            el.owned_display_handle(),
        ));
        if std::env::var_os("WGPU_BACKEND").is_none() {
            desc.backends = wgpu::Backends::VULKAN | wgpu::Backends::GL;
        }
        let instance = wgpu::Instance::new(desc);
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| cannot_open(&format!("no surface for the window: {e}")))?;
        let gpu = pollster::block_on(Gpu::request(&instance, Some(&surface)))
            .map_err(|e| cannot_open(&e.to_string()))?;
        let caps = surface.get_capabilities(&gpu.adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(wgpu::TextureFormat::is_srgb)
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| cannot_open("the surface offers no texture format"))?;
        let size = window.inner_size();
        // On a software rasterizer the console is drawn through a view of the surface without
        // its sRGB encoding, in gamma space as egui paints (its preferred target): no colour
        // conversions per pixel on the CPU. A GPU draws it as before, through the sRGB view.
        let console_format = if gpu.software && format.is_srgb() {
            format.remove_srgb_suffix()
        } else {
            format
        };
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: if opts.bench_frames.is_some() {
                wgpu::PresentMode::AutoNoVsync
            } else {
                wgpu::PresentMode::AutoVsync
            },
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: if console_format != format {
                vec![console_format]
            } else {
                vec![]
            },
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&gpu.device, &config);
        let supported = gpu
            .adapter
            .get_texture_format_features(format)
            .flags
            .sample_count_supported(4);
        let samples = opts
            .msaa
            .unwrap_or(if gpu.software || !supported { 1 } else { 4 });
        let egui =
            egui_wgpu::Renderer::new(&gpu.device, format, egui_wgpu::RendererOptions::default());
        let mut painter = Painter::new(&gpu.device, console_format);
        painter.dithering = !gpu.software;
        let egui_ctx = egui::Context::default();
        let egui_state = egui_winit::State::new(
            egui_ctx,
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.device.limits().max_texture_dimension_2d as usize),
        );
        let mut scene = Renderer::on_device(gpu, format, samples);
        scene.set_scenery(&app.scenery.terrain.mesh, &app.scenery.water);
        Ok(Live {
            window,
            instance,
            surface,
            config,
            scene,
            egui_state,
            egui,
            painter,
            console_format,
            scenery_generation: app.scenery_generation,
            last_picture: None,
        })
    }

    /// What the status line says of the drawing.
    fn note(&self) -> String {
        let samples = self.scene.samples();
        let msaa = if samples > 1 {
            format!("MSAA {samples}×")
        } else if self.gpu().software {
            "MSAA off (software rasterizer)".into()
        } else {
            "MSAA off".into()
        };
        format!("{} · {msaa}", self.gpu().adapter_name)
    }

    fn resize(&mut self, size: PhysicalSize<u32>) {
        if size.width > 0 && size.height > 0 {
            self.config.width = size.width;
            self.config.height = size.height;
            self.surface.configure(&self.gpu().device, &self.config);
        }
    }

    /// The surface's next texture, reconfiguring or recreating the surface when it is
    /// outdated or lost; `None` to skip this frame.
    fn acquire(&mut self) -> Option<wgpu::SurfaceTexture> {
        match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) => Some(t),
            wgpu::CurrentSurfaceTexture::Suboptimal(t) => {
                drop(t);
                self.surface.configure(&self.gpu().device, &self.config);
                None
            }
            wgpu::CurrentSurfaceTexture::Outdated => {
                self.surface.configure(&self.gpu().device, &self.config);
                None
            }
            wgpu::CurrentSurfaceTexture::Lost => {
                if let Ok(s) = self.instance.create_surface(self.window.clone()) {
                    self.surface = s;
                    self.surface.configure(&self.gpu().device, &self.config);
                }
                None
            }
            _ => None,
        }
    }

    /// Draws one frame of `app` (egui's output already run) and presents it; with `keep`, also
    /// reads the same frame back. With `split`, times each part, waiting for each pass.
    fn draw(
        &mut self,
        app: &App,
        mut out: egui::FullOutput,
        keep: bool,
        mut split: Option<&mut FrameSplit>,
    ) -> Result<()> {
        if app.scenery_generation != self.scenery_generation {
            self.scene
                .set_scenery(&app.scenery.terrain.mesh, &app.scenery.water);
            self.scenery_generation = app.scenery_generation;
        }
        let ctx = self.egui_state.egui_ctx().clone();
        let ppp = out.pixels_per_point;
        let t0 = Instant::now();
        let mut shapes = out.shapes;
        crate::painter::cull_covered(&mut shapes);
        self.scene
            .cover(&crate::painter::opaque_rects(&shapes, ppp));
        let jobs = ctx.tessellate(shapes, ppp);
        let gpu = self.gpu().clone();
        if let Some(s) = split.as_deref_mut() {
            s.tessellate_ms = ms_since(t0);
        }
        let size = (self.config.width, self.config.height);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [size.0, size.1],
            pixels_per_point: ppp,
        };
        let (overlay, camera) = app.view();
        let f = app.scenery.frame(&overlay, &camera);
        let t0 = Instant::now();
        let frame = self.acquire();
        let acquire_ms = ms_since(t0);
        if let Some(frame) = frame {
            let view = frame
                .texture
                .create_view(&wgpu::TextureViewDescriptor::default());
            let console = self.console_view(&frame.texture);
            let views = (&view, &console);
            match split.as_deref_mut() {
                None => {
                    self.update_textures(&mut out.textures_delta);
                    let mut encoder = encoder(&gpu, "window");
                    self.encode(&mut encoder, views, (&camera, &f), &jobs, &screen);
                    gpu.queue.submit([encoder.finish()]);
                }
                Some(s) => {
                    // The same work, one pass at a time, each waited for.
                    let t0 = Instant::now();
                    let mut e = encoder(&gpu, "scene");
                    self.scene_pass(&mut e, &view, size, (&camera, &f));
                    gpu.queue.submit([e.finish()]);
                    wait(&gpu);
                    s.scene_ms = ms_since(t0);
                    let t0 = Instant::now();
                    self.update_textures(&mut out.textures_delta);
                    let mut e = encoder(&gpu, "egui");
                    self.painter
                        .prepare(&gpu.device, &gpu.queue, &jobs, size_px(&screen), ppp);
                    self.egui_pass(&mut e, &console);
                    gpu.queue.submit([e.finish()]);
                    wait(&gpu);
                    s.egui_ms = ms_since(t0);
                }
            }
            let t0 = Instant::now();
            self.window.pre_present_notify();
            gpu.queue.present(frame);
            if let Some(s) = split {
                s.present_ms = acquire_ms + ms_since(t0);
            }
        } else {
            self.update_textures(&mut out.textures_delta);
        }
        if keep {
            // The same frame again, into a texture that can be read back.
            let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("screenshot"),
                size: wgpu::Extent3d {
                    width: size.0,
                    height: size.1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: self.config.format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                // The console's view of it, when that is another format (a software rasterizer).
                view_formats: if self.console_format != self.config.format {
                    std::slice::from_ref(&self.console_format)
                } else {
                    &[]
                },
            });
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let console = self.console_view(&texture);
            let mut encoder = encoder(&gpu, "screenshot");
            self.encode(
                &mut encoder,
                (&view, &console),
                (&camera, &f),
                &jobs,
                &screen,
            );
            self.last_picture = Some(read_back(&gpu, encoder, &texture)?);
        }
        self.free_textures(&mut out.textures_delta);
        Ok(())
    }

    /// egui's new and changed textures, uploaded (before painting).
    fn update_textures(&mut self, delta: &mut egui::TexturesDelta) {
        let gpu = self.gpu().clone();
        for (id, deltas) in delta.set.drain() {
            for d in &deltas {
                self.egui.update_texture(&gpu.device, &gpu.queue, id, d);
            }
        }
    }

    /// egui's textures no longer needed, freed (after painting).
    fn free_textures(&mut self, delta: &mut egui::TexturesDelta) {
        for id in delta.free.drain() {
            self.egui.free_texture(&id);
        }
    }

    /// A view of `texture` in the console's format.
    fn console_view(&self, texture: &wgpu::Texture) -> wgpu::TextureView {
        texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(self.console_format),
            ..Default::default()
        })
    }

    /// Encodes the scene (`frame` seen from its camera) into the first view and the console
    /// over it into the second (two views of one texture).
    fn encode(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        views: (&wgpu::TextureView, &wgpu::TextureView),
        frame: (&dynasim_scene::Camera, &dynasim_scene::FrameMeshes),
        jobs: &[egui::ClippedPrimitive],
        screen: &egui_wgpu::ScreenDescriptor,
    ) {
        let gpu = self.gpu().clone();
        self.painter.prepare(
            &gpu.device,
            &gpu.queue,
            jobs,
            size_px(screen),
            screen.pixels_per_point,
        );
        let size = (screen.size_in_pixels[0], screen.size_in_pixels[1]);
        self.scene_pass(encoder, views.0, size, frame);
        self.egui_pass(encoder, views.1);
    }

    /// The 3-D pass into `view`.
    fn scene_pass(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        size: (u32, u32),
        frame: (&dynasim_scene::Camera, &dynasim_scene::FrameMeshes),
    ) {
        let (camera, f) = frame;
        self.scene.draw(
            encoder,
            view,
            size,
            camera,
            &f.style,
            &f.opaque,
            &f.translucent,
        );
    }

    /// The console's pass over what `view` holds.
    fn egui_pass(&self, encoder: &mut wgpu::CommandEncoder, view: &wgpu::TextureView) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("console"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            ..Default::default()
        });
        self.painter.paint(&mut pass, &self.egui);
    }
}

fn size_px(screen: &egui_wgpu::ScreenDescriptor) -> [u32; 2] {
    screen.size_in_pixels
}

fn encoder(gpu: &Gpu, label: &str) -> wgpu::CommandEncoder {
    gpu.device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(label) })
}

/// Waits for what was submitted to `gpu` to finish.
fn wait(gpu: &Gpu) {
    let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
}

fn ms_since(t0: Instant) -> f64 {
    t0.elapsed().as_secs_f64() * 1e3
}

impl Host {
    /// One frame: the steps wall time owes, the console, the picture.
    fn frame(&mut self, el: &ActiveEventLoop) {
        let Some(live) = self.live.as_mut() else {
            return;
        };
        let now = Instant::now();
        let wall_dt = self
            .last_frame
            .map_or(1.0 / 60.0, |t| (now - t).as_secs_f64());
        self.last_frame = Some(now);
        if let Some(ended) = self.ended {
            // Lingering: the last frame stays on screen, nothing runs.
            if (now - ended).as_secs_f64() >= self.opts.linger_s {
                el.exit();
            }
            std::thread::sleep(std::time::Duration::from_millis(15));
            return;
        }
        let profile = self.opts.bench_frames.is_some();
        let mut split = FrameSplit::default();
        let t0 = Instant::now();
        self.app.advance(wall_dt);
        split.advance_ms = ms_since(t0);
        let raw = live.egui_state.take_egui_input(&live.window);
        let ctx = live.egui_state.egui_ctx().clone();
        let app = &mut self.app;
        let t0 = Instant::now();
        let out = ctx.run_ui(raw, |ui| app.ui(ui));
        split.layout_ms = ms_since(t0);
        live.egui_state
            .handle_platform_output(&live.window, out.platform_output.clone());
        let minimised = live.config.width == 0 || live.window.inner_size().width == 0;
        let ending = self.app.exit;
        let shot = self.app.screenshot.take();
        let keep = shot.is_some() || (ending && self.opts.screenshot.is_some());
        if minimised {
            // Nothing to draw into; egui's textures still change.
            let mut out = out;
            live.update_textures(&mut out.textures_delta);
            live.free_textures(&mut out.textures_delta);
        } else if let Err(e) = live.draw(&self.app, out, keep, profile.then_some(&mut split)) {
            self.app.say(format!("drawing failed: {e}"), true);
        }
        if let (Some(path), Some(p)) = (shot, live.last_picture.as_ref()) {
            match p.save_with_format(&path, image::ImageFormat::Png) {
                Ok(()) => self
                    .app
                    .say(format!("screenshot {}", path.display()), false),
                Err(e) => self.app.say(format!("{}: {e}", path.display()), true),
            }
        }
        self.measure(now, split, el);
        if self.app.exit {
            self.end(el);
        }
    }

    /// The benchmark's bookkeeping: after the warm-up, the time between frames.
    fn measure(&mut self, now: Instant, split: FrameSplit, el: &ActiveEventLoop) {
        let Some(n) = self.opts.bench_frames else {
            return;
        };
        let b = &mut self.bench;
        b.frames += 1;
        if b.frames == BENCH_WARM_UP {
            b.started = Some((now, self.app.time_s()));
        } else if let Some(last) = b.last.filter(|_| b.started.is_some()) {
            b.intervals_ms.push((now - last).as_secs_f64() * 1e3);
            b.splits.push(split);
        }
        b.last = Some(now);
        if b.intervals_ms.len() >= n as usize {
            let (t0, sim0) = b.started.unwrap_or((now, 0.0));
            let mut sorted = b.intervals_ms.clone();
            sorted.sort_by(f64::total_cmp);
            let pick = |q: f64| sorted[((sorted.len() - 1) as f64 * q).round() as usize];
            let wall = (now - t0).as_secs_f64();
            let setup = self.live.as_ref().map_or_else(String::new, |l| {
                format!(
                    "{}x{} window, {}",
                    l.config.width,
                    l.config.height,
                    l.note()
                )
            });
            self.report = Some(BenchReport {
                frames: sorted.len(),
                p50_ms: pick(0.5),
                p95_ms: pick(0.95),
                real_time_factor: (self.app.time_s() - sim0) / wall.max(1e-9),
                setup,
                split: FrameSplit::median(&b.splits),
            });
            self.app.exit = true;
            self.end(el);
        }
    }

    /// Ends the session: the screenshot asked for, then the event loop (at once, or after
    /// lingering).
    fn end(&mut self, el: &ActiveEventLoop) {
        if self.ended.is_some() {
            return;
        }
        self.ended = Some(Instant::now());
        if let (Some(path), Some(live)) = (&self.opts.screenshot, &self.live) {
            match &live.last_picture {
                Some(p) => {
                    if let Err(e) = p.save_with_format(path, image::ImageFormat::Png) {
                        self.failed = Some(anyhow!(
                            "{}: cannot write the screenshot: {e}",
                            path.display()
                        ));
                    }
                }
                None => {
                    self.failed = Some(anyhow!(
                        "{}: no frame was presented to write",
                        path.display()
                    ))
                }
            }
        }
        println!(
            "ended     at t = {:.2} s ({} steps); the window closes in {} s",
            self.app.time_s(),
            self.app.world.run.sim.step_index(),
            self.opts.linger_s
        );
        use std::io::Write as _;
        let _ = std::io::stdout().flush();
        if self.opts.linger_s <= 0.0 {
            el.exit();
        }
    }
}

impl ApplicationHandler for Host {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.live.is_some() {
            return;
        }
        match Live::open(el, &self.app, &self.opts) {
            Ok(live) => {
                self.app.render_note = live.note();
                live.window.request_redraw();
                self.live = Some(live);
            }
            Err(e) => {
                self.failed = Some(e);
                el.exit();
            }
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(live) = self.live.as_mut() else {
            return;
        };
        let _ = live.egui_state.on_window_event(&live.window, &event);
        match event {
            WindowEvent::CloseRequested => {
                self.app.exit = true;
                self.end(el);
                el.exit();
            }
            WindowEvent::Resized(size) => live.resize(size),
            WindowEvent::ScaleFactorChanged { .. } => {
                let size = live.window.inner_size();
                live.resize(size);
            }
            WindowEvent::RedrawRequested => self.frame(el),
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _: &ActiveEventLoop) {
        if let Some(live) = &self.live {
            live.window.request_redraw();
        }
    }
}
