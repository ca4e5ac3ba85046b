//! `dynasim identify LOG... --vehicle V --fit KEY...`: coefficients of a vehicle file
//! estimated from measured runs by output error: the logs' commands replayed on the model
//! (`dynasim compare`'s replay), and the chosen coefficients, with each log's initial state,
//! moved by Levenberg–Marquardt (the `levenberg-marquardt` crate) to minimise the weighted
//! squared differences of every logged channel. Each estimate comes with its standard error
//! and 95 % interval from the Jacobian at the optimum (`s² (JᵀJ)⁻¹`), the correlation matrix
//! with pairs above 0.9 flagged as not separable from these manoeuvres, and the fit before
//! and after.
//!
//! Each channel is weighted by its noise: the RMS of its residuals at the start, and again
//! after a first fit (so a position in metres and a rate in rad/s count alike). Each log's
//! initial state is estimated beside the coefficients (twelve nuisance parameters a log): its
//! first row is as noisy as the rest, and an open-loop replay from a wrong start drifts.

use anyhow::{anyhow, bail, Result};
use dynasim_sim::compare::log::{Log, CHANNELS};
use dynasim_sim::compare::{compare, Comparison, Start};
use dynasim_sim::math::wrap_pi;
use dynasim_sim::scenario::Mode;
use dynasim_sim::tuning::Tuning;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra34::{storage::Owned, DMatrix, DVector, Dyn};
use serde::Serialize;

/// One coefficient's estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    /// Its key in the vehicle file.
    pub key: String,
    /// Its unit.
    pub unit: String,
    /// Where the fit started (the vehicle file's value).
    pub initial: f64,
    /// The estimate.
    pub value: f64,
    /// Its standard error.
    pub standard_error: f64,
    /// The 95 % interval's ends (± 1.96 standard errors).
    pub interval_95: (f64, f64),
}

/// A pair the manoeuvres cannot separate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inseparable {
    /// One key.
    pub a: String,
    /// The other.
    pub b: String,
    /// Their estimates' correlation.
    pub correlation: f64,
}

/// What `dynasim identify` found.
#[derive(Debug, Clone, Serialize)]
pub struct Identification {
    /// How.
    pub method: Method,
    /// Where the output error started: `the file's values` or `the equation error's
    /// estimates`.
    pub started_from: &'static str,
    /// The estimates, in the order asked for.
    pub estimates: Vec<Estimate>,
    /// The estimates' correlation matrix (the keys' order).
    pub correlation: Vec<Vec<f64>>,
    /// Pairs with |correlation| above 0.9.
    pub inseparable: Vec<Inseparable>,
    /// Each log's fit with the file's values (its initial state from its first row).
    pub before: Vec<Comparison>,
    /// Each log's fit with the estimates (and the estimated initial states).
    pub after: Vec<Comparison>,
    /// Each channel's noise as the fit found it (the RMS of its residuals, SI units), by name.
    pub noise: Vec<(&'static str, f64)>,
    /// Residuals and parameters.
    pub residuals: usize,
    /// Parameters estimated (the coefficients and the logs' initial states).
    pub parameters: usize,
    /// Replays the fit took.
    pub replays: usize,
    /// Whether Levenberg–Marquardt ended on a converged test.
    pub converged: bool,
}

/// The logs to fit and how to replay them.
pub struct Problem<'a> {
    base: Tuning,
    keys: Vec<String>,
    scale: Vec<f64>,
    initial: Vec<f64>,
    logs: &'a [Log],
    dt_s: f64,
    mode: Mode,
    /// Each channel's weight (1/σ), [`CHANNELS`] order.
    weight: [f64; 12],
    /// The parameters: each key's value relative to its scale, then each log's initial state
    /// offsets (12 a log, SI).
    params: DVector<f64>,
    replays: std::cell::Cell<usize>,
}

/// Relative step of the Jacobian's differences.
const STEP: f64 = 1e-6;

