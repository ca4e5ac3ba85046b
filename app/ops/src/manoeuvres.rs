//! `dynasim manoeuvres`: a vehicle's standard manoeuvre figures (ITTC), optionally after
//! coefficient changes, as text or one JSON object, so a coefficient sweep can be scripted.

use anyhow::{anyhow, bail, Context, Result};
use dynasim_sim::catalog;
use dynasim_sim::environment::Water;
use dynasim_sim::manoeuvres::{standard_figures_for, FigureRequest, StandardFigures};
use dynasim_sim::tuning::Tuning;
use dynasim_sim::vehicle::groups;
use std::path::Path;

/// The vehicle `vehicle` (a name or a file) as a tuning base.
pub(crate) fn tuning(vehicle: &str) -> Result<Tuning> {
    let water = Water::default();
    let as_file = Path::new(vehicle);
    if vehicle.ends_with(".toml") || as_file.is_file() {
        return Ok(Tuning::read(as_file, water)?);
    }
    let (_, source) = catalog::resolve(Path::new("."), vehicle, water)?;
    match catalog::builtin_text(vehicle) {
        Some(text) if source == "built-in" => Ok(Tuning::from_text(
            Path::new(&format!("{vehicle}.toml")),
            text,
            water,
        )?),
        _ => Ok(Tuning::read(Path::new(&source), water)?),
    }
}

/// `KEY=VALUE`, the key as the vehicle file names it; a polynomial term may be written
/// without its quotes (`hydro.N.u*r`).
pub(crate) fn apply(t: &mut Tuning, assignment: &str) -> Result<()> {
    let (key, value) = assignment
        .rsplit_once('=')
        .ok_or_else(|| anyhow!("--set `{assignment}`: expected TABLE.COEF=VALUE"))?;
    let value: f64 = value
        .trim()
        .parse()
        .map_err(|_| anyhow!("--set `{assignment}`: `{value}` is not a number"))?;
    let key = key.trim();
    let quoted = match key.rsplit_once('.') {
        Some((table, term)) if !term.starts_with('"') && term.contains('*') => {
            format!("{table}.\"{term}\"")
        }
        _ => key.to_string(),
    };
    let key = if t.get(key).is_some() { key } else { &quoted };
    t.set(key, value)
        .map(|_| ())
        .with_context(|| format!("--set `{assignment}`"))
}

/// The main screws' speed the figures are at when none is given (rpm), or the screws' limit if
/// lower: the speed of the published NPS AUV and REMUS 100 manoeuvres.
pub const DEFAULT_RPM: f64 = 1500.0;

