//! The scatter plots: compare's pareto.png, a panel per light, each technique a numbered
//! marker in its family's colour, its number placed clear of every other number and marker.

use std::path::Path;

use plotters::prelude::*;

use super::{register_font, tick, to_png_sized, FONT};

/// One labelled point of a scatter plot.
pub struct Point {
    pub label: String,
    pub x: f64,
    pub y: f64,
    /// Where the point moved from (compare --tune: the defaults' point, the tuned one being
    /// the point itself), drawn as a hollow marker joined to it by a line.
    pub from: Option<(f64, f64)>,
    /// What colours the marker: the technique's family (the name before `:`), so that a
    /// family's entries read as one colour; named in the key.
    pub family: String,
}

/// Distinct colours for up to twelve families (after ColorBrewer's "Paired", darker ones
/// first); more families reuse them in order.
const FAMILY_COLORS: [RGBColor; 12] = [
    RGBColor(31, 120, 180),
    RGBColor(227, 26, 28),
    RGBColor(51, 160, 44),
    RGBColor(255, 127, 0),
    RGBColor(106, 61, 154),
    RGBColor(177, 89, 40),
    RGBColor(166, 206, 227),
    RGBColor(251, 154, 153),
    RGBColor(178, 223, 138),
    RGBColor(253, 191, 111),
    RGBColor(202, 178, 214),
    RGBColor(90, 90, 90),
];

/// A rectangle in the picture's pixels: left, top, right, bottom (right and bottom excluded).
pub type Rect = [i32; 4];

fn overlaps(a: &Rect, b: &Rect) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// Where a scatter plot put its number labels, for the test that they are readable.
pub struct ScatterLayout {
    /// The plotting area (inside the axes).
    pub plot: Rect,
    /// Each point's number label, in `points`' order.
    pub labels: Vec<Rect>,
    /// Each point's marker.
    pub markers: Vec<Rect>,
    /// The hollow markers of the points that moved (`Point::from`), in their order.
    pub hollow: Vec<Rect>,
}

/// The picture's size: the plot on the left, the key of numbered names on the right.
const SCATTER_SIZE: (u32, u32) = (1400, 860);
const SCATTER_PLOT_WIDTH: u32 = 1000;
const MARKER_RADIUS: i32 = 6;

/// An axis over `values`: logarithmic when they span more than a decade (and are positive),
/// as (log, low, high) in the axis' own units (log10 of the value when logarithmic).
fn axis(values: impl Iterator<Item = f64> + Clone) -> (bool, f64, f64) {
    let lo = values.clone().fold(f64::INFINITY, f64::min);
    let hi = values.fold(0.0f64, f64::max).max(1e-3);
    if lo > 0.0 && hi / lo > 10.0 {
        let (a, b) = (lo.log10(), hi.log10());
        let pad = (b - a) * 0.06;
        (true, a - pad, b + pad)
    } else {
        (false, 0.0, hi * 1.12)
    }
}

/// A labelled scatter plot written as PNG, one panel: see [`scatter_panels_png`].
pub fn scatter_png(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[Point],
) -> anyhow::Result<ScatterLayout> {
    let mut layouts = scatter_panels_png(path, x_label, y_label, &[(title.to_string(), points)])?;
    Ok(layouts.remove(0))
}

