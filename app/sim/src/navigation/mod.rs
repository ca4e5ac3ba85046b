//! Navigation for every scenario: the sensors of a `[navigation]` table measuring the true
//! motion with their noise, biases, rates, limits and latencies, and an error-state Kalman
//! filter ([`eskf`]) fusing them into the estimate that guidance, the autopilots, the holds,
//! the missions and the avoider then fly on. The judge, contacts and the world keep the truth.
//!
//! Every physics step the IMU measures the step's mean specific force and angular rate (the
//! truth plus the run's biases and white noise) and the filter integrates them; each other
//! sensor measures when its period comes round. A USBL fix is measured now and arrives later,
//! by three travel times of sound (interrogation, reply, the fix sent down to the vehicle):
//! with `compensate_latency` the filter goes back to its state when the fix was measured
//! (it keeps [`MAX_LATENCY_S`] of history), applies it there and replays the IMU and the other
//! measurements since; without, it applies the old fix as if it were new.
//!
//! All random draws come from the scenario's seed, on a stream of their own (the rest of a
//! scenario's random numbers are unchanged by adding a `[navigation]`).

pub mod eskf;
pub mod spec;
pub mod terrain;

pub use spec::NavigationSpec;

use crate::guidance::NavState;
use eskf::{idx, Eskf, ProcessNoise};
use glam::{DQuat, DVec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use std::collections::VecDeque;

/// Standard gravity for the mg unit (m/s²).
pub(crate) const G0_MPS2: f64 = 9.806_65;

/// How late a fix may arrive (s): the filter keeps this much history to put it in its place.
pub const MAX_LATENCY_S: f64 = 5.0;

/// The random stream of navigation's draws, apart from the scenario's other streams.
const NAV_STREAM: u64 = 0x6e61_7669_6761_7465;

/// The true motion at one instant, as the sensors see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    /// Time (s).
    pub t_s: f64,
    /// Position (m, NED).
    pub position_ned_m: DVec3,
    /// Attitude.
    pub world_from_body: DQuat,
    /// Body velocities over ground `[u v w p q r]`.
    pub nu: [f64; 6],
    /// The current (m/s, NED).
    pub current_ned_mps: DVec3,
    /// The floor's height under the vehicle (m), where a terrain is known.
    pub altitude_m: Option<f64>,
}

impl Truth {
    fn v_body(&self) -> DVec3 {
        DVec3::new(self.nu[0], self.nu[1], self.nu[2])
    }
    fn w_body(&self) -> DVec3 {
        DVec3::new(self.nu[3], self.nu[4], self.nu[5])
    }
    fn v_ned(&self) -> DVec3 {
        self.world_from_body * self.v_body()
    }
}

/// One measurement as the filter takes it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Meas {
    Position {
        z_ned_m: DVec3,
        sigma_m: f64,
    },
    Horizontal {
        north_m: f64,
        east_m: f64,
        sigma_m: f64,
    },
    BodyVelocity {
        z_body_mps: DVec3,
        sigma_mps: f64,
    },
    Depth {
        z_m: f64,
        sigma_m: f64,
    },
    Heading {
        z_rad: f64,
        sigma_rad: f64,
    },
    Tilt {
        roll_rad: f64,
        pitch_rad: f64,
        sigma_rad: f64,
    },
}

/// Which sensor a measurement came from, for its innovation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Source {
    Usbl,
    Gps,
    Terrain,
    Dvl,
    Depth,
    Compass,
    VerticalGyro,
}

/// The latest innovation of each aided sensor (residual components and NIS), for the log.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Innovations {
    /// USBL position residual (m, NED) and its NIS.
    pub usbl: Option<([f64; 3], f64)>,
    /// DVL velocity residual (m/s, body) and its NIS.
    pub dvl: Option<([f64; 3], f64)>,
    /// Depth residual (m) and its NIS.
    pub depth: Option<(f64, f64)>,
    /// Heading residual (rad) and its NIS.
    pub compass: Option<(f64, f64)>,
    /// GPS residual (m, north and east) and its NIS.
    pub gps: Option<([f64; 2], f64)>,
    /// Terrain matching's fix residual (m, north and east) and its NIS.
    pub terrain: Option<([f64; 2], f64)>,
    /// The vertical gyro's residual (roll, pitch; rad) and its NIS.
    pub tilt: Option<([f64; 2], f64)>,
}

