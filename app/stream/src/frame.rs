//! Each frame's numbers, the paths and waypoints, the trail and the events as they happen.

#[allow(unused_imports)]
use super::*;

impl RerunStream {
    /// Copies a frame's numbers for the worker, in the feed's order (see `new`).
    pub(crate) fn frame(&mut self, w: &WorldRun) -> Result<(), StreamError> {
        let sim = &w.run.sim;
        let (t, tick) = (
            sim.time_s() + self.offset.0,
            sim.step_index() as i64 + self.offset.1,
        );
        self.last = (t, tick);
        let s = &sim.state;
        self.frames += 1;
        let f = &mut self.pending;
        f.times_s.push(t);
        f.ticks.push(tick);
        let v = &mut f.values;
        let start = v.len();
        let (p, q) = (s.position_ned_m, s.world_from_body);
        v.extend_from_slice(&[p.x, p.y, p.z, q.x, q.y, q.z, q.w]);
        let acts = &sim.actuators.actuators;
        v.extend(self.layout.fins.iter().map(|&i| acts[i].actual));
        let limited = |i: usize| {
            let a = &acts[i];
            (a.actual, a.command.clamp(-a.spec.limit, a.spec.limit))
        };
        for &i in &self.layout.fins {
            let (actual, cmd) = limited(i);
            v.extend_from_slice(&[actual.to_degrees(), cmd.to_degrees()]);
        }
        for &i in &self.layout.props {
            let (actual, cmd) = limited(i);
            v.extend_from_slice(&[actual, cmd]);
        }
        v.extend_from_slice(&s.nu);
        v.extend_from_slice(&sim.step_acceleration());
        if self.layout.guided {
            // Errors, then the image point, LOS point and forerunner; NaN where absent.
            let out = w.run.mission.as_ref().and_then(|m| m.last);
            let nan3 = [f64::NAN; 3];
            let pt = |p: Option<DVec3>| p.map_or(nan3, |p| p.to_array());
            let e = out.map(|o| o.errors);
            v.extend_from_slice(&e.map_or(nan3, |e| [e.along_m, e.cross_m, e.vertical_m]));
            v.extend_from_slice(&pt(e.map(|e| e.closest_ned_m)));
            v.extend_from_slice(&pt(out.and_then(|o| o.los_point_ned_m)));
            v.extend_from_slice(&pt(out.and_then(|o| o.forerunner_ned_m)));
        }
        // Each beam in the body frame, from its mount along its axis to the echo of its last
        // ping or to its range (so that it changes only when an echo does), once every sonar
        // switched on has pinged.
        let sonar = &w.sensors;
        if !self.layout.sonars_on.is_empty() {
            let pinged = self
                .layout
                .sonars_on
                .iter()
                .all(|&k| sonar.readings.sonars[k].at_s >= 0.0);
            for (&k, &(o, axis)) in self.layout.sonars_on.iter().zip(&self.layout.beams_body) {
                let (spec, r) = (&sonar.spec.sonar[k], &sonar.readings.sonars[k]);
                let reach = r
                    .hit_ned_m
                    .map_or(spec.max_range_m, |h| h.distance(r.axis_ned.0));
                let end = o + axis * reach;
                if pinged {
                    v.extend_from_slice(&[o.x, o.y, o.z, end.x, end.y, end.z]);
                } else {
                    v.extend_from_slice(&[f64::NAN; 6]);
                }
            }
        }
        v.extend(
            sonar
                .readings
                .sonars
                .iter()
                .map(|r| r.range_m.unwrap_or(f64::NAN)),
        );
        if let (true, Some(pw)) = (self.layout.platform, &w.platform) {
            // The platform's frame: where its recovery point is and how it is turned.
            let pose = pw.platform.pose(sim.time_s());
            let q = pose.world_from_platform();
            let o = pose.origin_ned_m;
            v.extend_from_slice(&[o.x, o.y, o.z, q.x, q.y, q.z, q.w]);
        }
        if let (true, Some(n)) = (self.layout.navigated, &w.run.navigation) {
            // Where the vehicle thinks it is, and how far that is from where it is.
            let f = &n.filter;
            let (o, q) = (f.position_ned_m, f.world_from_body);
            v.extend_from_slice(&[o.x, o.y, o.z, q.x, q.y, q.z, q.w]);
            let (half, axes) = f.position_ellipsoid_3sigma();
            v.extend_from_slice(&[o.x, o.y, o.z, half.x, half.y, half.z]);
            v.extend_from_slice(&[axes.x, axes.y, axes.z, axes.w]);
            let three_sigma = 3.0 * f.sigma(0).hypot(f.sigma(1));
            v.extend_from_slice(&[(s.position_ned_m - o).length(), three_sigma]);
            let inn = &n.innovations;
            let three = |x: Option<([f64; 3], f64)>| x.map_or([f64::NAN; 3], |(r, _)| r);
            v.extend_from_slice(&three(inn.usbl));
            v.extend_from_slice(&three(inn.dvl));
            v.push(inn.depth.map_or(f64::NAN, |d| d.0));
            v.push(inn.compass.map_or(f64::NAN, |c| c.0));
        }
        debug_assert_eq!(v.len() - start, self.layout.width, "a frame's values");
        self.paths(w, t, tick)?;
        Ok(())
    }

