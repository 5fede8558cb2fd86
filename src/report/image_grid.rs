//! Labelled image grids for side-by-side pictures (the cube cross, later the comparisons).
//! Labels use the public-domain 8×8 bitmap font of the `font8x8` crate.

use std::cell::{Cell, RefCell};

use font8x8::UnicodeFonts;
use image::{Rgba, RgbaImage};

thread_local! {
    /// The smallest text drawn into pictures since the last [`take_smallest_text`], in pixels.
    static SMALLEST_TEXT: Cell<Option<u32>> = const { Cell::new(None) };
    /// Every label drawn since the last [`take_texts`]: what a picture says, for the tests
    /// that hold a picture's numbers to its section's.
    static TEXTS: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
}

/// The labels drawn since the last call, and forgets them.
pub fn take_texts() -> Vec<String> {
    TEXTS.with(|t| t.take())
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

/// One cell of a grid: an image and the label in the caption band above it.
pub struct Tile {
    pub image: RgbaImage,
    pub label: String,
}

/// The glyph of `ch`: ASCII, then Latin-1 (for "²", "°", "×"), else "?".
fn glyph(ch: char) -> [u8; 8] {
    font8x8::BASIC_FONTS
        .get(ch)
        .or_else(|| font8x8::LATIN_FONTS.get(ch))
        .or_else(|| font8x8::BASIC_FONTS.get('?'))
        .unwrap_or([0; 8])
}

/// Draws `text` at (x, y) with each font pixel `scale`×`scale`, white on a dark box.
pub fn draw_label(img: &mut RgbaImage, x: u32, y: u32, text: &str, scale: u32) {
    TEXTS.with(|t| t.borrow_mut().push(text.to_string()));
    draw_tick(img, x, y, text, scale);
}

/// Draws a scale's mark (a colour bar's "1/16", "64") as [`draw_label`] does, without
/// counting it among what the picture says: a tick is the axis, not a figure of the run.
pub fn draw_tick(img: &mut RgbaImage, x: u32, y: u32, text: &str, scale: u32) {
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
        for (row, bits) in glyph(ch).iter().enumerate() {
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
/// Each cell is a caption band with the label (several lines at `\n`; a line wider than its
/// cell is wrapped, never cut) over the tile's image, which no label covers.
pub fn grid(tiles: Vec<Option<Tile>>, columns: usize, background: Rgba<u8>) -> RgbaImage {
    let (cw, ch) = tiles.iter().flatten().fold((1, 1), |(w, h), t| (w.max(t.image.width()), h.max(t.image.height())));
    // Labels 16 pixels tall from cells of 201 pixels up, 24 from 401: readable at the size
    // the page shows them (11 CSS px or more).
    let scale = cw.div_ceil(200).clamp(1, 3);
    // A label of n characters is (8n + 4)·scale pixels wide, drawn 2 pixels in.
    let fits = ((cw.saturating_sub(2) / scale).saturating_sub(4) / 8).max(1) as usize;
    let labels: Vec<Vec<String>> = tiles
        .iter()
        .map(|t| t.as_ref().filter(|t| !t.label.is_empty()).map_or(Vec::new(), |t| wrap_label(&t.label, fits)))
        .collect();
    // One band height for every cell: the longest label's lines, 2 pixels above and below.
    let lines = labels.iter().map(Vec::len).max().unwrap_or(0) as u32;
    let band = if lines == 0 { 0 } else { lines * 12 * scale + 4 };
    let rows = tiles.len().div_ceil(columns);
    let mut out = RgbaImage::from_pixel(cw * columns as u32, (band + ch) * rows as u32, background);
    for (i, (tile, label)) in tiles.into_iter().zip(labels).enumerate() {
        let Some(tile) = tile else { continue };
        let (x0, y0) = ((i % columns) as u32 * cw, (i / columns) as u32 * (band + ch));
        image::imageops::overlay(&mut out, &tile.image, x0 as i64, (y0 + band) as i64);
        for (line, text) in label.iter().enumerate() {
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
/// in grey, and under it a band with the colour bar, its ticks and its unit (the band is
/// outside the view: no label covers a pixel of it).
pub fn density_legend_image(pixels_per_texel: &[f32], w: u32, h: u32) -> RgbaImage {
    let (lo, hi) = ((1.0f32 / 16.0).log2(), 64f32.log2());
    let t = |v: f32| (v.log2() - lo) / (hi - lo);
    let scale = (w / 320).clamp(1, 2);
    let (bar_h, margin, line) = (10 * scale, 4 * scale, 12 * scale);
    let band = margin + bar_h + 2 * line + margin;
    let mut img = RgbaImage::from_pixel(w, h + band, Rgba([20, 20, 24, 255]));
    for y in 0..h {
        for x in 0..w {
            let v = pixels_per_texel[(y * w + x) as usize];
            let c = if v > 0.0 && v.is_finite() { heat_color(t(v)) } else { Rgba([70, 70, 70, 255]) };
            img.put_pixel(x, y, c);
        }
    }
    let bar_y = h + margin;
    let (bar_x, bar_w) = (margin * 2, w.saturating_sub(4 * margin).max(1));
    for x in 0..bar_w {
        let c = heat_color(x as f32 / bar_w as f32);
        for y in 0..bar_h {
            img.put_pixel(bar_x + x, bar_y + y, c);
        }
    }
    // Each tick's label centred under its place on the bar, kept inside the picture.
    for (label, v) in [("1/16", 1.0 / 16.0), ("1/4", 0.25), ("1", 1.0), ("4", 4.0), ("16", 16.0), ("64", 64.0)] {
        let width = (label.len() as u32 * 8 + 4) * scale;
        let at = bar_x + (t(v) * bar_w as f32) as u32;
        let x = at.saturating_sub(width / 2).clamp(margin, w.saturating_sub(width + margin).max(margin));
        draw_tick(&mut img, x, bar_y + bar_h, label, scale);
    }
    draw_label(&mut img, bar_x, bar_y + bar_h + line, "screen px per texel (log scale)", scale);
    img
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
    use super::{density_legend_image, grid, wrap_label, Tile};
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

    /// Labels sit in a band above the image: every tile's pixels come through untouched
    /// (broke: the labels drawn over the tile's top-left corner, as until 12-22).
    #[test]
    fn no_label_covers_its_tile() {
        let tile = |c: u8| RgbaImage::from_fn(120, 40, |x, y| Rgba([c, x as u8, y as u8, 255]));
        let tiles = vec![
            Some(Tile { image: tile(200), label: "a long label that wraps onto lines\nand a second".into() }),
            None,
            Some(Tile { image: tile(100), label: "short".into() }),
        ];
        let out = grid(tiles, 2, Rgba([0, 0, 0, 255]));
        let band = out.height() / 2 - 40;
        assert!(band > 0, "no caption band");
        for (i, c) in [(0u32, 200u8), (2, 100)] {
            let (x0, y0) = ((i % 2) * 120, (i / 2) * (band + 40) + band);
            let expected = tile(c);
            for (x, y, p) in expected.enumerate_pixels() {
                assert_eq!(out.get_pixel(x0 + x, y0 + y), p, "tile {i}: a label covers ({x}, {y})");
            }
        }
        // The density legend lies under the view, not on it.
        let values = vec![1.0f32; 64 * 36];
        let legend = density_legend_image(&values, 64, 36);
        assert!(legend.height() > 36);
        let one = *legend.get_pixel(0, 0);
        assert!((0..36).all(|y| (0..64).all(|x| *legend.get_pixel(x, y) == one)), "the legend covers the view");
    }
}
