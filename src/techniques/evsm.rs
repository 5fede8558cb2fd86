//! # Exponential variance shadow maps (BEYOND.md B1)
//!
//! **What it fixes.** VSM's light bleeding (V9): where occluders at very different depths
//! share a texel, σ² is large and Chebyshev's bound stays well above 0 in the shadow. EVSM
//! (Lauritzen & McCool 2008) stores the moments of the depth warped through an exponential,
//! p = exp(c⁺·z) with z ∈ [−1, 1]: the warp is steep, so the nearer occluder's spread is tiny
//! beside the receiver's distance in warped space and the bound falls towards 0. EVSM4 also
//! warps with n = −exp(−c⁻·z), which is steep at the other end, and takes the smaller bound.
//!
//! **What it costs.** EVSM2 stores (p, p²) in RG32F, exactly VSM's memory; EVSM4 (p, p², n, n²)
//! in RGBA32F, twice it. Both filter like VSM (the shared prefilter: blur, mipmaps). p² must
//! stay finite in float32: c⁺ (and c⁻) at most about 44 ([`C_FLOAT32_LIMIT`]); above it the
//! far texels overflow to infinity (`overflow.png` shows it, as E4 does for ESM).

use serde::Serialize;

use crate::gl::{read_texture_channels, Gpu, Program};
use crate::params::Ranged;
use crate::report::{grid, Tile};
use crate::scene::{Light, Scene};

use super::moments::{MomentFilter, MomentParams, MomentShadow, Moments, Storage};
use super::vsm::ChebyshevParams;
use super::{Frame, LightKind, MainPass, TechniqueBuild, TechniqueInfo};

/// What the technique is, in the lecture's words: its registry entry's name, slides and light.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "evsm",
    slides: &["B1", "V5", "V9", "E4"],
    light: LightKind::Directional,
    summary: "exponential variance shadow maps: VSM's moments of exponentially warped depth, less light bleeding",
};

/// Above this exponent the map overflows float32: the second moment of the farthest depth is
/// exp(2c), finite up to c = ln(f32::MAX) / 2 = 44.36, and the blur adds two taps before
/// weighting them, which halves the headroom: ln(f32::MAX / 2) / 2 = 44.01. Measured here:
/// the largest finite c⁺ is 44.006 with the blur, 44.360 without.
pub const C_FLOAT32_LIMIT: f32 = 44.0;
/// The exponent `overflow.png` shows past the limit.
pub const OVERFLOWING_C: f32 = 50.0;
/// An exponent c⁺ or c⁻; values past the float32 limit are refused with their sentence.
pub const EXPONENT: Ranged<f32> = Ranged::above(0.0, 100.0, 0.5, "");
/// EVSM2 or EVSM4.
const COMPONENTS: Ranged<u32> = Ranged::whole(2, 4, 2, "moments");

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct EvsmParams {
    /// VSM's bound on each warp (V5, V9)
    #[command(flatten)]
    #[serde(flatten)]
    pub bound: ChebyshevParams,
    #[command(flatten)]
    #[serde(flatten)]
    pub map: MomentParams,
    /// Moments stored: 2 (the positive warp, RG32F: VSM's memory) or 4 (both warps, RGBA32F)
    #[arg(long, default_value_t = 4, value_parser = COMPONENTS, add = COMPONENTS)]
    pub components: u32,
    /// Exponent c⁺ of the positive warp exp(c⁺·z), z in [-1, 1]; float32 holds its square (and the blur's sums) up to 44
    #[arg(long, default_value_t = 40.0, value_parser = EXPONENT, add = EXPONENT, allow_negative_numbers = true)]
    pub c_pos: f32,
    /// Exponent c⁻ of the negative warp -exp(-c⁻·z) (EVSM4)
    #[arg(long, default_value_t = 5.0, value_parser = EXPONENT, add = EXPONENT, allow_negative_numbers = true)]
    pub c_neg: f32,
}

/// The technique: its parameters on the family's plumbing ([`Moments`]).
pub type Evsm = Moments<EvsmParams>;

impl TechniqueBuild for Evsm {
    type Params = EvsmParams;
    const INFO: TechniqueInfo = INFO;
    const VARIANTS_AT_MAP_SIZE: bool = true;

    fn idle_flags(p: &EvsmParams, _light: &Light) -> Vec<super::IdleFlag> {
        super::idle_when(p.components == 2, &["c_neg"], || {
            "it is the negative warp's exponent and --components 2 stores the positive warp alone; add --components 4"
                .to_string()
        })
    }

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: EvsmParams) -> anyhow::Result<Self> {
        for (flag, c) in [("--c-pos", params.c_pos), ("--c-neg", params.c_neg)] {
            if c > C_FLOAT32_LIMIT {
                anyhow::bail!("{flag} {c} overflows float32: the blurred second moment exp(2c) is infinite above c = {C_FLOAT32_LIMIT}; use {flag} {C_FLOAT32_LIMIT} or less");
            }
        }
        Evsm::overflowing(gpu, scene, light, params)
    }
}

impl Evsm {
    /// EVSM with any exponent, even where float32 overflows (the map then holds infinities,
    /// which [`Evsm::non_finite_texels`] counts): the experiment of `overflow.png`.
    pub fn overflowing(gpu: &Gpu, scene: &Scene, light: Light, params: EvsmParams) -> anyhow::Result<Evsm> {
        let format = if params.components == 4 { glow::RGBA32F } else { glow::RG32F };
        let defines = [("COMPONENTS", params.components.to_string())];
        let shadow = MomentShadow::new(gpu, scene, light, "evsm", &params.map, Storage::one(format), &defines)?;
        Ok(Moments { params, stores: (), shadow })
    }

