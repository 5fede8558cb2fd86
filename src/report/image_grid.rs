//! Labelled image grids for side-by-side pictures (the cube cross, later the comparisons).
//! Labels use the public-domain 8×8 bitmap font of the `font8x8` crate.

use std::cell::Cell;

use font8x8::UnicodeFonts;
use image::{Rgba, RgbaImage};

thread_local! {
    /// The smallest text drawn into pictures since the last [`take_smallest_text`], in pixels.
    static SMALLEST_TEXT: Cell<Option<u32>> = const { Cell::new(None) };
}

/// Notes that text `px` pixels tall (a bitmap label's 8·scale cell, a font's size) went into
/// the picture being built, so that the page can show it large enough to read.
pub fn note_text(px: u32) {
    SMALLEST_TEXT.with(|s| s.set(Some(s.get().map_or(px, |m| m.min(px)))));
}

/// The smallest text noted since the last call, and forgets it: a picture's text size when
/// the picture is built just before it is taken (the lecture page's pictures are).
pub fn take_smallest_text() -> Option<u32> {
    SMALLEST_TEXT.with(|s| s.take())
}

/// `img` shrunk by the whole factor `k`, each pixel the mean of a k×k block (a picture made
/// for a wider page, halved for the lecture's column); the text noted for it shrinks too.
pub fn shrink(img: &RgbaImage, k: u32) -> RgbaImage {
    if let Some(px) = take_smallest_text() {
        note_text(px / k);
    }
    let (w, h) = (img.width() / k, img.height() / k);
    RgbaImage::from_fn(w, h, |x, y| {
        let mut sum = [0u32; 4];
        for dy in 0..k {
            for dx in 0..k {
                let p = img.get_pixel(x * k + dx, y * k + dy).0;
                for c in 0..4 {
                    sum[c] += p[c] as u32;
                }
            }
        }
        Rgba(sum.map(|v| ((v + k * k / 2) / (k * k)) as u8))
    })
}

/// One cell of a grid: an image and the label drawn in its top-left corner.
pub struct Tile {
    pub image: RgbaImage,
    pub label: String,
}

