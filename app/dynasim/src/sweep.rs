//! `dynasim sweep STUDY.toml --out DIR`: a recovery study's matrix flown on every core, with
//! one row per run (CSV and Parquet), a summary per cell and plots in the style of the study's Figs. 6–9; and
//! `dynasim sweep merge SHARD_DIR... --out DIR`, which combines shards into exactly what one
//! unsharded sweep writes.
//!
//! Every run's seed comes from the study's seed, its cell and its index, so the rows are the
//! same for any thread count, order or sharding; rows are written in run order and numbers in
//! Rust's shortest round-trip form, so a merge reads back the very values a shard wrote.

use crate::plot::{draw, Plot, Series};
use anyhow::{anyhow, bail, Context, Result};
use dynasim_sim::recovery::fly::{fly, TraceRow};
use dynasim_sim::recovery::study::{RunId, Study};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The columns of `runs.csv`, in order.
pub const RUN_COLUMNS: [&str; 24] = [
    "index",
    "cell",
    "refresh_s",
    "platform_speed_kn",
    "radius_m",
    "run",
    "seed",
    "start_x_m",
    "start_y_m",
    "start_z_m",
    "start_yaw_deg",
    "success",
    "position_error_m",
    "position_error_h_m",
    "position_error_v_m",
    "bearing_error_yaw_deg",
    "bearing_error_pitch_deg",
    "arrival_time_s",
    "failure",
    "failure_time_s",
    "failure_x_m",
    "failure_y_m",
    "failure_z_m",
    "steps",
];

/// One row of `runs.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// Global index.
    pub index: u64,
    /// Cell index.
    pub cell: usize,
    /// USBL refresh (s).
    pub refresh_s: f64,
    /// Platform speed (kn).
    pub platform_speed_kn: f64,
    /// Platform radius (m; inf for straight).
    pub radius_m: f64,
    /// Run within the cell.
    pub run: u32,
    /// Seed.
    pub seed: u64,
    /// Start in the platform's frame (m) and heading (deg).
    pub start: [f64; 4],
    /// Arrived within the bounds.
    pub success: bool,
    /// Final errors: position, h, v (m), yaw, pitch (deg); NaN when it did not arrive.
    pub errors: [f64; 5],
    /// Arrival time (s); NaN when it did not arrive.
    pub arrival_time_s: f64,
    /// Failure label, empty on success.
    pub failure: String,
    /// Failure time (s) and place (m, platform frame); NaN on success.
    pub failure_at: [f64; 4],
    /// Steps flown.
    pub steps: u64,
}

fn fly_row(study: &Study, id: &RunId) -> RunRow {
    let setup = study.setup(id);
    let o = fly(&setup, id.seed, None);
    let (failure, failure_at) = match &o.failure {
        Some(f) => (
            f.kind.label(),
            [f.time_s, f.position_m.x, f.position_m.y, f.position_m.z],
        ),
        None => (String::new(), [f64::NAN; 4]),
    };
    RunRow {
        index: id.index,
        cell: id.cell.index,
        refresh_s: id.cell.refresh_s,
        platform_speed_kn: id.cell.platform_speed_kn,
        radius_m: id.cell.radius_m,
        run: id.run,
        seed: id.seed,
        start: [
            setup.start_m.x,
            setup.start_m.y,
            setup.start_m.z,
            setup.start_yaw_rad.to_degrees(),
        ],
        success: o.success,
        errors: [
            o.position_error_m(),
            o.position_error_h_m,
            o.position_error_v_m,
            o.bearing_error_yaw_deg,
            o.bearing_error_pitch_deg,
        ],
        arrival_time_s: o.arrival_time_s.unwrap_or(f64::NAN),
        failure,
        failure_at,
        steps: o.steps,
    }
}

