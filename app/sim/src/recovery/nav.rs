//! Navigation for the recovery (the recovery study's §2.3 I): a strapdown IMU integrated every
//! physics step, reset by USBL fixes of position and attitude relative to the platform.
//!
//! The IMU is of the KVH 1750 class the study names: each accelerometer axis has a bias drawn
//! once per run with the study's ±2 mg as its standard deviation, each gyro axis a bias with
//! ±2 °/h, and both white noise (the densities below are assumptions of the same class; the
//! study gives only the ± figures). The estimate is integrated in the world frame: attitude
//! from the gyros, velocity from the accelerometers rotated by the estimated attitude with
//! gravity added back, position from velocity (trapezoid).
//!
//! A USBL fix every refresh interval gives position and attitude with the study's ±0.01 m and
//! ±0.1° (standard deviations of Gaussian errors per axis). The fix replaces the estimated
//! position and attitude. The velocity, which a USBL does not measure, and the accelerometers'
//! bias are corrected from the position innovation e over the interval T (an α-β-γ filter
//! with α = 1: v += β e / T, b −= γ e / T², β = min(½, T/τ), γ = β²/4, τ the velocity time
//! constant): without it a 2 mg bias alone would make a velocity error of 12 m/s over a
//! ten-minute approach. The study does not say how its estimate keeps its velocity.

use glam::{DQuat, DVec3};
use rand_chacha::ChaCha8Rng;

use crate::navigation::spec::FilterKind;
use crate::navigation::{normal3, NavigationSpec, G0_MPS2};

/// The reset rule's figures: the IMU's and the USBL's errors, from a `[navigation]` with
/// `filter = "reset"` ([`NavErrors::from_spec`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavErrors {
    /// Accelerometer bias, per axis, standard deviation (mg).
    pub accel_bias_mg: f64,
    /// Gyro bias, per axis, standard deviation (°/h).
    pub gyro_bias_degph: f64,
    /// Accelerometer white noise density (mg/√Hz).
    pub accel_noise_mg_per_rthz: f64,
    /// Gyro angle random walk (°/√h).
    pub gyro_arw_deg_per_rth: f64,
    /// USBL position error, per axis, standard deviation (m).
    pub usbl_position_m: f64,
    /// USBL attitude error, per axis, standard deviation (°).
    pub usbl_attitude_deg: f64,
    /// Time constant of the velocity and bias correction from the fixes (s).
    pub velocity_time_constant_s: f64,
}

impl Default for NavErrors {
    fn default() -> NavErrors {
        NavErrors::from_spec(&NavigationSpec::recovery_study())
    }
}

impl NavErrors {
    /// The reset rule's figures in `spec`: its IMU, its USBL's `min_error_m` and its
    /// `[navigation.reset]`.
    pub fn from_spec(spec: &NavigationSpec) -> NavErrors {
        let reset = spec.reset.unwrap_or_default();
        NavErrors {
            accel_bias_mg: spec.imu.accel_bias_mg,
            gyro_bias_degph: spec.imu.gyro_bias_degph,
            accel_noise_mg_per_rthz: spec.imu.accel_noise_mg_per_rthz,
            gyro_arw_deg_per_rth: spec.imu.gyro_arw_deg_per_rth,
            usbl_position_m: spec.usbl.map_or(0.0, |u| u.min_error_m),
            usbl_attitude_deg: reset.attitude_deg,
            velocity_time_constant_s: reset.velocity_time_constant_s,
        }
    }

    /// No errors at all: the estimate is the truth (to the integration's rounding).
    pub fn perfect() -> NavErrors {
        NavErrors {
            accel_bias_mg: 0.0,
            gyro_bias_degph: 0.0,
            accel_noise_mg_per_rthz: 0.0,
            gyro_arw_deg_per_rth: 0.0,
            usbl_position_m: 0.0,
            usbl_attitude_deg: 0.0,
            velocity_time_constant_s: 1.0,
        }
    }
}

/// The navigation of a recovery run: the study's reset rule, or the Kalman filter.
#[derive(Debug, Clone)]
pub enum Estimator {
    /// [`Navigator`]: fixes of position and attitude replace the estimate.
    Reset(Box<Navigator>),
    /// [`crate::navigation::Navigation`] with USBL fixes from the platform.
    Ekf(Box<crate::navigation::Navigation>),
}