impl Problem<'_> {
    fn n_keys(&self) -> usize {
        self.keys.len()
    }

    /// The model at parameters `p`, or why the file's validation refuses it.
    fn model(&self, p: &DVector<f64>) -> Result<dynasim_sim::VehicleModel, String> {
        let mut t = self.base.clone();
        let mut model = t.model().clone();
        for (k, key) in self.keys.iter().enumerate() {
            model = t
                .set(key, self.initial[k] + p[k] * self.scale[k])
                .map_err(|e| e.to_string())?;
        }
        Ok(model)
    }

    /// Log `l` replayed at parameters `p`.
    fn replay(
        &self,
        model: &dynasim_sim::VehicleModel,
        l: usize,
        p: &DVector<f64>,
    ) -> Option<Comparison> {
        self.replays.set(self.replays.get() + 1);
        let mut log = self.logs[l].clone();
        let o = self.n_keys() + 12 * l;
        for c in 0..12 {
            log.initial[c] += p[o + c];
        }
        compare(
            model,
            &log,
            Start::FromLog {
                dt_s: self.dt_s,
                mode: self.mode,
            },
        )
        .ok()
    }

    /// Log `l`'s weighted residuals of comparison `c` (a replay that stopped early: its
    /// missing rows count 1e3 each, so that the fit turns away).
    fn residuals_of(&self, l: usize, c: &Comparison, out: &mut Vec<f64>) {
        let log = &self.logs[l];
        for k in 0..12 {
            let Some(m) = &log.channels[k] else { continue };
            for j in 0..log.rows() {
                let r = if j < c.rows {
                    let d = c.simulated[k][j] - m[j];
                    if (3..6).contains(&k) {
                        wrap_pi(d)
                    } else {
                        d
                    }
                } else {
                    1e3 / self.weight[k]
                };
                out.push(r * self.weight[k]);
            }
        }
    }

    fn all_residuals(&self, p: &DVector<f64>) -> Option<Vec<f64>> {
        let model = self.model(p).ok()?;
        let mut out = Vec::new();
        for l in 0..self.logs.len() {
            let c = self.replay(&model, l, p)?;
            self.residuals_of(l, &c, &mut out);
        }
        Some(out)
    }

    /// The residuals of log `l` only.
    fn log_residuals(&self, l: usize, p: &DVector<f64>) -> Option<Vec<f64>> {
        let model = self.model(p).ok()?;
        let c = self.replay(&model, l, p)?;
        let mut out = Vec::new();
        self.residuals_of(l, &c, &mut out);
        Some(out)
    }

    /// Where log `l`'s residuals start in the residual vector.
    fn offsets(&self) -> Vec<usize> {
        let mut out = vec![0];
        for log in self.logs {
            let n = log.channels.iter().flatten().count() * log.rows();
            out.push(out[out.len() - 1] + n);
        }
        out
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.params.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.params.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        self.all_residuals(&self.params).map(DVector::from_vec)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let p = &self.params;
        let offsets = self.offsets();
        let m = offsets[offsets.len() - 1];
        let n = p.len();
        let base = self.all_residuals(p)?;
        let mut jac = DMatrix::<f64>::zeros(m, n);
        // The coefficients move every log's residuals; a log's initial state only its own.
        for i in 0..n {
            let mut q = p.clone();
            q[i] += STEP;
            if i < self.n_keys() {
                let r = self.all_residuals(&q)?;
                for j in 0..m {
                    jac[(j, i)] = (r[j] - base[j]) / STEP;
                }
            } else {
                let l = (i - self.n_keys()) / 12;
                let r = self.log_residuals(l, &q)?;
                for (j, v) in r.iter().enumerate() {
                    let row = offsets[l] + j;
                    jac[(row, i)] = (v - base[row]) / STEP;
                }
            }
        }
        Some(jac)
    }
}

/// Half-width of the equation error's smoothing window (rows): 11 rows, a second at 10 Hz.
const SMOOTH_ROWS: usize = 5;

