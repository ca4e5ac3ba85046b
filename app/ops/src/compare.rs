//! `dynasim compare LOG [SCENARIO] [--vehicle V] [--map MAP.toml]`: a measured run's initial
//! state and commands replayed on the model, per channel the RMS and worst difference, as text,
//! one JSON object and overlay plots (measured against simulated).

use crate::manoeuvres::{apply, tuning};
use crate::plot::{Plot, Series};
use anyhow::{anyhow, bail, Context, Result};
use dynasim_sim::compare::log::{wanted, Log, LogMap, CHANNELS};
use dynasim_sim::compare::table::{read_csv, Columns, RowNames, MAX_LOG_BYTES};
use dynasim_sim::compare::{compare, Comparison, Start};
use dynasim_sim::scenario_run::ScenarioRun;
use dynasim_sim::{InputError, Scenario, VehicleModel};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What to replay a log on.
#[derive(Debug, Clone)]
pub enum Model {
    /// A scenario: its vehicle, physics step and water; its exact start when the log is its own.
    Scenario(PathBuf),
    /// A vehicle (a name or a file), at this physics step (s).
    Vehicle {
        /// The vehicle.
        vehicle: String,
        /// Physics step (s).
        dt_s: f64,
    },
}

impl Model {
    /// The scenario, or else the vehicle at `dt_s` (checked: above 0 and at most 1 s); one of
    /// the two must be given, and not both.
    pub fn choose(
        scenario: Option<std::path::PathBuf>,
        vehicle: Option<String>,
        dt_s: f64,
    ) -> Result<Model> {
        match (scenario, vehicle) {
            (Some(_), Some(_)) => bail!("give the scenario or a vehicle, not both"),
            (Some(s), None) => Ok(Model::Scenario(s)),
            (None, Some(vehicle)) => {
                if !(dt_s.is_finite() && dt_s > 0.0 && dt_s <= 1.0) {
                    bail!("--dt: expected a physics step above 0 and at most 1 s, got {dt_s}");
                }
                Ok(Model::Vehicle { vehicle, dt_s })
            }
            (None, None) => bail!(
                "give the scenario the log was flown in, or a vehicle (--vehicle NAME) to start \
                 from the log's first row"
            ),
        }
    }
}

/// The physics step a replay on a bare vehicle takes when none is given (s): the scenarios'
/// default.
pub const DEFAULT_DT_S: f64 = 0.01;

