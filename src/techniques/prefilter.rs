//! Prefiltering a filterable shadow map before the main pass (F7): a separable Gaussian blur
//! as its own two passes (across, then down: 2·(2R+1) taps per texel instead of (2R+1)²), then
//! optionally the mip chain (glGenerateMipmap) for trilinear lookups. One implementation for
//! every filterable map (ESM's exp(C·z), VSM's moments, ...), in linear or log space.

use glow::HasContext;

use crate::gl::{Framebuffer, FullscreenTriangle, Gl, Gpu, Program, RenderState, Texture};
use crate::params::Ranged;
use crate::report::Timings;
use crate::shader;

use super::MapInfo;

/// Side of a filterable map: float texels, a blur scratch copy and mipmaps (16384² RG32F is
/// 2 GiB before them).
pub const FILTERABLE_MAP_SIZE: Ranged<u32> = Ranged::whole(16, 16384, 1, "texels").logarithmic();
/// The Gaussian's radius (F7): 2R + 1 taps per pass.
pub const BLUR: Ranged<u32> = Ranged::whole(0, 32, 1, "texels");

pub struct Prefilter {
    pub radius: u32,
    pub mipmaps: bool,
    /// The first pass's output (the map's own format and size, one layer).
    scratch: Texture,
    into_scratch: Framebuffer,
    /// The second pass's target: the map, or each layer of an array map.
    into_map: Vec<Framebuffer>,
    /// The blur reading a 2D texture (the scratch, or a 2D map), and, for an array map, the
    /// first pass reading one of its layers.
    program: Option<Program>,
    array_program: Option<Program>,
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
    /// A prefilter for `map` (a float colour texture, 2D or a 2D array blurred layer by
    /// layer); radius 0 = no blur.
    pub fn new(gpu: &Gpu, map: &Texture, radius: u32, mipmaps: bool, log_space: bool) -> anyhow::Result<Prefilter> {
        let gl = &gpu.gl;
        let array = map.target == glow::TEXTURE_2D_ARRAY;
        if array && mipmaps {
            anyhow::bail!("mipmaps of an array shadow map are not supported");
        }
        let scratch = Texture::new_2d(gl, map.internal_format, map.width, map.height);
        let into_scratch = Framebuffer::builder(gl, map.width, map.height).color(&scratch).build()?;
        let into_map = if array {
            (0..map.layers)
                .map(|layer| Framebuffer::builder(gl, map.width, map.height).color_layer(map, layer).build())
                .collect::<Result<Vec<_>, _>>()?
        } else {
            vec![Framebuffer::builder(gl, map.width, map.height).color(map).build()?]
        };
        let mut defines = vec![("RADIUS", radius.max(1).to_string())];
        if log_space {
            defines.push(("LOG_SPACE", "1".into()));
        }
        let blur = |extra: Option<(&'static str, String)>| -> anyhow::Result<Option<Program>> {
            if radius == 0 {
                return Ok(None);
            }
            let mut defines = defines.clone();
            defines.extend(extra);
            Ok(Some(shader::program(gl, "common/fullscreen.vert", "common/blur.frag", &defines)?))
        };
        let program = blur(None)?;
        let array_program = if array { blur(Some(("ARRAY_SOURCE", "1".into())))? } else { None };
        if mipmaps {
            map.allocate_mipmaps();
        }
        Ok(Prefilter {
            radius,
            mipmaps,
            scratch,
            into_scratch,
            into_map,
            program,
            array_program,
            weights: gaussian_weights(radius.max(1)),
            triangle: FullscreenTriangle::new(gl),
        })
    }

    /// Blurs `map` in place: across into the scratch texture, down back into `map` (each
    /// layer of an array map in turn).
    pub fn blur(&self, map: &Texture) {
        let Some(program) = &self.program else { return };
        for (layer, into_map) in self.into_map.iter().enumerate() {
            match &self.array_program {
                Some(across) => self.pass(across, map, Some(layer), &self.into_scratch, [1, 0]),
                None => self.pass(program, map, None, &self.into_scratch, [1, 0]),
            }
            self.pass(program, &self.scratch, None, into_map, [0, 1]);
        }
    }

    /// One direction of the blur: `source` (its layer `layer`, for an array) into `target`.
    fn pass(&self, program: &Program, source: &Texture, layer: Option<usize>, target: &Framebuffer, dir: [i32; 2]) {
        target.begin(RenderState::FULLSCREEN);
        program.bind();
        program.set_f32_array("uWeights[0]", &self.weights);
        program.set_texture("uSource", source);
        if let Some(layer) = layer {
            program.set_i32("uLayer", layer as i32);
        }
        program.set_ivec2("uDirection", dir);
        self.triangle.draw();
    }

