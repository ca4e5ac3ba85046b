//! Parametric paths on the chord-length parameter: cubic Hermite spans (Catmull-Rom, monotone
//! Fritsch–Carlson and natural-spline tangents) and B-splines (de Boor), with an arc-length
//! table to space their samples.

#[allow(unused_imports)]
use super::*;

/// A span of a parametric curve.
#[derive(Debug, Clone)]
pub(super) enum Param {
    /// Cubic Hermite on `t ∈ [0, h]` in x and y; depth linear in horizontal arc length from
    /// `p0.z` to `p1.z`.
    Hermite {
        p0: DVec3,
        p1: DVec3,
        m0: DVec3,
        m1: DVec3,
        h: f64,
    },
    /// The span `[knots[span], knots[span + 1]]` of a B-spline (depth from the basis too).
    BSpline { curve: Rc<BSpline>, span: usize },
}

impl Param {
    pub(super) fn range(&self) -> (f64, f64) {
        match self {
            Param::Hermite { h, .. } => (0.0, *h),
            Param::BSpline { curve, span } => (curve.knots[*span], curve.knots[*span + 1]),
        }
    }

    /// Depths at the two ends when depth is linear in horizontal arc length.
    pub(super) fn linear_depth(&self) -> Option<(f64, f64)> {
        match self {
            Param::Hermite { p0, p1, .. } => Some((p0.z, p1.z)),
            Param::BSpline { .. } => None,
        }
    }

    /// Position and first and second derivatives with respect to the parameter.
    pub(super) fn eval(&self, t: f64) -> (DVec3, DVec3, DVec3) {
        match self {
            Param::Hermite { p0, p1, m0, m1, h } => hermite(*p0, *p1, *m0, *m1, *h, t),
            Param::BSpline { curve, span } => curve.eval(*span, t),
        }
    }

    /// The arc-length table (horizontal where depth is linear in it, 3-D otherwise): the
    /// parameters, the cumulative length at each, the total, and the length in 3-D.
    pub(super) fn arc_table(&self) -> (Vec<f64>, Vec<f64>, f64, f64) {
        let (t0, t1) = self.range();
        let depth = self.linear_depth();
        let measure = |v: DVec3| {
            if depth.is_some() {
                horizontal(v)
            } else {
                v.length()
            }
        };
        let ts: Vec<f64> = (0..=TABLE_STEPS)
            .map(|i| t0 + (t1 - t0) * i as f64 / TABLE_STEPS as f64)
            .collect();
        let mut cum = Vec::with_capacity(ts.len());
        let mut prev = self.eval(t0).0;
        let mut total = 0.0;
        for &t in &ts {
            let p = self.eval(t).0;
            total += measure(p - prev);
            cum.push(total);
            prev = p;
        }
        let length_3d = match depth {
            Some((z0, z1)) => total.hypot(z1 - z0),
            None => total,
        };
        (ts, cum, total, length_3d)
    }

    pub(super) fn sample(&self, spacing_m: f64, first: bool, out: &mut SampledPath) {
        let (t0, t1) = self.range();
        let depth = self.linear_depth();
        let (ts, cum, total, length_3d) = self.arc_table();
        let m = steps(length_3d, spacing_m);
        for k in (if first { 0 } else { 1 })..=m {
            let f = k as f64 / m as f64;
            let t = if k == m {
                t1
            } else if total > MIN_PIECE_M {
                invert_table(&ts, &cum, f * total)
            } else {
                t0 + f * (t1 - t0)
            };
            let (mut p, d1, d2) = self.eval(t);
            if let Some((z0, z1)) = depth {
                p.z = z0 + f * (z1 - z0);
            }
            let side = if k == m { -1.0 } else { 1.0 };
            let (course, curvature) = course_and_curvature(d1, d2, side);
            push_sample(out, p, course, curvature);
        }
    }
}