/// Equation error: the coefficients that make the model's accelerations at each logged state
/// (smoothed over [`SMOOTH_ROWS`] rows either side, with the actuators the logged commands
/// drive) best match the logged velocities' derivatives (the slope of a line fitted over the
/// same window), by Gauss–Newton on the six degrees of freedom, each weighted by its
/// residual RMS at the start. Returns each coefficient's value and their covariance
/// (`s² (JᵀJ)⁻¹` of the regression). It needs no
/// replay, so it cannot diverge; its estimates carry the bias of differentiated, noisy data,
/// which makes it the output error's start rather than its end.
pub fn equation_error(
    base: &Tuning,
    logs: &[Log],
    before: &[Comparison],
    keys: &[String],
) -> Result<(Vec<f64>, DMatrix<f64>)> {
    use dynasim_sim::dynamics::VehicleState;
    use dynasim_sim::math::quat_from_euler_zyx;
    let m = SMOOTH_ROWS;
    // The regression rows: (state, actuators, current, measured acceleration).
    let mut rows = Vec::new();
    for (log, cmp) in logs.iter().zip(before) {
        let ch = |k: usize| {
            log.channels[k].as_ref().ok_or_else(|| {
                anyhow!(
                    "--method equation-error: {} has no {}; the equation error needs every state channel",
                    log.path.display(),
                    CHANNELS[k].0
                )
            })
        };
        let c: Vec<&Vec<f64>> = (0..12).map(ch).collect::<Result<_>>()?;
        let t = &log.t_s;
        for j in m..cmp.rows.saturating_sub(m) {
            let window = j - m..=j + m;
            let mean = |k: usize| {
                if (3..6).contains(&k) {
                    // Angles about the centre's, so that a wrap does not tear the mean.
                    c[k][j]
                        + window
                            .clone()
                            .map(|i| wrap_pi(c[k][i] - c[k][j]))
                            .sum::<f64>()
                            / (2 * m + 1) as f64
                } else {
                    window.clone().map(|i| c[k][i]).sum::<f64>() / (2 * m + 1) as f64
                }
            };
            let tm = window.clone().map(|i| t[i]).sum::<f64>() / (2 * m + 1) as f64;
            let slope = |k: usize| {
                let (mut num, mut den) = (0.0, 0.0);
                let ym = mean(k);
                for i in window.clone() {
                    num += (t[i] - tm) * (c[k][i] - ym);
                    den += (t[i] - tm) * (t[i] - tm);
                }
                num / den
            };
            let x: Vec<f64> = (0..12).map(mean).collect();
            let state = VehicleState {
                position_ned_m: glam::DVec3::new(x[0], x[1], x[2]),
                world_from_body: quat_from_euler_zyx(x[3], x[4], x[5]),
                nu: [x[6], x[7], x[8], x[9], x[10], x[11]],
            };
            let acc: [f64; 6] = std::array::from_fn(|d| slope(6 + d));
            let current = log
                .current_ned_mps
                .as_ref()
                .map_or(glam::DVec3::ZERO, |(n, e)| {
                    glam::DVec3::new(n[j], e[j], 0.0)
                });
            rows.push((state, cmp.actuators[j], current, acc));
        }
    }
    if rows.len() * 6 <= keys.len() {
        bail!(
            "--method equation-error: too few rows for {} coefficients",
            keys.len()
        );
    }
    let mut value: Vec<f64> = keys
        .iter()
        .map(|k| base.get(k).map_or(0.0, |c| c.current))
        .collect();
    let scale: Vec<f64> = value
        .iter()
        .map(|v| if *v != 0.0 { v.abs() } else { 1.0 })
        .collect();
    let model_at = |v: &[f64]| -> Result<dynasim_sim::VehicleModel> {
        let mut t = base.clone();
        let mut model = t.model().clone();
        for (k, key) in keys.iter().enumerate() {
            model = t.set(key, v[k])?;
        }
        Ok(model)
    };
    let errors = |model: &dynasim_sim::VehicleModel| -> Vec<[f64; 6]> {
        rows.iter()
            .map(|(s, a, c, meas)| {
                let f = model.acceleration(s, *c, a);
                std::array::from_fn(|d| meas[d] - f[d])
            })
            .collect()
    };
    let start = errors(&model_at(&value)?);
    let weight: [f64; 6] = std::array::from_fn(|d| {
        let ms = start.iter().map(|e| e[d] * e[d]).sum::<f64>() / start.len() as f64;
        1.0 / ms.sqrt().max(1e-12)
    });
    let flat = |e: &[[f64; 6]]| -> DVector<f64> {
        DVector::from_iterator(
            e.len() * 6,
            e.iter().flat_map(|r| (0..6).map(move |d| r[d] * weight[d])),
        )
    };
    let mut cov = DMatrix::<f64>::zeros(keys.len(), keys.len());
    for _ in 0..8 {
        let r = flat(&errors(&model_at(&value)?));
        let mut jac = DMatrix::<f64>::zeros(r.len(), keys.len());
        for i in 0..keys.len() {
            let mut v = value.clone();
            let h = STEP * scale[i];
            v[i] += h;
            let ri = flat(&errors(&model_at(&v)?));
            jac.set_column(i, &((ri - &r) / h));
        }
        let normal = jac.transpose() * &jac;
        let singular = || {
            anyhow!("--method equation-error: the logs do not determine the coefficients (singular normal equations)")
        };
        let step = normal
            .clone()
            .lu()
            .solve(&(-(jac.transpose() * &r)))
            .ok_or_else(singular)?;
        let s2 = r.norm_squared() / (r.len() - keys.len()).max(1) as f64;
        cov = normal.try_inverse().ok_or_else(singular)? * s2;
        let mut largest: f64 = 0.0;
        for i in 0..keys.len() {
            value[i] += step[i];
            largest = largest.max((step[i] / scale[i]).abs());
        }
        if largest < 1e-9 {
            break;
        }
    }
    Ok((value, cov))
}