    pub fn bytes(&self) -> u64 {
        if self.program.is_some() {
            self.scratch.bytes()
        } else {
            0
        }
    }
}

/// One or more float colour targets rendered at once (glDrawBuffers) with a depth buffer of
/// their own, each prefiltered the same way: the shadow map of every filterable technique
/// (ESM's exp(C·z0), VSM's moments, the convolution map's Fourier coefficients).
pub struct FilterableMap {
    gl: Gl,
    /// The colour targets; one 2D array for an array map.
    pub targets: Vec<Texture>,
    /// The depth buffer the targets were drawn with.
    pub depth: Texture,
    /// One framebuffer, or one per layer of an array map.
    framebuffers: Vec<Framebuffer>,
    /// Every layer of an array map attached at once (its depth then an array too).
    layered: Option<Framebuffer>,
    prefilters: Vec<Prefilter>,
    pub blur_radius: u32,
    pub mipmaps: bool,
}

impl FilterableMap {
    /// `count` targets of `format`, `size`², blurred with `blur` (0 = off) and mipmapped if
    /// asked; `log_space` blurs logarithms (ESM).
    pub fn new(
        gpu: &Gpu,
        format: u32,
        size: u32,
        count: usize,
        blur: u32,
        mipmaps: bool,
        log_space: bool,
    ) -> anyhow::Result<FilterableMap> {
        // Each target with its mip chain (a third more) if asked and its own blur scratch
        // (every target has a Prefilter), the depth buffer, a readback.
        let texel = crate::gl::bytes_per_texel(format);
        let chain = if mipmaps { (4 * texel).div_ceil(3) } else { texel };
        let per_texel = count as u64 * (chain + texel) + 4 + super::readback_bytes(format);
        let what = format!("{count} filterable {size}² map(s), their blur scratch and a readback");
        let size = super::shadow_map_side(gpu, size, per_texel, &what)?;
        let gl = &gpu.gl;
        let targets: Vec<Texture> = (0..count).map(|_| Texture::new_2d(gl, format, size, size)).collect();
        let depth = Texture::new_2d(gl, glow::DEPTH_COMPONENT24, size, size);
        let mut builder = Framebuffer::builder(gl, size, size);
        for t in &targets {
            builder = builder.color(t);
        }
        let framebuffer = builder.depth(&depth).build()?;
        FilterableMap::finish(gpu, targets, depth, (vec![framebuffer], None), blur, mipmaps, log_space)
    }

    /// One target of `format`: a 2D array of `layers` maps of `size`² (cascades), each layer
    /// drawn and blurred on its own and all read through one sampler2DArray; with
    /// `layered`, also one framebuffer holding every layer (and a depth array to match) for
    /// [`FilterableMap::render_layered`].
    pub fn new_array(
        gpu: &Gpu,
        format: u32,
        size: u32,
        layers: u32,
        layered: bool,
        blur: u32,
        log_space: bool,
    ) -> anyhow::Result<FilterableMap> {
        let depth_layers = if layered { layers as u64 } else { 1 };
        let per_texel =
            (layers as u64 + 1) * crate::gl::bytes_per_texel(format) + 4 * depth_layers + super::readback_bytes(format);
        let what = format!("{layers} filterable {size}² layers, a blur scratch and a readback");
        let size = super::shadow_map_side(gpu, size, per_texel, &what)?;
        let gl = &gpu.gl;
        let target = Texture::new_2d_array(gl, format, size, size, layers as i32);
        let (framebuffers, depth, layered) = if layered {
            // A layered framebuffer's attachments are all layered: the depth is an array too.
            let depth = Texture::new_2d_array(gl, glow::DEPTH_COMPONENT24, size, size, layers as i32);
            let per_layer = (0..layers as i32)
                .map(|l| Framebuffer::builder(gl, size, size).color_layer(&target, l).depth_layer(&depth, l).build())
                .collect::<Result<Vec<_>, _>>()?;
            let all = Framebuffer::builder(gl, size, size).color_layered(&target).depth_layered(&depth).build()?;
            (per_layer, depth, Some(all))
        } else {
            let depth = Texture::new_2d(gl, glow::DEPTH_COMPONENT24, size, size);
            let per_layer = (0..layers as i32)
                .map(|l| Framebuffer::builder(gl, size, size).color_layer(&target, l).depth(&depth).build())
                .collect::<Result<Vec<_>, _>>()?;
            (per_layer, depth, None)
        };
        FilterableMap::finish(gpu, vec![target], depth, (framebuffers, layered), blur, false, log_space)
    }

