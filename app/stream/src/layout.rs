//! What each frame sends for a run as it is configured ([`Layout`]), laid out anew when a
//! mission starts or stops or a sonar is switched, with the series' names and the default
//! blueprint.

#[allow(unused_imports)]
use super::*;

/// What each frame sends for a run as it is configured: the actuators and sonars behind the
/// entities fed every frame ([`Layout::of`] also gives the worker's [`Feed`] of them).
#[derive(Debug)]
pub(crate) struct Layout {
    /// Values a frame.
    pub(crate) width: usize,
    /// The fins' actuator indices.
    pub(crate) fins: Vec<usize>,
    /// The propellers' actuator indices.
    pub(crate) props: Vec<usize>,
    /// Whether there are guidance errors and points (a mission).
    pub(crate) guided: bool,
    /// The sonars switched on (their beams go in one entity).
    pub(crate) sonars_on: Vec<usize>,
    /// Their mounts and axes in the body frame.
    pub(crate) beams_body: Vec<(DVec3, DVec3)>,
    /// Whether the run has a recovery platform (its pose is fed every frame).
    pub(crate) platform: bool,
    /// Whether the run navigates (`[navigation]`): the estimate's pose, its position's 3σ
    /// ellipsoid and its error are fed every frame.
    pub(crate) navigated: bool,
}

/// The series of `plots/innovations`: each aiding sensor's latest residual, measured minus
/// predicted (held between its readings; NaN before its first).
pub(crate) const INNOVATIONS: [&str; 8] = [
    "USBL north (m)",
    "USBL east (m)",
    "USBL down (m)",
    "DVL u (m/s)",
    "DVL v (m/s)",
    "DVL w (m/s)",
    "depth (m)",
    "compass (rad)",
];

impl Layout {
    pub(crate) fn of(w: &WorldRun) -> (Layout, Feed) {
        let sim = &w.run.sim;
        let model = &sim.model;
        let fins: Vec<usize> = (0..model.actuators.len())
            .filter(|&i| model.actuators[i].kind == ActuatorKind::Fin)
            .collect();
        let props: Vec<usize> = (0..model.actuators.len())
            .filter(|&i| model.actuators[i].kind == ActuatorKind::Propeller)
            .collect();
        // The entities fed every frame, in the order `frame` writes their values.
        let mut tracks = vec![Track::new("world/vehicle", Kind::Pose, 7)];
        for f in &model.spec.fins {
            let axis = DVec3::from_array(f.span_axis).normalize_or_zero();
            tracks.push(Track::new(
                format!("world/vehicle/fins/{}", f.name),
                Kind::Turn { axis: f3(axis) },
                1,
            ));
        }
        for &i in &fins {
            let path = format!("plots/fins/{}", model.actuators[i].name);
            tracks.push(Track::scalars(path, 2));
        }
        for &i in &props {
            let path = format!("plots/rpm/{}", model.actuators[i].name);
            tracks.push(Track::scalars(path, 2));
        }
        tracks.push(Track::scalars("plots/velocity", 6));
        tracks.push(Track::scalars("plots/acceleration", 6));
        let guided = w.run.mission.is_some();
        if guided {
            tracks.push(Track::scalars("plots/errors", 3));
            for name in ["image_point", "los_point", "forerunner"] {
                tracks.push(Track::new(format!("world/guidance/{name}"), Kind::Point, 3));
            }
        }
        let sonars_on: Vec<usize> = (0..w.sensors.spec.sonar.len())
            .filter(|&k| w.sensors.spec.sonar[k].enabled)
            .collect();
        if !sonars_on.is_empty() {
            tracks.push(Track::new(
                "world/vehicle/sonar",
                Kind::Beams,
                6 * sonars_on.len(),
            ));
        }
        for s in &w.sensors.spec.sonar {
            tracks.push(Track::scalars(format!("plots/sonar/{}", s.name), 1));
        }
        let platform = w.platform.is_some();
        if platform {
            tracks.push(Track::new("world/platform", Kind::Pose, 7));
        }
        let navigated = w.run.navigation.is_some();
        if navigated {
            tracks.push(Track::new("world/estimate", Kind::Pose, 7));
            tracks.push(Track::new("world/estimate_3sigma", Kind::Ellipsoid, 10));
            tracks.push(Track::scalars("plots/navigation", 2));
            tracks.push(Track::scalars("plots/innovations", INNOVATIONS.len()));
        }
        let feed = Feed { tracks };
        let beams_body = sonars_on
            .iter()
            .map(|&k| {
                let s = &w.sensors.spec.sonar[k];
                let axis = beam_axis_body(s.bearing_deg.to_radians(), s.elevation_deg.to_radians());
                (
                    s.position_body_m.map_or(DVec3::ZERO, DVec3::from_array),
                    axis,
                )
            })
            .collect();
        let layout = Layout {
            width: feed.width(),
            fins,
            props,
            guided,
            sonars_on,
            beams_body,
            platform,
            navigated,
        };
        (layout, feed)
    }
}