/// Each channel's RMS residual over `comparisons` (SI), floored so that no weight is infinite.
fn channel_noise(comparisons: &[Comparison]) -> [f64; 12] {
    let mut out = [0.0; 12];
    for (k, ch) in CHANNELS.iter().enumerate() {
        let (mut sum, mut n) = (0.0, 0usize);
        for c in comparisons {
            if let Some(f) = c.channel(ch.0) {
                sum += f.rms * f.rms * c.rows as f64;
                n += c.rows;
            }
        }
        out[k] = if n > 0 {
            (sum / n as f64).sqrt().max(1e-9)
        } else {
            1.0
        };
    }
    out
}

/// How the estimates are made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// [`equation_error`] alone (no replay in the fit; standard errors from its regression,
    /// which its smoothed, differentiated data make optimistic).
    EquationError,
    /// Output error from the equation error's estimates (or from the file's values, where
    /// those replay better).
    OutputError,
}

/// Estimates `keys` of `base` from `logs`, replayed at physics step `dt_s`, by output error
/// (started from the equation error's estimates where they replay better than the file's).
pub fn identify(base: &Tuning, logs: &[Log], keys: &[String], dt_s: f64) -> Result<Identification> {
    identify_with(base, logs, keys, dt_s, Method::OutputError)
}