impl RunRow {
    fn csv(&self) -> String {
        let mut s = String::new();
        let _ = write!(
            s,
            "{},{},{},{},{},{},{}",
            self.index,
            self.cell,
            self.refresh_s,
            self.platform_speed_kn,
            self.radius_m,
            self.run,
            self.seed
        );
        for v in self.start {
            let _ = write!(s, ",{v}");
        }
        let _ = write!(s, ",{}", self.success);
        for v in self.errors {
            let _ = write!(s, ",{v}");
        }
        let _ = write!(
            s,
            ",{},{}",
            self.arrival_time_s,
            self.failure.replace(',', ";")
        );
        for v in self.failure_at {
            let _ = write!(s, ",{v}");
        }
        let _ = write!(s, ",{}", self.steps);
        s
    }

    fn parse(path: &Path, line_no: usize, line: &str) -> Result<RunRow> {
        let cols: Vec<&str> = line.split(',').collect();
        if cols.len() != RUN_COLUMNS.len() {
            bail!(
                "{}:{line_no}: {} columns, expected {}",
                path.display(),
                cols.len(),
                RUN_COLUMNS.len()
            );
        }
        let f = |i: usize| -> Result<f64> {
            cols[i].parse::<f64>().map_err(|_| {
                anyhow!(
                    "{}:{line_no}: {}: `{}` is not a number",
                    path.display(),
                    RUN_COLUMNS[i],
                    cols[i]
                )
            })
        };
        let u = |i: usize| -> Result<u64> {
            cols[i].parse::<u64>().map_err(|_| {
                anyhow!(
                    "{}:{line_no}: {}: `{}` is not a count",
                    path.display(),
                    RUN_COLUMNS[i],
                    cols[i]
                )
            })
        };
        Ok(RunRow {
            index: u(0)?,
            cell: u(1)? as usize,
            refresh_s: f(2)?,
            platform_speed_kn: f(3)?,
            radius_m: f(4)?,
            run: u(5)? as u32,
            seed: u(6)?,
            start: [f(7)?, f(8)?, f(9)?, f(10)?],
            success: match cols[11] {
                "true" => true,
                "false" => false,
                other => bail!(
                    "{}:{line_no}: success: `{other}`, expected true or false",
                    path.display()
                ),
            },
            errors: [f(12)?, f(13)?, f(14)?, f(15)?, f(16)?],
            arrival_time_s: f(17)?,
            failure: cols[18].to_string(),
            failure_at: [f(19)?, f(20)?, f(21)?, f(22)?],
            steps: u(23)?,
        })
    }
}

/// `--shard K/N`: 1-based K of N.
pub fn parse_shard(text: &str) -> Result<(u64, u64)> {
    let (k, n) = text
        .split_once('/')
        .ok_or_else(|| anyhow!("--shard `{text}`: expected K/N, e.g. 2/8"))?;
    let (k, n): (u64, u64) = (
        k.trim()
            .parse()
            .map_err(|_| anyhow!("--shard `{text}`: K `{k}` is not a count"))?,
        n.trim()
            .parse()
            .map_err(|_| anyhow!("--shard `{text}`: N `{n}` is not a count"))?,
    );
    if n == 0 || k == 0 || k > n {
        bail!("--shard `{text}`: expected 1 ≤ K ≤ N");
    }
    Ok((k, n))
}

/// Runs a study (or shard `K/N` of it) on `threads` threads (all cores when `None`) and writes
/// its results into `out`.
pub fn sweep(
    study_path: &Path,
    out: &Path,
    shard: Option<(u64, u64)>,
    threads: Option<usize>,
) -> Result<()> {
    let study = Study::read(study_path)?;
    let all = study.runs();
    let runs: Vec<RunId> = match shard {
        Some((k, n)) => all
            .iter()
            .copied()
            .filter(|r| r.index % n == k - 1)
            .collect(),
        None => all.clone(),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("starting the worker threads")?;
    let n_threads = pool.current_num_threads();
    let bar = indicatif::ProgressBar::new(runs.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{bar:40}] {pos}/{len} runs, {per_sec}, ETA {eta}",
        )
        .map_err(|e| anyhow!("progress bar: {e}"))?
        .progress_chars("=> "),
    );
    bar.set_prefix(format!("sweep {}", study.spec.name));
    let started = Instant::now();
    let rows: Vec<RunRow> = pool.install(|| {
        runs.par_iter()
            .map(|id| {
                let row = fly_row(&study, id);
                bar.inc(1);
                row
            })
            .collect()
    });
    bar.finish_and_clear();
    let wall_s = started.elapsed().as_secs_f64();
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create", out.display()))?;
    std::fs::write(out.join("study.toml"), &study.text)
        .with_context(|| format!("{}: cannot write", out.join("study.toml").display()))?;
    write_runs(&out.join("runs.csv"), &rows)?;
    let steps: u64 = rows.iter().map(|r| r.steps).sum();
    println!(
        "sweep     {} runs in {wall_s:.1} s on {n_threads} threads: {:.1} runs/s, {:.1} ms per run, \
         {:.2} µs per step",
        rows.len(),
        rows.len() as f64 / wall_s,
        1e3 * wall_s * n_threads as f64 / rows.len().max(1) as f64,
        1e6 * wall_s * n_threads as f64 / steps.max(1) as f64
    );
    match shard {
        Some((k, n)) => {
            std::fs::write(
                out.join("shard.txt"),
                format!("{k}/{n} {} of {} runs\n", rows.len(), all.len()),
            )?;
            println!("shard     {k}/{n} in {}", out.display());
        }
        None => finish(&study, &rows, out)?,
    }
    Ok(())
}

