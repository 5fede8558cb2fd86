//! Plots with `plotters` (bitmap backend, text through ab_glyph with egui's bundled Ubuntu
//! font, so no system font is needed).

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::FontStyle;

mod scatter;

pub use scatter::{scatter_panels_png, scatter_png, Point, Rect, ScatterLayout};

const FONT: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is compiled in and valid; if registering failed, text would only be missing.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT);
    });
}

const SIZE: (u32, u32) = (1000, 640);

/// Draws a plot into memory, then writes it as a PNG (under a temporary name, renamed).
fn to_png(
    path: &Path,
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    to_png_sized(path, SIZE, draw)
}

fn to_png_sized(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let mut rgb = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw(&root)?;
        root.present()?;
    }
    let rgb = image::RgbImage::from_raw(size.0, size.1, rgb).expect("the buffer is the plot's size");
    super::save_png(path, &image::DynamicImage::ImageRgb8(rgb).to_rgba8())
}

/// A tick's text: the value itself on a log axis (two significant digits), the plain number
/// otherwise.
fn tick(log: bool, v: f64) -> String {
    let value = if log { 10f64.powf(v) } else { v };
    if value.abs() < 1e-12 {
        return "0".into();
    }
    let digits = (1 - value.abs().max(1e-12).log10().floor() as i32).max(0) as usize;
    format!("{value:.digits$}")
}

/// One curve of a line plot.
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub color: (u8, u8, u8),
    pub dashed: bool,
}

/// Grouped bars written as PNG: for each category (its name under the axis) one bar per series
/// side by side, each series' `points` as (category index, value), the value printed over its
/// bar. The axis reaches a third above the highest bar so that the legend, top left, covers none.
pub fn bars_png(path: &Path, title: &str, categories: &[&str], y_label: &str, series: &[Series]) -> anyhow::Result<()> {
    register_font();
    super::note_text(14);
    to_png(path, |root| {
        root.fill(&WHITE)?;
        let hi = series.iter().flat_map(|s| s.points.iter().map(|p| p.1)).fold(0.0f64, f64::max).max(1e-6);
        let n = categories.len() as f64;
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 22))
            .margin(20)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(-0.5..n - 0.5, 0.0..hi * 1.34)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(categories.len())
            .x_label_formatter(&|v| {
                let i = v.round();
                let name = categories.get(i as usize).filter(|_| (v - i).abs() < 1e-6 && i >= 0.0);
                name.map_or(String::new(), |c| c.to_string())
            })
            .y_desc(y_label)
            .label_style((FONT, 17))
            .axis_desc_style((FONT, 17))
            .draw()?;
        let width = 0.8 / series.len().max(1) as f64;
        for (k, s) in series.iter().enumerate() {
            let color = RGBColor(s.color.0, s.color.1, s.color.2);
            let left = |x: f64| x - 0.4 + k as f64 * width;
            chart
                .draw_series(s.points.iter().map(|&(x, y)| {
                    Rectangle::new([(left(x) + 0.01, 0.0), (left(x) + width - 0.01, y)], color.filled())
                }))?
                .label(s.label.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], color.filled()));
            // A bar of 0 (nothing measured there) is left unlabelled.
            chart.draw_series(s.points.iter().filter(|p| p.1 > 0.0).map(|&(x, y)| {
                Text::new(format!("{y:.2}"), (left(x), y + hi * 0.05), (FONT, 13).into_font().color(&BLACK))
            }))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font((FONT, 15))
            .draw()?;
        Ok(())
    })
}

/// A line plot with a legend, written as PNG.
pub fn lines_png(path: &Path, title: &str, x_label: &str, y_label: &str, series: &[Series]) -> anyhow::Result<()> {
    let points = || series.iter().flat_map(|s| s.points.iter());
    let (lo, hi) = points().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
    let (x0, x1) = points().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let pad = (hi - lo).max(1e-6) * 0.08;
    line_chart(path, title, (x_label, y_label), (x0..x1, (lo - pad)..(hi + pad)), series, |_| true, 14)
}

/// A log-log line plot with a legend (scaling laws: a slope of 1 is linear in x).
pub fn loglog_png(path: &Path, title: &str, x_label: &str, y_label: &str, series: &[Series]) -> anyhow::Result<()> {
    let positive = |p: &(f64, f64)| p.0 > 0.0 && p.1 > 0.0;
    let all = series.iter().flat_map(|s| s.points.iter()).filter(|p| positive(p));
    let (x0, x1, y0, y1) = all.fold((f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64), |(a, b, c, d), (x, y)| {
        (a.min(*x), b.max(*x), c.min(*y), d.max(*y))
    });
    let (x0, x1) = if x0.is_finite() { (x0 * 0.8, x1 * 1.25) } else { (1.0, 10.0) };
    let (y0, y1) = if y0.is_finite() { (y0 * 0.8, y1 * 1.25) } else { (1.0, 10.0) };
    let axes = ((x0..x1).log_scale(), (y0..y1).log_scale());
    line_chart(path, title, (x_label, y_label), axes, series, positive, 13)
}

/// At most this many series keep their legend inside the plot; more get a column
/// beside it (bench's shadow_size.png has a line per entry, ~35: inside, the legend covered
/// most of the lines and ran off the image).
const LEGEND_INSIDE: usize = 8;

