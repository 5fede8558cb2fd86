//! Prefiltering a filterable shadow map before the main pass (F7): a separable Gaussian blur
//! as its own two passes (across, then down: 2·(2R+1) taps per texel instead of (2R+1)²), then
//! optionally the mip chain (glGenerateMipmap) for trilinear lookups. One implementation for
//! every filterable map (ESM's exp(C·z), VSM's moments, ...), in linear or log space.

use glow::HasContext;

use crate::gl::{Framebuffer, FullscreenTriangle, Gl, Gpu, Program, Texture};
use crate::report::Timings;
use crate::shader;

pub struct Prefilter {
    gl: Gl,
    pub radius: u32,
    pub mipmaps: bool,
    /// The first pass's output (the map's own format and size).
    scratch: Texture,
    into_scratch: Framebuffer,
    into_map: Framebuffer,
    program: Option<Program>,
    weights: Vec<f32>,
    triangle: FullscreenTriangle,
}

/// Normalised Gaussian weights for taps 0..=radius (σ = radius / 2, the usual choice that
/// keeps the kernel's tails under 5%).
pub fn gaussian_weights(radius: u32) -> Vec<f32> {
    let sigma = (radius as f32 * 0.5).max(0.5);
    let w: Vec<f32> = (0..=radius).map(|i| (-(i as f32).powi(2) / (2.0 * sigma * sigma)).exp()).collect();
    let total = w[0] + 2.0 * w[1..].iter().sum::<f32>();
    w.iter().map(|x| x / total).collect()
}

impl Prefilter {
    /// A prefilter for `map` (a float colour texture); radius 0 = no blur.
    pub fn new(gpu: &Gpu, map: &Texture, radius: u32, mipmaps: bool, log_space: bool) -> anyhow::Result<Prefilter> {
        let gl = &gpu.gl;
        let scratch = Texture::new_2d(gl, map.internal_format, map.width, map.height);
        let into_scratch = Framebuffer::builder(gl, map.width, map.height).color(&scratch).build().map_err(anyhow::Error::msg)?;
        let into_map = Framebuffer::builder(gl, map.width, map.height).color(map).build().map_err(anyhow::Error::msg)?;
        let mut defines = vec![("RADIUS", radius.max(1).to_string())];
        if log_space {
            defines.push(("LOG_SPACE", "1".into()));
        }
        let program = if radius > 0 { Some(shader::program(gl, "common/fullscreen.vert", "common/blur.frag", &defines)?) } else { None };
        if mipmaps {
            map.allocate_mipmaps();
        }
        Ok(Prefilter { gl: gl.clone(), radius, mipmaps, scratch, into_scratch, into_map, program, weights: gaussian_weights(radius.max(1)), triangle: FullscreenTriangle::new(gl) })
    }

    /// Blurs `map` in place (across into the scratch texture, down back into `map`), then
    /// builds its mip chain; each step timed ("prefilter_blur", "prefilter_mipmaps") and the
    /// whole as "prefilter".
    pub fn apply(&self, gpu: &Gpu, map: &Texture, timings: &mut Timings) {
        let mut total = 0.0;
        if let Some(program) = &self.program {
            total += self.timed(gpu, timings, "prefilter_blur", || {
                unsafe {
                    self.gl.disable(glow::DEPTH_TEST);
                    self.gl.disable(glow::BLEND);
                }
                program.bind();
                program.set_i32("uSource", 0);
                program.set_f32_array("uWeights[0]", &self.weights);
                for (source, target, dir) in [(map, &self.into_scratch, [1, 0]), (&self.scratch, &self.into_map, [0, 1])] {
                    target.bind();
                    source.bind(0);
                    program.set_ivec2("uDirection", dir);
                    self.triangle.draw();
                }
            });
        }
        if self.mipmaps {
            total += self.timed(gpu, timings, "prefilter_mipmaps", || map.generate_mipmaps());
        }
        if self.program.is_some() || self.mipmaps {
            timings.record("prefilter", total);
        }
    }

    fn timed(&self, gpu: &Gpu, timings: &mut Timings, name: &str, f: impl FnOnce()) -> f64 {
        timings.time(gpu, name, f);
        timings.last(name).unwrap_or(0.0)
    }
}