/// `runs.csv` and, beside it, `runs.parquet` with the same columns typed.
fn write_runs(path: &Path, rows: &[RunRow]) -> Result<()> {
    let mut text = RUN_COLUMNS.join(",");
    text.push('\n');
    for r in rows {
        text.push_str(&r.csv());
        text.push('\n');
    }
    std::fs::write(path, text).with_context(|| format!("{}: cannot write", path.display()))?;
    let pq = path.with_extension("parquet");
    write_parquet(&pq, rows).with_context(|| format!("{}: cannot write", pq.display()))
}

fn write_parquet(path: &Path, rows: &[RunRow]) -> Result<()> {
    use arrow_array::{
        ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array,
    };
    use arrow_schema::{DataType, Field, Schema};
    use std::sync::Arc;
    let u = |f: &dyn Fn(&RunRow) -> u64| -> ArrayRef {
        Arc::new(UInt64Array::from(rows.iter().map(f).collect::<Vec<_>>()))
    };
    let x = |f: &dyn Fn(&RunRow) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from(rows.iter().map(f).collect::<Vec<_>>()))
    };
    let columns: Vec<ArrayRef> = vec![
        u(&|r| r.index),
        u(&|r| r.cell as u64),
        x(&|r| r.refresh_s),
        x(&|r| r.platform_speed_kn),
        x(&|r| r.radius_m),
        u(&|r| u64::from(r.run)),
        u(&|r| r.seed),
        x(&|r| r.start[0]),
        x(&|r| r.start[1]),
        x(&|r| r.start[2]),
        x(&|r| r.start[3]),
        Arc::new(BooleanArray::from(
            rows.iter().map(|r| r.success).collect::<Vec<_>>(),
        )),
        x(&|r| r.errors[0]),
        x(&|r| r.errors[1]),
        x(&|r| r.errors[2]),
        x(&|r| r.errors[3]),
        x(&|r| r.errors[4]),
        x(&|r| r.arrival_time_s),
        Arc::new(StringArray::from(
            rows.iter().map(|r| r.failure.as_str()).collect::<Vec<_>>(),
        )),
        x(&|r| r.failure_at[0]),
        x(&|r| r.failure_at[1]),
        x(&|r| r.failure_at[2]),
        x(&|r| r.failure_at[3]),
        u(&|r| r.steps),
    ];
    let fields: Vec<Field> = RUN_COLUMNS
        .iter()
        .zip(&columns)
        .map(|(name, c)| Field::new(*name, c.data_type().clone(), false))
        .collect();
    debug_assert!(fields.iter().any(|f| f.data_type() == &DataType::Boolean));
    let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), columns)?;
    let file = std::fs::File::create(path)?;
    let mut w = parquet::arrow::ArrowWriter::try_new(file, batch.schema(), None)?;
    w.write(&batch)?;
    w.close()?;
    Ok(())
}

/// The most bytes a shard's runs.csv may have: 1 GiB, five times the 10^6-run cap's table.
const MAX_RUNS_CSV_BYTES: u64 = 1 << 30;