/// Draws `text` at (x, y) with each font pixel `scale`×`scale`, white on a dark box.
pub fn draw_label(img: &mut RgbaImage, x: u32, y: u32, text: &str, scale: u32) {
    note_text(8 * scale);
    let w = (text.chars().count() as u32 * 8 + 4) * scale;
    let h = 12 * scale;
    for py in y..(y + h).min(img.height()) {
        for px in x..(x + w).min(img.width()) {
            let p = img.get_pixel_mut(px, py);
            for c in 0..3 {
                p.0[c] = (p.0[c] as u32 * 2 / 5) as u8;
            }
        }
    }
    for (i, ch) in text.chars().enumerate() {
        let glyph = font8x8::BASIC_FONTS.get(ch).or_else(|| font8x8::BASIC_FONTS.get('?')).unwrap_or([0; 8]);
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                if bits >> col & 1 == 1 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            let px = x + (2 + i as u32 * 8 + col) * scale + dx;
                            let py = y + (2 + row as u32) * scale + dy;
                            if px < img.width() && py < img.height() {
                                img.put_pixel(px, py, Rgba([255, 255, 255, 255]));
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Lays `tiles` out on a `columns`-wide grid of equal cells; `None` leaves a cell empty.
/// A label may have several lines (`\n`); a line wider than its cell is wrapped, never cut.
pub fn grid(tiles: Vec<Option<Tile>>, columns: usize, background: Rgba<u8>) -> RgbaImage {
    let (cw, ch) = tiles.iter().flatten().fold((1, 1), |(w, h), t| (w.max(t.image.width()), h.max(t.image.height())));
    let rows = tiles.len().div_ceil(columns);
    let mut out = RgbaImage::from_pixel(cw * columns as u32, ch * rows as u32, background);
    // Labels 16 pixels tall from cells of 201 pixels up, 24 from 401: readable at the size
    // the page shows them (11 CSS px or more).
    let scale = cw.div_ceil(200).clamp(1, 3);
    // A label of n characters is (8n + 4)·scale pixels wide, drawn 2 pixels in.
    let fits = ((cw.saturating_sub(2) / scale).saturating_sub(4) / 8).max(1) as usize;
    for (i, tile) in tiles.into_iter().enumerate() {
        let Some(tile) = tile else { continue };
        let (x0, y0) = ((i % columns) as u32 * cw, (i / columns) as u32 * ch);
        image::imageops::overlay(&mut out, &tile.image, x0 as i64, y0 as i64);
        for (line, text) in wrap_label(&tile.label, fits).iter().enumerate() {
            draw_label(&mut out, x0 + 2, y0 + 2 + line as u32 * 12 * scale, text, scale);
        }
    }
    out
}

/// `text`'s lines, each broken at spaces into lines of at most `width` characters; a word
/// longer than that is split at the width.
pub fn wrap_label(text: &str, width: usize) -> Vec<String> {
    let width = width.max(1);
    let mut out = Vec::new();
    for line in text.lines() {
        let mut current = String::new();
        for word in line.split(' ') {
            let mut word: Vec<char> = word.chars().collect();
            while word.len() > width {
                if !current.is_empty() {
                    out.push(std::mem::take(&mut current));
                }
                out.push(word.drain(..width).collect());
            }
            let word: String = word.into_iter().collect();
            let len = current.chars().count();
            if len > 0 && len + 1 + word.chars().count() > width {
                out.push(std::mem::take(&mut current));
            }
            if !current.is_empty() {
                current.push(' ');
            }
            current.push_str(&word);
        }
        out.push(current);
    }
    out
}

/// A grey image from values in [0, 1] (row-major, row 0 at the top).
pub fn gray_image(values: &[f32], w: u32, h: u32) -> RgbaImage {
    RgbaImage::from_fn(w, h, |x, y| {
        let v = (values[(y * w + x) as usize].clamp(0.0, 1.0) * 255.0).round() as u8;
        Rgba([v, v, v, 255])
    })
}

/// A perceptually ordered colour ramp (dark blue → teal → yellow → red) for t in [0, 1].
pub fn heat_color(t: f32) -> Rgba<u8> {
    const STOPS: [[f32; 3]; 5] =
        [[0.10, 0.10, 0.45], [0.10, 0.50, 0.75], [0.30, 0.78, 0.45], [0.98, 0.85, 0.20], [0.85, 0.15, 0.10]];
    let x = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f32;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f32;
    let c: Vec<u8> = (0..3).map(|k| ((STOPS[i][k] * (1.0 - f) + STOPS[i + 1][k] * f) * 255.0) as u8).collect();
    Rgba([c[0], c[1], c[2], 255])
}

/// The effective-resolution heat map (D3): screen pixels per shadow-map texel on a log scale
/// from 1/16 to 64 (lower is better: blue is sharp, red is blocky), pixels without a value
/// in grey, and a legend bar with its labels along the bottom.
pub fn density_legend_image(pixels_per_texel: &[f32], w: u32, h: u32) -> RgbaImage {
    let (lo, hi) = ((1.0f32 / 16.0).log2(), 64f32.log2());
    let t = |v: f32| (v.log2() - lo) / (hi - lo);
    let mut img = RgbaImage::from_fn(w, h, |x, y| {
        let v = pixels_per_texel[(y * w + x) as usize];
        if v > 0.0 && v.is_finite() {
            heat_color(t(v))
        } else {
            Rgba([70, 70, 70, 255])
        }
    });
    let scale = (w / 320).clamp(1, 2);
    let (bar_h, margin) = (10 * scale, 4 * scale);
    let bar_y = h.saturating_sub(bar_h + 16 * scale + margin);
    let (bar_x, bar_w) = (margin, w.saturating_sub(2 * margin));
    for x in 0..bar_w {
        let c = heat_color(x as f32 / bar_w.max(1) as f32);
        for y in 0..bar_h {
            if bar_y + y < h {
                img.put_pixel(bar_x + x, bar_y + y, c);
            }
        }
    }
    for (label, v) in [("1/16", 1.0 / 16.0), ("1/4", 0.25), ("1", 1.0), ("4", 4.0), ("16", 16.0), ("64 px/texel", 64.0)]
    {
        let x = bar_x + (t(v) * bar_w as f32) as u32;
        let x = x.min(w.saturating_sub((label.len() as u32 * 8 + 4) * scale));
        draw_label(&mut img, x, bar_y + bar_h, label, scale);
    }
    img
}

// ---------------------------------------------------------------------------------------------
// Errors painted, and where the techniques disagree, magnified
// ---------------------------------------------------------------------------------------------

/// False shadow (darker than the truth) and missing shadow (lighter), as every error picture
/// paints them.
pub const FALSE_SHADOW: Rgba<u8> = Rgba([230, 40, 40, 255]);
pub const MISSING_SHADOW: Rgba<u8> = Rgba([40, 90, 240, 255]);

/// Where a frame's shadow factor (or AO) disagrees with the truth: on the other side of 0.5,
/// or, for a threshold below 0.5 (AO), darker or lighter by more than the threshold.
pub struct ErrorOverlay<'a> {
    pub visibility: &'a [f32],
    pub reference: &'a [f32],
    pub mask: &'a [bool],
    pub threshold: f32,
}

impl ErrorOverlay<'_> {
    /// The error colour of pixel `i`, if it is wrong.
    pub fn color(&self, i: usize) -> Option<Rgba<u8>> {
        if !self.mask[i] {
            return None;
        }
        let (v, t) = (self.visibility[i], self.reference[i]);
        let (too_dark, too_light) = if self.threshold >= 0.5 {
            (v < 0.5 && t >= 0.5, v >= 0.5 && t < 0.5)
        } else {
            (v < t - self.threshold, v > t + self.threshold)
        };
        if too_dark {
            Some(FALSE_SHADOW)
        } else if too_light {
            Some(MISSING_SHADOW)
        } else {
            None
        }
    }
}

/// The `cw`×`ch` window of a `w`×`h` image where `weight` sums highest (a summed-area table;
/// the first such window in reading order on ties), as [x, y, cw, ch].
pub fn heaviest_window(weight: &[f32], w: u32, h: u32, (cw, ch): (u32, u32)) -> [u32; 4] {
    let (cw, ch) = (cw.clamp(1, w), ch.clamp(1, h));
    let (wu, hu) = (w as usize, h as usize);
    let mut sat = vec![0f64; (wu + 1) * (hu + 1)];
    for y in 0..hu {
        let mut row = 0.0;
        for x in 0..wu {
            row += weight[y * wu + x] as f64;
            sat[(y + 1) * (wu + 1) + x + 1] = sat[y * (wu + 1) + x + 1] + row;
        }
    }
    let at = |x: usize, y: usize| sat[y * (wu + 1) + x];
    let (mut best, mut pos) = (f64::NEG_INFINITY, (0, 0));
    for y in 0..=(hu - ch as usize) {
        for x in 0..=(wu - cw as usize) {
            let (x1, y1) = (x + cw as usize, y + ch as usize);
            let sum = at(x1, y1) - at(x, y1) - at(x1, y) + at(x, y);
            if sum > best + 1e-9 {
                (best, pos) = (sum, (x, y));
            }
        }
    }
    [pos.0 as u32, pos.1 as u32, cw, ch]
}

/// A tile of two panels of `panel` size: the whole view shrunk into the first, the errors of
/// `overlay` painted over it (a panel pixel is painted when any pixel it covers is wrong) and
/// the magnified area outlined in yellow; in the second, the full-resolution `image` around
/// the crop `[x, y, cw, ch]` magnified by the largest whole factor that fits the whole crop
/// (even from 2 up, so that the picture halved by [`shrink`] stays nearest-neighbour; compare's
/// regions are a quarter of the panel, so 4×), nearest neighbour, its errors painted pixel for
/// pixel. The area shown is the crop widened about its centre to the panel's shape, so that
/// the panel is filled (no black band under a thin crop), with the crop itself outlined in it;
/// a crop larger than the panel is shown about its centre.
pub fn view_with_inset(
    image: &RgbaImage,
    overlay: Option<&ErrorOverlay>,
    [x, y, cw, ch]: [u32; 4],
    (pw, ph): (u32, u32),
) -> RgbaImage {
    let (w, h) = image.dimensions();
    let k = (pw / cw.max(1)).min(ph / ch.max(1)).max(1);
    let k = if k >= 2 { k & !1 } else { 1 };
    // The area shown: the panel's size over k, centred on the crop, inside the image.
    let (sw, sh) = ((pw / k).min(w).max(1), (ph / k).min(h).max(1));
    let centre =
        |at: u32, size: u32, shown: u32, whole: u32| (at + size / 2).saturating_sub(shown / 2).min(whole - shown);
    let (sx0, sy0) = (centre(x, cw, sw, w), centre(y, ch, sh, h));
    let mut out = RgbaImage::from_pixel(pw * 2, ph, Rgba([20, 20, 24, 255]));
    let view = image::imageops::resize(image, pw, ph, image::imageops::FilterType::Triangle);
    image::imageops::overlay(&mut out, &view, 0, 0);
    if let Some(o) = overlay {
        for py in 0..ph {
            for px in 0..pw {
                let (x0, x1) = (px * w / pw, ((px + 1) * w / pw).max(px * w / pw + 1).min(w));
                let (y0, y1) = (py * h / ph, ((py + 1) * h / ph).max(py * h / ph + 1).min(h));
                let colors = (y0..y1).flat_map(|sy| (x0..x1).map(move |sx| (sy * w + sx) as usize));
                // False shadow wins a tie: it is what a student looks for first (acne).
                let mut found = None;
                for c in colors.filter_map(|i| o.color(i)) {
                    found = Some(c);
                    if c == FALSE_SHADOW {
                        break;
                    }
                }
                if let Some(c) = found {
                    out.put_pixel(px, py, c);
                }
            }
        }
    }
    // The area magnified, outlined on the view.
    let (ox0, oy0) = (sx0 * pw / w, sy0 * ph / h);
    let (ox1, oy1) = (((sx0 + sw) * pw / w).min(pw - 1), ((sy0 + sh) * ph / h).min(ph - 1));
    outline(&mut out, [ox0, oy0, ox1, oy1]);
    let (ix, iy) = (pw + (pw - sw * k) / 2, (ph - sh * k) / 2);
    for cy in 0..sh * k {
        for cx in 0..sw * k {
            let (sx, sy) = (sx0 + cx / k, sy0 + cy / k);
            let i = (sy * w + sx) as usize;
            let p = overlay.and_then(|o| o.color(i)).unwrap_or(*image.get_pixel(sx, sy));
            out.put_pixel(ix + cx, iy + cy, p);
        }
    }
    // The crop itself, outlined in the magnified area where it is smaller than the area.
    if cw < sw || ch < sh {
        let to = |v: u32, o: u32, shown: u32| (v.saturating_sub(o)).min(shown) * k;
        let (cx0, cy0) = (ix + to(x, sx0, sw), iy + to(y, sy0, sh));
        let (cx1, cy1) = (ix + to(x + cw, sx0, sw).max(1) - 1, iy + to(y + ch, sy0, sh).max(1) - 1);
        outline(&mut out, [cx0, cy0, cx1, cy1]);
    }
    out
}

/// A one-pixel yellow rectangle with corners (x0, y0) and (x1, y1), inclusive.
fn outline(img: &mut RgbaImage, [x0, y0, x1, y1]: [u32; 4]) {
    let yellow = Rgba([255, 210, 0, 255]);
    for px in x0..=x1 {
        for py in [y0, y1] {
            img.put_pixel(px, py, yellow);
        }
    }
    for py in y0..=y1 {
        for px in [x0, x1] {
            img.put_pixel(px, py, yellow);
        }
    }
}

/// A band `width` wide with `text` in it, large, wrapped at spaces to the width: the header
/// of a group of tiles.
pub fn header_band(width: u32, text: &str, scale: u32) -> RgbaImage {
    let fits = ((width / scale).saturating_sub(8) / 8).max(1) as usize;
    let lines = wrap_label(text, fits);
    let mut band = RgbaImage::from_pixel(width, (12 * lines.len() as u32 + 2) * scale, Rgba([52, 56, 70, 255]));
    for (i, line) in lines.iter().enumerate() {
        draw_label(&mut band, 4, scale + i as u32 * 12 * scale, line, scale);
    }
    band
}

/// `images` one under another, left-aligned, on `background`.
pub fn stack(images: &[RgbaImage], background: Rgba<u8>) -> RgbaImage {
    let w = images.iter().map(|i| i.width()).max().unwrap_or(1);
    let h = images.iter().map(|i| i.height()).sum::<u32>().max(1);
    let mut out = RgbaImage::from_pixel(w, h, background);
    let mut y = 0;
    for i in images {
        image::imageops::overlay(&mut out, i, 0, y as i64);
        y += i.height();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{heaviest_window, view_with_inset, wrap_label, ErrorOverlay, FALSE_SHADOW, MISSING_SHADOW};
    use image::{Rgba, RgbaImage};

    #[test]
    fn labels_wrap_at_spaces_and_never_exceed_the_width() {
        assert_eq!(wrap_label("lispsm: n_opt 1.23 m", 12), vec!["lispsm:", "n_opt 1.23 m"]);
        assert_eq!(wrap_label("short\nsecond line", 40), vec!["short", "second line"]);
        assert_eq!(wrap_label("abcdefghij", 4), vec!["abcd", "efgh", "ij"]);
        for width in 1..30 {
            let text = "pcss (19 mm at 0.25 m, 69 mm at 1 m) and a_very_long_identifier_here";
            let lines = wrap_label(text, width);
            assert!(lines.iter().all(|l| l.chars().count() <= width), "{width}: {lines:?}");
            let words: Vec<&str> = text.split(' ').collect();
            assert_eq!(lines.concat().replace(' ', ""), words.concat(), "nothing is lost at width {width}");
        }
    }

    /// The window found covers the heaviest patch, wherever it is (broke: the summed-area
    /// table's corner terms swapped -> the window lands elsewhere).
    #[test]
    fn the_heaviest_window_covers_the_peak() {
        let (w, h) = (64u32, 40u32);
        for (px, py) in [(3u32, 2u32), (50, 30), (20, 17)] {
            let weight: Vec<f32> = (0..w * h)
                .map(|i| {
                    let (x, y) = (i % w, i / w);
                    let near = x.abs_diff(px + 4) <= 4 && y.abs_diff(py + 3) <= 3;
                    if near {
                        1.0
                    } else {
                        0.01
                    }
                })
                .collect();
            let [x, y, cw, ch] = heaviest_window(&weight, w, h, (10, 8));
            assert_eq!((cw, ch), (10, 8));
            assert!(x <= px && px + 9 <= x + cw && y <= py && py + 7 <= y + ch, "peak at {px},{py}: window {x},{y}");
        }
    }

    /// One wrong pixel shows on the shrunk view and as a k×k block in the magnified crop.
    #[test]
    fn a_single_wrong_pixel_shows_in_both_panels() {
        let (w, h) = (80u32, 40u32);
        let image = RgbaImage::from_pixel(w, h, Rgba([200, 200, 200, 255]));
        let mut visibility = vec![1.0f32; (w * h) as usize];
        let reference = vec![1.0f32; (w * h) as usize];
        let mask = vec![true; (w * h) as usize];
        let wrong = (13 * w + 21) as usize;
        visibility[wrong] = 0.0;
        let o = ErrorOverlay { visibility: &visibility, reference: &reference, mask: &mask, threshold: 0.5 };
        let tile = view_with_inset(&image, Some(&o), [16, 10, 10, 5], (40, 20));
        let red = |x0: u32, x1: u32| {
            (x0..x1)
                .flat_map(|x| (0..20).map(move |y| (x, y)))
                .filter(|&(x, y)| *tile.get_pixel(x, y) == FALSE_SHADOW)
                .count()
        };
        assert_eq!(red(0, 40), 1, "the view panel paints the wrong pixel");
        assert_eq!(red(40, 80), 16, "the crop (4x) paints it as a 4x4 block");
        assert!(!tile.pixels().any(|p| *p == MISSING_SHADOW));
    }
}
