//! Clothoid corners: each interior waypoint's corner cut by two Euler spirals of equal length
//! (curvature linear in arc length up to the limit), their Fresnel integrals by Simpson's rule.

#[allow(unused_imports)]
use super::*;

/// A horizontal piece whose curvature is linear in horizontal arc length σ:
/// `κ(σ) = k0 + dk σ`, course `course0 + k0 σ + dk σ²/2`; depth linear in σ.
#[derive(Debug, Clone, Copy)]
pub(super) struct Spiral {
    pub(super) start: DVec3,
    pub(super) course0: f64,
    pub(super) k0: f64,
    pub(super) dk: f64,
    /// Horizontal length (m).
    pub(super) length_m: f64,
    pub(super) z_end: f64,
}

impl Spiral {
    pub(super) fn line(from: DVec3, to: DVec3) -> Spiral {
        Spiral {
            start: from,
            course0: leg_course(from, to),
            k0: 0.0,
            dk: 0.0,
            length_m: horizontal(to - from),
            z_end: to.z,
        }
    }

    pub(super) fn course(&self, sigma: f64) -> f64 {
        self.course0 + self.k0 * sigma + 0.5 * self.dk * sigma * sigma
    }

    pub(super) fn curvature(&self, sigma: f64) -> f64 {
        self.k0 + self.dk * sigma
    }

    /// The point at fraction `f` of the piece.
    pub(super) fn point(&self, f: f64) -> DVec3 {
        let (x, y) = self.offset(f * self.length_m);
        DVec3::new(
            self.start.x + x,
            self.start.y + y,
            self.start.z + f * (self.z_end - self.start.z),
        )
    }

    /// Horizontal offset from the start after arc length `sigma`.
    pub(super) fn offset(&self, sigma: f64) -> (f64, f64) {
        let c0 = self.course0;
        if self.dk == 0.0 && self.k0 == 0.0 {
            (sigma * c0.cos(), sigma * c0.sin())
        } else if self.dk == 0.0 {
            let c1 = self.course(sigma);
            (
                (c1.sin() - c0.sin()) / self.k0,
                (c0.cos() - c1.cos()) / self.k0,
            )
        } else {
            self.fresnel(sigma)
        }
    }

    /// `(∫cos θ, ∫sin θ)` from 0 to `sigma` by composite Simpson's rule.
    pub(super) fn fresnel(&self, sigma: f64) -> (f64, f64) {
        let fraction = if self.length_m > 0.0 {
            sigma / self.length_m
        } else {
            1.0
        };
        let half_intervals = steps(fraction * SIMPSON_INTERVALS as f64, 2.0);
        let n = 2 * half_intervals;
        let h = sigma / n as f64;
        let (mut sx, mut sy) = (0.0, 0.0);
        for i in 0..=n {
            let w = simpson_weight(i, n);
            let c = self.course(i as f64 * h);
            sx += w * c.cos();
            sy += w * c.sin();
        }
        (sx * h / 3.0, sy * h / 3.0)
    }

    pub(super) fn sample(&self, spacing_m: f64, first: bool, out: &mut SampledPath) {
        let length_3d = self.length_m.hypot(self.z_end - self.start.z);
        let m = steps(length_3d, spacing_m);
        for k in (if first { 0 } else { 1 })..=m {
            let f = k as f64 / m as f64;
            let sigma = f * self.length_m;
            push_sample(
                out,
                self.point(f),
                self.course(sigma),
                self.curvature(sigma),
            );
        }
    }
}

pub(super) fn simpson_weight(i: usize, n: usize) -> f64 {
    if i == 0 || i == n {
        1.0
    } else if i % 2 == 1 {
        4.0
    } else {
        2.0
    }
}

/// A rounded corner: two Euler spirals from `entry`, each of horizontal length `len`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Corner {
    pub(super) entry: DVec3,
    pub(super) course_in: f64,
    /// +1 starboard, −1 port.
    pub(super) sign: f64,
    pub(super) len: f64,
    pub(super) peak: f64,
    pub(super) z_mid: f64,
    pub(super) z_exit: f64,
}