fn read_runs(path: &Path) -> Result<Vec<RunRow>> {
    let text = dynasim_sim::files::read_text(path, MAX_RUNS_CSV_BYTES, "a sweep's runs.csv")
        .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", path.display()))?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("");
    if header != RUN_COLUMNS.join(",") {
        bail!(
            "{}:1: not a sweep's runs.csv (the header differs)",
            path.display()
        );
    }
    lines
        .enumerate()
        .map(|(i, l)| RunRow::parse(path, i + 2, l))
        .collect()
}

/// Combines shard directories into `out`: the runs in order (each exactly once, all of the
/// study's), then the summary and plots as an unsharded sweep writes them.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<()> {
    let Some(first) = dirs.first() else {
        bail!("sweep merge: give the shard directories to merge");
    };
    let read_study = |p: &Path| {
        dynasim_sim::files::read_toml_text(p)
            .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", p.display()))
    };
    let text = read_study(&first.join("study.toml"))?;
    let mut rows = Vec::new();
    for d in dirs {
        let t = read_study(&d.join("study.toml"))?;
        if t != text {
            bail!(
                "{}: a different study from {}'s",
                d.join("study.toml").display(),
                first.display()
            );
        }
        rows.extend(read_runs(&d.join("runs.csv"))?);
    }
    let study = Study::from_toml(&first.join("study.toml"), &text)?;
    let expected = study.runs().len() as u64;
    rows.sort_by_key(|r| r.index);
    for (i, r) in rows.iter().enumerate() {
        if r.index != i as u64 {
            let what = if r.index < i as u64 {
                "twice"
            } else {
                "missing"
            };
            bail!(
                "sweep merge: run {} is {what} (the shards do not cover the study once)",
                if r.index < i as u64 {
                    r.index
                } else {
                    i as u64
                }
            );
        }
    }
    if rows.len() as u64 != expected {
        bail!(
            "sweep merge: {} runs, the study has {expected} (runs {}.. are missing)",
            rows.len(),
            rows.len()
        );
    }
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create", out.display()))?;
    std::fs::write(out.join("study.toml"), &text)?;
    write_runs(&out.join("runs.csv"), &rows)?;
    println!("merge     {} runs from {} shards", rows.len(), dirs.len());
    finish(&study, &rows, out)
}

/// Saves the study's first run as a rerun recording at `rrd`.
pub fn save_first_run(study_path: &Path, rrd: &Path) -> Result<()> {
    use dynasim_stream::recovery::{save_recovery, RecoveryFrame, ZoneBox};
    let study = Study::read(study_path)?;
    let Some(id) = study.runs().first().copied() else {
        bail!("{}: the study has no runs", study_path.display());
    };
    let setup = study.setup(&id);
    let mut trace: Vec<TraceRow> = Vec::new();
    fly(&setup, id.seed, Some(&mut trace));
    let plan = dynasim_sim::recovery::plan::plan(setup.start_m, setup.start_yaw_rad, &setup.plan)
        .map(|p| p.points.iter().map(|q| q.position_m).collect::<Vec<_>>())
        .unwrap_or_default();
    let zones: Vec<ZoneBox> = setup
        .cage
        .zones()
        .iter()
        .map(|z| ZoneBox {
            name: z.name,
            min_m: z.min_m,
            max_m: z.max_m,
        })
        .collect();
    let frames: Vec<RecoveryFrame> = trace
        .iter()
        .map(|r| {
            let pose = setup.platform.pose(r.t_s);
            let (yaw, pitch, roll) = r.attitude_rad;
            let bow = glam::DVec3::new(0.5 * setup.model.spec.length_m, 0.0, 0.0);
            let q = dynasim_sim::math::quat_from_euler_zyx(roll, pitch, yaw + pose.heading_rad);
            RecoveryFrame {
                t_s: r.t_s,
                vehicle_ned_m: r.position_ned_m,
                world_from_body: q,
                estimate_ned_m: pose.to_world(r.bow_estimate_m) - q * bow,
                platform_ned_m: pose.origin_ned_m,
                platform_heading_rad: pose.heading_rad,
                position_error_m: [r.true_errors_m.0, r.true_errors_m.1],
                bearing_error_deg: [
                    r.true_bearing_errors_rad.0.to_degrees(),
                    r.true_bearing_errors_rad.1.to_degrees(),
                ],
            }
        })
        .collect();
    save_recovery(rrd, &setup.model.spec, &plan, &zones, &frames)
        .with_context(|| format!("{}: cannot save the recording", rrd.display()))?;
    println!(
        "rerun     run 0 ({} frames, {:.0} s) saved to {}",
        frames.len(),
        trace.last().map_or(0.0, |r| r.t_s),
        rrd.display()
    );
    Ok(())
}