/// A step of the filter's history: its state after the IMU brought it to the step, the
/// measurements it took there, and the IMU sample that leads to the next step.
#[derive(Debug, Clone)]
struct Entry {
    step: u64,
    filter: Eskf,
    measured: Vec<(Source, Meas)>,
    imu_to_next: Option<(DVec3, DVec3)>,
}

/// A fix measured and not yet arrived.
#[derive(Debug, Clone, Copy)]
struct InFlight {
    measured_step: u64,
    arrives_s: f64,
    meas: Meas,
}

/// The sensors, their errors and the filter of a run.
#[derive(Debug, Clone)]
pub struct Navigation {
    /// What the scenario asked for.
    pub spec: NavigationSpec,
    /// The estimator.
    pub filter: Eskf,
    /// The latest innovations.
    pub innovations: Innovations,
    /// USBL fixes taken (arrived and applied) and lost (out of range or dropped).
    pub usbl_fixes: (u64, u64),
    /// Where the USBL transceiver is now, when it moves (a platform's); the spec's place when
    /// none.
    pub usbl_transceiver_ned_m: Option<DVec3>,
    /// Terrain-aided navigation, with `[navigation.terrain_matching]`.
    pub matcher: Option<terrain::TerrainMatcher>,
    accel_bias_mps2: DVec3,
    gyro_bias_radps: DVec3,
    dvl_scale: f64,
    rng: ChaCha8Rng,
    dt_s: f64,
    last: Truth,
    step: u64,
    history: VecDeque<Entry>,
    in_flight: Vec<InFlight>,
}

/// A draw of three independent Gaussians of `sigma` (none drawn for a `sigma` of 0).
pub(crate) fn normal3(rng: &mut ChaCha8Rng, sigma: f64) -> DVec3 {
    DVec3::new(normal(rng, sigma), normal(rng, sigma), normal(rng, sigma))
}

fn normal(rng: &mut ChaCha8Rng, sigma: f64) -> f64 {
    if sigma == 0.0 {
        return 0.0;
    }
    let n: f64 = StandardNormal.sample(rng);
    n * sigma
}

/// The IMU's measurement over a step from the truth before and after it: the mean specific
/// force (m/s², body) and angular rate (rad/s, body).
pub fn true_imu(gravity_mps2: f64, dt_s: f64, before: &Truth, after: &Truth) -> (DVec3, DVec3) {
    imu_over_step(
        gravity_mps2,
        dt_s,
        (before.world_from_body, before.v_body(), before.w_body()),
        (after.world_from_body, after.v_body(), after.w_body()),
    )
}

/// The same from the attitude, body velocity and body rate at each end of the step (the
/// recovery study's navigator takes its samples here too).
pub fn imu_over_step(
    gravity_mps2: f64,
    dt_s: f64,
    before: (DQuat, DVec3, DVec3),
    after: (DQuat, DVec3, DVec3),
) -> (DVec3, DVec3) {
    let a_ned = (after.0 * after.1 - before.0 * before.1) / dt_s;
    let mid = before.0.slerp(after.0, 0.5);
    let f = mid.conjugate() * (a_ned - DVec3::new(0.0, 0.0, gravity_mps2));
    (f, 0.5 * (before.2 + after.2))
}

