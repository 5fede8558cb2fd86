//! How wrong a technique is: its per-pixel shadow factor (or AO) against the ground truth,
//! over the receiver pixels only. One implementation for every example and for `compare`.

use image::{Rgba, RgbaImage};

/// Visibility error over the receiver pixels, in percent of them (and plain MAE/RMSE).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct VisibilityMetrics {
    /// |v − v_ref| > 0.5: the pixel is on the wrong side of lit/shadowed.
    pub mismatch_pct: f64,
    /// v < 0.5 where the reference is lit (v_ref ≥ 0.5): acne, peter-panning's opposite, bleeding.
    pub false_shadow_pct: f64,
    /// v ≥ 0.5 where the reference is shadowed: lost thin casters, peter-panning, light leaks.
    pub missing_shadow_pct: f64,
    pub mae: f64,
    pub rmse: f64,
    pub receivers: usize,
}

pub fn compare_visibility(v: &[f32], reference: &[f32], mask: &[bool]) -> VisibilityMetrics {
    let (mut n, mut mismatch, mut false_shadow, mut missing, mut abs, mut sq) =
        (0usize, 0usize, 0usize, 0usize, 0f64, 0f64);
    for i in 0..v.len() {
        if !mask[i] {
            continue;
        }
        n += 1;
        let (a, b) = (v[i] as f64, reference[i] as f64);
        let e = (a - b).abs();
        abs += e;
        sq += e * e;
        if e > 0.5 {
            mismatch += 1;
        }
        if a < 0.5 && b >= 0.5 {
            false_shadow += 1;
        }
        if a >= 0.5 && b < 0.5 {
            missing += 1;
        }
    }
    let pct = |k: usize| if n == 0 { 0.0 } else { 100.0 * k as f64 / n as f64 };
    let nf = n.max(1) as f64;
    VisibilityMetrics {
        mismatch_pct: pct(mismatch),
        false_shadow_pct: pct(false_shadow),
        missing_shadow_pct: pct(missing),
        mae: abs / nf,
        rmse: (sq / nf).sqrt(),
        receivers: n,
    }
}

/// AO error over the receiver pixels: mean absolute error and Pearson correlation.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct AoMetrics {
    pub mae: f64,
    pub correlation: f64,
    pub receivers: usize,
}

pub fn compare_ao(ao: &[f32], reference: &[f32], mask: &[bool]) -> AoMetrics {
    let pairs: Vec<(f64, f64)> =
        (0..ao.len()).filter(|&i| mask[i]).map(|i| (ao[i] as f64, reference[i] as f64)).collect();
    let n = pairs.len().max(1) as f64;
    let mae = pairs.iter().map(|(a, b)| (a - b).abs()).sum::<f64>() / n;
    let (ma, mb) = (pairs.iter().map(|p| p.0).sum::<f64>() / n, pairs.iter().map(|p| p.1).sum::<f64>() / n);
    let cov: f64 = pairs.iter().map(|(a, b)| (a - ma) * (b - mb)).sum();
    let (va, vb): (f64, f64) =
        (pairs.iter().map(|(a, _)| (a - ma).powi(2)).sum(), pairs.iter().map(|(_, b)| (b - mb).powi(2)).sum());
    let correlation = if va > 0.0 && vb > 0.0 { cov / (va * vb).sqrt() } else { 0.0 };
    AoMetrics { mae, correlation, receivers: pairs.len() }
}

/// error.png: red where the technique shadows a pixel the reference lights (false shadow),
/// blue where it lights a pixel the reference shadows (missing shadow), grey elsewhere
/// (light grey for lit receivers, mid grey for shadowed ones, dark for the background).
pub fn error_image(v: &[f32], reference: &[f32], mask: &[bool], width: u32, height: u32) -> RgbaImage {
    RgbaImage::from_fn(width, height, |x, y| {
        let i = (y * width + x) as usize;
        if !mask[i] {
            return Rgba([40, 40, 40, 255]);
        }
        match (v[i] < 0.5, reference[i] < 0.5) {
            (true, false) => Rgba([230, 40, 40, 255]),
            (false, true) => Rgba([40, 90, 240, 255]),
            (_, true) => Rgba([110, 110, 110, 255]),
            _ => Rgba([190, 190, 190, 255]),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_count_each_kind_of_error() {
        let v = [1.0, 0.0, 1.0, 0.0, 0.3];
        let r = [1.0, 1.0, 0.0, 0.0, 1.0];
        let mask = [true, true, true, true, false];
        let m = compare_visibility(&v, &r, &mask);
        assert_eq!((m.mismatch_pct, m.false_shadow_pct, m.missing_shadow_pct, m.receivers), (50.0, 25.0, 25.0, 4));
        assert!((m.mae - 0.5).abs() < 1e-9 && (m.rmse - 0.5f64.sqrt()).abs() < 1e-9);
    }

    #[test]
    fn ao_correlation_of_a_scaled_copy_is_one() {
        let r = [0.2, 0.5, 0.9, 1.0];
        let a = [0.1, 0.25, 0.45, 0.5];
        let m = compare_ao(&a, &r, &[true; 4]);
        assert!((m.correlation - 1.0).abs() < 1e-9);
    }
}