/// The columns `wanted` of a Parquet file (numbers of any width; a null is an error naming its
/// row and column).
pub fn read_parquet(path: &Path, wanted: &[String]) -> Result<Columns, InputError> {
    use arrow_array::cast::AsArray;
    use arrow_array::types::{
        Float32Type, Float64Type, Int32Type, Int64Type, UInt32Type, UInt64Type,
    };
    use arrow_schema::DataType;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    use parquet::arrow::ProjectionMask;
    let bad = |field: String, message: String| InputError::invalid(path, field, message);
    let file =
        dynasim_sim::files::open_regular(path, MAX_LOG_BYTES, "a log").map_err(|source| {
            InputError::Read {
                path: path.to_path_buf(),
                source,
            }
        })?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| {
        bad(
            "parquet".into(),
            format!("not a readable Parquet file: {e}"),
        )
    })?;
    let header: Vec<String> = builder
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect();
    Columns::check_header(path, &header, wanted)?;
    let leaves: Vec<usize> = wanted
        .iter()
        .map(|w| header.iter().position(|h| h == w).unwrap_or(0))
        .collect();
    let mask = ProjectionMask::roots(builder.parquet_schema(), leaves);
    let reader = builder
        .with_projection(mask)
        .build()
        .map_err(|e| bad("parquet".into(), e.to_string()))?;
    let mut data: Vec<(String, Vec<f64>)> =
        wanted.iter().map(|w| (w.clone(), Vec::new())).collect();
    let cols = Columns {
        path: path.to_path_buf(),
        header: header.clone(),
        data: Vec::new(),
        names: RowNames::Rows,
    };
    let mut offset = 0usize;
    for batch in reader {
        let batch = batch.map_err(|e| bad("parquet".into(), e.to_string()))?;
        for (name, out) in data.iter_mut() {
            let a = batch
                .column_by_name(name)
                .ok_or_else(|| cols.missing(name))?;
            let values: Vec<Option<f64>> = match a.data_type() {
                DataType::Float64 => a.as_primitive::<Float64Type>().iter().collect(),
                DataType::Float32 => a
                    .as_primitive::<Float32Type>()
                    .iter()
                    .map(|v| v.map(f64::from))
                    .collect(),
                DataType::Int64 => a
                    .as_primitive::<Int64Type>()
                    .iter()
                    .map(|v| v.map(|x| x as f64))
                    .collect(),
                DataType::Int32 => a
                    .as_primitive::<Int32Type>()
                    .iter()
                    .map(|v| v.map(f64::from))
                    .collect(),
                DataType::UInt64 => a
                    .as_primitive::<UInt64Type>()
                    .iter()
                    .map(|v| v.map(|x| x as f64))
                    .collect(),
                DataType::UInt32 => a
                    .as_primitive::<UInt32Type>()
                    .iter()
                    .map(|v| v.map(f64::from))
                    .collect(),
                other => {
                    return Err(bad(
                        format!("column `{}`", dynasim_sim::error::shown(name)),
                        format!("its type is {other}; expected numbers (floats or integers)"),
                    ))
                }
            };
            for (k, v) in values.into_iter().enumerate() {
                match v {
                    Some(x) if x.is_finite() => out.push(x),
                    Some(x) => {
                        return Err(cols.cell_error(
                            offset + k,
                            name,
                            format!("{x} is not a finite number"),
                        ))
                    }
                    None => {
                        return Err(cols.cell_error(
                            offset + k,
                            name,
                            "the cell is null; expected a number",
                        ))
                    }
                }
            }
        }
        offset += batch.num_rows();
    }
    Ok(Columns { data, ..cols })
}

/// The log at `path` for `model` (Parquet for `.parquet`, else CSV), through `map`.
pub fn read_log(path: &Path, model: &VehicleModel, map: Option<&Path>) -> Result<Log> {
    let m = map.map(LogMap::load).transpose()?;
    let wanted = wanted(model, m.as_ref());
    let is_parquet = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("parquet"));
    let cols = if is_parquet {
        read_parquet(path, &wanted)?
    } else {
        read_csv(path, &wanted)?
    };
    Ok(Log::build(&cols, model, m.as_ref(), map)?)
}

/// A replay and what it replayed.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Report {
    /// The log.
    pub log: PathBuf,
    /// The scenario or vehicle it was replayed on.
    pub model_source: String,
    /// The coefficient changes made first.
    pub changes: Vec<String>,
    /// Whether the replay started from the scenario's exact start (its own log) or the log's
    /// first row.
    pub start: &'static str,
    /// The fit.
    pub comparison: Comparison,
}

