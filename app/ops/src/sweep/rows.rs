//! A sweep's rows: one per run, its columns (`runs.csv`), flying one run into its row, and the
//! CSV written and read back (numbers in Rust's shortest round-trip form).

#[allow(unused_imports)]
use super::*;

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

pub(super) fn fly_row(study: &Study, id: &RunId) -> RunRow {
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
    pub(super) fn csv(&self) -> String {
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

    pub(super) fn parse(path: &Path, line_no: usize, line: &str) -> Result<RunRow> {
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

/// `runs.csv` and, beside it, `runs.parquet` with the same columns typed.
/// runs.csv written as a sweep goes, a block of runs at a time, each block flushed: a sweep
/// stopped part way (Ctrl-C, a node lost) leaves the runs finished before it, in run order,
/// whole rows. The same bytes as [`write_runs`] once every block is in.
pub(super) struct RunsWriter {
    path: std::path::PathBuf,
    file: std::io::BufWriter<std::fs::File>,
}

impl RunsWriter {
    /// Creates `path` with the header.
    pub(super) fn create(path: &Path) -> Result<RunsWriter> {
        use std::io::Write;
        let file = std::fs::File::create(path)
            .with_context(|| format!("{}: cannot create", path.display()))?;
        let mut w = RunsWriter {
            path: path.to_path_buf(),
            file: std::io::BufWriter::new(file),
        };
        let header = format!("{}\n", RUN_COLUMNS.join(","));
        w.file
            .write_all(header.as_bytes())
            .and_then(|()| w.file.flush())
            .with_context(|| format!("{}: cannot write", w.path.display()))?;
        Ok(w)
    }

    /// Appends `rows` and flushes them to the file.
    pub(super) fn append(&mut self, rows: &[RunRow]) -> Result<()> {
        use std::io::Write;
        let mut text = String::new();
        for r in rows {
            text.push_str(&r.csv());
            text.push('\n');
        }
        self.file
            .write_all(text.as_bytes())
            .and_then(|()| self.file.flush())
            .with_context(|| format!("{}: cannot write", self.path.display()))
    }
}

pub(super) fn write_runs(path: &Path, rows: &[RunRow]) -> Result<()> {
    let mut text = RUN_COLUMNS.join(",");
    text.push('\n');
    for r in rows {
        text.push_str(&r.csv());
        text.push('\n');
    }
    std::fs::write(path, text).with_context(|| format!("{}: cannot write", path.display()))?;
    write_runs_parquet(path, rows)
}

/// runs.parquet beside `csv_path`.
pub(super) fn write_runs_parquet(csv_path: &Path, rows: &[RunRow]) -> Result<()> {
    let pq = csv_path.with_extension("parquet");
    write_parquet(&pq, rows).with_context(|| format!("{}: cannot write", pq.display()))
}

/// The most bytes a shard's runs.csv may have: 1 GiB, five times the 10^6-run cap's table.
pub(super) const MAX_RUNS_CSV_BYTES: u64 = 1 << 30;

pub(super) fn read_runs(path: &Path) -> Result<Vec<RunRow>> {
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

/// Whether `row` is what the study's run at its index wrote: its cell, run, seed and start
/// drawn from the study's seed (bit for bit), and its outcome consistent (a success has finite
/// errors and no failure; a failure names a known kind and its time). A shard from another
/// study, or a row edited by hand, is refused with what differs.
pub(super) fn check_row(study: &Study, ids: &[RunId], row: &RunRow) -> Result<(), String> {
    let Some(id) = ids.get(row.index as usize) else {
        return Err(format!(
            "run {} is beyond the study's {} runs",
            row.index,
            ids.len()
        ));
    };
    let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
    let setup = study.setup(id);
    let start = [
        setup.start_m.x,
        setup.start_m.y,
        setup.start_m.z,
        setup.start_yaw_rad.to_degrees(),
    ];
    let differs: Vec<&str> = [
        ("cell", row.cell == id.cell.index),
        ("refresh_s", same(row.refresh_s, id.cell.refresh_s)),
        (
            "platform_speed_kn",
            same(row.platform_speed_kn, id.cell.platform_speed_kn),
        ),
        ("radius_m", same(row.radius_m, id.cell.radius_m)),
        ("run", row.run == id.run),
        ("seed", row.seed == id.seed),
        (
            "start",
            row.start.iter().zip(start).all(|(a, b)| same(*a, b)),
        ),
    ]
    .into_iter()
    .filter(|(_, ok)| !ok)
    .map(|(name, _)| name)
    .collect();
    if !differs.is_empty() {
        return Err(format!(
            "run {}: not this study's run {} ({} differ): a shard of another study, or edited",
            row.index,
            row.index,
            differs.join(", ")
        ));
    }
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    let known = matches!(
        row.failure.as_str(),
        "plan" | "missed" | "timeout" | "lost" | "guard"
    ) || row.failure.starts_with("forbidden: ");
    let outcome = if row.success {
        if !row.failure.is_empty() {
            Some("a success with a failure")
        } else if !finite(&row.errors) || !row.arrival_time_s.is_finite() {
            Some("a success without finite errors and arrival time")
        } else {
            None
        }
    } else if !known {
        Some("a failure of no known kind")
    } else if !row.failure_at[0].is_finite() {
        Some("a failure without its time")
    } else if row.arrival_time_s.is_finite() != finite(&row.errors) {
        Some("an arrival time without its errors, or errors without it")
    } else {
        None
    };
    match outcome {
        Some(what) => Err(format!(
            "run {}: {what} (success = {}, failure = `{}`): edited, or not written by a sweep",
            row.index,
            row.success,
            dynasim_sim::error::shown(&row.failure)
        )),
        None => Ok(()),
    }
}
