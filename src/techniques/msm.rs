//! # Moment shadow maps (BEYOND.md B2)
//!
//! **What it fixes.** Two moments (VSM) know only a mean and a variance, and Chebyshev's bound
//! for them leaks light wherever occluders at different depths share a texel (V9). Peters &
//! Klein (2015) store four, (z, z², z³, z⁴), in RGBA32F and filter them like VSM's; from the
//! filtered moments the Hamburger 4MSM reconstruction finds, among all depth distributions
//! with these moments, the one that puts the most weight behind the receiver, and reads the
//! shadow intensity off it: a far tighter bound than Chebyshev's.
//!
//! **What it costs.** Four floats per texel (twice VSM), and per pixel a 3×3 Cholesky solve and
//! a quadratic. The moments must be pulled towards (½, ½, ½, ½) by a small bias α
//! (`--alpha`), or float32 rounding leaves the Hankel matrix singular: 3·10⁻⁵, the value used
//! with 32-bit moments, is the default.
//!
//! **At 64 bits (`--quantize`).** The paper's optimized quantization: the moments go through a
//! fixed affine map into a basis where they spread over [0, 1], are stored in RGBA16 (half the
//! memory, VSM's) and are mapped back after filtering; the coarser storage needs a larger
//! bias, 6·10⁻⁵ by default. `quantization.png` puts 128 and 64 bits side by side,
//! `quantization_error.png` where they differ.

use serde::Serialize;

use crate::gl::{read_texture_channels, Gpu, Program, Texture};
use crate::params::Ranged;
use crate::scene::{Light, Scene};

use super::moments::{self, side_by_side, MomentFilter, MomentParams, MomentShadow, Moments};
use super::{Frame, LightKind, TechniqueBuild, TechniqueInfo};

/// What the technique is, in the lecture's words: its registry entry's name, slides and light.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "msm",
    slides: &["B2", "V5", "V9"],
    light: LightKind::Directional,
    summary: "moment shadow maps: four depth moments and the Hamburger 4MSM reconstruction, little light bleeding",
};

/// The moment bias α: a fraction of the way towards (½, ½, ½, ½); at 1 the Hankel matrix is singular.
pub const ALPHA: Ranged<f32> = Ranged::above(0.0, 1.0, 0.0, "").below_max().logarithmic();

/// The optimized 16-bit basis of glsl/msm/quantize.glsl: `QUANTIZE[i]` is what moment i
/// (z, z², z³, z⁴) adds to the four stored channels.
const QUANTIZE: [[f64; 4]; 4] = [
    [-2.07224649, 13.7948857237, 0.105877704, 9.7924062118],
    [32.23703778, -59.4683975703, -1.9077466311, -33.7652110555],
    [-68.571074599, 82.0359750338, 9.3496555107, 47.9456096605],
    [39.3703274134, -35.364903257, -6.6543490743, -23.9728048165],
];
const DEQUANTIZE: [[f64; 4]; 4] = [
    [0.2227744146, 0.1549679261, 0.1451988946, 0.163127443],
    [0.0771972861, 0.1394629426, 0.2120202157, 0.2591432266],
    [0.7926986636, 0.7963415838, 0.7258694464, 0.6539092497],
    [0.0319417555, -0.1722823173, -0.2758014811, -0.3376131734],
];
const QUANTIZE_OFFSET: f64 = 0.035955884801;

fn combine(columns: &[[f64; 4]; 4], v: [f64; 4]) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (c, x) in columns.iter().zip(v) {
        for j in 0..4 {
            out[j] += c[j] * x;
        }
    }
    out
}

/// Moments (z, z², z³, z⁴) to the stored 16-bit basis (glsl/msm/quantize.glsl's quantizeMoments).
pub fn quantize(moments: [f32; 4]) -> [f32; 4] {
    let mut q = combine(&QUANTIZE, moments.map(f64::from));
    q[0] += QUANTIZE_OFFSET;
    q.map(|c| c as f32)
}

/// The stored basis back to moments (dequantizeMoments).
pub fn dequantize(stored: [f32; 4]) -> [f32; 4] {
    let mut stored = stored.map(f64::from);
    stored[0] -= QUANTIZE_OFFSET;
    combine(&DEQUANTIZE, stored).map(|m| m as f32)
}