impl RerunStream {
    /// The run's configuration changed (a mission started or stopped, a sonar was switched):
    /// what is sent each frame is laid out anew, from the next frame on.
    pub(crate) fn reconfigure(&mut self, w: &WorldRun) -> Result<(), StreamError> {
        self.flush()?;
        self.worker.finish()?;
        let (layout, feed) = Layout::of(w);
        self.worker = Worker::start(self.rec.clone(), feed)?;
        self.pending = Frames::default();
        self.layout = layout;
        self.log_names(w)
    }

    /// Whether `w` has what the present layout was made for.
    pub(crate) fn laid_out_for(&self, w: &WorldRun) -> bool {
        let mut on = w
            .sensors
            .spec
            .sonar
            .iter()
            .enumerate()
            .filter(|(_, s)| s.enabled)
            .map(|(k, _)| k);
        self.layout.guided == w.run.mission.is_some()
            && on.by_ref().eq(self.layout.sonars_on.iter().copied())
    }

    /// The names of the plotted series and of the sonar beams, for the present layout.
    pub(crate) fn log_names(&mut self, w: &WorldRun) -> Result<(), StreamError> {
        let rec = &self.rec;
        let pair = |a: &str, b: &str| rerun::SeriesLines::new().with_names([a, b]);
        let model = &w.run.sim.model;
        for &i in &self.layout.fins {
            let p = format!("plots/fins/{}", model.actuators[i].name);
            rec.log_static(p.as_str(), &pair("actual (deg)", "command (deg)"))?;
        }
        for &i in &self.layout.props {
            let p = format!("plots/rpm/{}", model.actuators[i].name);
            rec.log_static(p.as_str(), &pair("actual (rpm)", "command (rpm)"))?;
        }
        let triple = |a: &str, b: &str, c: &str| rerun::SeriesLines::new().with_names([a, b, c]);
        rec.log_static(
            "plots/velocity",
            &rerun::SeriesLines::new().with_names([
                "u (m/s)",
                "v (m/s)",
                "w (m/s)",
                "p (rad/s)",
                "q (rad/s)",
                "r (rad/s)",
            ]),
        )?;
        if self.layout.navigated {
            rec.log_static(
                "plots/navigation",
                &pair("error from the truth (m)", "horizontal 3σ (m)"),
            )?;
            rec.log_static(
                "plots/innovations",
                &rerun::SeriesLines::new().with_names(INNOVATIONS),
            )?;
        }
        rec.log_static(
            "plots/acceleration",
            &rerun::SeriesLines::new().with_names([
                "du/dt (m/s²)",
                "dv/dt (m/s²)",
                "dw/dt (m/s²)",
                "dp/dt (rad/s²)",
                "dq/dt (rad/s²)",
                "dr/dt (rad/s²)",
            ]),
        )?;
        if !self.layout.sonars_on.is_empty() {
            let names = self
                .layout
                .sonars_on
                .iter()
                .map(|&k| rerun::Text::from(format!("sonar {}", w.sensors.spec.sonar[k].name)));
            rec.log_static(
                "world/vehicle/sonar",
                &rerun::LineStrips3D::update_fields()
                    .with_labels(names)
                    .with_colors([rerun::Color::from_rgb(80, 220, 255)]),
            )?;
        }
        if self.layout.guided {
            rec.log_static(
                "plots/errors",
                &triple("along-track (m)", "cross-track (m)", "vertical (m)"),
            )?;
        }
        Ok(())
    }

    /// The default layout: the 3-D view beside the time series.
    pub(crate) fn send_layout(&self) -> Result<(), StreamError> {
        use rerun::blueprint::{Blueprint, Horizontal, Spatial3DView, TimeSeriesView, Vertical};
        let plots = Vertical::new([
            TimeSeriesView::new("Fins").with_origin("plots/fins").into(),
            TimeSeriesView::new("RPM").with_origin("plots/rpm").into(),
            TimeSeriesView::new("Velocities")
                .with_origin("plots/velocity")
                .into(),
            TimeSeriesView::new("Guidance errors")
                .with_origin("plots/errors")
                .into(),
        ]);
        let layout = Horizontal::new([
            Spatial3DView::new("World").with_origin("world").into(),
            plots.into(),
        ])
        .with_column_shares([0.6, 0.4]);
        // Simulated seconds as the timeline the viewer opens on (not the tick counter).
        let blueprint = Blueprint::new(layout)
            .with_time_panel(rerun::blueprint::TimePanel::new().with_timeline("sim_time"));
        let mut msgs = blueprint::messages(&blueprint)?;
        blueprint::whole_run_in_plots(&mut msgs.0, "sim_time")?;
        self.rec.send_blueprint(msgs.0, msgs.1);
        Ok(())
    }
}
