//! The CSV log of a run. The first columns are fixed (others script against them):
//! `t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,u_mps,v_mps,w_mps,p_radps,q_radps,r_radps`
//! (SI, NED world frame, body velocities), then each actuator's actual and commanded value,
//! then the current, then the guidance columns ([`GUIDANCE_COLUMNS`]; empty while no mission
//! flies and where a law has no such quantity: a mission can start and stop at any moment, and
//! every row is as wide as the header), then for a `[recovery]` its path errors
//! ([`RECOVERY_COLUMNS`]). Each row is written with one `write` call and flushed, so a run that
//! crashes leaves a file that ends at its last complete row.

use crate::scenario_run::ScenarioRun;
use crate::simulation::Simulation;
use crate::vehicle::ActuatorKind;
use std::fmt::Write as _;
use std::io::Write;

/// The fixed leading columns.
pub const CORE_COLUMNS: [&str; 13] = [
    "t_s",
    "x_m",
    "y_m",
    "z_m",
    "roll_rad",
    "pitch_rad",
    "yaw_rad",
    "u_mps",
    "v_mps",
    "w_mps",
    "p_radps",
    "q_radps",
    "r_radps",
];

/// The guidance columns (every log has them; empty while no mission flies).
pub const GUIDANCE_COLUMNS: [&str; 15] = [
    "active_leg",
    "along_track_m",
    "cross_track_m",
    "vertical_track_m",
    "heading_cmd_rad",
    "pitch_cmd_rad",
    "depth_cmd_m",
    "curvature_cmd_per_m",
    "image_x_m",
    "image_y_m",
    "image_z_m",
    "los_x_m",
    "los_y_m",
    "los_z_m",
    "forerunner_x_m",
];

/// Columns added when the scenario has a `[recovery]` approach: the path errors of its last
/// control step (empty before it starts and after it ends), as the study names them.
pub const RECOVERY_COLUMNS: [&str; 6] = [
    "recovery_e_h_m",
    "recovery_e_z_m",
    "recovery_xi_h_rad",
    "recovery_xi_z_rad",
    "recovery_e_v_mps",
    "recovery_distance_m",
];

/// Writes rows of a simulation to any writer.
pub struct CsvLog<W: Write> {
    out: W,
    line: String,
    values: Vec<Option<f64>>,
    rows: u64,
    /// Bytes of the header and the complete rows written.
    bytes: u64,
    /// The most bytes the log may take, if bounded ([`CsvLog::with_limit`]).
    limit_bytes: Option<u64>,
    /// Seeded sensor noise added to the twelve state columns ([`CsvLog::with_noise`]).
    noise: Option<rand_chacha::ChaCha8Rng>,
}

/// The noise [`CsvLog::with_noise`] adds to the state columns (one σ, SI): 5 cm of position,
/// 0.2° of attitude, 1 cm/s of velocity, 0.2°/s of rate, a navigation suite's order of error.
pub const MEASUREMENT_SIGMA: [f64; 12] = [
    0.05, 0.05, 0.05, 0.0035, 0.0035, 0.0035, 0.01, 0.01, 0.01, 0.0035, 0.0035, 0.0035,
];

/// Every column name for a run.
pub fn columns(run: &ScenarioRun) -> Vec<String> {
    let mut cols = sim_columns(&run.sim);
    // Always: a mission can start and stop at any moment (a command, the console), and every
    // row must be as wide as the header.
    cols.extend(GUIDANCE_COLUMNS.iter().map(|s| s.to_string()));
    cols.push("forerunner_y_m".into());
    cols.push("forerunner_z_m".into());
    if run.approach.is_some() {
        cols.extend(RECOVERY_COLUMNS.iter().map(|s| s.to_string()));
    }
    if run.navigation.is_some() {
        cols.extend(crate::navigation::Navigation::csv_columns());
    }
    cols
}

fn sim_columns(sim: &Simulation) -> Vec<String> {
    let mut cols: Vec<String> = CORE_COLUMNS.iter().map(|s| s.to_string()).collect();
    for a in &sim.model.actuators {
        match a.kind {
            ActuatorKind::Fin => {
                cols.push(format!("fin_{}_rad", a.name));
                cols.push(format!("fin_{}_cmd_rad", a.name));
            }
            ActuatorKind::Propeller => {
                cols.push(format!("{}_rpm", a.name));
                cols.push(format!("{}_cmd_rpm", a.name));
            }
        }
    }
    cols.push("current_n_mps".into());
    cols.push("current_e_mps".into());
    cols
}

impl<W: Write> CsvLog<W> {
    /// Writes the header for `run`'s vehicle and mission.
    pub fn new(out: W, run: &ScenarioRun) -> std::io::Result<CsvLog<W>> {
        Self::with_columns(out, run, &[])
    }

    /// Writes the header for `run` followed by `extra` columns (the world's), whose cells
    /// [`CsvLog::record_with`] takes.
    pub fn with_columns(
        mut out: W,
        run: &ScenarioRun,
        extra: &[String],
    ) -> std::io::Result<CsvLog<W>> {
        let mut cols = columns(run);
        cols.extend(extra.iter().cloned());
        let mut header = cols.join(",");
        header.push('\n');
        out.write_all(header.as_bytes())?;
        out.flush()?;
        Ok(CsvLog {
            out,
            line: String::with_capacity(512),
            values: Vec::with_capacity(64),
            rows: 0,
            bytes: header.len() as u64,
            limit_bytes: None,
            noise: None,
        })
    }