/// The moment bias for each storage: 32-bit floats, and the 16-bit optimized basis.
pub const ALPHA_FLOAT32: f32 = 3e-5;
pub const ALPHA_QUANTIZED: f32 = 6e-5;

/// How far a 16-bit storage's shadow factor may stray from RGBA32F's before
/// quantization_error.png counts the pixel as off.
pub const QUANTIZATION_OFF: f32 = 0.05;

/// B2's reconstruction on the CPU, line for line glsl/msm/hamburger.glsl: the shadow intensity
/// (0 = lit) at receiver depth `z` of the filtered moments `b` = (E[z], E[z²], E[z³], E[z⁴]).
pub fn hamburger(moments: [f32; 4], z: f32, alpha: f32) -> f32 {
    let b = moments.map(|m| m + (0.5 - m) * alpha);
    let d2 = b[1] - b[0] * b[0];
    let l32 = (b[2] - b[0] * b[1]) / d2;
    let d3 = b[3] - b[1] * b[1] - l32 * l32 * d2;
    let y2 = (z - b[0]) / d2;
    let y3 = (z * z - b[1] - l32 * (z - b[0])) / d3;
    let c3 = y3;
    let c2 = y2 - l32 * c3;
    let c1 = 1.0 - b[0] * c2 - b[1] * c3;
    let (p, q) = (c2 / c3, c1 / c3);
    let r = (p * p * 0.25 - q).max(0.0).sqrt();
    let (z2, z3) = (-0.5 * p - r, -0.5 * p + r);
    let g = if z <= z2 {
        0.0
    } else if z <= z3 {
        (z * z3 - b[0] * (z + z3) + b[1]) / ((z3 - z2) * (z - z2))
    } else {
        1.0 - (z2 * z3 - b[0] * (z2 + z3) + b[1]) / ((z - z2) * (z - z3))
    };
    g.clamp(0.0, 1.0)
}

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct MsmParams {
    #[command(flatten)]
    #[serde(flatten)]
    pub map: MomentParams,
    /// Moment bias α: the moments are pulled this fraction of the way towards (½, ½, ½, ½) before the reconstruction (default 3e-5 for 32-bit moments, 6e-5 with --quantize)
    #[arg(long, value_parser = ALPHA, add = ALPHA, allow_negative_numbers = true)]
    pub alpha: Option<f32>,
    /// Store the moments in RGBA16 through the paper's optimized basis (64 bits per texel, VSM's memory) instead of RGBA32F
    #[arg(long)]
    pub quantize: bool,
}

/// The technique: its parameters on the family's plumbing ([`Moments`]).
pub type Msm = Moments<MsmParams>;

impl TechniqueBuild for Msm {
    type Params = MsmParams;
    const INFO: TechniqueInfo = INFO;
    const VARIANTS_AT_MAP_SIZE: bool = true;

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: MsmParams) -> anyhow::Result<Self> {
        let storage = if params.quantize { Storage::Optimized16 } else { Storage::Float32 };
        Msm::stored(gpu, scene, light, params, storage)
    }
}

/// How the moments are stored: `--quantize` picks the paper's 16-bit basis; plain 16-bit
/// moments are only `quantization.png`'s counter-example.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Storage {
    Float32,
    Optimized16,
    Plain16,
}

impl Msm {
    pub fn stored(gpu: &Gpu, scene: &Scene, light: Light, params: MsmParams, storage: Storage) -> anyhow::Result<Msm> {
        let format = if storage == Storage::Float32 { glow::RGBA32F } else { glow::RGBA16 };
        let defines: Vec<(&str, String)> =
            if storage == Storage::Optimized16 { vec![("QUANTIZE", "1".to_string())] } else { Vec::new() };
        let shadow = MomentShadow::new(gpu, scene, light, "msm", &params.map, moments::Storage::one(format), &defines)?;
        Ok(Moments { params, stores: (), shadow })
    }

