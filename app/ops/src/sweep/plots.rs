//! The sweep's PNG plots, in the style of the recovery paper's Figs. 6–9: errors along the
//! path, final errors by each factor with two or more values, the first run's pictures.

#[allow(unused_imports)]
use super::*;

/// The plots: errors along the first run's path (Fig. 6) and final errors against each factor
/// the study varies (Figs. 7–9).
pub(super) fn plots(study: &Study, rows: &[RunRow], out: &Path) -> Result<()> {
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
