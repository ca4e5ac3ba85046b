//! `cells.csv`: a summary per cell (count, successes, each metric's mean, deviation and worst),
//! and the plots after it.

#[allow(unused_imports)]
use super::*;

/// The metrics summarised per cell, with their `runs.csv` column.
pub(super) const METRICS: [&str; 5] = [
    "position_error_m",
    "position_error_h_m",
    "position_error_v_m",
    "bearing_error_yaw_deg",
    "bearing_error_pitch_deg",
];

/// `cells.csv`, the plots and the summary lines, from the rows in order.
pub(super) fn finish(study: &Study, rows: &[RunRow], out: &Path, report: &Report) -> Result<()> {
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
    report.line(&format!(
        "results   {} of {} runs within ±0.4 m and ±10° at the recovery point; {} written",
        ok,
        rows.len(),
        out.join("cells.csv").display()
    ));
    plots(study, rows, out, report)?;
    Ok(())
}

/// Mean, standard deviation and worst (largest magnitude, signed) of `v`; NaN for none.
pub(super) fn stats(v: &[f64]) -> (f64, f64, f64) {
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