    fn finish(
        gpu: &Gpu,
        targets: Vec<Texture>,
        depth: Texture,
        (framebuffers, layered): (Vec<Framebuffer>, Option<Framebuffer>),
        blur: u32,
        mipmaps: bool,
        log_space: bool,
    ) -> anyhow::Result<FilterableMap> {
        let gl = &gpu.gl;
        let prefilters = targets
            .iter()
            .map(|t| Prefilter::new(gpu, t, blur, mipmaps, log_space))
            .collect::<anyhow::Result<Vec<_>>>()?;
        for t in &targets {
            t.set_filter(if mipmaps { glow::LINEAR_MIPMAP_LINEAR } else { glow::LINEAR }, glow::LINEAR);
        }
        Ok(FilterableMap {
            gl: gl.clone(),
            targets,
            depth,
            framebuffers,
            layered,
            prefilters,
            blur_radius: blur,
            mipmaps,
        })
    }

    /// Every layer of an array map in one pass: `program` (bound, its uniforms set) has a
    /// geometry shader that sends each triangle to the layers through gl_Layer.
    pub fn render_layered(&self, frame: &super::Frame, program: &Program, clear: [f32; 4]) {
        let Some(framebuffer) = &self.layered else {
            return crate::gl::report_error(&self.gl, "render_layered on a map made without a layered framebuffer");
        };
        self.draw_into(framebuffer, frame, program, clear);
    }

    /// Draws the scene with `program` (bound, its uniforms set) into every target at once,
    /// after clearing each to `clear` (what an empty texel means) and depth to 1.
    pub fn render(&self, frame: &super::Frame, program: &Program, clear: [f32; 4]) {
        self.render_layer(frame, 0, program, clear);
    }

    /// [`FilterableMap::render`] into layer `layer` of an array map.
    pub fn render_layer(&self, frame: &super::Frame, layer: usize, program: &Program, clear: [f32; 4]) {
        self.draw_into(&self.framebuffers[layer], frame, program, clear);
    }

    /// Layer `layer` of an array map cleared to `clear` and nothing drawn: a cascade that
    /// sees none of the scene.
    pub fn clear_layer(&self, layer: usize, clear: [f32; 4]) {
        self.framebuffers[layer].begin(RenderState::SCENE);
        self.clear(clear);
    }

    fn draw_into(&self, framebuffer: &Framebuffer, frame: &super::Frame, program: &Program, clear: [f32; 4]) {
        framebuffer.begin(RenderState::SCENE);
        program.bind();
        self.clear(clear);
        frame.mesh.draw();
    }

    /// Every target to `clear` (what an empty texel means), depth to 1, in the bound framebuffer.
    fn clear(&self, clear: [f32; 4]) {
        let gl = &self.gl;
        unsafe {
            for i in 0..self.targets.len() {
                gl.clear_buffer_f32_slice(glow::COLOR, i as u32, &clear);
            }
            gl.clear_buffer_f32_slice(glow::DEPTH, 0, &[1.0]);
        }
    }

    /// F7: blur every target, then build their mip chains; timed as "prefilter_blur",
    /// "prefilter_mipmaps" and their sum "prefilter".
    pub fn prefilter(&self, gpu: &Gpu, timings: &mut Timings) {
        let mut total = 0.0;
        if self.blur_radius > 0 {
            timings
                .time(gpu, "prefilter_blur", || self.targets.iter().zip(&self.prefilters).for_each(|(t, p)| p.blur(t)));
            total += timings.last("prefilter_blur").unwrap_or(0.0);
        }
        if self.mipmaps {
            timings.time(gpu, "prefilter_mipmaps", || self.targets.iter().for_each(Texture::generate_mipmaps));
            total += timings.last("prefilter_mipmaps").unwrap_or(0.0);
        }
        if self.blur_radius > 0 || self.mipmaps {
            timings.record("prefilter", total);
        }
    }

    /// The targets with their mip chains, and the blur's scratch textures.
    pub fn bytes(&self) -> u64 {
        let levels = if self.mipmaps { 4.0 / 3.0 } else { 1.0 };
        let targets: u64 = self.targets.iter().map(|t| (t.bytes() as f64 * levels) as u64).sum();
        targets + self.prefilters.iter().map(Prefilter::bytes).sum::<u64>()
    }

    pub fn shadow_maps(&self) -> Vec<MapInfo> {
        let t = &self.targets[0];
        vec![MapInfo {
            mipmaps: Some(self.mipmaps),
            bytes: self.bytes(),
            note: Some("bytes: every target with its mip chain, plus the blur's scratch textures"),
            ..MapInfo::of("2d", t, self.targets.len() as i32)
        }]
    }
}
