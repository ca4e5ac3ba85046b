//! The sweep's PNG plots, in the style of the recovery paper's Figs. 6–9: errors along the
//! path, final errors by each factor with two or more values, the first run's pictures.

#[allow(unused_imports)]
use super::*;

/// A factor the study varies: file-name part, axis label, its value for a run, the values the
/// study gives it.
type Factor<'a> = (&'a str, &'a str, &'a dyn Fn(&RunRow) -> f64, Vec<f64>);

/// The plots: errors along the first run's path (Fig. 6) and final errors against each factor
/// the study varies (Figs. 7–9).
pub(super) fn plots(study: &Study, rows: &[RunRow], out: &Path, report: &Report) -> Result<()> {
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
            Err(e) => report.line(&format!("pictures  not drawn: {e:#}")),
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
                x_ticks: Vec::new(),
            };
            draw(&p, &plot, 900, 500)?;
            written.push(p);
        }
    }
    // Figs. 7–9: final errors against platform speed, radius and refresh, every arrived run a
    // dot (spread a little across its column so the dispersion shows): the study's values
    // evenly spaced (a straight path as ∞), the bounds drawn, the runs outside them in orange, the
    // runs that never arrived counted under the axis by failure.
    let factors: [Factor; 3] = [
        (
            "speed",
            "platform speed (kn)",
            &|r: &RunRow| r.platform_speed_kn,
            study.spec.platform_speed_kn.clone(),
        ),
        (
            "radius",
            "platform path radius (m)",
            &|r: &RunRow| r.radius_m,
            study.spec.radius_m.clone(),
        ),
        (
            "refresh",
            "USBL refresh interval (s)",
            &|r: &RunRow| r.refresh_s,
            study.spec.refresh_s.clone(),
        ),
    ];
    for (name, label, x, mut values) in factors {
        if values.len() < 2 {
            continue;
        }
        values.sort_by(f64::total_cmp);
        values.dedup();
        let place = |v: f64| values.iter().position(|&w| w == v).unwrap_or(0) as f64;
        let ticks: Vec<(f64, String)> = values
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                let l = if v.is_infinite() {
                    "∞ (straight)".to_string()
                } else {
                    format!("{v}")
                };
                (i as f64, l)
            })
            .collect();
        // Each run its own place across a narrow band, horizontal left of the value and
        // vertical right of it, so that the dispersion shows.
        let per_cell = f64::from(study.spec.runs_per_cell.max(2) - 1);
        let jitter =
            |r: &RunRow, k: f64| place(x(r)) + 0.12 * k + 0.1 * (f64::from(r.run) / per_cell - 0.5);
        let arrived = |ok: bool| -> Vec<&RunRow> {
            rows.iter()
                .filter(|r| r.arrival_time_s.is_finite() && r.success == ok)
                .collect()
        };
        let (inside, outside) = (arrived(true), arrived(false));
        let pts = |runs: &[&RunRow], k: usize, side: f64| -> Vec<(f64, f64)> {
            runs.iter()
                .map(|r| (jitter(r, side), r.errors[k]))
                .collect()
        };
        // The runs that failed before the recovery point's plane, by failure.
        let mut lost: std::collections::BTreeMap<String, usize> = Default::default();
        for r in rows.iter().filter(|r| !r.arrival_time_s.is_finite()) {
            let kind = r.failure.split(':').next().unwrap_or("").to_string();
            *lost.entry(kind).or_default() += 1;
        }
        let lost_text = match lost.is_empty() {
            true => String::new(),
            false => format!(
                "; not arrived: {}",
                lost.iter()
                    .map(|(k, n)| format!("{n} {k}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        };
        let x_label = format!("{label}{lost_text}");
        let span = (-0.5, values.len() as f64 - 0.5);
        for (what, y_label, a, b, la, lb, bound) in [
            (
                "position",
                "final error (m; + starboard, + deep)",
                1,
                2,
                "horizontal",
                "vertical",
                0.4,
            ),
            (
                "bearing",
                "final error (deg; + to starboard, + nose up)",
                3,
                4,
                "yaw",
                "pitch",
                10.0,
            ),
        ] {
            let p = out.join(format!("final-{what}-errors-by-{name}.png"));
            let title = format!(
                "Final {what} errors against {} (bounds ±{bound})",
                label.split(" (").next().unwrap_or(label)
            );
            let mut missed = pts(&outside, a, -1.0);
            missed.extend(pts(&outside, b, 1.0));
            let mut series = vec![
                Series::dots(la, pts(&inside, a, -1.0), 0),
                Series::dots(lb, pts(&inside, b, 1.0), 1),
            ];
            if !missed.is_empty() {
                series.push(Series::dots("outside the bounds", missed, 3));
            }
            draw(
                &p,
                &Plot {
                    title: &title,
                    x_label: &x_label,
                    y_label,
                    series,
                    equal_aspect: false,
                    outlines: vec![
                        vec![(span.0, bound), (span.1, bound)],
                        vec![(span.0, -bound), (span.1, -bound)],
                    ],
                    x_ticks: ticks.clone(),
                },
                900,
                500,
            )?;
            written.push(p);
        }
    }
    report.line(&format!(
        "plots     {}",
        written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    ));
    Ok(())
}