impl Navigation {
    /// The sensors and the filter of `spec` for a run starting at `truth` with physics steps
    /// of `dt_s`, seeded by the scenario's `seed`: the run's biases are drawn, and the estimate
    /// starts off the truth by a draw of `spec.initial`'s errors.
    pub fn new(
        spec: NavigationSpec,
        truth: Truth,
        gravity_mps2: f64,
        dt_s: f64,
        seed: u64,
    ) -> Navigation {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(NAV_STREAM);
        let imu = spec.imu;
        let accel_bias_sigma = imu.accel_bias_mg * 1e-3 * G0_MPS2;
        let gyro_bias_sigma = imu.gyro_bias_degph.to_radians() / 3600.0;
        let accel_bias_mps2 = normal3(&mut rng, accel_bias_sigma);
        let gyro_bias_radps = normal3(&mut rng, gyro_bias_sigma);
        let dvl_scale = spec.dvl.map_or(0.0, |d| normal(&mut rng, d.scale_factor));
        let init = spec.initial;
        let att_sigma = init.attitude_deg.to_radians();
        let q0 = (truth.world_from_body * DQuat::from_scaled_axis(normal3(&mut rng, att_sigma)))
            .normalize();
        let mut cov = eskf::Cov::zeros();
        for i in 0..3 {
            cov[(idx::P + i, idx::P + i)] = init.position_m.powi(2).max(1e-12);
            cov[(idx::V + i, idx::V + i)] = init.velocity_mps.powi(2).max(1e-12);
            cov[(idx::TH + i, idx::TH + i)] = att_sigma.powi(2).max(1e-14);
            cov[(idx::BA + i, idx::BA + i)] = accel_bias_sigma.powi(2).max(1e-14);
            cov[(idx::BG + i, idx::BG + i)] = gyro_bias_sigma.powi(2).max(1e-18);
        }
        let scale_sigma = spec.dvl.map_or(0.0, |d| d.scale_factor);
        cov[(idx::SF, idx::SF)] = scale_sigma.powi(2).max(1e-12);
        let accel_density = imu.accel_noise_mg_per_rthz * 1e-3 * G0_MPS2;
        let gyro_density = imu.gyro_arw_deg_per_rth.to_radians() / 60.0;
        let filter = Eskf {
            position_ned_m: truth.position_ned_m
                + normal3(&mut rng, init.position_m)
                + DVec3::from_array(init.offset_ned_m),
            velocity_ned_mps: truth.v_ned() + normal3(&mut rng, init.velocity_mps),
            world_from_body: q0,
            accel_bias_mps2: DVec3::ZERO,
            gyro_bias_radps: DVec3::ZERO,
            dvl_scale: 0.0,
            cov,
            gravity_mps2,
            noise: ProcessNoise {
                // At least a little of each, so the covariance stays positive.
                accel_psd: accel_density.powi(2).max(1e-12),
                gyro_psd: gyro_density.powi(2).max(1e-16),
                // The run's biases are constant; a small walk keeps the filter listening.
                accel_bias_psd: (0.01 * accel_bias_sigma).powi(2).max(1e-16) / 60.0,
                gyro_bias_psd: (0.01 * gyro_bias_sigma).powi(2).max(1e-22) / 60.0,
                scale_psd: (0.01 * scale_sigma).powi(2).max(1e-16) / 60.0,
            },
        };
        let matcher = spec.terrain_matching.map(|m| {
            let p = filter.position_ned_m;
            terrain::TerrainMatcher::new(m, (p.x, p.y), truth.t_s, &mut rng)
        });
        let mut nav = Navigation {
            spec,
            history: VecDeque::new(),
            filter,
            innovations: Innovations::default(),
            usbl_fixes: (0, 0),
            usbl_transceiver_ned_m: None,
            matcher,
            accel_bias_mps2,
            gyro_bias_radps,
            dvl_scale,
            rng,
            dt_s,
            last: truth,
            step: 0,
            in_flight: Vec::new(),
        };
        nav.push_entry();
        nav.measure(&truth);
        nav
    }