    /// The filtered moments, four floats per texel, GL row order (for tests).
    pub fn moments(&self) -> Vec<[f32; 4]> {
        read_texture_channels(&self.shadow.gl, self.moments_texture(), glow::RGBA, 4)
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect()
    }

    /// This MSM with its moments in `storage`, at that storage's default moment bias.
    fn stored_as(&self, frame: &Frame, storage: Storage) -> anyhow::Result<Msm> {
        let params = MsmParams { quantize: storage != Storage::Float32, alpha: None, ..self.params.clone() };
        Msm::stored(frame.gpu, frame.scene, self.shadow.light(), params, storage)
    }

    /// quantization_error.png: where each 16-bit storage (the optimized basis, plain moments)
    /// differs from RGBA32F on `frame` (|shadow factor at 16 bits − at 32 bits|, amplified
    /// 20x), with the pixels off by more than [`QUANTIZATION_OFF`] and the pixels compared that
    /// its labels print, so that whoever quotes them quotes this very experiment.
    pub fn quantization_error_image(&self, frame: &Frame) -> anyhow::Result<(image::RgbaImage, [usize; 2], usize)> {
        let pass = super::main_pass::MainPass::new(&frame.gpu.gl, frame.view.width, frame.view.height)?;
        let visibility = |storage: Storage| -> anyhow::Result<Vec<f32>> {
            pass.render(frame, &mut self.stored_as(frame, storage)?);
            Ok(pass.visibility())
        };
        let float32 = visibility(Storage::Float32)?;
        let (w, h) = (frame.view.width as u32, frame.view.height as u32);
        let (mut tiles, mut off) = (Vec::new(), [0; 2]);
        for (slot, (storage, name)) in
            [(Storage::Optimized16, "optimized basis"), (Storage::Plain16, "plain moments")].into_iter().enumerate()
        {
            let d: Vec<f32> = visibility(storage)?.iter().zip(&float32).map(|(a, b)| (a - b).abs()).collect();
            off[slot] = d.iter().filter(|x| **x > QUANTIZATION_OFF).count();
            let image =
                image::RgbaImage::from_fn(w, h, |x, y| crate::report::heat_color(20.0 * d[(y * w + x) as usize]));
            let label = format!(
                "RGBA16, {name}: |RGBA32F - it| x 20\n{} of {} px off by more than {QUANTIZATION_OFF}",
                off[slot],
                d.len()
            );
            tiles.push(Some(crate::report::Tile { image, label }));
        }
        Ok((crate::report::grid(tiles, 2, image::Rgba([0, 0, 0, 255])), off, float32.len()))
    }

    pub fn moments_texture(&self) -> &Texture {
        &self.shadow.map.targets[0]
    }

    /// The moment bias in use: `--alpha`, or the default for the storage.
    pub fn alpha(&self) -> f32 {
        self.params.alpha.unwrap_or(if self.params.quantize { ALPHA_QUANTIZED } else { ALPHA_FLOAT32 })
    }
}

impl MomentFilter for Msm {
    // -----------------------------------------------------------------------------------------
    // Shadow pass: four moments; the family's prefilter follows (VSM's)
    // -----------------------------------------------------------------------------------------
    fn store(&self, frame: &Frame) {
        // An empty texel: one occluder at the far side of the box, z = 1.
        let empty = if self.params.quantize { quantize([1.0; 4]) } else { [1.0; 4] };
        self.shadow.store(frame, empty, |_| {});
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: the Hamburger 4MSM reconstruction
    // -----------------------------------------------------------------------------------------
    fn bind_reconstruction(&self, p: &Program) {
        p.set_texture("uMoments", self.moments_texture());
        p.set_f32("uAlpha", self.alpha());
    }

    // -----------------------------------------------------------------------------------------
    // Debug views: 128 bits (RGBA32F) beside 64 (the optimized RGBA16 basis), and where they differ
    // -----------------------------------------------------------------------------------------
    fn pictures(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        let stored = |storage: Storage| move || self.stored_as(frame, storage);
        let quantization = side_by_side(
            frame,
            &[],
            &[
                (&stored(Storage::Float32), &|_| format!("RGBA32F, a = {ALPHA_FLOAT32:e}")),
                (&stored(Storage::Optimized16), &|_| format!("RGBA16, optimized basis, a = {ALPHA_QUANTIZED:e}")),
                (&stored(Storage::Plain16), &|_| format!("RGBA16, plain moments, a = {ALPHA_QUANTIZED:e}")),
            ],
            true,
        )?;
        // At display size the three frames look alike: where they differ, each 16-bit storage's
        // shadow factor against the 32-bit one's.
        let (error, _, _) = self.quantization_error_image(frame)?;
        Ok(vec![("quantization.png".into(), quantization), ("quantization_error.png".into(), error)])
    }

    fn report_extra(&self) -> serde_json::Value {
        serde_json::json!({ "alpha": self.alpha() })
    }
}

#[cfg(test)]
mod tests {
    use super::hamburger;