/// [`identify`] by `method`.
pub fn identify_with(
    base: &Tuning,
    logs: &[Log],
    keys: &[String],
    dt_s: f64,
    method: Method,
) -> Result<Identification> {
    if keys.is_empty() {
        bail!("--fit: name at least one coefficient to estimate (keys: dynasim manoeuvres VEHICLE --keys)");
    }
    if logs.is_empty() {
        bail!("identify: give at least one log");
    }
    let mut file_values = Vec::new();
    let mut units = Vec::new();
    for (i, k) in keys.iter().enumerate() {
        let c = base.get(k).ok_or_else(|| {
            anyhow!("--fit `{k}`: vehicle `{}` has no such coefficient; `dynasim manoeuvres {} --keys` lists them", base.model().spec.name, base.model().spec.name)
        })?;
        if keys[..i].contains(k) {
            bail!("--fit `{k}`: named twice; name each coefficient once");
        }
        file_values.push(c.current);
        units.push(c.unit.to_string());
    }
    let replay = |model: &dynasim_sim::VehicleModel| -> Result<Vec<Comparison>> {
        logs.iter()
            .map(|l| {
                compare(
                    model,
                    l,
                    Start::FromLog {
                        dt_s,
                        mode: Mode::Dynamic,
                    },
                )
                .map_err(|e| anyhow!("{}: {e}", l.path.display()))
            })
            .collect()
    };
    let before = replay(base.model())?;
    let tuned = |values: &[f64]| -> Option<Tuning> {
        let mut t = base.clone();
        keys.iter()
            .zip(values)
            .all(|(k, v)| t.set(k, *v).is_ok())
            .then_some(t)
    };
    let ee = equation_error(base, logs, &before, keys);
    if method == Method::EquationError {
        let (values, cov) = ee?;
        let t = tuned(&values).ok_or_else(|| {
            anyhow!(
                "--method equation-error: the estimates make a vehicle the file's checks refuse"
            )
        })?;
        let after = replay(t.model())?;
        let (correlation, inseparable) = correlations(keys, &cov);
        return Ok(Identification {
            method: Method::EquationError,
            started_from: "the file's values",
            estimates: estimates(keys, &units, &file_values, &values, &cov),
            correlation,
            inseparable,
            noise: noise_list(logs, &channel_noise(&after)),
            before,
            after,
            residuals: logs.iter().map(|l| 6 * l.rows()).sum(),
            parameters: keys.len(),
            replays: 2 * logs.len(),
            converged: true,
        });
    }
    // Output error, from the equation error's estimates where they replay better.
    let cost = |cs: &[Comparison]| -> f64 {
        cs.iter()
            .map(|c| {
                if c.stopped.is_some() {
                    return f64::INFINITY;
                }
                c.channels
                    .iter()
                    .map(|f| f.rms * f.rms / (1e-12 + f.measured_spread * f.measured_spread))
                    .sum::<f64>()
            })
            .sum()
    };
    let mut start = base.clone();
    let mut started_from = "the file's values";
    if let Some(t) = ee.ok().and_then(|(v, _)| tuned(&v)) {
        if replay(t.model()).is_ok_and(|c| cost(&c) < cost(&before)) {
            start = t;
            started_from = "the equation error's estimates";
        }
    }
    let initial: Vec<f64> = keys
        .iter()
        .map(|k| start.get(k).map_or(0.0, |c| c.current))
        .collect();
    let scale: Vec<f64> = file_values
        .iter()
        .map(|v| if *v != 0.0 { v.abs() } else { 1.0 })
        .collect();
    let n = keys.len() + 12 * logs.len();
    let rows: usize = logs
        .iter()
        .map(|l| l.channels.iter().flatten().count() * l.rows())
        .sum();
    if rows <= n {
        bail!("identify: {rows} measurements for {n} parameters (the coefficients and each log's initial state); give longer logs");
    }
    let mut problem = Problem {
        base: start,
        keys: keys.to_vec(),
        scale,
        initial,
        logs,
        dt_s,
        mode: Mode::Dynamic,
        weight: [1.0; 12],
        params: DVector::zeros(n),
        replays: std::cell::Cell::new(0),
    };
    let mut converged = false;
    let start_fit: Vec<Comparison> = {
        let model = problem.model(&problem.params).map_err(|e| anyhow!(e))?;
        (0..logs.len())
            .map(|l| problem.replay(&model, l, &problem.params))
            .collect::<Option<_>>()
            .ok_or_else(|| anyhow!("identify: the model cannot replay the logs from the start"))?
    };
    let mut noise = channel_noise(&start_fit);
    // Twice: weights from the start's residuals, then from the first fit's.
    for _ in 0..2 {
        problem.weight = noise.map(|s| 1.0 / s);
        let (p, report) = LevenbergMarquardt::new()
            .with_patience(30)
            .minimize(problem);
        problem = p;
        converged = report.termination.was_successful();
        let model = problem.model(&problem.params).map_err(|e| anyhow!(e))?;
        let after: Vec<Comparison> = (0..logs.len())
            .map(|l| problem.replay(&model, l, &problem.params))
            .collect::<Option<_>>()
            .ok_or_else(|| anyhow!("identify: the fitted model cannot replay the logs"))?;
        noise = channel_noise(&after);
    }
    // The covariance at the optimum, with the final weights.
    problem.weight = noise.map(|s| 1.0 / s);
    let fail = || anyhow!("identify: the fitted model cannot replay the logs");
    let r = problem.residuals().ok_or_else(fail)?;
    let jac = problem.jacobian().ok_or_else(fail)?;
    let m = r.len();
    let s2 = r.norm_squared() / (m - n) as f64;
    let cov_all = (jac.transpose() * &jac)
        .try_inverse()
        .ok_or_else(|| anyhow!("identify: the logs do not determine the parameters (the information matrix is singular): fit fewer coefficients or add manoeuvres that excite them"))?
        * s2;
    let k = keys.len();
    // Back to the coefficients' own units.
    let cov = DMatrix::from_fn(k, k, |i, j| {
        cov_all[(i, j)] * problem.scale[i] * problem.scale[j]
    });
    let values: Vec<f64> = (0..k)
        .map(|i| problem.initial[i] + problem.params[i] * problem.scale[i])
        .collect();
    let (correlation, inseparable) = correlations(keys, &cov);
    let model = problem.model(&problem.params).map_err(|e| anyhow!(e))?;
    let after: Vec<Comparison> = (0..logs.len())
        .map(|l| problem.replay(&model, l, &problem.params))
        .collect::<Option<_>>()
        .ok_or_else(fail)?;
    Ok(Identification {
        method: Method::OutputError,
        started_from,
        estimates: estimates(keys, &units, &file_values, &values, &cov),
        correlation,
        inseparable,
        before,
        after,
        noise: noise_list(logs, &noise),
        residuals: m,
        parameters: n,
        replays: problem.replays.get(),
        converged,
    })
}

