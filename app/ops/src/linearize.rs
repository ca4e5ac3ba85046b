//! `dynasim linearize`: a vehicle's linear model at an operating point (the trim at a surge
//! speed), its modes and stability derivatives, and its autopilot's loops closed on it with
//! their margins, as text, one JSON object, and Bode plots.

use crate::manoeuvres::{apply, tuning};
use crate::plot::{Plot, Series};
use anyhow::{anyhow, bail, Context, Result};
use dynasim_sim::linear::loops::{closed_loop_with, ClosedLoop, LoopResponse};
use dynasim_sim::linear::{linearize, Linearization};
use dynasim_sim::vehicle::spec::AutopilotGains;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What `dynasim linearize` finds.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// The coefficient changes made first (`TABLE.COEF=VALUE`).
    pub changes: Vec<String>,
    /// The autopilot gains changed (`NAME=VALUE`).
    pub gain_changes: Vec<String>,
    /// The linear model.
    pub linear: Linearization,
    /// The gains the loops were closed with (the vehicle's `[autopilot]`, changed).
    pub gains: Option<AutopilotGains>,
    /// The autopilot closed on it; `None` for a vehicle without `[autopilot]` gains.
    pub closed_loop: Option<ClosedLoop>,
}

/// The gains `g` with the `NAME=VALUE` changes made (`heading_kd=2`, as the vehicle file's
/// `[autopilot]` names them).
pub fn with_gains(g: AutopilotGains, changes: &[String]) -> Result<AutopilotGains> {
    let mut value = serde_json::to_value(g)?;
    let map = value
        .as_object_mut()
        .ok_or_else(|| anyhow!("the autopilot gains are not a table"))?;
    for c in changes {
        let (name, v) = c
            .split_once('=')
            .ok_or_else(|| anyhow!("--gain `{c}`: expected NAME=VALUE (e.g. heading_kd=2)"))?;
        let name = name.trim();
        let v: f64 = v
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| anyhow!("--gain `{c}`: `{}` is not a finite number", v.trim()))?;
        match map.get_mut(name) {
            Some(slot) if slot.is_number() => *slot = serde_json::json!(v),
            _ => {
                let names: Vec<&str> = map
                    .iter()
                    .filter(|(_, v)| v.is_number())
                    .map(|(k, _)| k.as_str())
                    .collect();
                bail!(
                    "--gain `{c}`: `{name}` is not an autopilot gain; expected one of {}",
                    names.join(", ")
                );
            }
        }
    }
    Ok(serde_json::from_value(value)?)
}

/// Linearises `vehicle` (a name or a file) at `speed_mps` and `depth_m` after the coefficient
/// changes `set` (`TABLE.COEF=VALUE`), and closes its autopilot with the `gain` changes.
pub fn report(
    vehicle: &str,
    speed_mps: f64,
    depth_m: f64,
    set: &[String],
    gain: &[String],
) -> Result<Report> {
    let mut t = tuning(vehicle)?;
    for s in set {
        apply(&mut t, s)?;
    }
    let model = t.model();
    let linear = linearize(model, speed_mps, depth_m).map_err(|e| anyhow!("{vehicle}: {e}"))?;
    let gains = match model.spec.autopilot {
        Some(g) => Some(with_gains(g, gain)?),
        None if !gain.is_empty() => bail!(
            "--gain: vehicle `{}` has no [autopilot] gains to change",
            model.spec.name
        ),
        None => None,
    };
    let closed_loop = gains.map(|g| closed_loop_with(model, &linear, g));
    Ok(Report {
        changes: set.to_vec(),
        gain_changes: gain.to_vec(),
        linear,
        gains,
        closed_loop,
    })
}

fn opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map_or_else(|| "—".to_string(), f)
}

