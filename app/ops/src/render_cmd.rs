//! `dynasim render` (one picture of a scenario at a moment) and `dynasim run --frames` (a PNG
//! sequence): the headless side of the renderer.

use anyhow::{bail, Context, Result};
use dynasim_render::{Picture, SceneRenderer};
use dynasim_scene::camera::parse_view;
use dynasim_scene::{overlay, CameraKind, Tracker};
use dynasim_sim::Scenario;
use dynasim_world::{Terrain, WorldRun};
use std::path::Path;

/// A picture request: camera, its dials, size.
#[derive(Debug, Clone)]
pub struct Shot {
    /// Which camera.
    pub camera: CameraKind,
    /// `--view` dials over the defaults, if given.
    pub view: Option<String>,
    /// Width and height.
    pub size: Size,
}

/// Parses `30s`, `30`, `1.5s`, `2m`, `1h` into seconds.
pub fn parse_time_s(text: &str) -> Result<f64> {
    let t = text.trim();
    let (num, scale) = if let Some(n) = t.strip_suffix("ms") {
        (n, 0.001)
    } else if let Some(n) = t.strip_suffix("min") {
        (n, 60.0)
    } else if let Some(n) = t.strip_suffix('s') {
        (n, 1.0)
    } else if let Some(n) = t.strip_suffix('m') {
        (n, 60.0)
    } else if let Some(n) = t.strip_suffix('h') {
        (n, 3600.0)
    } else {
        (t, 1.0)
    };
    let v: f64 = num
        .trim()
        .parse()
        .with_context(|| format!("`{text}`: expected a time such as 30s, 1.5s, 2m"))?;
    if !(v.is_finite() && v >= 0.0) {
        bail!("`{text}`: expected a time of 0 or more");
    }
    Ok(v * scale)
}

/// A picture's size in pixels: 16 to 8192 on each side (the largest texture every GPU backend
/// takes). Built by [`Size::new`] or parsed from `1280x720`; never out of range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size {
    width_px: u32,
    height_px: u32,
}

impl Size {
    /// The fewest pixels on a side.
    pub const MIN_PX: u32 = 16;
    /// The most pixels on a side.
    pub const MAX_PX: u32 = 8192;
    /// 1280x720, the command line's default.
    pub const HD: Size = Size {
        width_px: 1280,
        height_px: 720,
    };

    /// `width_px` by `height_px`, each from [`Size::MIN_PX`] to [`Size::MAX_PX`].
    pub fn new(width_px: u32, height_px: u32) -> Result<Size> {
        let range = Size::MIN_PX..=Size::MAX_PX;
        if !range.contains(&width_px) || !range.contains(&height_px) {
            bail!(
                "{width_px}x{height_px}: expected {}..={} pixels on each side",
                Size::MIN_PX,
                Size::MAX_PX
            );
        }
        Ok(Size {
            width_px,
            height_px,
        })
    }

    /// Width (pixels).
    pub fn width_px(self) -> u32 {
        self.width_px
    }

    /// Height (pixels).
    pub fn height_px(self) -> u32 {
        self.height_px
    }

    /// (width, height) in pixels.
    pub fn pixels(self) -> (u32, u32) {
        (self.width_px, self.height_px)
    }
}

impl Default for Size {
    /// [`Size::HD`].
    fn default() -> Size {
        Size::HD
    }
}

impl std::fmt::Display for Size {
    /// `1280x720`, as [`Size::from_str`](std::str::FromStr) reads it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}", self.width_px, self.height_px)
    }
}

impl std::str::FromStr for Size {
    type Err = anyhow::Error;

    /// Parses `1280x720` (or `1280X720`).
    fn from_str(text: &str) -> Result<Size> {
        let (w, h) = text
            .split_once(['x', 'X'])
            .with_context(|| format!("`{text}`: expected WIDTHxHEIGHT, e.g. 1280x720"))?;
        let px = |s: &str| -> Result<u32> {
            s.trim()
                .parse()
                .with_context(|| format!("`{text}`: `{s}` is not a whole number of pixels"))
        };
        Size::new(px(w)?, px(h)?).with_context(|| format!("`{text}`"))
    }
}

/// Parses `1280x720` (the command line's `--size`).
pub fn parse_size(text: &str) -> Result<Size> {
    text.parse()
}

