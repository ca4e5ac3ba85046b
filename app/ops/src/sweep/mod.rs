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
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

mod parquet_file;
mod plots;
mod rows;
mod summary;

use parquet_file::*;
use plots::*;
use rows::*;
pub use rows::{RunRow, RUN_COLUMNS};
use summary::*;

/// One shard of a study: the K-th (1-based) of N, the runs whose index is K−1 modulo N. Built by
/// [`Shard::new`] or parsed from `K/N`; always 1 ≤ K ≤ N.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    k: u64,
    n: u64,
}

impl Shard {
    /// Shard `k` of `n`, 1 ≤ `k` ≤ `n`.
    pub fn new(k: u64, n: u64) -> Result<Shard> {
        if n == 0 || k == 0 || k > n {
            bail!("shard {k}/{n}: expected K/N with 1 ≤ K ≤ N");
        }
        Ok(Shard { k, n })
    }

    /// K, 1-based.
    pub fn k(self) -> u64 {
        self.k
    }

    /// N, the number of shards.
    pub fn n(self) -> u64 {
        self.n
    }

    /// Whether run `index` (0-based, in study order) is in this shard.
    pub fn holds(self, index: u64) -> bool {
        index % self.n == self.k - 1
    }
}

impl std::fmt::Display for Shard {
    /// `K/N`, as [`Shard::from_str`](std::str::FromStr) reads it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

impl std::str::FromStr for Shard {
    type Err = anyhow::Error;

    /// Parses `K/N`, e.g. `2/8`.
    fn from_str(text: &str) -> Result<Shard> {
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| anyhow!("--shard `{text}`: expected K/N, e.g. 2/8"))?;
        let count = |what: &str, s: &str| -> Result<u64> {
            s.trim()
                .parse()
                .map_err(|_| anyhow!("--shard `{text}`: {what} `{s}` is not a count"))
        };
        Shard::new(count("K", k)?, count("N", n)?)
            .map_err(|_| anyhow!("--shard `{text}`: expected 1 ≤ K ≤ N"))
    }
}

/// `--shard K/N`: 1-based K of N.
pub fn parse_shard(text: &str) -> Result<Shard> {
    text.parse()
}

/// The most worker threads a sweep may ask for: a few per core of the largest machines; past
/// that threads only contend (and 10^5 of them took minutes to start before any run flew).
pub const MAX_THREADS: usize = 256;

/// Where a sweep's lines (its progress, figures and what it wrote) go: standard output, as
/// the CLI prints them, or a function (the Python module hands them to `logging`; nothing is
/// printed and no progress bar drawn).
pub enum Report<'a> {
    /// Standard output (progress on standard error, or a progress bar on a terminal).
    Stdout,
    /// Each line to this function.
    To(&'a (dyn Fn(&str) + Sync)),
}

impl Report<'_> {
    /// One line of the sweep's report.
    pub fn line(&self, text: &str) {
        match self {
            Report::Stdout => println!("{text}"),
            Report::To(f) => f(text),
        }
    }

    /// A progress line: standard error for the CLI.
    fn progress(&self, text: &str) {
        match self {
            Report::Stdout => eprintln!("{text}"),
            Report::To(f) => f(text),
        }
    }
}

/// Runs a study (or shard `K/N` of it) on `threads` threads (all cores when `None`; 1 to
/// [`MAX_THREADS`]) and writes its results into `out`.
pub fn sweep(
    study_path: &Path,
    out: &Path,
    shard: Option<Shard>,
    threads: Option<usize>,
) -> Result<()> {
    sweep_until(
        study_path,
        out,
        shard,
        threads,
        &AtomicBool::new(false),
        &Report::Stdout,
    )
}