/// The metrics summarised per cell, with their `runs.csv` column.
const METRICS: [&str; 5] = [
    "position_error_m",
    "position_error_h_m",
    "position_error_v_m",
    "bearing_error_yaw_deg",
    "bearing_error_pitch_deg",
];

/// `cells.csv`, the plots and the summary lines, from the rows in order.
fn finish(study: &Study, rows: &[RunRow], out: &Path) -> Result<()> {
    let mut text = String::from(
        "cell,refresh_s,platform_speed_kn,radius_m,runs,successes,success_rate,arrived",
    );
    for m in METRICS {
        let _ = write!(text, ",{m}_mean,{m}_sd,{m}_worst");
    }
    text.push_str(",failures\n");
    for cell in study.cells() {
        let in_cell: Vec<&RunRow> = rows.iter().filter(|r| r.cell == cell.index).collect();
        let n = in_cell.len();
        let ok = in_cell.iter().filter(|r| r.success).count();
        let arrived: Vec<&&RunRow> = in_cell
            .iter()
            .filter(|r| r.arrival_time_s.is_finite())
            .collect();
        let _ = write!(
            text,
            "{},{},{},{},{n},{ok},{},{}",
            cell.index,
            cell.refresh_s,
            cell.platform_speed_kn,
            cell.radius_m,
            ok as f64 / n.max(1) as f64,
            arrived.len()
        );
        for k in 0..METRICS.len() {
            let v: Vec<f64> = arrived.iter().map(|r| r.errors[k]).collect();
            let (mean, sd, worst) = stats(&v);
            let _ = write!(text, ",{mean},{sd},{worst}");
        }
        let mut kinds = std::collections::BTreeMap::<&str, usize>::new();
        for r in &in_cell {
            if !r.failure.is_empty() {
                *kinds.entry(r.failure.as_str()).or_default() += 1;
            }
        }
        let f: Vec<String> = kinds.iter().map(|(k, n)| format!("{k} {n}")).collect();
        let _ = writeln!(text, ",{}", f.join("; "));
    }
    std::fs::write(out.join("cells.csv"), text)?;
    let ok = rows.iter().filter(|r| r.success).count();
    println!(
        "results   {} of {} runs within ±0.4 m and ±10° at the recovery point; {} written",
        ok,
        rows.len(),
        out.join("cells.csv").display()
    );
    plots(study, rows, out)?;
    Ok(())
}

/// Mean, standard deviation and worst (largest magnitude, signed) of `v`; NaN for none.
fn stats(v: &[f64]) -> (f64, f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    let worst = v
        .iter()
        .copied()
        .fold(0.0f64, |w, x| if x.abs() > w.abs() { x } else { w });
    (mean, sd, worst)
}

/// A factor the study varies: file-name part, axis label, its value for a run, how many
/// values it takes.
type Factor<'a> = (&'a str, &'a str, &'a dyn Fn(&RunRow) -> f64, usize);