    /// The reconstruction against brute force: for sampled depth distributions (one to three
    /// clusters, as a blurred texel straddling edges holds), the shadow intensity it gives
    /// never exceeds the true fraction of occluders in front of the receiver by more than the
    /// bias allows: MSM may leak light, it does not invent shadow.
    #[test]
    fn the_reconstruction_bounds_the_shadow_of_sampled_distributions() {
        let mut lcg = crate::scene::Lcg32(7);
        let mut rand = || lcg.uniform();
        let mut worst = 0.0f32;
        for _ in 0..400 {
            let clusters = 1 + (rand() * 3.0) as usize;
            let centres: Vec<f32> = (0..clusters).map(|_| 0.1 + 0.8 * rand()).collect();
            let n = 4 + (rand() * 40.0) as usize;
            let samples: Vec<f32> = (0..n)
                .map(|_| (centres[(rand() * clusters as f32) as usize % clusters] + 0.02 * rand()).min(1.0))
                .collect();
            let m = |k: i32| (samples.iter().map(|z| (*z as f64).powi(k)).sum::<f64>() / n as f64) as f32;
            let moments = [m(1), m(2), m(3), m(4)];
            for k in 0..64 {
                let z = k as f32 / 63.0;
                let g = hamburger(moments, z, 3e-5);
                let shadow = samples.iter().filter(|s| **s < z).count() as f32 / n as f32;
                worst = worst.max(g - shadow);
            }
        }
        eprintln!("largest excess of the reconstructed over the true shadow: {worst}");
        // Measured: 1.4e-5 (the moment bias and float32 rounding).
        assert!(worst < 1e-3, "the reconstruction shows {worst} more shadow than the distribution has");
    }

    /// The 16-bit basis: the CPU twins undo each other, and the moments of every depth in
    /// [0, 1] land inside [0, 1] in every channel, as RGBA16's unsigned normalized channels
    /// need (measured: the channels span exactly 0..1, to 7e-7 of float32 rounding; round trip
    /// error 6e-8, the paper's ten digits).
    #[test]
    fn the_optimized_basis_holds_every_depth_in_unit_channels_and_inverts() {
        let mut span = (f32::INFINITY, f32::NEG_INFINITY);
        let mut worst = 0.0f32;
        for k in 0..=1000 {
            let z = k as f32 / 1000.0;
            let m = [z, z * z, z * z * z, z * z * z * z];
            let q = super::quantize(m);
            for c in q {
                span = (span.0.min(c), span.1.max(c));
            }
            let back = super::dequantize(q);
            worst = back.iter().zip(m).map(|(a, b)| (a - b).abs()).fold(worst, f32::max);
        }
        eprintln!("stored channels span {span:?}, round trip error {worst}");
        assert!(span.0 >= -1e-5 && span.1 <= 1.0 + 1e-5, "channels span {span:?}");
        assert!(worst < 1e-6, "round trip error {worst}");
    }

    /// A single depth z0: lit in front of it, shadowed behind it.
    #[test]
    fn a_single_depth_is_a_step() {
        let z0 = 0.4f32;
        let b = [z0, z0 * z0, z0 * z0 * z0, z0 * z0 * z0 * z0];
        assert!(hamburger(b, 0.35, 3e-5) < 0.01);
        assert!(hamburger(b, 0.5, 3e-5) > 0.95);
    }
}