impl Estimator {
    /// The estimator `spec` asks for, from the true pose and velocity at the start, its draws
    /// from `seed`; USBL fixes every `refresh_s` (the spec's own refresh is not read) and steps
    /// of `dt_s`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        spec: &NavigationSpec,
        gravity_mps2: f64,
        dt_s: f64,
        refresh_s: f64,
        t_s: f64,
        (position_ned_m, world_from_body, nu): (DVec3, DQuat, [f64; 6]),
        seed: u64,
    ) -> Estimator {
        use rand::SeedableRng;
        let v = world_from_body * DVec3::new(nu[0], nu[1], nu[2]);
        match spec.filter {
            FilterKind::Reset => Estimator::Reset(Box::new(Navigator::new(
                NavErrors::from_spec(spec),
                gravity_mps2,
                position_ned_m,
                world_from_body,
                v,
                ChaCha8Rng::seed_from_u64(seed),
            ))),
            FilterKind::Ekf => {
                let truth = crate::navigation::Truth {
                    t_s,
                    position_ned_m,
                    world_from_body,
                    nu,
                    current_ned_mps: DVec3::ZERO,
                    altitude_m: None,
                };
                Estimator::Ekf(Box::new(crate::navigation::Navigation::new(
                    NavigationSpec {
                        usbl: spec
                            .usbl
                            .map(|u| crate::navigation::spec::UsblSpec { refresh_s, ..u }),
                        ..*spec
                    },
                    truth,
                    gravity_mps2,
                    dt_s,
                    seed,
                )))
            }
        }
    }

    /// One physics step of `dt_s` ending at `t_s`, between the true attitudes and body
    /// velocities `before` and `after`, the vehicle at `position_ned_m` after it and the
    /// platform's USBL transceiver at `transceiver_ned_m`; `fix_due`: the reset rule's fix.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        gravity_mps2: f64,
        dt_s: f64,
        t_s: f64,
        before: (DQuat, [f64; 6]),
        after: (DQuat, [f64; 6]),
        position_ned_m: DVec3,
        transceiver_ned_m: DVec3,
        fix_due: bool,
    ) {
        match self {
            Estimator::Reset(n) => {
                n.propagate_over(gravity_mps2, dt_s, before, after);
                if fix_due {
                    n.fix(t_s, position_ned_m, after.0);
                }
            }
            Estimator::Ekf(n) => {
                n.usbl_transceiver_ned_m = Some(transceiver_ned_m);
                n.advance(crate::navigation::Truth {
                    t_s,
                    position_ned_m,
                    world_from_body: after.0,
                    nu: after.1,
                    current_ned_mps: DVec3::ZERO,
                    altitude_m: None,
                });
            }
        }
    }

    /// The estimate: position (m, NED), attitude, velocity (m/s, NED).
    pub fn seen(&self) -> (DVec3, DQuat, DVec3) {
        match self {
            Estimator::Reset(n) => (n.position_ned_m, n.world_from_body, n.velocity_ned_mps),
            Estimator::Ekf(n) => (
                n.filter.position_ned_m,
                n.filter.world_from_body,
                n.filter.velocity_ned_mps,
            ),
        }
    }
}

/// What the IMU measures over one step: the mean specific force and angular rate in the body
/// axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuSample {
    /// Specific force (m/s², body).
    pub specific_force_mps2: DVec3,
    /// Angular rate (rad/s, body).
    pub rate_radps: DVec3,
}

/// The navigation estimate and the errors that drive it.
#[derive(Debug, Clone)]
pub struct Navigator {
    /// Estimated position (m, NED).
    pub position_ned_m: DVec3,
    /// Estimated velocity (m/s, NED).
    pub velocity_ned_mps: DVec3,
    /// Estimated attitude.
    pub world_from_body: DQuat,
    errors: NavErrors,
    accel_bias_mps2: DVec3,
    gyro_bias_radps: DVec3,
    /// Estimated accelerometer bias, in the world frame (m/s²).
    bias_estimate_ned_mps2: DVec3,
    rng: ChaCha8Rng,
    gravity_mps2: f64,
    /// Fixes taken.
    pub fixes: u64,
    last_fix_s: f64,
}

