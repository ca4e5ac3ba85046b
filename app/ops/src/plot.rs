//! Line plots to PNG (plotters on a bitmap, the font embedded from epaint's defaults).

use anyhow::{anyhow, Result};
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// One line on a plot.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Points in plot coordinates.
    pub points: Vec<(f64, f64)>,
    /// Colour index into [`PALETTE`].
    pub color: usize,
    /// Drawn as dots (a scatter) instead of a line.
    pub dots: bool,
    /// Drawn one pixel wide: a noisy measured trace, whose sharp turns a wide line's mitred
    /// joins would turn into spikes far past its points.
    pub thin: bool,
}

impl Series {
    /// A series.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, color: usize) -> Series {
        Series {
            label: label.into(),
            points,
            color,
            dots: false,
            thin: false,
        }
    }

    /// A line one pixel wide.
    pub fn thin(label: impl Into<String>, points: Vec<(f64, f64)>, color: usize) -> Series {
        Series {
            thin: true,
            ..Series::new(label, points, color)
        }
    }

    /// A scatter of dots.
    pub fn dots(label: impl Into<String>, points: Vec<(f64, f64)>, color: usize) -> Series {
        Series {
            dots: true,
            ..Series::new(label, points, color)
        }
    }
}

/// Colours readable on white, in order.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// A plot to draw.
#[derive(Debug, Clone)]
pub struct Plot<'a> {
    /// Title, top centre.
    pub title: &'a str,
    /// Horizontal axis label.
    pub x_label: &'a str,
    /// Vertical axis label.
    pub y_label: &'a str,
    /// Lines.
    pub series: Vec<Series>,
    /// Same scale on both axes (tracks).
    pub equal_aspect: bool,
    /// Extra dark-grey outlines (walls, reference paths, bounds) drawn under the series.
    pub outlines: Vec<Vec<(f64, f64)>>,
    /// A categorical horizontal axis: a label at each of these places instead of numbers
    /// (empty: a numeric axis).
    pub x_ticks: Vec<(f64, String)>,
}

fn register_font() {
    static FONT: Once = Once::new();
    FONT.call_once(|| {
        // Only fails for a malformed font; the embedded one is fine, and without it text is
        // simply not drawn.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

fn bounds(plot: &Plot) -> (f64, f64, f64, f64) {
    let all = plot
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .chain(plot.outlines.iter().flatten());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in all {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if !x0.is_finite() {
        return (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |a: f64, b: f64| {
        let span = (b - a).max(1e-9);
        (a - 0.05 * span, b + 0.05 * span)
    };
    let (x0, x1) = pad(x0, x1);
    let (y0, y1) = pad(y0, y1);
    (x0, x1, y0, y1)
}

/// Draws `plot` into a PNG of `width × height` pixels at `path`.
pub fn draw(path: &Path, plot: &Plot, width: u32, height: u32) -> Result<()> {
    register_font();
    let (mut x0, mut x1, mut y0, mut y1) = bounds(plot);
    if plot.equal_aspect {
        // Widen the narrower range so that one metre is as long on both axes.
        let plot_w = f64::from(width) - 100.0;
        let plot_h = f64::from(height) - 110.0;
        let per_px = ((x1 - x0) / plot_w).max((y1 - y0) / plot_h);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        x0 = cx - 0.5 * per_px * plot_w;
        x1 = cx + 0.5 * per_px * plot_w;
        y0 = cy - 0.5 * per_px * plot_h;
        y1 = cy + 0.5 * per_px * plot_h;
    }
    let mut rgb = vec![0u8; 3 * width as usize * height as usize];
    draw_into(&mut rgb, plot, (x0, x1, y0, y1), width, height)
        .map_err(|e| anyhow!("{}: drawing the plot: {e}", path.display()))?;
    image::RgbImage::from_raw(width, height, rgb)
        .ok_or_else(|| anyhow!("{}: the plot's buffer is short", path.display()))?
        .save(path)
        .map_err(|e| anyhow!("{}: writing the plot: {e}", path.display()))
}

/// Draws `plot` over the ranges `(x0, x1, y0, y1)` into an RGB buffer of `width × height`.
fn draw_into(
    rgb: &mut [u8],
    plot: &Plot,
    ranges: (f64, f64, f64, f64),
    width: u32,
    height: u32,
) -> Result<(), String> {
    let root = BitMapBackend::with_buffer(rgb, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    draw_on(&root, plot, ranges)?;
    root.present().map_err(|e| e.to_string())
}

/// Draws `plots` one above the other, each over its own ranges, into a PNG of
/// `width × height` pixels at `path` (a Bode plot: magnitude above, phase below).
pub fn draw_stack(path: &Path, plots: &[Plot], width: u32, height: u32) -> Result<()> {
    register_font();
    let mut rgb = vec![0u8; 3 * width as usize * height as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        let drawn = root.fill(&WHITE).map_err(|e| e.to_string()).and_then(|()| {
            for (area, plot) in root.split_evenly((plots.len().max(1), 1)).iter().zip(plots) {
                draw_on(area, plot, bounds(plot))?;
            }
            root.present().map_err(|e| e.to_string())
        });
        drawn.map_err(|e| anyhow!("{}: drawing the plot: {e}", path.display()))?;
    }
    image::RgbImage::from_raw(width, height, rgb)
        .ok_or_else(|| anyhow!("{}: the plot's buffer is short", path.display()))?
        .save(path)
        .map_err(|e| anyhow!("{}: writing the plot: {e}", path.display()))
}

/// Draws `plot` over the ranges `(x0, x1, y0, y1)` on `root`.
fn draw_on<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    plot: &Plot,
    (x0, x1, y0, y1): (f64, f64, f64, f64),
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let mut chart = ChartBuilder::on(root)
        .caption(plot.title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    let ticks = &plot.x_ticks;
    let categorical = |x: &f64| {
        ticks
            .iter()
            .find(|(at, _)| (at - x).abs() < 1e-6)
            .map_or(String::new(), |(_, l)| l.clone())
    };
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(plot.x_label)
        .y_desc(plot.y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .light_line_style(RGBColor(235, 235, 235));
    if !ticks.is_empty() {
        // Places 0, 1, … (the ticks' own): one label a place, no grid between.
        mesh.x_labels(((x1 - x0).round() as usize + 1).max(2))
            .x_label_formatter(&categorical)
            .disable_x_mesh();
    }
    mesh.draw().map_err(|e| err(&e))?;
    for o in &plot.outlines {
        chart
            .draw_series(LineSeries::new(
                o.iter().copied(),
                RGBColor(90, 90, 90).stroke_width(2),
            ))
            .map_err(|e| err(&e))?;
    }
    for s in plot.series.iter().filter(|s| s.dots) {
        let color = PALETTE[s.color % PALETTE.len()];
        chart
            .draw_series(
                s.points
                    .iter()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .map(|&p| Circle::new(p, 3, color.filled())),
            )
            .map_err(|e| err(&e))?
            .label(s.label.clone())
            .legend(move |(x, y)| Circle::new((x + 12, y), 4, color.filled()));
    }
    for s in plot.series.iter().filter(|s| !s.dots) {
        let color = PALETTE[s.color % PALETTE.len()];
        let width = if s.thin { 1 } else { 2 };
        chart
            .draw_series(LineSeries::new(
                s.points.iter().copied(),
                color.stroke_width(width),
            ))
            .map_err(|e| err(&e))?
            .label(s.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| err(&e))?;
    Ok(())
}
