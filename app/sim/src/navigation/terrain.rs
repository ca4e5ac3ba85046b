//! Terrain-aided navigation (Magrino 1991: position updates from ranges matched to the
//! environment model): a particle filter over the horizontal position that weighs each
//! particle by how well the floor depth the map gives under it matches the floor depth the
//! vehicle measures (its depth sensor plus its altimeter). The particles move with the main
//! filter's estimate and spread as dead reckoning would; once they agree (their spread within
//! `fix_spread_m`), their mean is a horizontal position fix for the main filter, every
//! `fix_every_s`.

use super::spec::TerrainMatchingSpec;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// The floor's depth under a horizontal position (m, down), where the map has it.
pub trait FloorMap {
    /// Depth of the floor at (`north_m`, `east_m`); `None` off the map.
    fn floor_depth_m(&self, north_m: f64, east_m: f64) -> Option<f64>;
}

/// The particle filter.
#[derive(Debug, Clone)]
pub struct TerrainMatcher {
    spec: TerrainMatchingSpec,
    /// Particles' horizontal positions (north, east; m).
    particles: Vec<(f64, f64)>,
    weights: Vec<f64>,
    /// The main estimate's horizontal position at the last update.
    last_estimate: (f64, f64),
    last_t_s: f64,
    last_fix_s: f64,
    /// Updates so far.
    pub updates: u64,
    /// Fixes given to the main filter.
    pub fixes: u64,
}

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}

impl TerrainMatcher {
    /// Particles spread by `search_m` round the estimate (`estimate`: north, east; m) at `t_s`.
    pub fn new(
        spec: TerrainMatchingSpec,
        estimate: (f64, f64),
        t_s: f64,
        rng: &mut ChaCha8Rng,
    ) -> TerrainMatcher {
        let mut m = TerrainMatcher {
            spec,
            particles: Vec::new(),
            weights: Vec::new(),
            last_estimate: estimate,
            last_t_s: t_s,
            last_fix_s: f64::NEG_INFINITY,
            updates: 0,
            fixes: 0,
        };
        m.spread(estimate, rng);
        m
    }

    fn spread(&mut self, (n, e): (f64, f64), rng: &mut ChaCha8Rng) {
        let s = self.spec.search_m;
        let count = self.spec.particles as usize;
        self.particles = (0..count)
            .map(|_| (n + s * gauss(rng), e + s * gauss(rng)))
            .collect();
        self.weights = vec![1.0 / count as f64; count];
    }

    /// The main estimate was moved to `estimate` by a correction, not by the vehicle's motion:
    /// the particles do not follow it.
    pub fn moved_to(&mut self, estimate: (f64, f64)) {
        self.last_estimate = estimate;
    }

    /// The weighted mean (north, east) and the larger per-axis standard deviation (m).
    pub fn mean_and_spread(&self) -> ((f64, f64), f64) {
        let (mut n, mut e) = (0.0, 0.0);
        for (&(pn, pe), &w) in self.particles.iter().zip(&self.weights) {
            n += w * pn;
            e += w * pe;
        }
        let (mut vn, mut ve) = (0.0, 0.0);
        for (&(pn, pe), &w) in self.particles.iter().zip(&self.weights) {
            vn += w * (pn - n).powi(2);
            ve += w * (pe - e).powi(2);
        }
        ((n, e), vn.max(ve).sqrt())
    }

    /// One update at `t_s`: the particles moved as the main estimate moved (now `estimate`)
    /// and spread as dead reckoning would, then weighed by the measured floor depth
    /// `floor_m` (standard deviation `sigma_m` with the map's error) on `map`. Returns a
    /// horizontal fix (north, east, σ; m) when one is due.
    pub fn update(
        &mut self,
        t_s: f64,
        estimate: (f64, f64),
        floor_m: f64,
        sigma_m: f64,
        map: &dyn FloorMap,
        rng: &mut ChaCha8Rng,
    ) -> Option<(f64, f64, f64)> {
        let dt = (t_s - self.last_t_s).max(0.0);
        let (dn, de) = (
            estimate.0 - self.last_estimate.0,
            estimate.1 - self.last_estimate.1,
        );
        let walk = self.spec.drift_mps * dt.sqrt();
        for p in &mut self.particles {
            p.0 += dn + walk * gauss(rng);
            p.1 += de + walk * gauss(rng);
        }
        self.last_estimate = estimate;
        self.last_t_s = t_s;
        let s2 = sigma_m.powi(2) + self.spec.map_error_m.powi(2);
        let mut total = 0.0;
        for (p, w) in self.particles.iter().zip(self.weights.iter_mut()) {
            *w *= match map.floor_depth_m(p.0, p.1) {
                Some(d) => (-0.5 * (floor_m - d).powi(2) / s2).exp(),
                None => 0.0,
            };
            total += *w;
        }
        self.updates += 1;
        if !(total > 0.0 && total.is_finite()) {
            // Every particle ruled out (the estimate far off, or off the map): start again
            // round the estimate.
            self.spread(estimate, rng);
            return None;
        }
        for w in &mut self.weights {
            *w /= total;
        }
        let n_eff = 1.0 / self.weights.iter().map(|w| w * w).sum::<f64>();
        if n_eff < 0.5 * self.particles.len() as f64 {
            self.resample(rng);
        }
        let ((n, e), spread) = self.mean_and_spread();
        let due = t_s - self.last_fix_s >= self.spec.fix_every_s - 1e-9;
        if due && spread <= self.spec.fix_spread_m && self.updates >= 5 {
            self.last_fix_s = t_s;
            self.fixes += 1;
            return Some((n, e, spread.max(self.spec.min_fix_sigma_m)));
        }
        None
    }

    /// Systematic resampling, with a little roughening so that copies spread apart.
    fn resample(&mut self, rng: &mut ChaCha8Rng) {
        let count = self.particles.len();
        let step = 1.0 / count as f64;
        let mut u = rng.random::<f64>() * step;
        let mut c = self.weights[0];
        let mut i = 0;
        let mut next = Vec::with_capacity(count);
        for _ in 0..count {
            while u > c && i + 1 < count {
                i += 1;
                c += self.weights[i];
            }
            let (n, e) = self.particles[i];
            let r = self.spec.roughening_m;
            next.push((n + r * gauss(rng), e + r * gauss(rng)));
            u += step;
        }
        self.particles = next;
        self.weights = vec![step; count];
    }
}