/// `(∫₀¹ cos(θe u²) du, ∫₀¹ sin(θe u²) du)` by composite Simpson's rule: the end of a unit
/// spiral that turns by `θe` with curvature rising linearly from 0.
pub(super) fn unit_spiral(theta_e: f64) -> (f64, f64) {
    let n = SIMPSON_INTERVALS;
    let h = 1.0 / n as f64;
    let (mut sx, mut sy) = (0.0, 0.0);
    for i in 0..=n {
        let u = i as f64 * h;
        let w = simpson_weight(i, n);
        sx += w * (theta_e * u * u).cos();
        sy += w * (theta_e * u * u).sin();
    }
    (sx * h / 3.0, sy * h / 3.0)
}

/// The corner at interior waypoint `i`, or none where the legs are (nearly) in line.
pub(super) fn corner(w: &[DVec3], i: usize, kmax: f64) -> Result<Option<Corner>, GenerateError> {
    let course_in = leg_course(w[i - 1], w[i]);
    let delta = wrap_pi(leg_course(w[i], w[i + 1]) - course_in);
    if delta.abs() < 1e-9 {
        return Ok(None);
    }
    let half = 0.5 * delta.abs();
    // Each spiral: curvature 0 → kmax over `len` turns by kmax·len/2 = |δ|/2.
    let len = delta.abs() / kmax;
    let (xh, yh) = unit_spiral(half);
    // By symmetry the waypoint lies on the corner's bisector: tangent length X + Y tan(θe).
    let tangent = len * (xh + yh * half.tan());
    let (leg_in, leg_out) = (horizontal(w[i] - w[i - 1]), horizontal(w[i + 1] - w[i]));
    let available = 0.5 * leg_in.min(leg_out);
    if !(tangent.is_finite() && tangent <= available) {
        return Err(GenerateError::ClothoidDoesNotFit {
            index: i,
            needed_m: tangent,
            available_m: available,
            max_curvature_per_m: kmax,
        });
    }
    Ok(Some(Corner {
        entry: w[i] + (w[i - 1] - w[i]) * (tangent / leg_in),
        course_in,
        sign: delta.signum(),
        len,
        peak: kmax,
        z_mid: w[i].z,
        z_exit: w[i].z + (w[i + 1].z - w[i].z) * (tangent / leg_out),
    }))
}

pub(super) fn clothoid_pieces(w: &[DVec3], kmax: f64) -> Result<Vec<Piece>, GenerateError> {
    require_horizontal_legs(w, "clothoid")?;
    let n = w.len();
    let mut corners = vec![None; n];
    for (i, c) in corners.iter_mut().enumerate().take(n - 1).skip(1) {
        *c = corner(w, i, kmax)?;
    }
    let mut pieces = Vec::new();
    let mut pos = w[0];
    for i in 0..n - 1 {
        let target = corners[i + 1].map_or(w[i + 1], |c: Corner| c.entry);
        if (target - pos).length() >= MIN_PIECE_M {
            pieces.push(Piece::Spiral(Spiral::line(pos, target)));
        }
        pos = target;
        if let Some(c) = corners[i + 1] {
            pos = push_corner(&mut pieces, pos, &c);
        }
    }
    Ok(pieces)
}

/// Appends a corner's two spirals starting at `pos`; returns where they end.
pub(super) fn push_corner(pieces: &mut Vec<Piece>, pos: DVec3, c: &Corner) -> DVec3 {
    let rate = c.sign * c.peak / c.len;
    let first = Spiral {
        start: pos,
        course0: c.course_in,
        k0: 0.0,
        dk: rate,
        length_m: c.len,
        z_end: c.z_mid,
    };
    let mid = first.point(1.0);
    let second = Spiral {
        start: mid,
        course0: first.course(c.len),
        k0: c.sign * c.peak,
        dk: -rate,
        length_m: c.len,
        z_end: c.z_exit,
    };
    let end = second.point(1.0);
    pieces.push(Piece::Spiral(first));
    pieces.push(Piece::Spiral(second));
    end
}

// ---------------------------------------------------------------------------------------------
// Hermite splines (CHSI, monotone CHSI, natural spline in Hermite form).