    /// The path (when it changes), the emergency waypoints, the trail.
    pub(crate) fn paths(&mut self, w: &WorldRun, t: f64, tick: i64) -> Result<(), StreamError> {
        let rec = &self.rec;
        // Logged at the frame's time (set only when something is logged: it costs).
        let mut timed = false;
        let mut at_frame = || {
            if !timed {
                rec.set_duration_secs("sim_time", t);
                rec.set_time_sequence("tick", tick);
                timed = true;
            }
        };
        // The recovery approach's plan, once it is planned: fixed in the platform's frame, so
        // under `world/platform` it moves with it.
        if let Some(plan) = w.run.approach.as_ref().and_then(|a| a.plan()) {
            if !self.approach_plan_shown {
                at_frame();
                rec.log(
                    "world/platform/plan",
                    &rerun::LineStrips3D::new([plan.points.iter().map(|p| f3(p.position_m))])
                        .with_colors([rerun::Color::from_rgb(230, 40, 160)]),
                )?;
                self.approach_plan_shown = true;
            }
        }
        if let Some(m) = &w.run.mission {
            let avoiding = w.avoider.as_ref().is_some_and(|a| a.avoiding());
            let leg = m.mission.follower.active();
            if !avoiding && self.last_leg != Some(leg) {
                let end = m
                    .mission
                    .follower
                    .active_segment()
                    .point_at(m.mission.follower.active_segment().length_m().min(1e9));
                at_frame();
                rec.log(
                    "log",
                    &rerun::TextLog::new(format!(
                        "t = {:.2} s: leg {leg} of {}, towards ({:.2}, {:.2}, {:.2}) m NED",
                        w.run.sim.time_s(),
                        m.mission.follower.segments.len(),
                        end.x,
                        end.y,
                        end.z
                    ))
                    .with_level(rerun::TextLogLevel::INFO),
                )?;
                self.last_leg = Some(leg);
            }
            let reference = w
                .avoider
                .as_ref()
                .and_then(|a| a.reference_segments())
                .unwrap_or(&m.mission.follower.segments);
            if reference != self.path_shown.as_slice() {
                let strips: Vec<Vec<[f32; 3]>> = reference
                    .iter()
                    .map(|s| sample_segment(s, 0.25).into_iter().map(f3).collect())
                    .collect();
                at_frame();
                rec.log(
                    "world/path",
                    &rerun::LineStrips3D::new(strips)
                        .with_colors([rerun::Color::from_rgb(230, 40, 160)]),
                )?;
                let wps: Vec<[f32; 3]> = reference
                    .iter()
                    .filter_map(|s| match s {
                        Segment::Line { from, .. } => Some(f3(*from)),
                        _ => None,
                    })
                    .collect();
                rec.log(
                    "world/waypoints",
                    &rerun::Points3D::new(wps).with_colors([rerun::Color::WHITE]),
                )?;
                self.path_shown = reference.to_vec();
            }
            let emergency: &[DVec3] = w
                .avoider
                .as_ref()
                .map_or(&[], |a| a.waypoints_ned_m.as_slice());
            if emergency != self.emergency_shown.as_slice() {
                at_frame();
                if emergency.is_empty() {
                    rec.log("world/emergency", &rerun::Clear::recursive())?;
                } else {
                    rec.log(
                        "world/emergency",
                        &rerun::LineStrips3D::new([emergency.iter().copied().map(f3)])
                            .with_colors([rerun::Color::from_rgb(60, 230, 90)]),
                    )?;
                }
                self.emergency_shown = emergency.to_vec();
            }
        }
        if t + 1e-9 >= self.next_trail_s {
            while self.next_trail_s <= t + 1e-9 {
                self.next_trail_s += TRAIL_POINT_EVERY_S;
            }
            self.trail.push(w.run.sim.state.position_ned_m);
            self.trail_at = Some((t, tick));
            if self.trail.len() > TRAIL_PIECE_POINTS {
                // In pieces, so that what is sent at each flush stays short: a full piece is
                // sent once more and never again, and the next starts where it ended.
                if let Some(piece) = self.trail_strip() {
                    self.strips.push(piece);
                }
                let end = self.trail[self.trail.len() - 1];
                self.trail.clear();
                self.trail.push(end);
                self.trail_piece += 1;
            }
        }
        Ok(())
    }

    /// Contacts and avoider actions as text (and contact points), as they happen.
    pub(crate) fn log_events(&mut self, w: &WorldRun) -> Result<(), StreamError> {
        if w.events.len() == self.logged_events {
            return Ok(());
        }
        for e in &w.events[self.logged_events..] {
            let (t, level) = match e {
                WorldEvent::Contact(c) => (c.t_s, rerun::TextLogLevel::WARN),
                WorldEvent::CommandRefused(c) => (c.t_s, rerun::TextLogLevel::WARN),
                WorldEvent::Avoider { t_s, .. } | WorldEvent::Recovery { t_s, .. } => {
                    (*t_s, rerun::TextLogLevel::INFO)
                }
            };
            self.rec.set_duration_secs("sim_time", t + self.offset.0);
            self.rec
                .set_time_sequence("tick", w.run.sim.step_index() as i64 + self.offset.1);
            self.rec
                .log("log", &rerun::TextLog::new(e.to_string()).with_level(level))?;
        }
        self.logged_events = w.events.len();
        let contacts: Vec<[f32; 3]> = w.contacts().map(|c| f3(c.contact.position_ned_m)).collect();
        if !contacts.is_empty() {
            self.rec.log(
                "world/contacts",
                &rerun::Points3D::new(contacts)
                    .with_colors([rerun::Color::from_rgb(255, 30, 30)])
                    .with_radii([0.1]),
            )?;
        }
        Ok(())
    }
}
