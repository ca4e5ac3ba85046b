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
    /// Width and height (pixels).
    pub size: (u32, u32),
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

/// Parses `1280x720`.
pub fn parse_size(text: &str) -> Result<(u32, u32)> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .with_context(|| format!("`{text}`: expected WIDTHxHEIGHT, e.g. 1280x720"))?;
    let px = |s: &str| -> Result<u32> {
        s.trim()
            .parse()
            .with_context(|| format!("`{text}`: `{s}` is not a whole number of pixels"))
    };
    let (w, h) = (px(w)?, px(h)?);
    if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
        bail!("`{text}`: expected 16..=8192 pixels on each side");
    }
    Ok((w, h))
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
    Ok(r.render(&o, &camera, shot.size.0, shot.size.1)?)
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
        assert_eq!(parse_size("1280x720").unwrap(), (1280, 720));
        assert!(parse_size("1280").is_err());
        assert!(parse_size("9x9")
            .unwrap_err()
            .to_string()
            .contains("16..=8192"));
        assert_eq!(parse_camera("cockpit").unwrap(), CameraKind::Cockpit);
        assert!(parse_camera("drone").is_err());
    }
}