/// The parameter at which the cumulative length `cum` (tabulated at `ts`) reaches `target`.
pub(super) fn invert_table(ts: &[f64], cum: &[f64], target: f64) -> f64 {
    if cum.len() < 2 {
        return ts.first().copied().unwrap_or(0.0);
    }
    let i = cum.partition_point(|&c| c < target).clamp(1, cum.len() - 1);
    let (c0, c1) = (cum[i - 1], cum[i]);
    let w = if c1 > c0 {
        ((target - c0) / (c1 - c0)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ts[i - 1] + w * (ts[i] - ts[i - 1])
}

/// Cubic Hermite on `[0, h]` with end values `p0`, `p1` and end derivatives `m0`, `m1` (per
/// unit parameter): position, first and second derivative at `t`.
pub(super) fn hermite(
    p0: DVec3,
    p1: DVec3,
    m0: DVec3,
    m1: DVec3,
    h: f64,
    t: f64,
) -> (DVec3, DVec3, DVec3) {
    let u = t / h;
    let (u2, u3) = (u * u, u * u * u);
    let (a0, b0) = (m0 * h, m1 * h);
    let p = p0 * (2.0 * u3 - 3.0 * u2 + 1.0)
        + a0 * (u3 - 2.0 * u2 + u)
        + p1 * (-2.0 * u3 + 3.0 * u2)
        + b0 * (u3 - u2);
    let d1 = (p0 * (6.0 * u2 - 6.0 * u)
        + a0 * (3.0 * u2 - 4.0 * u + 1.0)
        + p1 * (-6.0 * u2 + 6.0 * u)
        + b0 * (3.0 * u2 - 2.0 * u))
        / h;
    let d2 = (p0 * (12.0 * u - 6.0)
        + a0 * (6.0 * u - 4.0)
        + p1 * (-12.0 * u + 6.0)
        + b0 * (6.0 * u - 2.0))
        / (h * h);
    (p, d1, d2)
}

// ---------------------------------------------------------------------------------------------
// Dubins.

/// Chord lengths between consecutive waypoints (the parameter steps).
pub(super) fn chords(w: &[DVec3]) -> Vec<f64> {
    w.windows(2).map(|p| (p[1] - p[0]).length()).collect()
}

pub(super) fn hermite_pieces(w: &[DVec3], h: &[f64], m: &[DVec3]) -> Vec<Piece> {
    (0..w.len() - 1)
        .map(|i| {
            Piece::Param(Param::Hermite {
                p0: w[i],
                p1: w[i + 1],
                m0: m[i],
                m1: m[i + 1],
                h: h[i],
            })
        })
        .collect()
}

/// Catmull-Rom tangents for a non-uniform parameter; one-sided at the ends.
pub(super) fn catmull_rom_tangents(w: &[DVec3], h: &[f64]) -> Vec<DVec3> {
    let n = w.len();
    (0..n)
        .map(|k| {
            if k == 0 {
                (w[1] - w[0]) / h[0]
            } else if k == n - 1 {
                (w[n - 1] - w[n - 2]) / h[n - 2]
            } else {
                (w[k + 1] - w[k - 1]) / (h[k - 1] + h[k])
            }
        })
        .collect()
}

/// Fritsch–Carlson monotone tangents for one coordinate `v` with parameter steps `h`.
pub(super) fn fritsch_carlson(v: &[f64], h: &[f64]) -> Vec<f64> {
    let n = v.len();
    let delta: Vec<f64> = (0..n - 1).map(|k| (v[k + 1] - v[k]) / h[k]).collect();
    let mut m = vec![0.0; n];
    m[0] = delta[0];
    m[n - 1] = delta[n - 2];
    for k in 1..n - 1 {
        m[k] = if delta[k - 1] * delta[k] <= 0.0 {
            0.0
        } else {
            0.5 * (delta[k - 1] + delta[k])
        };
    }
    for k in 0..n - 1 {
        if delta[k] == 0.0 {
            m[k] = 0.0;
            m[k + 1] = 0.0;
            continue;
        }
        let (a, b) = (m[k] / delta[k], m[k + 1] / delta[k]);
        let s = a * a + b * b;
        if s > 9.0 {
            let tau = 3.0 / s.sqrt();
            m[k] = tau * a * delta[k];
            m[k + 1] = tau * b * delta[k];
        }
    }
    m
}

pub(super) fn monotone_tangents(w: &[DVec3], h: &[f64]) -> Vec<DVec3> {
    let coord = |f: fn(&DVec3) -> f64| fritsch_carlson(&w.iter().map(f).collect::<Vec<_>>(), h);
    let (mx, my, mz) = (coord(|p| p.x), coord(|p| p.y), coord(|p| p.z));
    (0..w.len())
        .map(|i| DVec3::new(mx[i], my[i], mz[i]))
        .collect()
}

/// Tangents of the natural cubic spline: second derivatives `M` from
/// `h_{i−1}M_{i−1} + 2(h_{i−1}+h_i)M_i + h_i M_{i+1} = 6(δ_i − δ_{i−1})`, `M_0 = M_n = 0`
/// (Thomas algorithm, all three coordinates at once), then
/// `S'(t_i) = δ_i − h_i(2M_i + M_{i+1})/6` and at the last point
/// `δ_{n−1} + h_{n−1}(M_{n−1} + 2M_n)/6`.
pub(super) fn natural_tangents(w: &[DVec3], h: &[f64]) -> Vec<DVec3> {
    let n = w.len();
    let delta: Vec<DVec3> = (0..n - 1).map(|i| (w[i + 1] - w[i]) / h[i]).collect();
    let mut mm = vec![DVec3::ZERO; n];
    let k = n.saturating_sub(2);
    let mut c_prime = vec![0.0; k];
    let mut d_prime = vec![DVec3::ZERO; k];
    for j in 0..k {
        let i = j + 1;
        let (a, b, c) = (h[i - 1], 2.0 * (h[i - 1] + h[i]), h[i]);
        let rhs = (delta[i] - delta[i - 1]) * 6.0;
        let (cp, dp) = if j == 0 {
            (0.0, DVec3::ZERO)
        } else {
            (c_prime[j - 1], d_prime[j - 1])
        };
        let denom = b - a * cp;
        c_prime[j] = c / denom;
        d_prime[j] = (rhs - dp * a) / denom;
    }
    for j in (0..k).rev() {
        let next = mm[j + 2];
        mm[j + 1] = d_prime[j] - next * c_prime[j];
    }
    (0..n)
        .map(|i| {
            if i < n - 1 {
                delta[i] - (mm[i] * 2.0 + mm[i + 1]) * (h[i] / 6.0)
            } else {
                delta[n - 2] + (mm[n - 2] + mm[n - 1] * 2.0) * (h[n - 2] / 6.0)
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// B-splines.

/// A clamped B-spline with its derivative curves (control points of `p'` and `p''`, on the
/// knot vector with one and two knots taken off each end).
#[derive(Debug)]
pub(super) struct BSpline {
    pub(super) degree: usize,
    pub(super) knots: Vec<f64>,
    pub(super) ctrl: Vec<DVec3>,
    pub(super) d1: Vec<DVec3>,
    pub(super) d2: Vec<DVec3>,
}

impl BSpline {
    /// Clamped uniform knots `0 (degree+1 times), 1, …, n−degree (degree+1 times)`.
    pub(super) fn new(ctrl: &[DVec3], degree: usize) -> BSpline {
        let spans = ctrl.len() - degree;
        let mut knots = vec![0.0; degree + 1];
        knots.extend((1..spans).map(|i| i as f64));
        knots.extend(std::iter::repeat_n(spans as f64, degree + 1));
        let d1 = derivative_controls(&knots, ctrl, degree);
        let d2 = if degree >= 1 {
            derivative_controls(&knots[1..knots.len() - 1], &d1, degree - 1)
        } else {
            Vec::new()
        };
        BSpline {
            degree,
            knots,
            ctrl: ctrl.to_vec(),
            d1,
            d2,
        }
    }

    /// Position, first and second derivative on knot span `span` (degree ≤ span < n) at `t`.
    pub(super) fn eval(&self, span: usize, t: f64) -> (DVec3, DVec3, DVec3) {
        let p = self.degree;
        let len = self.knots.len();
        let pos = de_boor(&self.knots, &self.ctrl, p, span, t);
        let d1 = if p >= 1 {
            de_boor(&self.knots[1..len - 1], &self.d1, p - 1, span - 1, t)
        } else {
            DVec3::ZERO
        };
        let d2 = if p >= 2 {
            de_boor(&self.knots[2..len - 2], &self.d2, p - 2, span - 2, t)
        } else {
            DVec3::ZERO
        };
        (pos, d1, d2)
    }
}

/// Control points of the derivative of a B-spline of `degree` on `knots`:
/// `Q_i = degree (P_{i+1} − P_i) / (u_{i+degree+1} − u_{i+1})`.
pub(super) fn derivative_controls(knots: &[f64], ctrl: &[DVec3], degree: usize) -> Vec<DVec3> {
    if degree == 0 {
        return Vec::new();
    }
    (0..ctrl.len().saturating_sub(1))
        .map(|i| (ctrl[i + 1] - ctrl[i]) * (degree as f64 / (knots[i + degree + 1] - knots[i + 1])))
        .collect()
}

/// De Boor's algorithm on knot span `k` (`knots[k] ≤ t ≤ knots[k+1]`, `k ≥ degree`).
pub(super) fn de_boor(knots: &[f64], ctrl: &[DVec3], degree: usize, k: usize, t: f64) -> DVec3 {
    let mut d: Vec<DVec3> = (0..=degree).map(|j| ctrl[j + k - degree]).collect();
    for r in 1..=degree {
        for j in (r..=degree).rev() {
            let i = j + k - degree;
            let denom = knots[i + 1 + degree - r] - knots[i];
            let alpha = if denom > 0.0 {
                (t - knots[i]) / denom
            } else {
                0.0
            };
            d[j] = d[j - 1] * (1.0 - alpha) + d[j] * alpha;
        }
    }
    d[degree]
}

pub(super) fn bspline_pieces(w: &[DVec3], degree: usize) -> Vec<Piece> {
    let curve = Rc::new(BSpline::new(w, degree));
    (degree..w.len())
        .map(|span| {
            Piece::Param(Param::BSpline {
                curve: Rc::clone(&curve),
                span,
            })
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Report helpers.