    /// Texels of the moments map with a non-finite component (overflowed warps).
    pub fn non_finite_texels(&self) -> usize {
        let channels = self.params.components as usize;
        let format = if channels == 4 { glow::RGBA } else { glow::RG };
        read_texture_channels(&self.shadow.gl, &self.shadow.map.targets[0], format, channels)
            .chunks_exact(channels)
            .filter(|t| t.iter().any(|v| !v.is_finite()))
            .count()
    }

    /// The map as a `w`×`h` picture (the square map centred, north up): each pixel grey with
    /// the depth its first warped moment stands for, red where any texel it covers holds a
    /// non-finite component.
    pub fn overflow_map(&self, w: u32, h: u32) -> image::RgbaImage {
        let channels = self.params.components as usize;
        let format = if channels == 4 { glow::RGBA } else { glow::RG };
        let texture = &self.shadow.map.targets[0];
        let texels = read_texture_channels(&self.shadow.gl, texture, format, channels);
        let size = texture.width as u32;
        let side = w.min(h).max(1);
        let mut out = image::RgbaImage::from_pixel(w, h, image::Rgba([20, 20, 24, 255]));
        for py in 0..side {
            for px in 0..side {
                let (x0, x1) = (px * size / side, ((px + 1) * size / side).max(px * size / side + 1));
                // GL's rows run bottom to top.
                let (y0, y1) = (py * size / side, ((py + 1) * size / side).max(py * size / side + 1));
                let block = (y0..y1).flat_map(|ty| (x0..x1).map(move |tx| ((size - 1 - ty) * size + tx) as usize));
                let (mut bad, mut z) = (false, 0.0f32);
                for t in block {
                    let texel = &texels[t * channels..(t + 1) * channels];
                    bad |= texel.iter().any(|v| !v.is_finite());
                    // p = exp(c⁺·z), z in [-1, 1].
                    z = (texel[0].max(1e-30).ln() / self.params.c_pos).clamp(-1.0, 1.0);
                }
                let p = if bad {
                    image::Rgba([230, 40, 40, 255])
                } else {
                    let grey = ((z + 1.0) * 0.5 * 230.0) as u8;
                    image::Rgba([grey, grey, grey, 255])
                };
                out.put_pixel((w - side) / 2 + px, (h - side) / 2 + py, p);
            }
        }
        out
    }

    /// The moments map's bytes (without the blur's scratch or mips): EVSM2 = VSM's.
    pub fn moments_bytes(&self) -> u64 {
        self.shadow.map.targets[0].bytes()
    }

    /// The map with its blur's scratch and mips.
    pub fn map_bytes(&self) -> u64 {
        self.shadow.map.bytes()
    }

    pub fn with_exponent(&self, gpu: &Gpu, scene: &Scene, c_pos: f32) -> anyhow::Result<Evsm> {
        Evsm::overflowing(gpu, scene, self.shadow.light(), EvsmParams { c_pos, ..self.params.clone() })
    }

    /// overflow.png, and the non-finite texels its labels print (at the limit, past it), so
    /// that whoever quotes the numbers quotes this very experiment. The frames at and past the
    /// limit look alike (the overflowed texels are where nothing casts, at the far side of the
    /// box), so the maps themselves are shown under them, each overflowed texel red.
    pub fn overflow_image(&self, frame: &Frame) -> anyhow::Result<(image::RgbaImage, [usize; 2])> {
        let (g, s) = (frame.gpu, frame.scene);
        let (mut tiles, mut maps, mut counts) = (Vec::new(), Vec::new(), [0; 2]);
        let pass = MainPass::new(&g.gl, frame.view.width, frame.view.height)?;
        for (slot, c) in [C_FLOAT32_LIMIT, OVERFLOWING_C].into_iter().enumerate() {
            let mut v = self.with_exponent(g, s, c)?;
            pass.render(frame, &mut v);
            let lit = pass.half_size_lit();
            let (w, h) = lit.dimensions();
            let n = v.non_finite_texels();
            counts[slot] = n;
            tiles.push(Some(Tile { image: lit, label: format!("c+ = {c}: the frame") }));
            maps.push(Some(Tile {
                image: v.overflow_map(w, h),
                label: format!("c+ = {c}: the map, {n} non-finite\ntexels red (grey: warped depth)"),
            }));
        }
        tiles.extend(maps);
        Ok((grid(tiles, 2, image::Rgba([20, 20, 24, 255])), counts))
    }
}

impl MomentFilter for Evsm {
    // -----------------------------------------------------------------------------------------
    // Shadow pass: the warped moments; the family's prefilter follows (VSM's)
    // -----------------------------------------------------------------------------------------
    fn store(&self, frame: &Frame) {
        let (c_pos, c_neg) = (self.params.c_pos, self.params.c_neg);
        // An empty texel: one occluder at the far side of the box, z = 1.
        let (p, n) = (c_pos.exp(), -(-c_neg).exp());
        self.shadow.store(frame, [p, p * p, n, n * n], |program| {
            program.set_f32("uCPos", c_pos);
            program.set_f32("uCNeg", c_neg);
        });
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: Chebyshev's bound on each warp, the smaller of the two
    // -----------------------------------------------------------------------------------------
    fn bind_reconstruction(&self, p: &Program) {
        p.set_texture("uMoments", &self.shadow.map.targets[0]);
        p.set_f32("uCPos", self.params.c_pos);
        p.set_f32("uCNeg", self.params.c_neg);
        self.params.bound.bind(p);
    }

    // -----------------------------------------------------------------------------------------
    // Debug view: the exponent at and past the float32 limit
    // -----------------------------------------------------------------------------------------
    fn pictures(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        Ok(vec![("overflow.png".into(), self.overflow_image(frame)?.0)])
    }
}