/// The line plots' one body: the axes over `x_range`, `y_range` (linear or logarithmic), each
/// series' points that `keep` keeps as a line (dashed where the series says), and the legend
/// in `legend_font` points.
fn line_chart<X, Y>(
    path: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    (x_range, y_range): (X, Y),
    series: &[Series],
    keep: impl Fn(&(f64, f64)) -> bool + Copy,
    legend_font: u32,
) -> anyhow::Result<()>
where
    X: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
    Y: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
    X::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
    Y::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
{
    register_font();
    // The legend's, the smallest text drawn.
    super::note_text(legend_font);
    let beside = series.len() > LEGEND_INSIDE;
    // Beside the plot: a column wide enough for the longest label, in as many columns as the
    // plot's height needs.
    let rows_per_column = ((SIZE.1 - 80) / (legend_font + 6)).max(1) as usize;
    let columns = if beside { series.len().div_ceil(rows_per_column) as u32 } else { 0 };
    let longest = series.iter().map(|s| s.label.chars().count()).max().unwrap_or(0) as u32;
    let column_width = 40 + longest * legend_font * 11 / 20;
    let size = (SIZE.0 + columns * column_width, SIZE.1);
    to_png_sized(path, size, |root| {
        root.fill(&WHITE)?;
        let (plot, key) = root.split_horizontally(SIZE.0);
        let mut chart = ChartBuilder::on(&plot)
            .caption(title, (FONT, 22))
            .margin(20)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(x_range, y_range)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .draw()?;
        for s in series {
            let color = RGBColor(s.color.0, s.color.1, s.color.2);
            let style = color.stroke_width(2);
            let points = s.points.iter().copied().filter(keep);
            let drawn = if s.dashed {
                chart.draw_series(DashedLineSeries::new(points, 8, 6, style))?
            } else {
                chart.draw_series(LineSeries::new(points, style))?
            };
            drawn.label(s.label.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        if !beside {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, legend_font))
                .draw()?;
            return Ok(());
        }
        for (i, s) in series.iter().enumerate() {
            let x = (i / rows_per_column) as i32 * column_width as i32 + 8;
            let y = 60 + (i % rows_per_column) as i32 * (legend_font as i32 + 6);
            let color = RGBColor(s.color.0, s.color.1, s.color.2);
            let line = [(x, y + legend_font as i32 / 2), (x + 24, y + legend_font as i32 / 2)];
            if s.dashed {
                key.draw(&PathElement::new(vec![line[0], (x + 9, line[0].1)], color.stroke_width(2)))?;
                key.draw(&PathElement::new(vec![(x + 15, line[0].1), line[1]], color.stroke_width(2)))?;
            } else {
                key.draw(&PathElement::new(line.to_vec(), color.stroke_width(2)))?;
            }
            key.draw(&Text::new(s.label.clone(), (x + 30, y), (FONT, legend_font).into_font().color(&BLACK)))?;
        }
        Ok(())
    })
}

/// Panels side by side sharing their axes, a line plot with markers in each (the legend in
/// the first), written as PNG: both axes logarithmic, values below `(x_floor, y_floor)` drawn
/// at the floor (a zero has no logarithm), whose tick reads "≤ floor" so that a point there
/// reads as "at most", not as the floor's value.
pub fn panels_png(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    (x_floor, y_floor): (f64, f64),
    panels: &[(String, Vec<Series>)],
) -> anyhow::Result<()> {
    register_font();
    super::note_text(15);
    let all = || panels.iter().flat_map(|(_, s)| s.iter().flat_map(|s| s.points.iter()));
    let x1 = all().map(|p| p.0).fold(x_floor * 10.0, f64::max) * 1.5;
    let y1 = all().map(|p| p.1).fold(y_floor * 10.0, f64::max) * 1.5;
    let at_floor = |v: f64, floor: f64| (v / floor - 1.0).abs() < 1e-6;
    let label = |v: &f64, floor: f64| {
        let text = tick(false, *v);
        if at_floor(*v, floor) {
            format!("≤{text}")
        } else {
            text
        }
    };
    // Three panels fit the lecture page's column (1280 pixels) at their own size.
    let width = 420 * panels.len().max(1) as u32;
    to_png_sized(path, (width, 620), |root| {
        root.fill(&WHITE)?;
        let (head, body) = root.split_vertically(44);
        head.draw(&Text::new(title.to_string(), (16, 10), (FONT, 24).into_font().color(&BLACK)))?;
        for (i, (area, (name, series))) in body.split_evenly((1, panels.len().max(1))).iter().zip(panels).enumerate() {
            let mut chart = ChartBuilder::on(area)
                .caption(name, (FONT, 20))
                .margin(12)
                .x_label_area_size(48)
                .y_label_area_size(if i == 0 { 70 } else { 50 })
                .build_cartesian_2d((x_floor * 0.8..x1).log_scale(), (y_floor * 0.8..y1).log_scale())?;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(if i == 0 { y_label } else { "" })
                .x_label_formatter(&|v| label(v, x_floor))
                .y_label_formatter(&|v| label(v, y_floor))
                .label_style((FONT, 15))
                .axis_desc_style((FONT, 16))
                .draw()?;
            for s in series {
                let color = RGBColor(s.color.0, s.color.1, s.color.2);
                let points: Vec<(f64, f64)> = s.points.iter().map(|&(x, y)| (x.max(x_floor), y.max(y_floor))).collect();
                let drawn = chart.draw_series(LineSeries::new(points.iter().copied(), color.stroke_width(2)))?;
                if i == 0 {
                    drawn
                        .label(s.label.clone())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
                }
                chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
            }
            if i == 0 {
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperRight)
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font((FONT, 15))
                    .draw()?;
            }
        }
        Ok(())
    })
}