/// The most pictures `dynasim run --frames` may write: an hour at 25 frames a second, and
/// about 100 GB of 1280x720 PNGs.
pub const MAX_FRAMES: f64 = 100_000.0;

/// The pictures `--frames` writes of a run of `duration_s` at one every `every_s` (above 0),
/// or an error past [`MAX_FRAMES`] naming the flag.
pub fn frame_count(duration_s: f64, every_s: f64, every_text: &str) -> Result<u64> {
    if every_s <= 0.0 {
        bail!("--every: expected a time above 0, got {every_text}");
    }
    let frames = (duration_s / every_s).floor() + 1.0;
    if frames > MAX_FRAMES {
        bail!(
            "--every {every_text}: {} s at one picture every {every_s} s is {frames:.0} \
             pictures, more than the limit of {MAX_FRAMES}; give a longer --every",
            duration_s
        );
    }
    Ok(frames as u64)
}

/// Parses `external`, `cockpit` or `follow`.
pub fn parse_camera(text: &str) -> Result<CameraKind> {
    Ok(match text {
        "external" => CameraKind::External,
        "cockpit" => CameraKind::Cockpit,
        "follow" => CameraKind::Follow,
        other => bail!("--camera `{other}`: expected external, cockpit or follow"),
    })
}

/// The renderer for a scenario's world, printing the adapter it found.
pub fn scene_renderer(scenario: &Scenario, terrain: Option<&Terrain>) -> Result<SceneRenderer> {
    let mut r = SceneRenderer::new(terrain, scenario.initial_state.position_ned_m)?;
    r.scenery.obstacles = scenario.spec.obstacles.clone();
    eprintln!("adapter   {}", r.adapter_name());
    Ok(r)
}

/// One picture of `w` as `shot` asks.
pub fn picture(
    r: &mut SceneRenderer,
    w: &WorldRun,
    tracker: &Tracker,
    shot: &Shot,
) -> Result<Picture> {
    let o = overlay(w, tracker);
    let mut view = r.default_view(shot.camera, w.run.sim.model.spec.length_m);
    if let Some(v) = &shot.view {
        view = parse_view(v, view).map_err(|e| anyhow::anyhow!("--view: {e}"))?;
    }
    let camera = r.camera(shot.camera, view, &o);
    Ok(r.render(&o, &camera, shot.size.width_px(), shot.size.height_px())?)
}

/// Runs `scenario` to `at_s` (or its end) and returns the picture there.
pub fn render_at(
    scenario: &Scenario,
    terrain: Option<Terrain>,
    at_s: f64,
    shot: &Shot,
) -> Result<Picture> {
    let mut r = scene_renderer(scenario, terrain.as_ref())?;
    let mut w = WorldRun::new(scenario, terrain);
    let mut tracker = Tracker::new(0.2);
    tracker.observe(&w);
    while !w.finished() && w.run.sim.time_s() + 0.5 * w.run.sim.dt_s < at_s {
        w.step()?;
        tracker.observe(&w);
    }
    picture(&mut r, &w, &tracker, shot)
}

/// Writes `picture` as PNG.
pub fn save(picture: &Picture, path: &Path) -> Result<()> {
    picture
        .save_with_format(path, image::ImageFormat::Png)
        .with_context(|| format!("{}: cannot write the PNG", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_sizes_and_cameras_parse() {
        assert_eq!(parse_time_s("30s").unwrap(), 30.0);
        assert_eq!(parse_time_s("2m").unwrap(), 120.0);
        assert_eq!(parse_time_s("1.5").unwrap(), 1.5);
        assert!(parse_time_s("soon")
            .unwrap_err()
            .to_string()
            .contains("expected a time"));
        assert_eq!(parse_size("1280x720").unwrap().pixels(), (1280, 720));
        assert_eq!(parse_size("1280x720").unwrap().to_string(), "1280x720");
        assert!(parse_size("1280").is_err());
        let small = parse_size("9x9").unwrap_err();
        assert!(format!("{small:#}").contains("16..=8192"), "{small:#}");
        assert!(Size::new(8193, 100).is_err());
        assert_eq!(Size::new(16, 8192).unwrap().pixels(), (16, 8192));
        assert_eq!(parse_camera("cockpit").unwrap(), CameraKind::Cockpit);
        assert!(parse_camera("drone").is_err());
    }
}
