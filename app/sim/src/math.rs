//! Small linear-algebra and attitude helpers in f64: 6-vectors and 6×6 matrices for the
//! generalised coordinates of Fossen's vectorial model, and ZYX Euler ↔ quaternion conversion.

use glam::{DQuat, DVec3};

/// A generalised 6-vector `[x, y, z, k, m, n]` (forces then moments, or linear then angular
/// velocities), as in Fossen's ν and τ.
pub type Vec6 = [f64; 6];

/// A 6×6 matrix, row-major.
pub type Mat6 = [[f64; 6]; 6];

/// The zero 6×6 matrix.
pub const MAT6_ZERO: Mat6 = [[0.0; 6]; 6];

/// `m · v`.
#[inline]
pub fn mat6_mul_vec(m: &Mat6, v: &Vec6) -> Vec6 {
    let mut out = [0.0; 6];
    for (o, row) in out.iter_mut().zip(m.iter()) {
        *o = row[0] * v[0]
            + row[1] * v[1]
            + row[2] * v[2]
            + row[3] * v[3]
            + row[4] * v[4]
            + row[5] * v[5];
    }
    out
}

/// `a + b`, element-wise.
pub fn mat6_add(a: &Mat6, b: &Mat6) -> Mat6 {
    let mut out = MAT6_ZERO;
    for i in 0..6 {
        for j in 0..6 {
            out[i][j] = a[i][j] + b[i][j];
        }
    }
    out
}

/// The inverse of `m` by Gauss–Jordan elimination with partial pivoting, or `None` when `m` is
/// singular (a pivot smaller than `1e-12` times the largest entry).
pub fn mat6_inverse(m: &Mat6) -> Option<Mat6> {
    let scale = m.iter().flatten().fold(0.0_f64, |acc, x| acc.max(x.abs()));
    if scale == 0.0 || !scale.is_finite() {
        return None;
    }
    let mut a = *m;
    let mut inv = MAT6_ZERO;
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for col in 0..6 {
        let mut pivot = col;
        for row in col + 1..6 {
            if a[row][col].abs() > a[pivot][col].abs() {
                pivot = row;
            }
        }
        if a[pivot][col].abs() < 1e-12 * scale {
            return None;
        }
        a.swap(col, pivot);
        inv.swap(col, pivot);
        let d = a[col][col];
        for j in 0..6 {
            a[col][j] /= d;
            inv[col][j] /= d;
        }
        for row in 0..6 {
            if row != col {
                let f = a[row][col];
                if f != 0.0 {
                    for j in 0..6 {
                        a[row][j] -= f * a[col][j];
                        inv[row][j] -= f * inv[col][j];
                    }
                }
            }
        }
    }
    Some(inv)
}

/// The Cholesky factor `L` (lower triangular, `m = L Lᵀ`) of the symmetric matrix `m`, read from
/// its lower triangle; or, when `m` is not positive definite, the first pivot `k` (0-based) whose
/// value `m[k][k] − Σ L[k][j]²` is not positive, and that value.
pub fn mat6_cholesky(m: &Mat6) -> Result<Mat6, (usize, f64)> {
    let mut l = MAT6_ZERO;
    for k in 0..6 {
        let pivot = m[k][k] - (0..k).map(|j| l[k][j] * l[k][j]).sum::<f64>();
        if pivot.is_nan() || pivot <= 0.0 {
            return Err((k, pivot));
        }
        l[k][k] = pivot.sqrt();
        for i in k + 1..6 {
            let s = m[i][k] - (0..k).map(|j| l[i][j] * l[k][j]).sum::<f64>();
            l[i][k] = s / l[k][k];
        }
    }
    Ok(l)
}

/// Splits a 6-vector into its linear and angular 3-vectors.
#[inline]
pub fn split6(v: &Vec6) -> (DVec3, DVec3) {
    (DVec3::new(v[0], v[1], v[2]), DVec3::new(v[3], v[4], v[5]))
}

/// Joins linear and angular 3-vectors into a 6-vector.
#[inline]
pub fn join6(a: DVec3, b: DVec3) -> Vec6 {
    [a.x, a.y, a.z, b.x, b.y, b.z]
}

/// Roll, pitch and yaw (ZYX convention, radians) of the rotation `world_from_body`.
///
/// Pitch is in `[-π/2, π/2]`; roll and yaw in `(-π, π]`.
pub fn euler_zyx_from_quat(world_from_body: DQuat) -> (f64, f64, f64) {
    let q = world_from_body;
    let (w, x, y, z) = (q.w, q.x, q.y, q.z);
    let roll = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
    let sin_pitch = (2.0 * (w * y - z * x)).clamp(-1.0, 1.0);
    let pitch = sin_pitch.asin();
    let yaw = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
    (roll, pitch, yaw)
}

/// The rotation `world_from_body` for roll, pitch and yaw (ZYX convention, radians):
/// `R = Rz(yaw) · Ry(pitch) · Rx(roll)`.
pub fn quat_from_euler_zyx(roll: f64, pitch: f64, yaw: f64) -> DQuat {
    DQuat::from_rotation_z(yaw) * DQuat::from_rotation_y(pitch) * DQuat::from_rotation_x(roll)
}

/// Two unit vectors perpendicular to the unit vector `axis` and to each other (the second is
/// `axis × first`): the basis across a beam, a tube or a shaft.
pub fn across(axis: DVec3) -> (DVec3, DVec3) {
    let helper = if axis.z.abs() < 0.9 {
        DVec3::Z
    } else {
        DVec3::X
    };
    let a = axis.cross(helper).normalize();
    (a, axis.cross(a))
}

