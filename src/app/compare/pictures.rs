//! compare's pictures: `grid.png` and `soft_grid.png`. Every tile shows its own error beside
//! the region where the techniques disagree most, magnified: in grid.png false shadow red and
//! missing shadow blue, in soft_grid.png the signed difference to the soft truth on a diverging
//! scale with its key. grid.png's tiles are grouped by family under a header row, under the
//! summary report.md opens with.

use image::RgbaImage;

use crate::reference::LightModel;
use crate::report::{
    diverging_key, gray_image, grid, header_band, heat_color, heaviest_window, signed_difference_image, stack,
    view_with_inset, ErrorOverlay, Tile,
};
use crate::techniques::{LightKind, REGISTRY};

use super::{light_kinds, megabytes, soft_rows, Measured, Row};

/// The size of a tile's two panels: the view at most 640 pixels wide.
fn panel_size(w: u32, h: u32) -> (u32, u32) {
    if w > 640 {
        (640, (640 * h / w).max(1))
    } else {
        (w, h)
    }
}

/// A group of frames of one view scored against one truth.
struct Scored<'a> {
    truth: &'a [f32],
    mask: &'a [bool],
    /// 0.5: a shadow on the wrong side of 0.5; AO: darker or lighter by more than this.
    threshold: f32,
    frames: Vec<(&'a Row, &'a Measured)>,
    /// Where the frames disagree most: [x, y, cw, ch] in the view's pixels.
    region: [u32; 4],
    /// Per pixel, the largest difference between two frames' shadow factors.
    spread: Vec<f32>,
}

impl<'a> Scored<'a> {
    /// The frames with their truth; the region is the window a quarter of the panel's size
    /// (so it shows 4× magnified) where the spread sums highest, on receivers only.
    fn new(
        truth: &'a [f32],
        mask: &'a [bool],
        threshold: f32,
        frames: Vec<(&'a Row, &'a Measured)>,
        w: u32,
        h: u32,
    ) -> Self {
        let spread: Vec<f32> = (0..truth.len())
            .map(|i| {
                let values = frames.iter().map(|(_, m)| m.visibility[i]);
                let (lo, hi) = values.fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
                if mask[i] && hi >= lo {
                    hi - lo
                } else {
                    0.0
                }
            })
            .collect();
        let (pw, ph) = panel_size(w, h);
        let window = ((pw / 4).max(1) * w / pw, (ph / 4).max(1) * h / ph);
        let region = heaviest_window(&spread, w, h, window);
        Scored { truth, mask, threshold, frames, region, spread }
    }

    fn tile(&self, image: &RgbaImage, visibility: Option<&[f32]>, label: String, w: u32, h: u32) -> Tile {
        let overlay = visibility.map(|v| ErrorOverlay {
            visibility: v,
            reference: self.truth,
            mask: self.mask,
            threshold: self.threshold,
        });
        Tile { image: view_with_inset(image, overlay.as_ref(), self.region, panel_size(w, h)), label }
    }

    /// The truth beside the region magnified.
    fn truth_tile(&self, what: &str, w: u32, h: u32) -> Tile {
        let label = format!("ray-traced truth: {what}\nthe yellow region, magnified on the right");
        self.tile(&gray_image(self.truth, w, h), None, label, w, h)
    }

    /// The truth, and the spread the region was chosen from (heat: 0 blue, 1 red).
    fn truth_and_spread(&self, what: &str, w: u32, h: u32) -> [Tile; 2] {
        let spread = RgbaImage::from_fn(w, h, |x, y| heat_color(self.spread[(y * w + x) as usize]));
        [
            self.truth_tile(what, w, h),
            self.tile(
                &spread,
                None,
                format!(
                    "where the {} techniques disagree: the spread\nof their values (red 1); region: its peak",
                    self.frames.len()
                ),
                w,
                h,
            ),
        ]
    }
}

/// A technique's tile: its view with the error painted, beside the region, labelled with its
/// name, time, error and memory.
fn technique_label(r: &Row, m: &Measured) -> String {
    match m.ao {
        Some(ao) => format!("{}\n{:.1} ms  AO MAE {:.3}  {}", r.name, m.frame_ms, ao.mae, megabytes(m.bytes)),
        None => {
            format!("{}\n{:.1} ms  {:.2}% wrong  {}", r.name, m.frame_ms, m.metrics.mismatch_pct, megabytes(m.bytes))
        }
    }
}

/// A header band over a grid of tiles, two a row; an odd group ends with `filler` (its truth
/// again) so that no cell is empty.
fn group(header: &str, mut tiles: Vec<Tile>, filler: impl FnOnce() -> Tile) -> [RgbaImage; 2] {
    if tiles.len() % 2 == 1 {
        tiles.push(filler());
    }
    let grid = grid(tiles.into_iter().map(Some).collect(), 2, image::Rgba([20, 20, 24, 255]));
    let scale = (grid.width() / 640).clamp(1, 3);
    [header_band(grid.width(), header, scale), grid]
}