fn loop_row(out: &mut String, l: &LoopResponse) {
    let list = |v: &[f64], f: &dyn Fn(f64) -> String| {
        if v.is_empty() {
            "—".to_string()
        } else {
            v.iter().map(|x| f(*x)).collect::<Vec<_>>().join(", ")
        }
    };
    let gm = match (l.gain_margin, l.gain_margin_db, l.gain_margin_radps) {
        (Some(g), Some(db), Some(w)) => format!("{g:.2} ({db:+.1} dB) at {w:.3} rad/s"),
        _ if l.gain_margins.is_empty() => "∞ (the phase never reaches −180°)".into(),
        _ => "no upper limit (|L| > 1 at every −180° crossing)".into(),
    };
    let lower = opt(l.lower_gain_margin, |g| {
        format!(", lower gain margin {g:.3}")
    });
    let _ = writeln!(
        out,
        "  {:<8} gain crossover {} rad/s, phase margin {}; gain margin {}{}",
        l.name,
        list(&l.gain_crossovers_radps, &|w| format!("{w:.3}")),
        list(&l.phase_margins_deg, &|p| format!("{p:.1}°")),
        gm,
        if l.lower_gain_margin.is_some() {
            lower.as_str()
        } else {
            ""
        },
    );
    let _ = writeln!(out, "           {}", l.description);
    if l.open_loop_unstable_poles > 0 {
        let _ = writeln!(
            out,
            "           its open loop has {} unstable pole(s): stable only with as many \
             counter-clockwise encirclements of −1, so read these margins as distances to the \
             crossings, not as a stable loop's room",
            l.open_loop_unstable_poles
        );
    }
}

