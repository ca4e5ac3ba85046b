//! The error-state (indirect) extended Kalman filter: a nominal state (position, velocity,
//! attitude, accelerometer and gyro biases) integrated from the IMU every step, and a
//! 15-element error state with its covariance, corrected by each measurement and folded back
//! into the nominal state (Solà, "Quaternion kinematics for the error-state Kalman filter",
//! 2017, §5–7; Farrell, "Aided Navigation", 2008).
//!
//! The attitude error is a small rotation in the body axes: the truth is the estimate turned by
//! δθ, `world_from_body = ŵorld_from_body · exp(δθ)`. The error state is
//! `[δp δv δθ δb_a δb_g δs]` (m, m/s, rad, m/s², rad/s, and the DVL's scale-factor error, a
//! fraction), positions and velocities in NED. Without the scale factor among its states the
//! filter is overconfident: a 0.2 % scale error is a velocity bias the DVL's noise does not
//! cover, and its position errors ran at twice their covariance.

use glam::{DMat3, DQuat, DVec3};
use nalgebra::{SMatrix, SVector};

/// The error state's size.
pub const N: usize = 16;

/// A 16 × 16 matrix.
pub type Cov = SMatrix<f64, N, N>;

/// Where each block of the error state starts.
pub mod idx {
    /// Position (m).
    pub const P: usize = 0;
    /// Velocity (m/s).
    pub const V: usize = 3;
    /// Attitude (rad, body axes).
    pub const TH: usize = 6;
    /// Accelerometer bias (m/s²).
    pub const BA: usize = 9;
    /// Gyro bias (rad/s).
    pub const BG: usize = 12;
    /// The DVL's scale-factor error (fraction).
    pub const SF: usize = 15;
}

/// Process noise densities of the IMU.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProcessNoise {
    /// Accelerometer white noise (m²/s³: (m/s²)²/Hz).
    pub accel_psd: f64,
    /// Gyro white noise (rad²/s).
    pub gyro_psd: f64,
    /// Accelerometer bias random walk ((m/s²)²/s).
    pub accel_bias_psd: f64,
    /// Gyro bias random walk ((rad/s)²/s).
    pub gyro_bias_psd: f64,
    /// DVL scale-factor random walk (1/s).
    pub scale_psd: f64,
}

/// The filter: nominal state and error covariance.
#[derive(Debug, Clone, PartialEq)]
pub struct Eskf {
    /// Position (m, NED).
    pub position_ned_m: DVec3,
    /// Velocity over ground (m/s, NED).
    pub velocity_ned_mps: DVec3,
    /// Attitude.
    pub world_from_body: DQuat,
    /// Accelerometer bias (m/s², body).
    pub accel_bias_mps2: DVec3,
    /// Gyro bias (rad/s, body).
    pub gyro_bias_radps: DVec3,
    /// The DVL's scale-factor error (fraction: it reads `1 + s` times the velocity).
    pub dvl_scale: f64,
    /// Covariance of the error state.
    pub cov: Cov,
    /// Gravity (m/s², down).
    pub gravity_mps2: f64,
    /// The IMU's noise.
    pub noise: ProcessNoise,
}

/// What a measurement did: its residual and the residual's predicted covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Innovation<const M: usize> {
    /// Measured minus predicted.
    pub residual: SVector<f64, M>,
    /// The normalised innovation squared, `yᵀ S⁻¹ y` (χ² with M degrees of freedom when the
    /// filter is consistent).
    pub nis: f64,
}

