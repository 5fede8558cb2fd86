//! Errors painted on a frame, and where the techniques disagree, magnified: the false and
//! missing shadow of a threshold, the signed difference of a soft one, the window the
//! disagreement is heaviest in, and the view beside that window at least 4× nearest-neighbour.

use image::{Rgba, RgbaImage};

use super::image_grid::draw_label;
#[cfg(doc)]
use super::image_grid::shrink;

/// The signed difference `visibility − truth` of each receiver on a diverging scale clamped at
/// ±`range`: red where the frame is darker than the truth, blue where lighter, the truth's grey
/// (dimmed) where they agree, so a soft edge's error shows by how much, not only on which side
/// of 0.5. Pixels that are not receivers are dark grey.
pub fn signed_difference_image(
    visibility: &[f32],
    truth: &[f32],
    mask: &[bool],
    w: u32,
    h: u32,
    range: f32,
) -> RgbaImage {
    RgbaImage::from_fn(w, h, |x, y| {
        let i = (y * w + x) as usize;
        if !mask[i] {
            return Rgba([45, 45, 50, 255]);
        }
        diverging_color((visibility[i] - truth[i]) / range, 0.25 + 0.5 * truth[i].clamp(0.0, 1.0))
    })
}

/// t in [−1, 1]: from `gray` at 0 towards [`FALSE_SHADOW`] at −1 and [`MISSING_SHADOW`] at +1.
fn diverging_color(t: f32, gray: f32) -> Rgba<u8> {
    let to = if t < 0.0 { FALSE_SHADOW } else { MISSING_SHADOW };
    let f = t.abs().min(1.0);
    let c = |k: usize| ((gray * 255.0) * (1.0 - f) + to[k] as f32 * f).round() as u8;
    Rgba([c(0), c(1), c(2), 255])
}

/// The key of [`signed_difference_image`]: a `width`-wide band with the colour bar from −range
/// to +range over a mid grey, its three ticks and what each end means.
pub fn diverging_key(width: u32, range: f32, scale: u32) -> RgbaImage {
    let (bar_h, margin, line) = (10 * scale, 4 * scale, 12 * scale);
    let mut band = RgbaImage::from_pixel(width, margin + bar_h + 2 * line + margin, Rgba([20, 20, 24, 255]));
    let (bar_x, bar_w) = (margin * 2, width.saturating_sub(4 * margin).max(2));
    for x in 0..bar_w {
        let c = diverging_color(2.0 * x as f32 / (bar_w - 1) as f32 - 1.0, 0.5);
        for y in 0..bar_h {
            band.put_pixel(bar_x + x, margin + y, c);
        }
    }
    let ticks = [format!("-{range}"), "0".to_string(), format!("+{range}")];
    for (k, label) in ticks.iter().enumerate() {
        let text_w = (label.len() as u32 * 8 + 4) * scale;
        let at = bar_x + k as u32 * (bar_w - 1) / 2;
        let x = at.saturating_sub(text_w / 2).clamp(margin, width.saturating_sub(text_w + margin).max(margin));
        draw_label(&mut band, x, margin + bar_h, label, scale);
    }
    let what = format!("shadow factor minus the truth: red darker, blue lighter (clamped at {range})");
    draw_label(&mut band, bar_x, margin + bar_h + line, &what, scale);
    band
}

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

/// The least magnification of an inset: "magnified" means at least this, nearest neighbour.
pub const INSET_ZOOM: u32 = 4;

/// The crop an inset magnifies `zoom` times in a `w`×`h` panel: `region` itself when it is
/// that small, else the window of `region` of the panel's size over `zoom` where `weight`
/// (the disagreement to show) sums highest, so a large region is shown where it matters
/// rather than shrunk to nothing or shown at 1×.
pub fn inset_window(weight: &[f32], w: u32, h: u32, region: [u32; 4], zoom: u32) -> [u32; 4] {
    let (cw, ch) = ((w / zoom).max(1), (h / zoom).max(1));
    let [x, y, rw, rh] = region;
    if rw <= cw && rh <= ch {
        return region;
    }
    // Inside the region only; a little weight on every pixel of it, so that a region without
    // any disagreement still gets a window inside it.
    let inside = |i: usize| {
        let (px, py) = (i as u32 % w, i as u32 / w);
        px >= x && px < x + rw && py >= y && py < y + rh
    };
    let weight: Vec<f32> = (0..weight.len()).map(|i| if inside(i) { weight[i] + 1e-3 } else { 0.0 }).collect();
    heaviest_window(&weight, w, h, (cw.min(rw), ch.min(rh)))
}