impl Navigator {
    /// Starts from a first USBL fix of the true pose with the true velocity (the vehicle
    /// waited in the start area, its estimate settled), drawing the run's biases from `rng`.
    pub fn new(
        errors: NavErrors,
        gravity_mps2: f64,
        position_ned_m: DVec3,
        world_from_body: DQuat,
        velocity_ned_mps: DVec3,
        mut rng: ChaCha8Rng,
    ) -> Navigator {
        let accel_bias_mps2 = normal3(&mut rng, errors.accel_bias_mg * 1e-3 * G0_MPS2);
        let gyro_bias_radps = normal3(&mut rng, errors.gyro_bias_degph.to_radians() / 3600.0);
        let mut nav = Navigator {
            position_ned_m,
            velocity_ned_mps,
            world_from_body,
            errors,
            accel_bias_mps2,
            gyro_bias_radps,
            bias_estimate_ned_mps2: DVec3::ZERO,
            rng,
            gravity_mps2,
            fixes: 0,
            last_fix_s: 0.0,
        };
        nav.fix(0.0, position_ned_m, world_from_body);
        nav.velocity_ned_mps = velocity_ned_mps;
        nav
    }

    /// The true IMU sample over a step from the true states before and after it.
    pub fn true_sample(
        gravity_mps2: f64,
        dt_s: f64,
        before: (&DQuat, DVec3, DVec3),
        after: (&DQuat, DVec3, DVec3),
    ) -> ImuSample {
        // (attitude, body velocity, body rate) at each end.
        let (specific_force_mps2, rate_radps) = crate::navigation::imu_over_step(
            gravity_mps2,
            dt_s,
            (*before.0, before.1, before.2),
            (*after.0, after.1, after.2),
        );
        ImuSample {
            specific_force_mps2,
            rate_radps,
        }
    }

    /// Integrates the step of `dt_s` between the true attitudes and body velocities (u, v, w,
    /// p, q, r) `before` and `after` it, as the IMU measures it ([`Navigator::true_sample`],
    /// then [`Navigator::propagate`]).
    pub fn propagate_over(
        &mut self,
        gravity_mps2: f64,
        dt_s: f64,
        before: (DQuat, [f64; 6]),
        after: (DQuat, [f64; 6]),
    ) {
        let v = |nu: &[f64; 6]| DVec3::new(nu[0], nu[1], nu[2]);
        let w = |nu: &[f64; 6]| DVec3::new(nu[3], nu[4], nu[5]);
        let sample = Navigator::true_sample(
            gravity_mps2,
            dt_s,
            (&before.0, v(&before.1), w(&before.1)),
            (&after.0, v(&after.1), w(&after.1)),
        );
        self.propagate(dt_s, &sample);
    }

    /// Integrates one step of `dt_s` of measurements (the truth plus the IMU's errors).
    pub fn propagate(&mut self, dt_s: f64, truth: &ImuSample) {
        let accel_sigma = self.errors.accel_noise_mg_per_rthz * 1e-3 * G0_MPS2 / dt_s.sqrt();
        let gyro_sigma = self.errors.gyro_arw_deg_per_rth.to_radians() / 60.0 / dt_s.sqrt();
        let f =
            truth.specific_force_mps2 + self.accel_bias_mps2 + normal3(&mut self.rng, accel_sigma);
        let w = truth.rate_radps + self.gyro_bias_radps + normal3(&mut self.rng, gyro_sigma);
        let before = self.world_from_body;
        let turn = w * dt_s;
        let after = (before * DQuat::from_scaled_axis(turn)).normalize();
        let mid = before.slerp(after, 0.5);
        let a_ned = mid * f + DVec3::new(0.0, 0.0, self.gravity_mps2) - self.bias_estimate_ned_mps2;
        let v0 = self.velocity_ned_mps;
        let v1 = v0 + a_ned * dt_s;
        self.position_ned_m += 0.5 * (v0 + v1) * dt_s;
        self.velocity_ned_mps = v1;
        self.world_from_body = after;
    }