/// For each light kind: the ray-traced truth and where the techniques disagree, then every
/// technique grouped by family under a header, each tile its view with false shadow red and
/// missing shadow blue beside the region where the techniques disagree most, magnified.
pub(super) fn grid_image(rows: &[Row], w: u32, h: u32) -> RgbaImage {
    let mut bands = Vec::new();
    for kind in light_kinds(rows) {
        let frames: Vec<_> =
            rows.iter().filter(|r| r.light == kind).filter_map(|r| r.result.as_ref().ok().map(|m| (r, m))).collect();
        let Some(&(_, first)) = frames.first() else { continue };
        let threshold = if kind == LightKind::Ambient { 0.15 } else { 0.5 };
        let legend = if kind == LightKind::Ambient {
            "Red: darker than the truth by > 0.15, blue: lighter"
        } else {
            "Red: false shadow, blue: missing shadow"
        };
        let scored = Scored::new(&first.reference, &first.mask, threshold, frames, w, h);
        let what = if kind == LightKind::Ambient {
            "ambient occlusion, white = open".to_string()
        } else {
            format!("{kind:?} light, white = lit")
        };
        bands.extend(group(
            &format!("{kind:?}: the truth and where the techniques disagree"),
            scored.truth_and_spread(&what, w, h).into(),
            || unreachable!("two tiles"),
        ));
        let mut families: Vec<(&str, Vec<Tile>)> = Vec::new();
        for &(r, m) in &scored.frames {
            let family = r.name.split(':').next().unwrap_or(r.name);
            let tile = scored.tile(&m.lit, Some(&m.visibility), technique_label(r, m), w, h);
            match families.iter_mut().find(|(f, _)| *f == family) {
                Some((_, tiles)) => tiles.push(tile),
                None => families.push((family, vec![tile])),
            }
        }
        for (family, tiles) in families {
            let summary = REGISTRY.iter().find(|e| e.info.name == family).map_or("", |e| e.info.summary);
            let header = format!("{family}: {}. {legend}", summary.split(':').next().unwrap_or(""));
            bands.extend(group(&header, tiles, || scored.truth_tile(&what, w, h)));
        }
    }
    for r in rows.iter().filter(|r| r.result.is_err()) {
        let e = r.result.as_ref().err().map(String::as_str).unwrap_or("");
        let (pw, ph) = panel_size(w, h);
        let tile = Tile {
            image: RgbaImage::from_pixel(pw * 2, ph, image::Rgba([90, 30, 30, 255])),
            label: format!("{}\nfailed: {}", r.name, e.chars().take(60).collect::<String>()),
        };
        bands.push(grid(vec![Some(tile)], 1, image::Rgba([20, 20, 24, 255])));
    }
    // The summary on top, as report.md opens with it: the answer before the evidence.
    let answers = super::summary::answers(rows);
    if let Some(width) = bands.iter().map(RgbaImage::width).max().filter(|_| !answers.is_empty()) {
        let lines: Vec<String> = answers.iter().map(|a| a.line()).collect();
        let text = format!("Best at equal shadow-map memory (report.md says how):\n{}", lines.join("\n"));
        bands.insert(0, header_band(width, &text, (width / 640).clamp(1, 3)));
    }
    stack(&bands, image::Rgba([20, 20, 24, 255]))
}

/// The soft reference and where the soft section's techniques disagree, then each of them
/// with its error against the soft reference painted, beside the same region magnified;
/// None without a soft section.
pub(super) fn soft_grid_image(rows: &[Row], model: LightModel, w: u32, h: u32) -> Option<RgbaImage> {
    let soft = soft_rows(rows);
    let (_, first_m, first) = soft.first()?;
    let LightModel::Soft { radius, .. } = model else { return None };
    let frames: Vec<_> = soft.iter().map(|&(r, m, _)| (r, m)).collect();
    let scored = Scored::new(&first.reference, &first_m.mask, 0.5, frames, w, h);
    let what = format!("a {radius} deg cone, white = lit");
    let mut tiles: Vec<Tile> = scored.truth_and_spread(&what, w, h).into();
    // A soft edge's error is how far off it is, not which side of 0.5 it falls on: each frame
    // painted as its signed difference to the soft truth.
    for &(r, m, s) in &soft {
        let difference = signed_difference_image(&m.visibility, &s.reference, &m.mask, w, h, SOFT_RANGE);
        let label =
            format!("{}\nMAE {:.4}  {:.2}% wrong against the cone", r.name, s.metrics.mae, s.metrics.mismatch_pct);
        tiles.push(scored.tile(&difference, None, label, w, h));
    }
    let header = format!("soft shadows against a {radius} deg cone: each frame minus the truth, key at the bottom");
    let [band, grid] = group(&header, tiles, || scored.truth_tile(&what, w, h));
    let key = diverging_key(grid.width(), SOFT_RANGE, (grid.width() / 640).clamp(1, 3));
    Some(stack(&[band, grid, key], image::Rgba([20, 20, 24, 255])))
}

/// Where soft_grid.png's colours saturate: a shadow factor off by a quarter (a penumbra's
/// error is mostly smaller; MAE 0.002–0.013 on the default stage).
const SOFT_RANGE: f32 = 0.25;