/// The plots: errors along the first run's path (Fig. 6) and final errors against each factor
/// the study varies (Figs. 7–9).
fn plots(study: &Study, rows: &[RunRow], out: &Path) -> Result<()> {
    let mut written = Vec::new();
    // Fig. 6: the first run flown again with its trace (the same run, bit for bit).
    if let Some(id) = study.runs().first() {
        let mut trace: Vec<TraceRow> = Vec::new();
        let setup = study.setup(id);
        fly(&setup, id.seed, Some(&mut trace));
        // The run in the renderer, where there is a graphics adapter (a cluster node may have
        // none: then one line says so and the rest is written).
        match crate::recovery_view::pictures(&setup, &trace, out, "run0") {
            Ok(files) => written.extend(files.into_iter().map(PathBuf::from)),
            Err(e) => println!("pictures  not drawn: {e:#}"),
        }
        let t = |f: &dyn Fn(&TraceRow) -> f64| trace.iter().map(|r| (r.t_s, f(r))).collect();
        let position = vec![
            Series::new("horizontal", t(&|r| r.true_errors_m.0), 0),
            Series::new("vertical", t(&|r| r.true_errors_m.1), 1),
        ];
        let bearing = vec![
            Series::new("yaw", t(&|r| r.true_bearing_errors_rad.0.to_degrees()), 0),
            Series::new("pitch", t(&|r| r.true_bearing_errors_rad.1.to_degrees()), 1),
        ];
        for (name, title, y_label, series) in [
            (
                "position",
                "Position errors along the path (run 0)",
                "error (m)",
                position,
            ),
            (
                "bearing",
                "Bearing errors along the path (run 0)",
                "error (deg)",
                bearing,
            ),
        ] {
            let p = out.join(format!("errors-along-path-{name}.png"));
            let plot = Plot {
                title,
                x_label: "time (s)",
                y_label,
                series,
                equal_aspect: false,
                outlines: Vec::new(),
            };
            draw(&p, &plot, 900, 500)?;
            written.push(p);
        }
    }
    // Figs. 7–9: final errors against platform speed, radius and refresh, every arrived run a
    // dot (spread a little across its column so the dispersion shows).
    let factors: [Factor; 3] = [
        (
            "speed",
            "platform speed (kn)",
            &|r: &RunRow| r.platform_speed_kn,
            study.spec.platform_speed_kn.len(),
        ),
        (
            "radius",
            "platform path radius (m; 0 = straight)",
            &|r: &RunRow| {
                if r.radius_m.is_finite() {
                    r.radius_m
                } else {
                    0.0
                }
            },
            study.spec.radius_m.len(),
        ),
        (
            "refresh",
            "USBL refresh interval (s)",
            &|r: &RunRow| r.refresh_s,
            study.spec.refresh_s.len(),
        ),
    ];
    for (name, label, x, count) in factors {
        if count < 2 {
            continue;
        }
        let xs: Vec<f64> = rows.iter().map(x).collect();
        let span = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - xs.iter().copied().fold(f64::INFINITY, f64::min);
        // Each run its own place across a narrow band, horizontal left of the value and
        // vertical right of it, so that the dispersion shows.
        let per_cell = f64::from(study.spec.runs_per_cell.max(2) - 1);
        let jitter = |r: &RunRow, k: f64| {
            x(r) + span * (0.02 * k + 0.016 * (f64::from(r.run) / per_cell - 0.5))
        };
        let arrived: Vec<&RunRow> = rows
            .iter()
            .filter(|r| r.arrival_time_s.is_finite())
            .collect();
        let pts = |k: usize, side: f64| -> Vec<(f64, f64)> {
            arrived
                .iter()
                .map(|r| (jitter(r, side), r.errors[k]))
                .collect()
        };
        for (what, y_label, a, b, la, lb) in [
            (
                "position",
                "final error (m)",
                1,
                2,
                "horizontal",
                "vertical",
            ),
            ("bearing", "final error (deg)", 3, 4, "yaw", "pitch"),
        ] {
            let p = out.join(format!("final-{what}-errors-by-{name}.png"));
            let title = format!(
                "Final {what} errors against {}",
                label.split(" (").next().unwrap_or(label)
            );
            draw(
                &p,
                &Plot {
                    title: &title,
                    x_label: label,
                    y_label,
                    series: vec![
                        Series::dots(la, pts(a, -1.0), 0),
                        Series::dots(lb, pts(b, 1.0), 1),
                    ],
                    equal_aspect: false,
                    outlines: Vec::new(),
                },
                900,
                500,
            )?;
            written.push(p);
        }
    }
    println!(
        "plots     {}",
        written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}