    /// A "measured" log: every row's twelve state columns (position, attitude, body
    /// velocities; not the time, the actuators or anything after) get Gaussian noise of
    /// [`MEASUREMENT_SIGMA`], drawn from `seed`: the same noise for the same seed, a log to
    /// try `dynasim compare` and `dynasim identify` on.
    pub fn with_noise(mut self, seed: u64) -> CsvLog<W> {
        use rand::SeedableRng;
        self.noise = Some(rand_chacha::ChaCha8Rng::seed_from_u64(
            seed ^ 0x4E01_5E00_0000_0001,
        ));
        self
    }

    /// Bounds the log to `limit_bytes` as it is written (not an estimate: a row of long cells,
    /// such as denormal numbers printed in full, counts what it takes): the row that would
    /// pass it is refused with an error of kind [`std::io::ErrorKind::FileTooLarge`], and the
    /// log ends at the row before.
    pub fn with_limit(mut self, limit_bytes: u64) -> CsvLog<W> {
        self.limit_bytes = Some(limit_bytes);
        self
    }

    /// Bytes of the header and of the complete rows written: where the file is cut back to
    /// when a write fails part way through a row.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// The writer, to cut it back to [`CsvLog::bytes`] after a failed write.
    pub fn get_mut(&mut self) -> &mut W {
        &mut self.out
    }

    /// The writer back.
    pub fn into_inner(self) -> W {
        self.out
    }

    /// Rows written.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Writes one row for the run's present state.
    pub fn record(&mut self, run: &ScenarioRun) -> std::io::Result<()> {
        self.record_with(run, "")
    }

    /// Writes one row with `extra` appended: the cells of the extra columns, each preceded by
    /// a comma.
    pub fn record_with(&mut self, run: &ScenarioRun, extra: &str) -> std::io::Result<()> {
        self.line.clear();
        self.values.clear();
        values(run, &mut self.values);
        if let Some(rng) = self.noise.as_mut() {
            use rand::Rng;
            for (k, sigma) in MEASUREMENT_SIGMA.iter().enumerate() {
                let n: f64 = rng.sample(rand_distr::StandardNormal);
                if let Some(v) = self.values[1 + k].as_mut() {
                    *v += sigma * n;
                }
            }
        }
        for (i, v) in self.values.iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            // `{}` prints the shortest text that reads back to the same f64: deterministic.
            if let Some(v) = v {
                let _ = write!(self.line, "{v}");
            }
        }
        self.line.push_str(extra);
        self.line.push('\n');
        let len = self.line.len() as u64;
        if let Some(limit) = self.limit_bytes {
            if self.bytes + len > limit {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::FileTooLarge,
                    format!(
                        "the log reached its limit of {limit} bytes at row {} (its cells are \
                         longer than estimated)",
                        self.rows
                    ),
                ));
            }
        }
        self.out.write_all(self.line.as_bytes())?;
        self.out.flush()?;
        self.rows += 1;
        self.bytes += len;
        Ok(())
    }
}

/// The cells of one row for the run's present state, in the order of [`columns`], appended to
/// `out`: `None` where a cell is empty (a guidance quantity the law does not have). The CSV
/// writes each `Some` with `{}`, which reads back to the same f64, so a reader of the CSV and a
/// caller of this function (the Python module) see the same numbers bit for bit.
pub fn values(run: &ScenarioRun, out: &mut Vec<Option<f64>>) {
    let sim = &run.sim;
    let s = &sim.state;
    let (roll, pitch, yaw) = sim.euler_rad();
    let p = s.position_ned_m;
    let c = sim.current.velocity_ned_mps();
    out.extend([sim.time_s(), p.x, p.y, p.z, roll, pitch, yaw].map(Some));
    out.extend(s.nu.map(Some));
    for a in &sim.actuators.actuators {
        out.push(Some(a.actual));
        out.push(Some(a.command.clamp(-a.spec.limit, a.spec.limit)));
    }
    out.push(Some(c.x));
    out.push(Some(c.y));
    {
        let m = run.mission.as_ref();
        let g = m.and_then(|m| m.last);
        let e = g.map(|g| g.errors);
        let p3 = |p: Option<glam::DVec3>| [p.map(|p| p.x), p.map(|p| p.y), p.map(|p| p.z)];
        out.extend([
            m.map(|m| m.mission.follower.active() as f64),
            e.map(|e| e.along_m),
            e.map(|e| e.cross_m),
            e.map(|e| e.vertical_m),
            g.and_then(|g| g.heading_rad),
            g.and_then(|g| g.pitch_rad)
                .or(m.and_then(|m| m.output.pitch_cmd_rad)),
            g.and_then(|g| g.depth_m),
            g.and_then(|g| g.curvature_per_m),
        ]);
        out.extend(p3(e.map(|e| e.closest_ned_m)));
        out.extend(p3(g.and_then(|g| g.los_point_ned_m)));
        out.extend(p3(g.and_then(|g| g.forerunner_ned_m)));
    }
    if let Some(a) = &run.approach {
        let e = a.last.map(|(e, _)| e);
        out.extend([
            e.map(|e| e.horizontal_m),
            e.map(|e| e.vertical_m),
            e.map(|e| e.yaw_rad),
            e.map(|e| e.climb_rad),
            e.map(|e| e.speed_mps),
            e.map(|e| e.distance_m),
        ]);
    }
    if let Some(n) = &run.navigation {
        n.csv_values(out);
    }
}