    /// The run's true sensor errors the filter estimates: the IMU's biases (accelerometer
    /// m/s², gyro rad/s; body) and the DVL's scale-factor error.
    pub fn true_errors(&self) -> (DVec3, DVec3, f64) {
        (self.accel_bias_mps2, self.gyro_bias_radps, self.dvl_scale)
    }

    /// The truth the filter last saw.
    pub fn truth(&self) -> &Truth {
        &self.last
    }

    /// Moves on to `truth`, one physics step after the last: the IMU's sample of the step
    /// integrated, then every sensor due now measured, then the fixes that arrive now taken.
    pub fn advance(&mut self, truth: Truth) {
        self.advance_over(truth, None);
    }

    /// As [`Navigation::advance`], with the terrain's `map` for terrain matching.
    pub fn advance_over(&mut self, truth: Truth, map: Option<&dyn terrain::FloorMap>) {
        let (f_true, w_true) = true_imu(self.filter.gravity_mps2, self.dt_s, &self.last, &truth);
        let imu = self.spec.imu;
        let accel_sigma = imu.accel_noise_mg_per_rthz * 1e-3 * G0_MPS2 / self.dt_s.sqrt();
        let gyro_sigma = imu.gyro_arw_deg_per_rth.to_radians() / 60.0 / self.dt_s.sqrt();
        let f = f_true + self.accel_bias_mps2 + normal3(&mut self.rng, accel_sigma);
        let w = w_true + self.gyro_bias_radps + normal3(&mut self.rng, gyro_sigma);
        if let Some(e) = self.history.back_mut() {
            e.imu_to_next = Some((f, w));
        }
        self.filter.propagate(self.dt_s, f, w);
        self.step += 1;
        self.last = truth;
        self.push_entry();
        self.measure(&truth);
        if let Some(map) = map {
            self.match_terrain(&truth, map);
        }
        self.deliver(truth.t_s);
    }

    /// Terrain matching's update when due: the floor depth measured (the depth sensor's
    /// reading plus the altimeter's range) matched on `map`; its fix, when it gives one, taken.
    fn match_terrain(&mut self, t: &Truth, map: &dyn terrain::FloorMap) {
        let Some(spec) = self.spec.terrain_matching else {
            return;
        };
        if !self.due(1.0 / spec.period_s) {
            return;
        }
        let Some(altitude) = t
            .altitude_m
            .filter(|a| (0.0..=spec.max_altitude_m).contains(a))
        else {
            return;
        };
        let depth_sigma = self.spec.depth.map_or(0.02, |d| d.noise_m);
        let floor = t.position_ned_m.z
            + normal(&mut self.rng, depth_sigma)
            + altitude
            + normal(&mut self.rng, spec.altimeter_noise_m);
        let sigma = depth_sigma.hypot(spec.altimeter_noise_m);
        let p = self.filter.position_ned_m;
        let Some(m) = self.matcher.as_mut() else {
            return;
        };
        let fix = m.update(t.t_s, (p.x, p.y), floor, sigma, map, &mut self.rng);
        // Only a fix that knows better than the filter: successive fixes share the map and the
        // particles' history, and taken every time they would make the filter sure of a
        // position it has only from them.
        let known_m = self.filter.sigma(idx::P).max(self.filter.sigma(idx::P + 1));
        if let Some((n, e, s)) = fix.filter(|f| f.2 < known_m) {
            self.apply_now(
                Source::Terrain,
                Meas::Horizontal {
                    north_m: n,
                    east_m: e,
                    sigma_m: s,
                },
            );
            // The fix moved the estimate; the particles stay where they are (the fix came
            // from them), so the jump is no motion of theirs.
            let p = self.filter.position_ned_m;
            if let Some(m) = self.matcher.as_mut() {
                m.moved_to((p.x, p.y));
            }
        }
    }

    fn push_entry(&mut self) {
        self.history.push_back(Entry {
            step: self.step,
            filter: self.filter.clone(),
            measured: Vec::new(),
            imu_to_next: None,
        });
        let keep = (MAX_LATENCY_S / self.dt_s).ceil() as usize + 2;
        while self.history.len() > keep {
            self.history.pop_front();
        }
    }