/// Wraps an angle to `(-π, π]`.
pub fn wrap_pi(angle_rad: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut a = angle_rad % TAU;
    if a <= -PI {
        a += TAU;
    } else if a > PI {
        a -= TAU;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    #[test]
    fn inverse_of_identity_is_identity() {
        let mut id = MAT6_ZERO;
        for (i, row) in id.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        assert_eq!(mat6_inverse(&id), Some(id));
    }

    #[test]
    fn singular_matrix_has_no_inverse() {
        assert_eq!(mat6_inverse(&MAT6_ZERO), None);
        let mut m = MAT6_ZERO;
        for (i, row) in m.iter_mut().enumerate().take(5) {
            row[i] = 1.0;
        }
        assert_eq!(mat6_inverse(&m), None);
    }

    #[test]
    fn cholesky_factors_a_positive_definite_matrix_and_names_the_failing_pivot() {
        let mut m = MAT6_ZERO;
        for i in 0..6 {
            m[i][i] = 4.0 + i as f64;
        }
        m[1][4] = 1.5;
        m[4][1] = 1.5;
        let l = mat6_cholesky(&m).expect("positive definite");
        for i in 0..6 {
            for j in 0..6 {
                let llt: f64 = (0..6).map(|k| l[i][k] * l[j][k]).sum();
                assert!((llt - m[i][j]).abs() < 1e-12, "({i}, {j})");
                if j > i {
                    assert_eq!(l[i][j], 0.0);
                }
            }
        }
        // A coupling larger than the geometric mean of its diagonal entries: the 2×2 minor of
        // rows 1 and 4 is 5 · 8 − 7² < 0, so the pivot of row 4 fails (all diagonals positive).
        m[1][4] = 7.0;
        m[4][1] = 7.0;
        let (k, pivot) = mat6_cholesky(&m).unwrap_err();
        assert_eq!(k, 4);
        assert!((pivot - (8.0 - 49.0 / 5.0)).abs() < 1e-12, "{pivot}");
        m[2][2] = f64::NAN;
        assert_eq!(mat6_cholesky(&m).unwrap_err().0, 2);
    }

    proptest! {
        #[test]
        fn euler_quat_round_trip(roll in -3.1f64..3.1, pitch in -1.55f64..1.55, yaw in -3.1f64..3.1) {
            let q = quat_from_euler_zyx(roll, pitch, yaw);
            prop_assert!((q.length() - 1.0).abs() < 1e-12);
            let (r2, p2, y2) = euler_zyx_from_quat(q);
            prop_assert!(wrap_pi(r2 - roll).abs() < 1e-9, "roll {} vs {}", r2, roll);
            prop_assert!((p2 - pitch).abs() < 1e-9);
            prop_assert!(wrap_pi(y2 - yaw).abs() < 1e-9);
        }

        #[test]
        fn quat_rotation_matches_fossen_matrix(roll in -3.1f64..3.1, pitch in -1.5f64..1.5, yaw in -3.1f64..3.1,
                                              x in -5.0f64..5.0, y in -5.0f64..5.0, z in -5.0f64..5.0) {
            // Fossen (2021) eq. 2.18: R = Rz Ry Rx written out element by element.
            let (cf, sf) = (roll.cos(), roll.sin());
            let (ct, st) = (pitch.cos(), pitch.sin());
            let (cp, sp) = (yaw.cos(), yaw.sin());
            let r = [
                [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
                [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
                [-st, ct * sf, ct * cf],
            ];
            let v = DVec3::new(x, y, z);
            let expect = DVec3::new(
                r[0][0] * x + r[0][1] * y + r[0][2] * z,
                r[1][0] * x + r[1][1] * y + r[1][2] * z,
                r[2][0] * x + r[2][1] * y + r[2][2] * z,
            );
            let got = quat_from_euler_zyx(roll, pitch, yaw) * v;
            prop_assert!((got - expect).length() < 1e-9);
        }

        #[test]
        fn wrap_pi_is_in_range_and_congruent(a in -1000.0f64..1000.0) {
            let w = wrap_pi(a);
            prop_assert!(w > -PI && w <= PI);
            let k = (a - w) / (2.0 * PI);
            prop_assert!((k - k.round()).abs() < 1e-9);
        }

        #[test]
        fn inverse_times_matrix_is_identity(d in prop::array::uniform6(1.0f64..10.0), off in prop::array::uniform6(-0.4f64..0.4)) {
            let mut m = MAT6_ZERO;
            for i in 0..6 {
                m[i][i] = d[i];
                m[i][(i + 1) % 6] = off[i];
                m[(i + 2) % 6][i] += off[(i + 3) % 6];
            }
            let inv = mat6_inverse(&m).expect("diagonally dominant matrix is invertible");
            for i in 0..6 {
                let mut e = [0.0; 6];
                e[i] = 1.0;
                let col = mat6_mul_vec(&inv, &mat6_mul_vec(&m, &e));
                for j in 0..6 {
                    prop_assert!((col[j] - e[j]).abs() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn wrap_pi_edges() {
        assert_eq!(wrap_pi(PI), PI);
        assert!((wrap_pi(-PI) - PI).abs() < 1e-15);
        assert!((wrap_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert_eq!(wrap_pi(0.0), 0.0);
    }
}