/// The estimates with their standard errors and 95 % intervals from `cov`.
fn estimates(
    keys: &[String],
    units: &[String],
    file: &[f64],
    values: &[f64],
    cov: &DMatrix<f64>,
) -> Vec<Estimate> {
    (0..keys.len())
        .map(|i| {
            let se = cov[(i, i)].max(0.0).sqrt();
            Estimate {
                key: keys[i].clone(),
                unit: units[i].clone(),
                initial: file[i],
                value: values[i],
                standard_error: se,
                interval_95: (values[i] - 1.96 * se, values[i] + 1.96 * se),
            }
        })
        .collect()
}

/// The correlation matrix of `cov` and the pairs above 0.9.
fn correlations(keys: &[String], cov: &DMatrix<f64>) -> (Vec<Vec<f64>>, Vec<Inseparable>) {
    let k = keys.len();
    let correlation: Vec<Vec<f64>> = (0..k)
        .map(|i| {
            (0..k)
                .map(|j| cov[(i, j)] / (cov[(i, i)] * cov[(j, j)]).sqrt())
                .collect()
        })
        .collect();
    let mut inseparable = Vec::new();
    for i in 0..k {
        for j in i + 1..k {
            if correlation[i][j].abs() > 0.9 {
                inseparable.push(Inseparable {
                    a: keys[i].clone(),
                    b: keys[j].clone(),
                    correlation: correlation[i][j],
                });
            }
        }
    }
    (correlation, inseparable)
}

/// The channels the logs have, with their noise.
fn noise_list(logs: &[Log], noise: &[f64; 12]) -> Vec<(&'static str, f64)> {
    CHANNELS
        .iter()
        .enumerate()
        .filter(|(k, _)| logs.iter().any(|l| l.channels[*k].is_some()))
        .map(|(k, c)| (c.0, noise[k]))
        .collect()
}

/// The base tuning with the estimates written in: the fitted vehicle file's tuning.
pub fn fitted(base: &Tuning, id: &Identification) -> Result<Tuning> {
    let mut t = base.clone();
    for e in &id.estimates {
        t.set(&e.key, e.value)?;
    }
    Ok(t)
}