    fn due(&self, rate_hz: f64) -> bool {
        self.step % crate::steps::period_steps(1.0 / rate_hz, self.dt_s) == 0
    }

    /// The measurements due at this step, taken now (the USBL's put in flight).
    fn measure(&mut self, t: &Truth) {
        let spec = self.spec;
        if let Some(d) = spec.dvl.filter(|d| self.due(d.rate_hz)) {
            let bottom = t
                .altitude_m
                .is_some_and(|a| (d.min_altitude_m..=d.max_altitude_m).contains(&a));
            let (v, sigma) = if bottom {
                (t.v_body(), d.noise_mps)
            } else {
                let water = t.v_body() - t.world_from_body.conjugate() * t.current_ned_mps;
                (water, d.water_track_noise_mps)
            };
            let z = v * (1.0 + self.dvl_scale) + normal3(&mut self.rng, sigma);
            self.apply_now(
                Source::Dvl,
                Meas::BodyVelocity {
                    z_body_mps: z,
                    sigma_mps: sigma,
                },
            );
        }
        if let Some(d) = spec.depth.filter(|d| self.due(d.rate_hz)) {
            let z = t.position_ned_m.z + normal(&mut self.rng, d.noise_m);
            self.apply_now(
                Source::Depth,
                Meas::Depth {
                    z_m: z,
                    sigma_m: d.noise_m,
                },
            );
        }
        if let Some(c) = spec.compass.filter(|c| self.due(c.rate_hz)) {
            let sigma = c.noise_deg.to_radians();
            let yaw = crate::math::euler_zyx_from_quat(t.world_from_body).2;
            let z = crate::math::wrap_pi(yaw + normal(&mut self.rng, sigma));
            self.apply_now(
                Source::Compass,
                Meas::Heading {
                    z_rad: z,
                    sigma_rad: sigma,
                },
            );
        }
        if let Some(v) = spec.vertical_gyro.filter(|v| self.due(v.rate_hz)) {
            let sigma = v.noise_deg.to_radians();
            let (roll, pitch, _) = crate::math::euler_zyx_from_quat(t.world_from_body);
            let m = Meas::Tilt {
                roll_rad: roll + normal(&mut self.rng, sigma),
                pitch_rad: pitch + normal(&mut self.rng, sigma),
                sigma_rad: sigma,
            };
            self.apply_now(Source::VerticalGyro, m);
        }
        if let Some(g) = spec.gps.filter(|g| self.due(g.rate_hz)) {
            if t.position_ned_m.z <= g.max_depth_m {
                let n = t.position_ned_m.x + normal(&mut self.rng, g.noise_m);
                let e = t.position_ned_m.y + normal(&mut self.rng, g.noise_m);
                self.apply_now(
                    Source::Gps,
                    Meas::Horizontal {
                        north_m: n,
                        east_m: e,
                        sigma_m: g.noise_m,
                    },
                );
            }
        }
        if let Some(u) = spec.usbl.filter(|u| self.due(1.0 / u.refresh_s)) {
            let transceiver = self
                .usbl_transceiver_ned_m
                .unwrap_or(DVec3::from_array(u.transceiver_ned_m.unwrap_or([0.0; 3])));
            let range = (t.position_ned_m - transceiver).length();
            let lost = self.rng.random::<f64>() < u.dropout;
            if range > u.max_range_m || lost {
                self.usbl_fixes.1 += 1;
            } else {
                let sigma = (u.range_fraction * range).max(u.min_error_m);
                let z = t.position_ned_m + normal3(&mut self.rng, sigma);
                self.in_flight.push(InFlight {
                    measured_step: self.step,
                    arrives_s: match u.latency {
                        true => t.t_s + 3.0 * range / u.sound_speed_mps,
                        false => t.t_s,
                    },
                    meas: Meas::Position {
                        z_ned_m: z,
                        sigma_m: sigma,
                    },
                });
            }
        }
    }