/// As [`sweep`], stopping with an error as soon as `cancel` is set (the runs in flight end,
/// no new one starts; nothing is written): the Python module sets it on Ctrl-C. Its lines go
/// to `report`.
pub fn sweep_until(
    study_path: &Path,
    out: &Path,
    shard: Option<Shard>,
    threads: Option<usize>,
    cancel: &AtomicBool,
    report: &Report,
) -> Result<()> {
    if let Some(n) = threads {
        if !(1..=MAX_THREADS).contains(&n) {
            bail!("--threads {n}: expected 1 to {MAX_THREADS} worker threads");
        }
    }
    let study = Study::read(study_path)?;
    let all = study.runs();
    let runs: Vec<RunId> = match shard {
        Some(shard) => all
            .iter()
            .copied()
            .filter(|r| shard.holds(r.index))
            .collect(),
        None => all.clone(),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("starting the worker threads")?;
    let n_threads = pool.current_num_threads();
    let bar = match report {
        Report::Stdout => indicatif::ProgressBar::new(runs.len() as u64),
        Report::To(_) => indicatif::ProgressBar::hidden(),
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{bar:40}] {pos}/{len} runs, {per_sec}, ETA {eta}",
        )
        .map_err(|e| anyhow!("progress bar: {e}"))?
        .progress_chars("=> "),
    );
    bar.set_prefix(format!("sweep {}", study.spec.name));
    // The output first: a directory that cannot be made fails now, not after the runs.
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create", out.display()))?;
    std::fs::write(out.join("study.toml"), &study.text)
        .with_context(|| format!("{}: cannot write", out.join("study.toml").display()))?;
    let mut writer = RunsWriter::create(&out.join("runs.csv"))?;
    // In blocks of runs, each written as it ends: progress on disk, and on standard error
    // where no progress bar is drawn (a batch job's log).
    let block = (16 * n_threads).max(1024);
    let logged =
        matches!(report, Report::To(_)) || !std::io::IsTerminal::is_terminal(&std::io::stderr());
    let started = Instant::now();
    let mut rows: Vec<RunRow> = Vec::with_capacity(runs.len());
    for chunk in runs.chunks(block) {
        let done: Option<Vec<RunRow>> = pool.install(|| {
            chunk
                .par_iter()
                .map(|id| {
                    if cancel.load(Ordering::Relaxed) {
                        return None;
                    }
                    let row = fly_row(&study, id);
                    bar.inc(1);
                    Some(row)
                })
                .collect()
        });
        let Some(done) = done else {
            bar.finish_and_clear();
            bail!(
                "sweep {}: interrupted after {} of {} runs ({} holds them)",
                study.spec.name,
                rows.len(),
                runs.len(),
                out.join("runs.csv").display()
            );
        };
        writer.append(&done)?;
        rows.extend(done);
        if logged && rows.len() < runs.len() {
            let t = started.elapsed().as_secs_f64();
            report.progress(&format!(
                "sweep     {}/{} runs, {t:.0} s, about {:.0} s to go",
                rows.len(),
                runs.len(),
                t * (runs.len() - rows.len()) as f64 / rows.len() as f64
            ));
        }
    }
    bar.finish_and_clear();
    let wall_s = started.elapsed().as_secs_f64();
    drop(writer);
    write_runs_parquet(&out.join("runs.csv"), &rows)?;
    let steps: u64 = rows.iter().map(|r| r.steps).sum();
    report.line(&format!(
        "sweep     {} runs in {wall_s:.1} s on {n_threads} threads: {:.1} runs/s, {:.1} ms per run, \
         {:.2} µs per step",
        rows.len(),
        rows.len() as f64 / wall_s,
        1e3 * wall_s * n_threads as f64 / rows.len().max(1) as f64,
        1e6 * wall_s * n_threads as f64 / steps.max(1) as f64
    ));
    match shard {
        Some(shard) => {
            std::fs::write(
                out.join("shard.txt"),
                format!("{shard} {} of {} runs\n", rows.len(), all.len()),
            )?;
            report.line(&format!("shard     {shard} in {}", out.display()));
        }
        None => finish(&study, &rows, out, report)?,
    }
    Ok(())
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
    let study = Study::from_toml(&first.join("study.toml"), &text)?;
    let ids = study.runs();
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
        let runs = d.join("runs.csv");
        for (j, row) in read_runs(&runs)?.into_iter().enumerate() {
            // Line j + 2: after the header.
            check_row(&study, &ids, &row)
                .map_err(|e| anyhow!("{}:{}: {e}", runs.display(), j + 2))?;
            rows.push(row);
        }
    }
    let expected = ids.len() as u64;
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
    finish(&study, &rows, out, &Report::Stdout)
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
