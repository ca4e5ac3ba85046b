//! A measured run read into the session (`dynasim window --log`): its track drawn beside the
//! vehicle's trail, its accelerations on the Velocities strip charts, and its fit to the
//! (tuned) model in the Coefficients panel, so that tuning a coefficient shows at once whether
//! the model moves toward the log.

use dynasim_sim::compare::log::Log;
use glam::DVec3;
use std::path::PathBuf;

/// The log's channels of the six body velocities ([`dynasim_sim::compare::log::CHANNELS`]).
const VELOCITY_CHANNELS: std::ops::Range<usize> = 6..12;

/// A measured run in the session.
#[derive(Debug, Clone)]
pub struct Reference {
    /// The file.
    pub path: PathBuf,
    /// The log.
    pub log: Log,
    /// Its track (m, NED), where it has a position.
    pub trail: Vec<DVec3>,
    /// Its body accelerations (SI, central differences of its velocities), per degree of
    /// freedom where it has the velocity.
    pub accelerations: [Option<Vec<f64>>; 6],
}

impl Reference {
    /// The reference of `log`, read from `path`.
    pub fn new(path: PathBuf, log: Log) -> Reference {
        let trail = match (&log.channels[0], &log.channels[1], &log.channels[2]) {
            (Some(x), Some(y), Some(z)) => (0..log.rows())
                .map(|k| DVec3::new(x[k], y[k], z[k]))
                .collect(),
            _ => Vec::new(),
        };
        let t = &log.t_s;
        let accelerations = std::array::from_fn(|dof| {
            log.channels[VELOCITY_CHANNELS.start + dof]
                .as_ref()
                .map(|v| {
                    let n = v.len();
                    (0..n)
                        .map(|k| {
                            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
                            (v[b] - v[a]) / (t[b] - t[a])
                        })
                        .collect()
                })
        });
        Reference {
            path,
            log,
            trail,
            accelerations,
        }
    }

    /// Each degree of freedom's acceleration at `t_s` (SI, interpolated between rows), `None`
    /// outside the log or where it has no such velocity.
    pub fn accelerations_at(&self, t_s: f64) -> [Option<f64>; 6] {
        let t = &self.log.t_s;
        let (first, last) = (t[0], t[t.len() - 1]);
        if !(first..=last).contains(&t_s) {
            return [None; 6];
        }
        let k = t.partition_point(|&x| x <= t_s).clamp(1, t.len() - 1);
        let f = (t_s - t[k - 1]) / (t[k] - t[k - 1]);
        std::array::from_fn(|dof| {
            self.accelerations[dof]
                .as_ref()
                .map(|a| a[k - 1] + f * (a[k] - a[k - 1]))
        })
    }
}

/// One coefficient's estimate from a log: key, value, standard error.
pub type Estimate = (String, f64, f64);

/// What estimates coefficients from a measured run for the Coefficients panel's "Fit to log"
/// (the binary gives the session `dynasim identify`'s output error; the console itself has no
/// estimator).
pub trait Fitter: Send + Sync {
    /// `keys` of `base` estimated from `log` replayed at `dt_s`, or why not.
    fn fit(
        &self,
        base: &dynasim_sim::tuning::Tuning,
        log: &Log,
        keys: &[String],
        dt_s: f64,
    ) -> Result<Vec<Estimate>, String>;
}