/// The report as `dynasim linearize` prints it.
pub fn text(r: &Report) -> String {
    let l = &r.linear;
    let p = &l.point;
    let mut out = String::new();
    let changes = if r.changes.is_empty() {
        String::new()
    } else {
        format!(" with {}", r.changes.join(", "))
    };
    let _ = writeln!(out, "vehicle   {}{changes}", l.vehicle);
    let _ = writeln!(
        out,
        "trim      {:.3} m/s at {:.0} m: {:.1} rpm, pitch {:+.3}°, roll {:+.3}°, rudder {:+.3}°, \
         stern planes {:+.3}°, sway {:+.4} m/s, heave {:+.4} m/s",
        p.speed_mps,
        p.depth_m,
        p.rpm,
        p.pitch_rad.to_degrees(),
        p.roll_rad.to_degrees(),
        p.rudder_rad.to_degrees(),
        p.stern_plane_rad.to_degrees(),
        p.v_mps,
        p.w_mps,
    );
    let _ = writeln!(
        out,
        "modes     fins and screws held (open loop): {}",
        if l.stable() { "stable" } else { "UNSTABLE" }
    );
    let _ = writeln!(
        out,
        "  {:<28} {:>22} {:>12} {:>10} {:>9} {:>9}",
        "mode", "eigenvalue (1/s)", "time const", "period", "damping", "ωn rad/s"
    );
    for m in &l.modes {
        let eig = if m.im > 0.0 {
            format!("{:+.4} ± {:.4}j", m.re, m.im)
        } else {
            format!("{:+.4}", m.re)
        };
        let tc = match m.time_constant_s {
            Some(t) if t > 0.0 => format!("{t:.2} s"),
            Some(t) => format!("doubles {:.2} s", -t * std::f64::consts::LN_2),
            None => "—".into(),
        };
        let _ = writeln!(
            out,
            "  {:<28} {:>22} {:>12} {:>10} {:>9.3} {:>9.4}{}",
            m.name,
            eig,
            tc,
            opt(m.period_s, |t| format!("{t:.2} s")),
            m.damping_ratio,
            m.natural_frequency_radps,
            if m.stable || m.name.ends_with("(integrator)") {
                ""
            } else {
                "  UNSTABLE"
            }
        );
    }
    let s = &l.stability;
    let _ = writeln!(
        out,
        "stability directional: Y_v {:.4e} N·s/m, Y_r {:.4e} N·s, N_v {:.4e} N·s, N_r {:.4e} N·m·s; \
         C = Y_v·N_r − N_v·Y_r = {:.4e} ({})",
        s.y_v,
        s.y_r,
        s.n_v,
        s.n_r,
        s.directional_index,
        if s.directionally_stable {
            "straight-line stable"
        } else {
            "NOT straight-line stable: it turns away from a disturbance"
        }
    );
    let _ = writeln!(
        out,
        "          vertical: Z_w {:.4e} N·s/m, Z_q {:.4e} N·s, M_w {:.4e} N·s, M_q {:.4e} N·m·s, \
         M_θ {:.4e} N·m/rad; Z_w·M_q − M_w·Z_q = {:.4e} ({})",
        s.z_w,
        s.z_q,
        s.m_w,
        s.m_q,
        s.m_theta,
        s.vertical_index,
        if s.depth_stable {
            "stable in heave and pitch"
        } else {
            "NOT stable in heave and pitch at fixed planes"
        }
    );
    match &r.closed_loop {
        None => {
            let _ = writeln!(out, "autopilot none: the vehicle has no [autopilot] gains");
        }
        Some(cl) => {
            let worst = cl.eigenvalues.first().copied().unwrap_or((0.0, 0.0));
            let gains = if r.gain_changes.is_empty() {
                String::new()
            } else {
                format!(" with {}", r.gain_changes.join(", "))
            };
            let _ = writeln!(
                out,
                "autopilot holding heading, depth and speed{gains}: closed loop {} (slowest \
                 eigenvalue {:+.4}{})",
                if cl.stable { "stable" } else { "UNSTABLE" },
                worst.0,
                if worst.1 > 0.0 {
                    format!(" ± {:.4}j", worst.1)
                } else {
                    String::new()
                }
            );
            for lp in &cl.loops {
                loop_row(&mut out, lp);
            }
        }
    }
    let _ = writeln!(out, "A = ∂ẋ/∂x, x = [{}]", l.states.join(" "));
    for row in &l.a {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:>11.4e}")).collect();
        let _ = writeln!(out, "  {}", cells.join(" "));
    }
    let groups: Vec<usize> = (0..l.inputs.len())
        .filter(|&k| l.inputs[k].name.starts_with("group:"))
        .collect();
    let names: Vec<String> = groups
        .iter()
        .map(|&k| format!("{} ({})", l.inputs[k].name, l.inputs[k].unit))
        .collect();
    let _ = writeln!(
        out,
        "B = ∂ẋ/∂u, groups' columns: {} (every actuator's in --json)",
        names.join(", ")
    );
    for row in &l.b {
        let cells: Vec<String> = groups
            .iter()
            .map(|&k| format!("{:>11.4e}", row[k]))
            .collect();
        let _ = writeln!(out, "  {}", cells.join(" "));
    }
    out
}