/// The report as `dynasim identify` prints it.
pub fn text(vehicle: &str, logs: &[std::path::PathBuf], id: &Identification) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let names: Vec<String> = logs.iter().map(|p| p.display().to_string()).collect();
    let _ = writeln!(
        out,
        "vehicle   {vehicle}, {} from {}, started from {} ({} residuals, {} parameters{}; {} replays{})",
        match id.method {
            Method::OutputError => "output error",
            Method::EquationError => "equation error",
        },
        names.join(", "),
        id.started_from,
        id.residuals,
        id.parameters,
        if id.method == Method::OutputError {
            format!(": {} coefficients and each log's initial state", id.estimates.len())
        } else {
            String::new()
        },
        id.replays,
        if id.converged { "" } else { "; NOT CONVERGED" }
    );
    let _ = writeln!(
        out,
        "  {:<34} {:>13} {:>13} {:>11}   {:<29}",
        "coefficient", "file", "estimate", "std error", "95 % interval"
    );
    for e in &id.estimates {
        let _ = writeln!(
            out,
            "  {:<34} {:>13.6e} {:>13.6e} {:>11.3e}   [{:.6e}, {:.6e}]  {}",
            e.key, e.initial, e.value, e.standard_error, e.interval_95.0, e.interval_95.1, e.unit
        );
    }
    if id.inseparable.is_empty() {
        let _ = writeln!(out, "separable every pair's correlation is within ±0.9");
    }
    for p in &id.inseparable {
        let _ = writeln!(
            out,
            "NOT SEPARABLE {} and {}: correlation {:+.3}; these manoeuvres cannot tell them apart (add ones that excite one without the other, or fit one)",
            p.a, p.b, p.correlation
        );
    }
    for (k, (b, a)) in id.before.iter().zip(&id.after).enumerate() {
        let fig = |c: &Comparison, n: &str| c.channel(n).map_or(f64::NAN, |f| f.rms);
        let _ = writeln!(
            out,
            "fit       {}: yaw rms {:.3}° -> {:.3}°, depth rms {:.3} m -> {:.3} m, sway rms {:.4} m/s -> {:.4} m/s",
            names.get(k).map_or("", String::as_str),
            fig(b, "yaw_rad").to_degrees(),
            fig(a, "yaw_rad").to_degrees(),
            fig(b, "z_m"),
            fig(a, "z_m"),
            fig(b, "v_mps"),
            fig(a, "v_mps"),
        );
    }
    let noise: Vec<String> = id
        .noise
        .iter()
        .map(|(n, s)| format!("{n} {s:.3e}"))
        .collect();
    let _ = writeln!(out, "residual  rms per channel (SI): {}", noise.join(", "));
    out
}

/// Reads the logs, fits `keys` and writes the fitted vehicle file to `out`: the vehicle's name
/// and the identification.
pub fn run(
    logs: &[std::path::PathBuf],
    model: &crate::compare::Model,
    map: Option<&std::path::Path>,
    keys: &[String],
    set: &[String],
    out: Option<&std::path::Path>,
    method: Method,
) -> Result<(String, Identification)> {
    let (mut t, dt_s) = match model {
        crate::compare::Model::Scenario(p) => {
            let s = dynasim_sim::Scenario::load(p)?;
            (
                Tuning::of_vehicle(&s.vehicle_source, &s.spec.vehicle, s.model.water)?,
                s.spec.dt_s,
            )
        }
        crate::compare::Model::Vehicle { vehicle, dt_s } => {
            (crate::manoeuvres::tuning(vehicle)?, *dt_s)
        }
    };
    for s in set {
        crate::manoeuvres::apply(&mut t, s)?;
    }
    let data: Vec<Log> = logs
        .iter()
        .map(|p| crate::compare::read_log(p, t.model(), map))
        .collect::<Result<_>>()?;
    let id = identify_with(&t, &data, keys, dt_s, method)?;
    if let Some(path) = out {
        let fitted = fitted(&t, &id)?;
        let names: Vec<String> = logs.iter().map(|p| p.display().to_string()).collect();
        let note = format!("fitted by dynasim identify from {}", names.join(", "));
        std::fs::write(path, fitted.to_toml(&note))
            .map_err(|e| anyhow!("{}: cannot write: {e}", path.display()))?;
    }
    Ok((t.model().spec.name.clone(), id))
}

/// `dynasim identify`: reads the logs, fits, prints, and writes the fitted vehicle file.
#[allow(clippy::too_many_arguments)]
pub fn print(
    logs: &[std::path::PathBuf],
    model: &crate::compare::Model,
    map: Option<&std::path::Path>,
    keys: &[String],
    set: &[String],
    out: Option<&std::path::Path>,
    method: Method,
    json: bool,
) -> Result<()> {
    let (vehicle, id) = run(logs, model, map, keys, set, out, method)?;
    if json {
        crate::write_stdout(format_args!("{}\n", serde_json::to_string_pretty(&id)?));
    } else {
        crate::write_stdout(format_args!("{}", text(&vehicle, logs, &id)));
        if let Some(p) = out {
            crate::write_stdout(format_args!("wrote     {}\n", p.display()));
        }
    }
    Ok(())
}