/// The factor [`view_with_inset`] magnifies the crop `[_, _, cw, ch]` by in a `pw`×`ph` panel:
/// the largest even factor that fits the whole crop, and never less than [`INSET_ZOOM`].
pub fn inset_zoom([_, _, cw, ch]: [u32; 4], (pw, ph): (u32, u32)) -> u32 {
    ((pw / cw.max(1)).min(ph / ch.max(1)).max(INSET_ZOOM)) & !1
}

/// A tile of two panels of `panel` size: the whole view shrunk into the first, the errors of
/// `overlay` painted over it (a panel pixel is painted when any pixel it covers is wrong) and
/// the magnified area outlined in yellow; in the second, the full-resolution `image` around
/// the crop `[x, y, cw, ch]` magnified by the largest even factor that fits the whole crop
/// (even, so that the picture halved by [`shrink`] stays nearest-neighbour), and never less
/// than [`INSET_ZOOM`]: a crop wider than a quarter of the panel is shown about its centre
/// (the callers pick the crop with [`inset_window`]). Nearest neighbour, its errors painted
/// pixel for pixel. The area shown is the crop widened about its centre to the panel's shape,
/// so that the panel is filled (no black band under a thin crop), with the crop outlined in it.
pub fn view_with_inset(
    image: &RgbaImage,
    overlay: Option<&ErrorOverlay>,
    [x, y, cw, ch]: [u32; 4],
    (pw, ph): (u32, u32),
) -> RgbaImage {
    let (w, h) = image.dimensions();
    let k = inset_zoom([x, y, cw, ch], (pw, ph));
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

#[cfg(test)]
mod tests {
    use super::{
        heaviest_window, inset_window, signed_difference_image, view_with_inset, ErrorOverlay, FALSE_SHADOW,
        MISSING_SHADOW,
    };
    use image::{Rgba, RgbaImage};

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

    /// An inset is magnified 4x or more, whatever the crop (broke: a crop wider than half the
    /// panel fell back to 1x, the inset repeating the view, as until 12-22).
    #[test]
    fn an_inset_is_magnified_at_least_4x() {
        let (w, h) = (64u32, 32u32);
        let image = RgbaImage::from_fn(w, h, |x, y| Rgba([(x * 4) as u8, (y * 8) as u8, 0, 255]));
        for crop in [[0, 0, w, h], [10, 5, 40, 20], [3, 3, 8, 4]] {
            let tile = view_with_inset(&image, None, crop, (w, h));
            // In the inset (the right panel) every source pixel is a block of 4 or more alike.
            let row: Vec<Rgba<u8>> = (w..2 * w).map(|x| *tile.get_pixel(x, h / 2)).collect();
            let mut runs = Vec::new();
            let mut n = 1;
            for pair in row.windows(2) {
                if pair[0] == pair[1] {
                    n += 1;
                } else {
                    runs.push(n);
                    n = 1;
                }
            }
            let inner = &runs[1..runs.len().saturating_sub(1)];
            assert!(!inner.is_empty() && inner.iter().all(|&n| n >= 4), "crop {crop:?}: runs {runs:?}");
        }
        // A large region's inset is its window where the weight is, inside the region.
        let mut weight = vec![0.0f32; (w * h) as usize];
        weight[(20 * w + 50) as usize] = 1.0;
        let [x, y, cw, ch] = inset_window(&weight, w, h, [0, 0, w, h], 4);
        assert_eq!((cw, ch), (16, 8));
        assert!((x..x + cw).contains(&50) && (y..y + ch).contains(&20), "{x},{y}");
        assert_eq!(inset_window(&weight, w, h, [2, 2, 10, 6], 4), [2, 2, 10, 6], "a small region is its own inset");
    }

    /// The soft error is painted by sign and size: darker red, lighter blue, equal the truth's
    /// grey, and a larger error more saturated than a smaller one.
    #[test]
    fn a_signed_difference_paints_sign_and_size() {
        let truth = [0.5; 5];
        let frame = [0.5, 0.25, 0.4, 0.75, 0.0];
        let mask = [true, true, true, true, false];
        let img = signed_difference_image(&frame, &truth, &mask, 5, 1, 0.25);
        let p = |x| img.get_pixel(x, 0).0;
        assert!(p(0)[0] == p(0)[1] && p(0)[1] == p(0)[2], "equal is grey: {:?}", p(0));
        assert_eq!(p(1), FALSE_SHADOW.0, "darker by the range is the false-shadow red");
        assert_eq!(p(3), MISSING_SHADOW.0, "lighter by the range is the missing-shadow blue");
        assert!(p(2)[0] > p(2)[2] && p(2)[0] < p(1)[0].max(p(0)[0]) + 1 && p(2)[1] > p(1)[1], "{:?}", p(2));
        assert_eq!(p(4), [45, 45, 50, 255], "not a receiver");
    }
}