/// Lists `vehicle`'s coefficient keys, table by table, with unit and value.
pub fn keys(vehicle: &str) -> Result<()> {
    use std::fmt::Write as _;
    use std::io::Write as _;
    let t = tuning(vehicle)?;
    let mut out = String::new();
    let mut last = None;
    for c in t.coefficients() {
        if last != Some(c.table) {
            let _ = writeln!(out, "{}", c.table.label());
            last = Some(c.table);
        }
        let _ = writeln!(out, "  {:<44} {:>14}  {}", c.key, c.base, c.unit);
    }
    match std::io::stdout().lock().write_all(out.as_bytes()) {
        // A reader that stopped early (`| head`) is not an error.
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

/// The figures of `vehicle` at `rudder_deg` and `rpm` (default [`DEFAULT_RPM`], or the screws'
/// limit if lower) after the `set` changes (`TABLE.COEF=VALUE`), and the vehicle's name; with
/// `hold_depth` the depth autopilot holds the turning circle's depth.
pub fn figures(
    vehicle: &str,
    rudder_deg: f64,
    rpm: Option<f64>,
    set: &[String],
    hold_depth: bool,
) -> Result<(String, StandardFigures)> {
    if !(rudder_deg.is_finite() && rudder_deg > 0.0) {
        bail!("--rudder-deg: expected an angle above 0, got {rudder_deg}");
    }
    let mut t = tuning(vehicle)?;
    for s in set {
        apply(&mut t, s)?;
    }
    let model = t.model();
    let rpm = match rpm {
        Some(r) if r.is_finite() && r > 0.0 => r,
        Some(r) => bail!("--rpm: expected a speed above 0, got {r}"),
        None => model
            .group(groups::MAIN)
            .and_then(|g| g.first())
            .map(|&i| model.actuators[i].limit.min(DEFAULT_RPM))
            .ok_or_else(|| anyhow!("vehicle `{}` has no main screws", model.spec.name))?,
    };
    let request = FigureRequest {
        hold_depth,
        ..FigureRequest::new(rudder_deg, rpm)
    };
    let f = standard_figures_for(model, &request).map_err(|e| anyhow!("{vehicle}: {e}"))?;
    Ok((model.spec.name.clone(), f))
}

/// Prints the figures of `vehicle` at `rudder_deg` and `rpm` after the `set` changes.
pub fn print(
    vehicle: &str,
    rudder_deg: f64,
    rpm: Option<f64>,
    set: &[String],
    hold_depth: bool,
    json: bool,
) -> Result<()> {
    let (name, f) = figures(vehicle, rudder_deg, rpm, set, hold_depth)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&f)?);
    } else {
        print!("{}", text(&name, set, &f));
    }
    Ok(())
}

/// The figures as `dynasim manoeuvres` prints them.
pub fn text(name: &str, set: &[String], f: &StandardFigures) -> String {
    let m = |v: Option<f64>| v.map_or("not reached".to_string(), |x| format!("{x:.2} m"));
    let tc = &f.turning_circle;
    let changes = if set.is_empty() {
        String::new()
    } else {
        format!(" with {}", set.join(", "))
    };
    let overshoots: Vec<String> = f
        .zigzag
        .overshoots_deg
        .iter()
        .map(|o| format!("{o:.2}°"))
        .collect();
    let vertical = if tc.level() {
        format!(
            "level: depth {:+.2} m after {:.0} s",
            tc.depth_change_m, tc.duration_s
        )
    } else {
        format!(
            "NOT LEVEL: {} {:.1} m in {:.0} s ({:+.3} m/s at the end, pitch {:.1}°){}",
            if tc.depth_change_m > 0.0 {
                "sank"
            } else {
                "rose"
            },
            tc.depth_change_m.abs(),
            tc.duration_s,
            tc.depth_rate_mps,
            tc.pitch_deg,
            if tc.depth_held {
                ""
            } else {
                "; --hold-depth holds it with the depth autopilot"
            }
        )
    };
    let planes = if tc.depth_held {
        "depth held by the autopilot"
    } else {
        "planes at trim"
    };
    format!(
        "vehicle   {name}{changes}\n\
         turning   {:.1}° rudder at {:.0} rpm ({planes}): advance {}, transfer {}, tactical diameter {}, steady diameter {} at {}; roll {:.1}°; {vertical}\n\
         zig-zag   {:.1}°/20° at {:.0} rpm: overshoots {}\n\
         dive      {:.1}° stern planes at {:.0} rpm: {:.2} m deeper, pitch {:.2}° after 60 s\n",
        tc.rudder_deg,
        tc.rpm,
        m(tc.advance_m),
        m(tc.transfer_m),
        m(tc.tactical_diameter_m),
        m(tc.steady_diameter_m),
        tc.steady_speed_mps.map_or("—".into(), |v| format!("{v:.3} m/s")),
        tc.roll_deg,
        f.zigzag.rudder_deg,
        f.zigzag.rpm,
        if overshoots.is_empty() { "none".into() } else { overshoots.join(", ") },
        f.dive.stern_plane_deg,
        f.dive.rpm,
        f.dive.depth_at_60s_m,
        f.dive.pitch_at_60s_deg,
    )
}
