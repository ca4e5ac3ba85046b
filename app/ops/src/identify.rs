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

/// Estimates `keys` of `base` from `logs`, replayed at physics step `dt_s`.
pub fn identify(base: &Tuning, logs: &[Log], keys: &[String], dt_s: f64) -> Result<Identification> {
    if keys.is_empty() {
        bail!("--fit: name at least one coefficient to estimate (keys: dynasim manoeuvres VEHICLE --keys)");
    }
    if logs.is_empty() {
        bail!("identify: give at least one log");
    }
    let mut initial = Vec::new();
    let mut scale = Vec::new();
    let mut units = Vec::new();
    for k in keys {
        let c = base.get(k).ok_or_else(|| {
            anyhow!("--fit `{k}`: vehicle `{}` has no such coefficient; `dynasim manoeuvres {} --keys` lists them", base.model().spec.name, base.model().spec.name)
        })?;
        initial.push(c.current);
        scale.push(if c.current != 0.0 {
            c.current.abs()
        } else {
            1.0
        });
        units.push(c.unit.to_string());
    }
    let n = keys.len() + 12 * logs.len();
    let rows: usize = logs
        .iter()
        .map(|l| l.channels.iter().flatten().count() * l.rows())
        .sum();
    if rows <= n {
        bail!("identify: {rows} measurements for {n} parameters (the coefficients and each log's initial state); give longer logs");
    }
    let before: Vec<Comparison> = logs
        .iter()
        .map(|l| {
            compare(
                base.model(),
                l,
                Start::FromLog {
                    dt_s,
                    mode: Mode::Dynamic,
                },
            )
        })
        .collect::<Result<_, _>>()?;
    let mut problem = Problem {
        base: base.clone(),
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
    let mut noise = channel_noise(&before);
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
    let r = problem
        .residuals()
        .ok_or_else(|| anyhow!("identify: the fitted model cannot replay the logs"))?;
    let jac = problem
        .jacobian()
        .ok_or_else(|| anyhow!("identify: the fitted model cannot replay the logs"))?;
    let m = r.len();
    let s2 = r.norm_squared() / (m - n) as f64;
    let info = jac.transpose() * &jac;
    let cov = info
        .try_inverse()
        .ok_or_else(|| anyhow!("identify: the logs do not determine the parameters (the information matrix is singular): fit fewer coefficients or add manoeuvres that excite them"))?
        * s2;
    let k = keys.len();
    let mut estimates = Vec::new();
    for i in 0..k {
        let value = problem.initial[i] + problem.params[i] * problem.scale[i];
        let se = cov[(i, i)].max(0.0).sqrt() * problem.scale[i];
        estimates.push(Estimate {
            key: keys[i].clone(),
            unit: units[i].clone(),
            initial: problem.initial[i],
            value,
            standard_error: se,
            interval_95: (value - 1.96 * se, value + 1.96 * se),
        });
    }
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
    let model = problem.model(&problem.params).map_err(|e| anyhow!(e))?;
    let after: Vec<Comparison> = (0..logs.len())
        .map(|l| problem.replay(&model, l, &problem.params))
        .collect::<Option<_>>()
        .ok_or_else(|| anyhow!("identify: the fitted model cannot replay the logs"))?;
    Ok(Identification {
        estimates,
        correlation,
        inseparable,
        before,
        after,
        noise: CHANNELS
            .iter()
            .enumerate()
            .filter(|(k, _)| logs.iter().any(|l| l.channels[*k].is_some()))
            .map(|(k, c)| (c.0, noise[k]))
            .collect(),
        residuals: m,
        parameters: n,
        replays: problem.replays.get(),
        converged,
    })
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
        "vehicle   {vehicle}, output error from {} ({} residuals, {} parameters: {} coefficients and each log's initial state; {} replays{})",
        names.join(", "),
        id.residuals,
        id.parameters,
        id.estimates.len(),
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
            if !(dt_s.is_finite() && *dt_s > 0.0 && *dt_s <= 1.0) {
                bail!("--dt: expected a physics step above 0 and at most 1 s, got {dt_s}");
            }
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
    let id = identify(&t, &data, keys, dt_s)?;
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
pub fn print(
    logs: &[std::path::PathBuf],
    model: &crate::compare::Model,
    map: Option<&std::path::Path>,
    keys: &[String],
    set: &[String],
    out: Option<&std::path::Path>,
    json: bool,
) -> Result<()> {
    let (vehicle, id) = run(logs, model, map, keys, set, out)?;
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