/// `[v]×`, the cross-product matrix.
pub fn skew(v: DVec3) -> SMatrix<f64, 3, 3> {
    SMatrix::<f64, 3, 3>::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// A glam rotation matrix as nalgebra's.
pub fn mat3(r: DMat3) -> SMatrix<f64, 3, 3> {
    let c = r.to_cols_array();
    SMatrix::<f64, 3, 3>::from_column_slice(&c)
}

fn vec3(v: DVec3) -> SVector<f64, 3> {
    SVector::<f64, 3>::new(v.x, v.y, v.z)
}

impl Eskf {
    /// Integrates one step of `dt_s` of measured specific force and angular rate (body axes),
    /// and grows the covariance by the step's process noise.
    pub fn propagate(&mut self, dt_s: f64, specific_force_mps2: DVec3, rate_radps: DVec3) {
        let f = specific_force_mps2 - self.accel_bias_mps2;
        let w = rate_radps - self.gyro_bias_radps;
        let q0 = self.world_from_body;
        let q1 = (q0 * DQuat::from_scaled_axis(w * dt_s)).normalize();
        let mid = q0.slerp(q1, 0.5);
        let a = mid * f + DVec3::new(0.0, 0.0, self.gravity_mps2);
        let v0 = self.velocity_ned_mps;
        let v1 = v0 + a * dt_s;
        self.position_ned_m += 0.5 * (v0 + v1) * dt_s;
        self.velocity_ned_mps = v1;
        self.world_from_body = q1;
        // The error's transition over the step, to first order in dt.
        let r = mat3(DMat3::from_quat(mid));
        let i3 = SMatrix::<f64, 3, 3>::identity();
        let mut phi = Cov::identity();
        phi.fixed_view_mut::<3, 3>(idx::P, idx::V)
            .copy_from(&(i3 * dt_s));
        phi.fixed_view_mut::<3, 3>(idx::V, idx::TH)
            .copy_from(&(-r * skew(f) * dt_s));
        phi.fixed_view_mut::<3, 3>(idx::V, idx::BA)
            .copy_from(&(-r * dt_s));
        phi.fixed_view_mut::<3, 3>(idx::TH, idx::TH)
            .copy_from(&(i3 - skew(w) * dt_s));
        phi.fixed_view_mut::<3, 3>(idx::TH, idx::BG)
            .copy_from(&(-i3 * dt_s));
        let mut q = Cov::zeros();
        let n = self.noise;
        for i in 0..3 {
            q[(idx::V + i, idx::V + i)] = n.accel_psd * dt_s;
            q[(idx::TH + i, idx::TH + i)] = n.gyro_psd * dt_s;
            q[(idx::BA + i, idx::BA + i)] = n.accel_bias_psd * dt_s;
            q[(idx::BG + i, idx::BG + i)] = n.gyro_bias_psd * dt_s;
        }
        q[(idx::SF, idx::SF)] = n.scale_psd * dt_s;
        // Position picks up the velocity noise integrated over the step.
        for i in 0..3 {
            let s = n.accel_psd;
            q[(idx::P + i, idx::P + i)] = s * dt_s.powi(3) / 3.0;
            q[(idx::P + i, idx::V + i)] = s * dt_s.powi(2) / 2.0;
            q[(idx::V + i, idx::P + i)] = s * dt_s.powi(2) / 2.0;
        }
        self.cov = phi * self.cov * phi.transpose() + q;
    }

    /// Corrects the estimate by a measurement with residual `residual` (measured − predicted),
    /// Jacobian `h` with respect to the error state and noise covariance `r`. None, and no
    /// change, when the innovation's covariance is singular.
    pub fn update<const M: usize>(
        &mut self,
        residual: SVector<f64, M>,
        h: SMatrix<f64, M, N>,
        r: SMatrix<f64, M, M>,
    ) -> Option<Innovation<M>> {
        let ph = self.cov * h.transpose();
        let s = h * ph + r;
        let s_inv = s.try_inverse()?;
        let k = ph * s_inv;
        let dx = k * residual;
        let ikh = Cov::identity() - k * h;
        // Joseph's form: stays symmetric and positive for any gain.
        let cov = ikh * self.cov * ikh.transpose() + k * r * k.transpose();
        self.cov = 0.5 * (cov + cov.transpose());
        self.inject(&dx);
        let nis = (residual.transpose() * s_inv * residual)[(0, 0)];
        Some(Innovation { residual, nis })
    }

    /// Folds an error-state correction into the nominal state.
    fn inject(&mut self, dx: &SVector<f64, N>) {
        let v = |i: usize| DVec3::new(dx[i], dx[i + 1], dx[i + 2]);
        self.position_ned_m += v(idx::P);
        self.velocity_ned_mps += v(idx::V);
        self.world_from_body =
            (self.world_from_body * DQuat::from_scaled_axis(v(idx::TH))).normalize();
        self.accel_bias_mps2 += v(idx::BA);
        self.gyro_bias_radps += v(idx::BG);
        self.dvl_scale += dx[idx::SF];
    }

    /// A position fix (m, NED) with per-axis standard deviation `sigma_m`.
    pub fn update_position(&mut self, z_ned_m: DVec3, sigma_m: f64) -> Option<Innovation<3>> {
        let mut h = SMatrix::<f64, 3, N>::zeros();
        h.fixed_view_mut::<3, 3>(0, idx::P)
            .copy_from(&SMatrix::<f64, 3, 3>::identity());
        let r = SMatrix::<f64, 3, 3>::identity() * sigma_m * sigma_m;
        self.update(vec3(z_ned_m - self.position_ned_m), h, r)
    }

    /// A horizontal position fix (north, east; m) with per-axis standard deviation `sigma_m`.
    pub fn update_horizontal(
        &mut self,
        north_m: f64,
        east_m: f64,
        sigma_m: f64,
    ) -> Option<Innovation<2>> {
        let mut h = SMatrix::<f64, 2, N>::zeros();
        h[(0, idx::P)] = 1.0;
        h[(1, idx::P + 1)] = 1.0;
        let r = SMatrix::<f64, 2, 2>::identity() * sigma_m * sigma_m;
        let y = SVector::<f64, 2>::new(
            north_m - self.position_ned_m.x,
            east_m - self.position_ned_m.y,
        );
        self.update(y, h, r)
    }

    /// A velocity in the body axes as a DVL reads it (`1 + s` times the truth), per-axis
    /// standard deviation `sigma_mps`.
    pub fn update_body_velocity(
        &mut self,
        z_body_mps: DVec3,
        sigma_mps: f64,
    ) -> Option<Innovation<3>> {
        let body_from_world = self.world_from_body.conjugate();
        let v_body = body_from_world * self.velocity_ned_mps;
        let k = 1.0 + self.dvl_scale;
        let predicted = v_body * k;
        let mut h = SMatrix::<f64, 3, N>::zeros();
        h.fixed_view_mut::<3, 3>(0, idx::V)
            .copy_from(&(mat3(DMat3::from_quat(body_from_world)) * k));
        // Rᵀ v with R = R̂ (I + [δθ]×): Rᵀ v ≈ R̂ᵀ v + [R̂ᵀ v]× δθ.
        h.fixed_view_mut::<3, 3>(0, idx::TH)
            .copy_from(&(skew(v_body) * k));
        h.fixed_view_mut::<3, 1>(0, idx::SF)
            .copy_from(&vec3(v_body));
        let r = SMatrix::<f64, 3, 3>::identity() * sigma_mps * sigma_mps;
        self.update(vec3(z_body_mps - predicted), h, r)
    }

    /// A depth (m, down), standard deviation `sigma_m`.
    pub fn update_depth(&mut self, z_m: f64, sigma_m: f64) -> Option<Innovation<1>> {
        let mut h = SMatrix::<f64, 1, N>::zeros();
        h[(0, idx::P + 2)] = 1.0;
        let r = SMatrix::<f64, 1, 1>::new(sigma_m * sigma_m);
        self.update(SVector::<f64, 1>::new(z_m - self.position_ned_m.z), h, r)
    }

    /// A heading (rad, ZYX yaw), standard deviation `sigma_rad`.
    pub fn update_heading(&mut self, z_rad: f64, sigma_rad: f64) -> Option<Innovation<1>> {
        let (roll, pitch, yaw) = self.euler_rad();
        // ψ changes with a body-axes rotation δθ as the Euler rates do: ψ̇ = (q sin φ + r cos φ)
        // / cos θ.
        let c = pitch.cos().max(1e-3);
        let mut h = SMatrix::<f64, 1, N>::zeros();
        h[(0, idx::TH + 1)] = roll.sin() / c;
        h[(0, idx::TH + 2)] = roll.cos() / c;
        let r = SMatrix::<f64, 1, 1>::new(sigma_rad * sigma_rad);
        let y = crate::math::wrap_pi(z_rad - yaw);
        self.update(SVector::<f64, 1>::new(y), h, r)
    }

    /// Roll and pitch (rad, ZYX; a vertical gyro's), standard deviation `sigma_rad` each.
    pub fn update_tilt(
        &mut self,
        roll_rad: f64,
        pitch_rad: f64,
        sigma_rad: f64,
    ) -> Option<Innovation<2>> {
        let (roll, pitch, _) = self.euler_rad();
        // The Euler rates of a body-axes rotation: φ̇ = p + (q sin φ + r cos φ) tan θ,
        // θ̇ = q cos φ − r sin φ.
        let (s, c, t) = (roll.sin(), roll.cos(), pitch.tan().clamp(-1e3, 1e3));
        let mut h = SMatrix::<f64, 2, N>::zeros();
        h[(0, idx::TH)] = 1.0;
        h[(0, idx::TH + 1)] = s * t;
        h[(0, idx::TH + 2)] = c * t;
        h[(1, idx::TH + 1)] = c;
        h[(1, idx::TH + 2)] = -s;
        let r = SMatrix::<f64, 2, 2>::identity() * sigma_rad * sigma_rad;
        let y = SVector::<f64, 2>::new(crate::math::wrap_pi(roll_rad - roll), pitch_rad - pitch);
        self.update(y, h, r)
    }

    /// Roll, pitch, yaw (rad, ZYX) of the estimate.
    pub fn euler_rad(&self) -> (f64, f64, f64) {
        crate::math::euler_zyx_from_quat(self.world_from_body)
    }

    /// The standard deviation of error-state element `i`.
    pub fn sigma(&self, i: usize) -> f64 {
        self.cov[(i, i)].max(0.0).sqrt()
    }

    /// The 3σ ellipsoid of the position's error about the estimate: its half axes (m, longest
    /// first) and the rotation taking its axes to NED (the covariance's eigenvectors).
    pub fn position_ellipsoid_3sigma(&self) -> (DVec3, DQuat) {
        let block = self.cov.fixed_view::<3, 3>(idx::P, idx::P).into_owned();
        let sym = 0.5 * (block + block.transpose());
        let eig = nalgebra::SymmetricEigen::new(sym);
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
        let half = |k: usize| 3.0 * eig.eigenvalues[order[k]].max(0.0).sqrt();
        let axis = |k: usize| {
            let c = eig.eigenvectors.column(order[k]);
            DVec3::new(c[0], c[1], c[2])
        };
        let (x, y) = (axis(0), axis(1));
        // A right-handed frame, whatever the eigenvectors' signs.
        let z = x.cross(y);
        let q = DQuat::from_mat3(&DMat3::from_cols(x, y, z)).normalize();
        (DVec3::new(half(0), half(1), half(2)), q)
    }

    /// The error state of the estimate against the truth (position, velocity, attitude; the
    /// biases and the DVL's scale against `true_errors`), in the filter's convention.
    pub fn error_against(
        &self,
        position_ned_m: DVec3,
        velocity_ned_mps: DVec3,
        world_from_body: DQuat,
        true_errors: (DVec3, DVec3, f64),
    ) -> SVector<f64, N> {
        let true_biases = (true_errors.0, true_errors.1);
        let mut e = SVector::<f64, N>::zeros();
        let mut put = |i: usize, v: DVec3| {
            e[i] = v.x;
            e[i + 1] = v.y;
            e[i + 2] = v.z;
        };
        put(idx::P, position_ned_m - self.position_ned_m);
        put(idx::V, velocity_ned_mps - self.velocity_ned_mps);
        put(
            idx::TH,
            (self.world_from_body.conjugate() * world_from_body).to_scaled_axis(),
        );
        put(idx::BA, true_biases.0 - self.accel_bias_mps2);
        put(idx::BG, true_biases.1 - self.gyro_bias_radps);
        e[idx::SF] = true_errors.2 - self.dvl_scale;
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ellipsoid_has_the_covariances_axes_and_three_sigmas() {
        // A covariance with σ = 4, 2, 1 m along axes turned 30° about down, then 10° about the
        // new north.
        let r = DQuat::from_rotation_z(30f64.to_radians()) * DQuat::from_rotation_x(0.17);
        let m = mat3(DMat3::from_quat(r));
        let d = SMatrix::<f64, 3, 3>::from_diagonal(&nalgebra::Vector3::new(16.0, 4.0, 1.0));
        let mut cov = Cov::identity() * 1e-6;
        cov.fixed_view_mut::<3, 3>(idx::P, idx::P)
            .copy_from(&(m * d * m.transpose()));
        let f = Eskf {
            position_ned_m: DVec3::ZERO,
            velocity_ned_mps: DVec3::ZERO,
            world_from_body: DQuat::IDENTITY,
            accel_bias_mps2: DVec3::ZERO,
            gyro_bias_radps: DVec3::ZERO,
            dvl_scale: 0.0,
            cov,
            gravity_mps2: 9.81,
            noise: ProcessNoise {
                accel_psd: 0.0,
                gyro_psd: 0.0,
                accel_bias_psd: 0.0,
                gyro_bias_psd: 0.0,
                scale_psd: 0.0,
            },
        };
        let (half, q) = f.position_ellipsoid_3sigma();
        assert!(
            (half - DVec3::new(12.0, 6.0, 3.0)).length() < 1e-9,
            "{half}"
        );
        // Each axis is the covariance's (up to its sign); the frame is right-handed.
        for (k, want) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().enumerate() {
            let got = q * want;
            assert!(
                (got.dot(r * want).abs() - 1.0).abs() < 1e-9,
                "axis {k}: {got}"
            );
        }
        assert!(((q * DVec3::X).cross(q * DVec3::Y) - q * DVec3::Z).length() < 1e-9);
    }
}