    /// Applies `m` to the filter now and keeps it in this step's history.
    fn apply_now(&mut self, source: Source, m: Meas) {
        self.apply(source, m);
        if let Some(e) = self.history.back_mut() {
            e.measured.push((source, m));
        }
    }

    fn apply(&mut self, source: Source, m: Meas) {
        let f = &mut self.filter;
        match m {
            Meas::Position { z_ned_m, sigma_m } => {
                if let Some(i) = f.update_position(z_ned_m, sigma_m) {
                    let r = [i.residual[0], i.residual[1], i.residual[2]];
                    self.innovations.usbl = Some((r, i.nis));
                }
            }
            Meas::Horizontal {
                north_m,
                east_m,
                sigma_m,
            } => {
                if let Some(i) = f.update_horizontal(north_m, east_m, sigma_m) {
                    let r = Some(([i.residual[0], i.residual[1]], i.nis));
                    match source {
                        Source::Terrain => self.innovations.terrain = r,
                        _ => self.innovations.gps = r,
                    }
                }
            }
            Meas::BodyVelocity {
                z_body_mps,
                sigma_mps,
            } => {
                if let Some(i) = f.update_body_velocity(z_body_mps, sigma_mps) {
                    let r = [i.residual[0], i.residual[1], i.residual[2]];
                    self.innovations.dvl = Some((r, i.nis));
                }
            }
            Meas::Depth { z_m, sigma_m } => {
                if let Some(i) = f.update_depth(z_m, sigma_m) {
                    self.innovations.depth = Some((i.residual[0], i.nis));
                }
            }
            Meas::Heading { z_rad, sigma_rad } => {
                if let Some(i) = f.update_heading(z_rad, sigma_rad) {
                    self.innovations.compass = Some((i.residual[0], i.nis));
                }
            }
            Meas::Tilt {
                roll_rad,
                pitch_rad,
                sigma_rad,
            } => {
                if let Some(i) = f.update_tilt(roll_rad, pitch_rad, sigma_rad) {
                    self.innovations.tilt = Some(([i.residual[0], i.residual[1]], i.nis));
                }
            }
        }
        debug_assert!(
            matches!(
                (source, m),
                (Source::Usbl, Meas::Position { .. })
                    | (Source::Gps | Source::Terrain, Meas::Horizontal { .. })
                    | (Source::Dvl, Meas::BodyVelocity { .. })
                    | (Source::Depth, Meas::Depth { .. })
                    | (Source::Compass, Meas::Heading { .. })
                    | (Source::VerticalGyro, Meas::Tilt { .. })
            ),
            "a measurement from the wrong sensor"
        );
    }

    /// Takes the fixes that have arrived by `now_s`, oldest first.
    fn deliver(&mut self, now_s: f64) {
        let half = 0.5 * self.dt_s;
        let mut arrived: Vec<InFlight> = Vec::new();
        self.in_flight.retain(|f| {
            let due = f.arrives_s <= now_s + half;
            if due {
                arrived.push(*f);
            }
            !due
        });
        let compensate = self.spec.usbl.is_some_and(|u| u.compensate_latency);
        for fix in arrived {
            self.usbl_fixes.0 += 1;
            let at = self
                .history
                .iter()
                .position(|e| e.step == fix.measured_step);
            match (compensate, at) {
                (true, Some(at)) => self.replay_with(at, fix.meas),
                // Too old for the history, or not compensated: taken as if measured now.
                _ => self.apply_now(Source::Usbl, fix.meas),
            }
        }
    }