/// Replays the log at `log` (through `map`) on `model` after the coefficient changes `set`.
pub fn report(log: &Path, map: Option<&Path>, model: &Model, set: &[String]) -> Result<Report> {
    let (base, scenario, source) = match model {
        Model::Scenario(p) => {
            let s = Scenario::load(p)?;
            let name = s.spec.vehicle.clone();
            (name, Some(s), p.display().to_string())
        }
        Model::Vehicle { vehicle, .. } => (vehicle.clone(), None, vehicle.clone()),
    };
    // The model: the scenario's vehicle (its model as loaded) or the named one, tuned.
    let tuned: VehicleModel = if set.is_empty() {
        match &scenario {
            Some(s) => s.model.clone(),
            None => tuning(&base)?.model().clone(),
        }
    } else {
        let mut t = match &scenario {
            Some(s) => dynasim_sim::tuning::Tuning::of_vehicle(
                &s.vehicle_source,
                &s.spec.vehicle,
                s.model.water,
            )?,
            None => tuning(&base)?,
        };
        for s in set {
            apply(&mut t, s)?;
        }
        t.model().clone()
    };
    let log_data = read_log(log, &tuned, map)?;
    let (start, how) = match (&scenario, map.is_none() && log_data.t_s[0] == 0.0) {
        (Some(s), true) => (
            Start::Simulation(Box::new(ScenarioRun::initial_simulation(s))),
            "the scenario's start",
        ),
        (Some(s), false) => (
            Start::FromLog {
                dt_s: s.spec.dt_s,
                mode: s.spec.mode,
            },
            "the log's first row",
        ),
        (None, _) => match model {
            Model::Vehicle { dt_s, .. } => (
                Start::FromLog {
                    dt_s: *dt_s,
                    mode: dynasim_sim::scenario::Mode::Dynamic,
                },
                "the log's first row",
            ),
            Model::Scenario(_) => unreachable!("a scenario model has a scenario"),
        },
    };
    let comparison =
        compare(&tuned, &log_data, start).map_err(|e| anyhow!("{}: {e}", log.display()))?;
    Ok(Report {
        log: log.to_path_buf(),
        model_source: source,
        changes: set.to_vec(),
        start: how,
        comparison,
    })
}

fn value(unit: &str, v: f64) -> String {
    match unit {
        "rad" => format!("{:.4}°", v.to_degrees()),
        "rad/s" => format!("{:.4}°/s", v.to_degrees()),
        u => format!("{v:.4} {u}"),
    }
}

/// The report as `dynasim compare` prints it.
pub fn text(r: &Report) -> String {
    let c = &r.comparison;
    let mut out = String::new();
    let changes = if r.changes.is_empty() {
        String::new()
    } else {
        format!(" with {}", r.changes.join(", "))
    };
    let _ = writeln!(
        out,
        "log       {}: {} rows over {:.2} s",
        r.log.display(),
        c.log_rows,
        c.duration_s
    );
    let _ = writeln!(
        out,
        "model     {} ({}){changes}, from {}, physics step {} s",
        c.vehicle, r.model_source, r.start, c.dt_s
    );
    if let Some(why) = &c.stopped {
        let _ = writeln!(
            out,
            "STOPPED   the model stopped after {} of {} rows: {why}",
            c.rows, c.log_rows
        );
    }
    if !c.channels.is_empty() && c.channels.iter().all(|ch| ch.max_abs == 0.0) {
        let _ = writeln!(
            out,
            "identical every channel the log has, in every row, bit for bit"
        );
    }
    let _ = writeln!(
        out,
        "  {:<10} {:>16} {:>16} {:>10} {:>16}",
        "channel", "rms difference", "worst", "at (s)", "measured spread"
    );
    for ch in &c.channels {
        let _ = writeln!(
            out,
            "  {:<10} {:>16} {:>16} {:>10.2} {:>16}",
            ch.name,
            value(ch.unit, ch.rms),
            value(ch.unit, ch.max_abs),
            ch.max_at_s,
            value(ch.unit, ch.measured_spread),
        );
    }
    out
}

