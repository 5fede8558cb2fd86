//! Plots with `plotters` (bitmap backend, text through ab_glyph with egui's bundled Ubuntu
//! font, so no system font is needed).

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::FontStyle;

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
    let mut rgb = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, SIZE).into_drawing_area();
        draw(&root)?;
        root.present()?;
    }
    let rgb = image::RgbImage::from_raw(SIZE.0, SIZE.1, rgb).expect("the buffer is SIZE");
    super::save_png(path, &image::DynamicImage::ImageRgb8(rgb).to_rgba8())
}

/// One labelled point of a scatter plot.
pub struct Point {
    pub label: String,
    pub x: f64,
    pub y: f64,
}

/// A labelled scatter plot written as PNG: `points` with `x_label`/`y_label` axes, the
/// Pareto front (points no other point beats on both axes) joined by a line.
pub fn scatter_png(path: &Path, title: &str, x_label: &str, y_label: &str, points: &[Point]) -> anyhow::Result<()> {
    register_font();
    to_png(path, |root| {
        root.fill(&WHITE)?;
        let max_x = points.iter().map(|p| p.x).fold(1e-3, f64::max) * 1.15;
        let max_y = points.iter().map(|p| p.y).fold(1e-3, f64::max) * 1.2;
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 24))
            .margin(20)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..max_x, 0.0..max_y)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .draw()?;

        let mut front: Vec<&Point> = points
            .iter()
            .filter(|p| !points.iter().any(|q| q.x <= p.x && q.y <= p.y && (q.x < p.x || q.y < p.y)))
            .collect();
        front.sort_by(|a, b| a.x.total_cmp(&b.x));
        chart
            .draw_series(LineSeries::new(front.iter().map(|p| (p.x, p.y)), RGBColor(120, 160, 220).stroke_width(2)))?;
        chart.draw_series(points.iter().map(|p| {
            EmptyElement::at((p.x, p.y))
                + Circle::new((0, 0), 6, RGBColor(200, 60, 40).filled())
                + Text::new(p.label.clone(), (9, -7), (FONT, 15).into_font().color(&BLACK))
        }))?;
        Ok(())
    })
}

/// One curve of a line plot.
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub color: (u8, u8, u8),
    pub dashed: bool,
}

/// A line plot with a legend, written as PNG.
pub fn lines_png(path: &Path, title: &str, x_label: &str, y_label: &str, series: &[Series]) -> anyhow::Result<()> {
    register_font();
    to_png(path, |root| {
        root.fill(&WHITE)?;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
        for s in series {
            for &(x, y) in &s.points {
                lo = lo.min(y);
                hi = hi.max(y);
                x0 = x0.min(x);
                x1 = x1.max(x);
            }
        }
        let pad = (hi - lo).max(1e-6) * 0.08;
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 22))
            .margin(20)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, (lo - pad)..(hi + pad))?;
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
            if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(s.points.iter().copied(), 8, 6, style))?
                    .label(s.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
            } else {
                chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), style))?
                    .label(s.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 14))
            .draw()?;
        Ok(())
    })
}

/// A log-log line plot with a legend (scaling laws: a slope of 1 is linear in x).
pub fn loglog_png(path: &Path, title: &str, x_label: &str, y_label: &str, series: &[Series]) -> anyhow::Result<()> {
    register_font();
    to_png(path, |root| {
        root.fill(&WHITE)?;
        let all = series.iter().flat_map(|s| s.points.iter()).filter(|(x, y)| *x > 0.0 && *y > 0.0);
        let (x0, x1, y0, y1) = all.fold((f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64), |(a, b, c, d), (x, y)| {
            (a.min(*x), b.max(*x), c.min(*y), d.max(*y))
        });
        let (x0, x1) = if x0.is_finite() { (x0 * 0.8, x1 * 1.25) } else { (1.0, 10.0) };
        let (y0, y1) = if y0.is_finite() { (y0 * 0.8, y1 * 1.25) } else { (1.0, 10.0) };
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 22))
            .margin(20)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .draw()?;
        for s in series {
            let color = RGBColor(s.color.0, s.color.1, s.color.2);
            chart
                .draw_series(LineSeries::new(
                    s.points.iter().copied().filter(|(x, y)| *x > 0.0 && *y > 0.0),
                    color.stroke_width(2),
                ))?
                .label(s.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 13))
            .draw()?;
        Ok(())
    })
}