    /// Puts `m` at history entry `at`, where it was measured, and replays the steps since.
    fn replay_with(&mut self, at: usize, m: Meas) {
        self.filter = self.history[at].filter.clone();
        let keep = self.innovations;
        for (s, old) in self.history[at].measured.clone() {
            self.apply(s, old);
        }
        self.apply(Source::Usbl, m);
        let usbl = self.innovations.usbl;
        self.history[at].measured.push((Source::Usbl, m));
        for i in at + 1..self.history.len() {
            let Some((f, w)) = self.history[i - 1].imu_to_next else {
                break;
            };
            self.filter.propagate(self.dt_s, f, w);
            self.history[i].filter = self.filter.clone();
            for (s, old) in self.history[i].measured.clone() {
                self.apply(s, old);
            }
        }
        // The log shows the sensors' latest innovations as they were first taken, and the
        // fix's where it was applied.
        self.innovations = Innovations { usbl, ..keep };
    }

    /// What guidance sees: the estimate. The velocity through the water is the estimate's
    /// over ground (the filter does not estimate the current).
    pub fn nav_state(&self) -> NavState {
        let f = &self.filter;
        NavState {
            position_ned_m: f.position_ned_m,
            velocity_ned_mps: f.velocity_ned_mps,
            euler_rad: f.euler_rad(),
            velocity_rel_body_mps: f.world_from_body.conjugate() * f.velocity_ned_mps,
        }
    }

    /// The body rates the gyros give, less the estimated bias (rad/s).
    pub fn body_rates_radps(&self) -> DVec3 {
        self.history
            .iter()
            .rev()
            .nth(1)
            .and_then(|e| e.imu_to_next)
            .map_or(DVec3::ZERO, |(_, w)| w - self.filter.gyro_bias_radps)
    }

    /// The log's columns for the estimate, its 3σ bounds and the innovations.
    pub fn csv_columns() -> Vec<String> {
        [
            "nav_x_m",
            "nav_y_m",
            "nav_z_m",
            "nav_vn_mps",
            "nav_ve_mps",
            "nav_vd_mps",
            "nav_roll_rad",
            "nav_pitch_rad",
            "nav_yaw_rad",
            "nav_x_3sigma_m",
            "nav_y_3sigma_m",
            "nav_z_3sigma_m",
            "nav_yaw_3sigma_rad",
            "nav_error_m",
            "usbl_innov_n_m",
            "usbl_innov_e_m",
            "usbl_innov_d_m",
            "dvl_innov_u_mps",
            "dvl_innov_v_mps",
            "dvl_innov_w_mps",
            "depth_innov_m",
            "compass_innov_rad",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    }

    /// The cells of [`Navigation::csv_columns`] now (`None`: no innovation yet), appended.
    pub fn csv_values(&self, out: &mut Vec<Option<f64>>) {
        let f = &self.filter;
        let (roll, pitch, yaw) = f.euler_rad();
        let p = f.position_ned_m;
        let v = f.velocity_ned_mps;
        out.extend([p.x, p.y, p.z, v.x, v.y, v.z, roll, pitch, yaw].map(Some));
        // The yaw's σ from the attitude error's covariance, through the heading's Jacobian.
        let c = pitch.cos().max(1e-3);
        let (a, b) = (roll.sin() / c, roll.cos() / c);
        let (i, j) = (idx::TH + 1, idx::TH + 2);
        let var_yaw = a * a * f.cov[(i, i)] + 2.0 * a * b * f.cov[(i, j)] + b * b * f.cov[(j, j)];
        out.extend(
            [
                3.0 * f.sigma(idx::P),
                3.0 * f.sigma(idx::P + 1),
                3.0 * f.sigma(idx::P + 2),
                3.0 * var_yaw.max(0.0).sqrt(),
                (self.last.position_ned_m - p).length(),
            ]
            .map(Some),
        );
        let inn = &self.innovations;
        let three = |x: Option<([f64; 3], f64)>| x.map_or([None; 3], |(r, _)| r.map(Some));
        out.extend(three(inn.usbl));
        out.extend(three(inn.dvl));
        out.push(inn.depth.map(|d| d.0));
        out.push(inn.compass.map(|c| c.0));
    }
}
