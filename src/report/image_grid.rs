//! Labelled image grids for side-by-side pictures (the cube cross, later the comparisons).
//! Labels use the public-domain 8×8 bitmap font of the `font8x8` crate.

use font8x8::UnicodeFonts;
use image::{Rgba, RgbaImage};

/// One cell of a grid: an image and the label drawn in its top-left corner.
pub struct Tile {
    pub image: RgbaImage,
    pub label: String,
}

/// Draws `text` at (x, y) with each font pixel `scale`×`scale`, white on a dark box.
pub fn draw_label(img: &mut RgbaImage, x: u32, y: u32, text: &str, scale: u32) {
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
    let scale = (cw / 320).clamp(1, 3);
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
    let scale = (w / 400).clamp(1, 2);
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
/// the crop outlined in yellow; the crop `[x, y, cw, ch]` of the full-resolution `image`
/// magnified into the second by a whole factor of at least 4 (a crop too large for that is
/// shrunk about its centre), nearest neighbour, its errors painted pixel for pixel.
pub fn view_with_inset(
    image: &RgbaImage,
    overlay: Option<&ErrorOverlay>,
    [x, y, cw, ch]: [u32; 4],
    (pw, ph): (u32, u32),
) -> RgbaImage {
    let (w, h) = image.dimensions();
    // At least 4×: a crop too large for that is shrunk about its centre.
    let k = (pw / cw).min(ph / ch).max(4);
    let (cw2, ch2) = (cw.min(pw / k).max(1), ch.min(ph / k).max(1));
    let (x, y, cw, ch) = (x + (cw - cw2) / 2, y + (ch - ch2) / 2, cw2, ch2);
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
    // The crop, outlined on the view.
    let (ox0, oy0) = (x * pw / w, y * ph / h);
    let (ox1, oy1) = (((x + cw) * pw / w).min(pw - 1), ((y + ch) * ph / h).min(ph - 1));
    for px in ox0..=ox1 {
        for py in [oy0, oy1] {
            out.put_pixel(px, py, Rgba([255, 210, 0, 255]));
        }
    }
    for py in oy0..=oy1 {
        for px in [ox0, ox1] {
            out.put_pixel(px, py, Rgba([255, 210, 0, 255]));
        }
    }
    let (ix, iy) = (pw + (pw - cw * k) / 2, (ph - ch * k) / 2);
    for cy in 0..ch * k {
        for cx in 0..cw * k {
            let (sx, sy) = (x + cx / k, y + cy / k);
            let i = (sy * w + sx) as usize;
            let p = overlay.and_then(|o| o.color(i)).unwrap_or(*image.get_pixel(sx, sy));
            out.put_pixel(ix + cx, iy + cy, p);
        }
    }
    out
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