    /// A USBL fix at `t_s` of the true position and attitude (each with the USBL's error).
    pub fn fix(&mut self, t_s: f64, true_position_ned_m: DVec3, true_world_from_body: DQuat) {
        let p = true_position_ned_m + normal3(&mut self.rng, self.errors.usbl_position_m);
        let tilt = normal3(&mut self.rng, self.errors.usbl_attitude_deg.to_radians());
        let interval = t_s - self.last_fix_s;
        if self.fixes > 0 && interval > 0.0 {
            let innovation = p - self.position_ned_m;
            let beta = (interval / self.errors.velocity_time_constant_s).min(0.5);
            let gamma = 0.25 * beta * beta;
            self.velocity_ned_mps += innovation * (beta / interval);
            self.bias_estimate_ned_mps2 -= innovation * (gamma / (interval * interval));
        }
        self.position_ned_m = p;
        self.world_from_body = (true_world_from_body * DQuat::from_scaled_axis(tilt)).normalize();
        self.fixes += 1;
        self.last_fix_s = t_s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn a_perfect_imu_follows_a_turning_accelerating_body() {
        // A body turning at 0.1 rad/s about z and speeding up at 0.05 m/s², integrated at 100 Hz.
        let dt = 0.01;
        let g = 9.81;
        let state = |t: f64| {
            let q = DQuat::from_rotation_z(0.1 * t) * DQuat::from_rotation_y(0.05);
            // The world turns at 0.1 rad/s about its z; in the tilted body that is Ry(−0.05)·ẑ.
            let rate = DQuat::from_rotation_y(0.05).conjugate() * DVec3::new(0.0, 0.0, 0.1);
            (q, DVec3::new(1.0 + 0.05 * t, 0.0, 0.0), rate)
        };
        let (q0, v0, _) = state(0.0);
        let mut nav = Navigator::new(
            NavErrors::perfect(),
            g,
            DVec3::ZERO,
            q0,
            q0 * v0,
            ChaCha8Rng::seed_from_u64(1),
        );
        let mut p_true = DVec3::ZERO;
        for k in 0..6000 {
            let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
            let (a, b) = (state(t0), state(t1));
            let s = Navigator::true_sample(g, dt, (&a.0, a.1, a.2), (&b.0, b.1, b.2));
            nav.propagate(dt, &s);
            p_true += 0.5 * (a.0 * a.1 + b.0 * b.1) * dt;
        }
        let (q1, _, _) = state(60.0);
        assert!(
            (nav.position_ned_m - p_true).length() < 0.05,
            "{}",
            nav.position_ned_m - p_true
        );
        assert!(nav.world_from_body.angle_between(q1) < 1e-4);
    }

    #[test]
    fn the_biases_make_the_drift_the_study_figures_predict() {
        // At rest, level, from a perfect first fix: a bias b makes ½ b t² of position error;
        // over 10 s with 2 mg σ the error's spread over many runs is ½ · 0.0196 · 100 ≈ 1 m per
        // axis, and the tilt from a 2 °/h gyro bias is negligible beside it (1.6 cm).
        let dt = 0.01;
        let mut errs = Vec::new();
        for seed in 0..400 {
            let mut nav = Navigator::new(
                NavErrors {
                    accel_noise_mg_per_rthz: 0.0,
                    gyro_arw_deg_per_rth: 0.0,
                    usbl_position_m: 0.0,
                    usbl_attitude_deg: 0.0,
                    ..NavErrors::default()
                },
                9.81,
                DVec3::ZERO,
                DQuat::IDENTITY,
                DVec3::ZERO,
                ChaCha8Rng::seed_from_u64(seed),
            );
            let rest = ImuSample {
                specific_force_mps2: DVec3::new(0.0, 0.0, -9.81),
                rate_radps: DVec3::ZERO,
            };
            for _ in 0..1000 {
                nav.propagate(dt, &rest);
            }
            errs.push(nav.position_ned_m.x);
        }
        let sd = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
        let expected = 0.5 * 2e-3 * G0_MPS2 * 100.0;
        assert!(
            (sd / expected - 1.0).abs() < 0.15,
            "spread {sd} m, expected {expected} m"
        );
    }

    #[test]
    fn fixes_scatter_with_the_usbl_figures() {
        let mut nav = Navigator::new(
            NavErrors::default(),
            9.81,
            DVec3::ZERO,
            DQuat::IDENTITY,
            DVec3::ZERO,
            ChaCha8Rng::seed_from_u64(7),
        );
        let (mut sp, mut sa) = (0.0, 0.0);
        let n = 4000;
        for k in 1..=n {
            nav.fix(k as f64 * 0.1, DVec3::ZERO, DQuat::IDENTITY);
            sp += nav.position_ned_m.x.powi(2);
            sa += nav.world_from_body.angle_between(DQuat::IDENTITY).powi(2);
            nav.velocity_ned_mps = DVec3::ZERO;
        }
        let sd_p = (sp / n as f64).sqrt();
        // The angle of a 3-axis Gaussian tilt has RMS σ√3.
        let rms_a = (sa / n as f64).sqrt().to_degrees() / 3f64.sqrt();
        assert!((sd_p / 0.01 - 1.0).abs() < 0.06, "{sd_p}");
        assert!((rms_a / 0.1 - 1.0).abs() < 0.06, "{rms_a}");
    }
}