/// Labelled scatter plots written as one PNG, one panel under another, each with its own
/// axes and key: `x_label`/`y_label` axes (each logarithmic where its values span more than a
/// decade), each point a numbered marker in its family's colour (the same in every panel)
/// whose name is in the key beside the plot, and the Pareto front (points no other point of
/// the panel beats on both axes) joined by a line and named in the legend. A number is placed
/// where it overlaps no other number, no marker and not the plot's edge, with a leader line
/// when it had to move away from its point. Returns where each panel's labels went.
pub fn scatter_panels_png(
    path: &Path,
    x_label: &str,
    y_label: &str,
    panels: &[(String, &[Point])],
) -> anyhow::Result<Vec<ScatterLayout>> {
    register_font();
    let mut families: Vec<&str> = Vec::new();
    for p in panels.iter().flat_map(|(_, points)| points.iter()) {
        if !families.contains(&p.family.as_str()) {
            families.push(&p.family);
        }
    }
    let color = |p: &Point| FAMILY_COLORS[families.iter().position(|f| *f == p.family).unwrap_or(0) % 12];
    let mut layouts = Vec::new();
    let size = (SCATTER_SIZE.0, SCATTER_SIZE.1 * panels.len().max(1) as u32);
    to_png_sized(path, size, |root| {
        root.fill(&WHITE)?;
        for (area, (title, points)) in root.split_evenly((panels.len().max(1), 1)).iter().zip(panels) {
            layouts.push(scatter_panel(area, title, x_label, y_label, points, &color)?);
        }
        Ok(())
    })?;
    Ok(layouts)
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn scatter_panel(
    root: &Area,
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[Point],
    color: &dyn Fn(&Point) -> RGBColor,
) -> anyhow::Result<ScatterLayout> {
    let mut layout = ScatterLayout { plot: [0; 4], labels: Vec::new(), markers: Vec::new(), hollow: Vec::new() };
    let (plot_area, key_area) = root.split_horizontally(SCATTER_PLOT_WIDTH);
    // The layout is in the picture's pixels; plot_area draws in its own, offset by its base.
    let (bx, by) = plot_area.get_base_pixel();
    let all = points.iter().flat_map(|p| std::iter::once((p.x, p.y)).chain(p.from));
    let (x_log, x0, x1) = axis(all.clone().map(|(x, _)| x));
    let (y_log, y0, y1) = axis(all.map(|(_, y)| y));
    let at_xy = |(x, y): (f64, f64)| (if x_log { x.log10() } else { x }, if y_log { y.max(1e-12).log10() } else { y });
    let at = |p: &Point| at_xy((p.x, p.y));
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(title, (FONT, 26))
        .margin(20)
        .x_label_area_size(56)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let scale = |log: bool| if log { " (log scale)" } else { "" };
    chart
        .configure_mesh()
        .x_desc(format!("{x_label}{}", scale(x_log)))
        .y_desc(format!("{y_label}{}", scale(y_log)))
        .x_label_formatter(&|v| tick(x_log, *v))
        .y_label_formatter(&|v| tick(y_log, *v))
        .label_style((FONT, 17))
        .axis_desc_style((FONT, 19))
        .draw()?;
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    layout.plot = [xr.start, yr.start, xr.end, yr.end];

    let on_front = |p: &Point| !points.iter().any(|q| q.x <= p.x && q.y <= p.y && (q.x < p.x || q.y < p.y));
    let mut front: Vec<&Point> = points.iter().filter(|p| on_front(p)).collect();
    front.sort_by(|a, b| a.x.total_cmp(&b.x));
    let front_color = RGBColor(40, 40, 40);
    chart.draw_series(LineSeries::new(front.iter().map(|p| at(p)), front_color.stroke_width(3)))?;
    let moved: Vec<(&Point, (f64, f64))> = points.iter().filter_map(|p| p.from.map(|f| (p, f))).collect();
    let moved_color = RGBColor(120, 120, 120);
    for &(p, from) in &moved {
        chart.draw_series(LineSeries::new([at_xy(from), at(p)], moved_color.stroke_width(2)))?;
    }
    chart.draw_series(
        moved.iter().map(|&(_, f)| Circle::new(at_xy(f), MARKER_RADIUS - 1, moved_color.stroke_width(2))),
    )?;
    chart.draw_series(points.iter().map(|p| Circle::new(at(p), MARKER_RADIUS, color(p).filled())))?;

    // Each point's pixel, then its number placed clear of every number, marker and edge.
    let pixel: Vec<(i32, i32)> = points.iter().map(|p| chart.backend_coord(&at(p))).collect();
    let box_at =
        |(x, y): (i32, i32)| [x - MARKER_RADIUS, y - MARKER_RADIUS, x + MARKER_RADIUS + 1, y + MARKER_RADIUS + 1];
    layout.markers = pixel.iter().map(|&p| box_at(p)).collect();
    // The hollow markers a label must not hide either.
    layout.hollow = moved.iter().map(|&(_, f)| box_at(chart.backend_coord(&at_xy(f)))).collect();
    let font = (FONT, 17).into_font();
    let inside = [layout.plot[0] + 2, layout.plot[1] + 2, layout.plot[2] - 2, layout.plot[3] - 2];
    for (i, &(px, py)) in pixel.iter().enumerate() {
        let text = format!("{}", i + 1);
        let (w, h) = plot_area.estimate_text_size(&text, &font.clone().color(&BLACK))?;
        let (w, h) = (w as i32 + 4, h as i32 + 2);
        let free = |r: &Rect| {
            r[0] >= inside[0]
                && r[1] >= inside[1]
                && r[2] <= inside[2]
                && r[3] <= inside[3]
                && !layout.labels.iter().any(|l| overlaps(l, r))
                && !layout.markers.iter().chain(&layout.hollow).any(|m| overlaps(m, r))
        };
        // Candidates on rings of growing radius around the point, eight directions each.
        let candidate = (0..40).flat_map(|ring| {
            let radius = 10.0 + 9.0 * ring as f64;
            (0..8).map(move |k| {
                let a = std::f64::consts::FRAC_PI_4 * k as f64 - std::f64::consts::FRAC_PI_4;
                let (cx, cy) = (px as f64 + radius * a.cos(), py as f64 - radius * a.sin());
                let r: Rect = [cx as i32 - w / 2, cy as i32 - h / 2, cx as i32 - w / 2 + w, cy as i32 - h / 2 + h];
                (radius, r)
            })
        });
        let (radius, rect) = candidate
            .into_iter()
            .find(|(_, r)| free(r))
            .ok_or_else(|| anyhow::anyhow!("no free place for label {} of {}", i + 1, points.len()))?;
        if radius > 20.0 {
            let centre = ((rect[0] + rect[2]) / 2 - bx, (rect[1] + rect[3]) / 2 - by);
            let from = (px - bx, py - by);
            plot_area.draw(&PathElement::new(vec![from, centre], RGBColor(150, 150, 150).stroke_width(1)))?;
        }
        let corners = [(rect[0] - bx, rect[1] - by), (rect[2] - bx, rect[3] - by)];
        plot_area.draw(&Rectangle::new(corners, WHITE.mix(0.9).filled()))?;
        plot_area.draw(&Text::new(text, (corners[0].0 + 2, corners[0].1 + 1), font.clone().color(&BLACK)))?;
        layout.labels.push(rect);
    }
    scatter_key(&key_area, points, x_label, y_label, !moved.is_empty(), &on_front, color)?;
    Ok(layout)
}

/// The key beside a scatter panel, so that it hides no point: the legend, the families'
/// colours, then each number's name and its two values.
fn scatter_key(
    key_area: &Area,
    points: &[Point],
    x_label: &str,
    y_label: &str,
    moved: bool,
    on_front: &dyn Fn(&Point) -> bool,
    color: &dyn Fn(&Point) -> RGBColor,
) -> anyhow::Result<()> {
    let black = |size: i32| (FONT, size).into_font().color(&BLACK);
    let moved_color = RGBColor(120, 120, 120);
    key_area.draw(&Text::new("a technique, numbered as in the key and", (10, 14), black(17)))?;
    key_area.draw(&Text::new("coloured by its family:", (10, 34), black(17)))?;
    let mut shown: Vec<&Point> = Vec::new();
    for p in points {
        if !shown.iter().any(|q| q.family == p.family) {
            shown.push(p);
        }
    }
    let mut top = 58;
    for (k, p) in shown.iter().enumerate() {
        let (x, y) = (10 + (k % 2) as i32 * 195, top + (k / 2) as i32 * 20);
        key_area.draw(&Circle::new((x + 6, y + 8), MARKER_RADIUS - 1, color(p).filled()))?;
        key_area.draw(&Text::new(p.family.clone(), (x + 16, y), black(14)))?;
    }
    top += shown.len().div_ceil(2) as i32 * 20 + 8;
    key_area.draw(&PathElement::new(vec![(10, top + 10), (34, top + 10)], RGBColor(40, 40, 40).stroke_width(3)))?;
    key_area.draw(&Text::new("Pareto front (*): none is both faster", (40, top), black(17)))?;
    key_area.draw(&Text::new("and less wrong", (40, top + 20), black(17)))?;
    top += 46;
    if moved {
        key_area.draw(&Circle::new((22, top + 2), MARKER_RADIUS - 1, moved_color.stroke_width(2)))?;
        key_area.draw(&Text::new("at its defaults; a line leads to its", (40, top - 8), black(17)))?;
        key_area.draw(&Text::new("tuned point (in the key: tuned from defaults)", (40, top + 12), black(17)))?;
        top += 48;
    }
    key_area.draw(&Text::new(format!("the values: {x_label},"), (10, top), black(14)))?;
    key_area.draw(&Text::new(y_label.to_string(), (10, top + 18), black(14)))?;
    let top = top + 46;
    let line = ((SCATTER_SIZE.1 as i32 - top - 10) / points.len().max(1) as i32).clamp(12, 24);
    crate::report::note_text(((line - 4).max(11) as u32).min(14));
    for (i, p) in points.iter().enumerate() {
        let mark = if on_front(p) { "*" } else { " " };
        let from = p.from.map_or(String::new(), |(x, y)| format!("  from {}, {}", tick(false, x), tick(false, y)));
        let text = format!("{:>2}{mark} {}  {}, {}{from}", i + 1, p.label, tick(false, p.x), tick(false, p.y));
        let y = top + i as i32 * line;
        key_area.draw(&Circle::new((14, y + (line - 4) / 2), 4, color(p).filled()))?;
        key_area.draw(&Text::new(text, (22, y), black((line - 4).max(11))))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{overlaps, scatter_panels_png, scatter_png, Point, SCATTER_SIZE};

    /// The numbers of a crowded scatter plot (31 techniques, most of them in one cluster, as
    /// compare's default stage gives) overlap no other number, no marker and not the plot's
    /// edge; the axes go logarithmic where the values span more than a decade.
    #[test]
    fn scatter_labels_never_overlap_each_other_the_markers_or_the_edge() {
        let mut lcg = crate::scene::Lcg32(5);
        let mut rand = || lcg.uniform() as f64;
        let mut points: Vec<Point> = (0..24)
            .map(|i| Point {
                label: format!("cluster:{i}"),
                x: 50.0 + 150.0 * rand(),
                y: 0.03 + 0.09 * rand(),
                from: None,
                family: "cluster".into(),
            })
            .collect();
        // Every third one tuned (compare --tune): it moved here from its defaults' point.
        for p in points.iter_mut().step_by(3) {
            p.from = Some((p.x * 1.1, p.y * 1.8));
        }
        points.extend((0..7).map(|i| Point {
            label: format!("spread:{i}"),
            x: 12.0 + 250.0 * rand(),
            y: 0.02 + 0.4 * rand(),
            from: None,
            family: format!("spread{}", i % 3),
        }));
        // Two points on top of each other: their numbers must still both be readable.
        points.push(Point { label: "twin".into(), x: points[0].x, y: points[0].y, from: None, family: "twin".into() });
        let path = std::env::temp_dir().join(format!("shadowlab-scatter-{}.png", std::process::id()));
        let layout = scatter_png(&path, "t", "x", "y", &points).unwrap();
        let _ = std::fs::remove_file(&path);
        assert_eq!(layout.labels.len(), points.len());
        assert_eq!(layout.hollow.len(), 8, "the moved points' defaults");
        let plot = layout.plot;
        for (i, l) in layout.labels.iter().enumerate() {
            assert!(
                l[0] >= plot[0] && l[1] >= plot[1] && l[2] <= plot[2] && l[3] <= plot[3],
                "label {} leaves the plot",
                i + 1
            );
            for (j, m) in layout.labels.iter().enumerate().filter(|(j, _)| *j != i) {
                assert!(!overlaps(l, m), "labels {} and {} overlap", i + 1, j + 1);
            }
            for (j, m) in layout.markers.iter().enumerate() {
                assert!(!overlaps(l, m), "label {} covers marker {}", i + 1, j + 1);
            }
            for (j, m) in layout.hollow.iter().enumerate() {
                assert!(!overlaps(l, m), "label {} covers the defaults' marker of moved point {}", i + 1, j + 1);
            }
        }
    }

    /// In a panel under another, each number is drawn where its layout says (dark text inside
    /// its box), and the panel's plot lies in its own half of the picture.
    #[test]
    fn a_lower_panel_draws_its_numbers_where_its_layout_says() {
        let point = |i: u32, family: &str| Point {
            label: format!("{family}:{i}"),
            x: 10.0 + 7.0 * i as f64,
            y: 0.05 + 0.01 * (i % 4) as f64,
            from: None,
            family: family.into(),
        };
        let first: Vec<Point> = (0..6).map(|i| point(i, "pcf")).collect();
        let second: Vec<Point> = (0..9).map(|i| point(i, if i % 2 == 0 { "vsm" } else { "pcf" })).collect();
        let path = std::env::temp_dir().join(format!("shadowlab-panels-{}.png", std::process::id()));
        let layouts = scatter_panels_png(&path, "x", "y", &[("a".into(), &first), ("b".into(), &second)]).unwrap();
        let image = image::open(&path).unwrap().to_rgb8();
        let _ = std::fs::remove_file(&path);
        assert_eq!(image.height(), 2 * SCATTER_SIZE.1);
        assert!(layouts[1].plot[1] >= SCATTER_SIZE.1 as i32, "the second plot is not in the lower half");
        for (k, layout) in layouts.iter().enumerate() {
            for (i, r) in layout.labels.iter().enumerate() {
                let dark = (r[1]..r[3])
                    .any(|y| (r[0]..r[2]).any(|x| image.get_pixel(x as u32, y as u32).0.iter().all(|&c| c < 80)));
                assert!(dark, "panel {k}: number {} is not drawn in its box {r:?}", i + 1);
            }
        }
    }
}