/// Writes one Bode plot per loop into `dir` (`bode-LOOP.png`: magnitude above, phase below,
/// the crossovers marked) and returns their paths.
pub fn bode(dir: &Path, r: &Report) -> Result<Vec<PathBuf>> {
    let Some(cl) = &r.closed_loop else {
        bail!(
            "--bode: vehicle `{}` has no [autopilot] gains: no loops to plot",
            r.linear.vehicle
        );
    };
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut out = Vec::new();
    for l in &cl.loops {
        let x: Vec<f64> = l.frequency_radps.iter().map(|w| w.log10()).collect();
        let mag: Vec<(f64, f64)> = x
            .iter()
            .copied()
            .zip(l.magnitude_db.iter().copied())
            .collect();
        let ph: Vec<(f64, f64)> = x.iter().copied().zip(l.phase_deg.iter().copied()).collect();
        let (x0, x1) = (x[0], x[x.len() - 1]);
        let gc: Vec<(f64, f64)> = l
            .gain_crossovers_radps
            .iter()
            .map(|w| (w.log10(), 0.0))
            .collect();
        let pc_mag: Vec<(f64, f64)> = l
            .phase_crossovers_radps
            .iter()
            .zip(&l.gain_margins)
            .map(|(w, g)| (w.log10(), -20.0 * g.log10()))
            .collect();
        // The phase at a crossover, interpolated on log ω in the table.
        let phase_at = |w: f64| {
            let lw = w.log10();
            let k = x
                .iter()
                .position(|v| *v >= lw)
                .unwrap_or(x.len() - 1)
                .max(1);
            let f = ((lw - x[k - 1]) / (x[k] - x[k - 1])).clamp(0.0, 1.0);
            l.phase_deg[k - 1] + f * (l.phase_deg[k] - l.phase_deg[k - 1])
        };
        // A phase crossover lies on a −180° + n·360° line exactly.
        let pc_phase: Vec<(f64, f64)> = l
            .phase_crossovers_radps
            .iter()
            .map(|&w| {
                let level = -180.0 + 360.0 * ((phase_at(w) + 180.0) / 360.0).round();
                (w.log10(), level)
            })
            .collect();
        let gc_phase: Vec<(f64, f64)> = l
            .gain_crossovers_radps
            .iter()
            .map(|&w| (w.log10(), phase_at(w)))
            .collect();
        let decades: Vec<(f64, String)> = (x0.ceil() as i32..=x1.floor() as i32)
            .map(|d| (f64::from(d), format!("{}", 10f64.powi(d))))
            .collect();
        // The −180° lines the phase crosses.
        let (lo, hi) = ph
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.1), b.max(p.1))
            });
        let mut outlines = vec![];
        let mut level = -180.0 + 360.0 * ((lo + 180.0) / 360.0).floor();
        while level <= hi + 360.0 && outlines.len() < 8 {
            if level >= lo - 30.0 && level <= hi + 30.0 {
                outlines.push(vec![(x0, level), (x1, level)]);
            }
            level += 360.0;
        }
        let title_mag = format!(
            "{}: {} loop, |L(jω)| (PM {}, GM {})",
            r.linear.vehicle,
            l.name,
            opt(l.phase_margin_deg, |p| format!("{p:.1}°")),
            opt(l.gain_margin_db, |g| format!("{g:.1} dB")),
        );
        let magnitude = Plot {
            title: &title_mag,
            x_label: "ω (rad/s)",
            y_label: "|L| (dB)",
            series: vec![
                Series::new("|L|", mag, 0),
                Series::dots("gain crossover", gc, 2),
                Series::dots("gain margin at the phase crossover", pc_mag, 1),
            ],
            equal_aspect: false,
            outlines: vec![vec![(x0, 0.0), (x1, 0.0)]],
            x_ticks: decades.clone(),
        };
        let title_phase = format!("{}: {} loop, phase of L(jω)", r.linear.vehicle, l.name);
        let phase = Plot {
            title: &title_phase,
            x_label: "ω (rad/s)",
            y_label: "phase (deg)",
            series: vec![
                Series::new("phase", ph, 0),
                Series::dots("phase margin at the gain crossover", gc_phase, 2),
                Series::dots("phase crossover (−180°)", pc_phase, 1),
            ],
            equal_aspect: false,
            outlines,
            x_ticks: decades.clone(),
        };
        let path = dir.join(format!("bode-{}.png", l.name));
        crate::plot::draw_stack(&path, &[magnitude, phase], 900, 900)?;
        out.push(path);
    }
    Ok(out)
}

/// `dynasim linearize`: prints the report (text or JSON) and writes the Bode plots.
pub fn print(
    vehicle: &str,
    speed_mps: f64,
    depth_m: f64,
    set: &[String],
    gain: &[String],
    json: bool,
    bode_dir: Option<&Path>,
) -> Result<()> {
    let r = report(vehicle, speed_mps, depth_m, set, gain)?;
    let plots = match bode_dir {
        Some(d) => bode(d, &r)?,
        None => vec![],
    };
    if json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        print!("{}", text(&r));
        for p in plots {
            println!("bode      {}", p.display());
        }
    }
    Ok(())
}