/// Writes the overlay plots into `dir`: the track (north against east), and position,
/// attitude, velocities and rates against time, measured against simulated. Returns their
/// paths.
pub fn plots(dir: &Path, r: &Report) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let c = &r.comparison;
    let mut out = Vec::new();
    // Attitudes and rates in degrees.
    let deg = |k: usize, v: f64| {
        if matches!(k, 3..=5 | 9..=11) {
            v.to_degrees()
        } else {
            v
        }
    };
    // Angles unwrapped, so that a heading through ±180° draws as a turn, not a jump.
    let unwrapped = |k: usize, v: &[f64]| -> Vec<f64> {
        if !(3..=5).contains(&k) {
            return v.to_vec();
        }
        let mut out = Vec::with_capacity(v.len());
        let mut last = v.first().copied().unwrap_or(0.0);
        for &x in v {
            last += dynasim_sim::math::wrap_pi(x - last);
            out.push(last);
        }
        out
    };
    let points = |k: usize, v: &[f64]| -> Vec<(f64, f64)> {
        c.t_s
            .iter()
            .zip(unwrapped(k, v))
            .map(|(t, v)| (*t, deg(k, v)))
            .collect()
    };
    let series = |k: usize| -> Vec<Series> {
        let mut s = Vec::new();
        if let Some(m) = &c.measured[k] {
            s.push(Series::thin("measured", points(k, m), 0));
        }
        s.push(Series::new("simulated", points(k, &c.simulated[k]), 1));
        s
    };
    let label = |k: usize| -> String {
        let (name, unit, _) = CHANNELS[k];
        let base = name.rsplit_once('_').map_or(name, |(b, _)| b);
        let unit = match unit {
            "rad" => "deg",
            "rad/s" => "deg/s",
            u => u,
        };
        format!("{base} ({unit})")
    };
    let titles: Vec<String> = (0..12)
        .map(|k| match c.channel(CHANNELS[k].0) {
            Some(f) => format!(
                "{}: {} rms {}",
                c.vehicle,
                CHANNELS[k].0,
                value(f.unit, f.rms)
            ),
            None => format!("{}: {} (simulated only)", c.vehicle, CHANNELS[k].0),
        })
        .collect();
    for (file, ks) in [
        ("position", [0usize, 1, 2]),
        ("attitude", [3, 4, 5]),
        ("velocity", [6, 7, 8]),
        ("rates", [9, 10, 11]),
    ] {
        let labels: Vec<String> = ks.iter().map(|&k| label(k)).collect();
        let panels: Vec<Plot> = ks
            .iter()
            .zip(&labels)
            .map(|(&k, l)| Plot {
                title: &titles[k],
                x_label: "t (s)",
                y_label: l,
                series: series(k),
                equal_aspect: false,
                outlines: vec![],
                x_ticks: vec![],
            })
            .collect();
        let path = dir.join(format!("compare-{file}.png"));
        crate::plot::draw_stack(&path, &panels, 900, 1100)?;
        out.push(path);
    }
    // The track.
    let mut track = Vec::new();
    if let (Some(x), Some(y)) = (&c.measured[0], &c.measured[1]) {
        track.push(Series::thin(
            "measured",
            y.iter().zip(x).map(|(e, n)| (*e, *n)).collect(),
            0,
        ));
    }
    track.push(Series::new(
        "simulated",
        c.simulated[1]
            .iter()
            .zip(&c.simulated[0])
            .map(|(e, n)| (*e, *n))
            .collect(),
        1,
    ));
    let title = format!("{}: track, measured and simulated", c.vehicle);
    let path = dir.join("compare-track.png");
    crate::plot::draw(
        &path,
        &Plot {
            title: &title,
            x_label: "east (m)",
            y_label: "north (m)",
            series: track,
            equal_aspect: true,
            outlines: vec![],
            x_ticks: vec![],
        },
        900,
        800,
    )?;
    out.push(path);
    Ok(out)
}

/// `dynasim compare`.
pub fn print(
    log: &Path,
    map: Option<&Path>,
    model: &Model,
    set: &[String],
    json: bool,
    plot_dir: Option<&Path>,
) -> Result<()> {
    let r = report(log, map, model, set)?;
    let written = match plot_dir {
        Some(d) => plots(d, &r)?,
        None => vec![],
    };
    if json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        print!("{}", text(&r));
        for p in written {
            println!("plot      {}", p.display());
        }
    }
    Ok(())
}
