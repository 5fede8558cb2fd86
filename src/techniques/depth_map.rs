//! # The depth-map family: a depth map the light renders, compared in the main pass
//!
//! Every technique that stores depth and compares against it (slides D1–D7, F1–F6, L1–L4,
//! the cascades, B3's PCSS and B6's bias methods) draws the scene's depth as the light sees
//! it into a GL_DEPTH_COMPONENT texture attached with glFramebufferTexture2D, pushed back by
//! glPolygonOffset against acne. What they share is written here once: the map and its
//! shadow pass ([`DepthMap`]), the polygon offset ([`BiasParams`]), a directional light's
//! fitted box with its map (directional_shadows' `OrthoDepth`), the uniforms of glsl/common/directional.glsl and
//! the light's report. Each technique's file keeps what its slide says differs: which box is
//! fitted (directional_shadows, psm, cascaded_shadows), how the map is sampled and filtered
//! (pcf, pcss) and how the comparison is biased (bias).

use glam::{Mat4, Vec3};
use glow::HasContext;
use serde::Serialize;

use crate::gl::{read_texture_depth, DepthTest, Framebuffer, Gl, Gpu, Program, RenderState, Texture};
use crate::params::Ranged;
use crate::projection::ortho::OrthoFit;
use crate::report::{gray_image, mat4_json};
use crate::scene::Light;
use crate::shader;

use super::Frame;

// ---------------------------------------------------------------------------------------------
// Parameters: the map's side and the polygon offset
// ---------------------------------------------------------------------------------------------

/// Side of a shadow map (or cube face) in texels; the driver's GL_MAX_TEXTURE_SIZE is checked
/// when the map is made.
pub const SHADOW_SIZE: Ranged<u32> = Ranged::whole(16, 65536, 1, "texels").logarithmic();
/// glPolygonOffset's factor.
pub const BIAS_SLOPE: Ranged<f32> = Ranged::real(0.0, 100.0, 0.1, "");
/// glPolygonOffset's units: steps of the depth buffer (a 24-bit one has 16.7 million).
pub const BIAS_CONSTANT: Ranged<f32> = Ranged::real(0.0, 1e6, 0.0, "depth steps").logarithmic();

/// glPolygonOffset in the shadow pass, against acne.
#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct BiasParams {
    /// Slope-scaled depth bias: glPolygonOffset's factor (against acne on sloped receivers)
    #[arg(long, default_value_t = 2.0, value_parser = BIAS_SLOPE, add = BIAS_SLOPE, allow_negative_numbers = true)]
    pub bias_slope: f32,
    /// Constant depth bias: glPolygonOffset's units, in steps of the depth buffer
    #[arg(long, default_value_t = 4.0, value_parser = BIAS_CONSTANT, add = BIAS_CONSTANT, allow_negative_numbers = true)]
    pub bias_constant: f32,
}

/// The depth format of array maps (the cascades): 32-bit float, as the cascades tutorial
/// uses. llvmpipe keeps a 24-bit depth texel in 32 bits beside 8 unused ones; the float
/// format is plain stores. Measured at 5 × 4096² on the cascades tutorial's stage (bench's
/// like-for-like flags, 5 interleaved runs, medians): the pass 146 → 130 ms, its depth-only
/// floor 107 → 92 ms. glPolygonOffset's constant unit follows the float's exponent at the
/// primitive's greatest depth (2^(e − 23)): the 24-bit unit 2^-24 from depth ½ up, finer
/// nearer the light's side of the box; the slope factor, which does most of the work, is
/// the same.
pub const ARRAY_DEPTH_FORMAT: u32 = glow::DEPTH_COMPONENT32F;

/// A depth map and its shadow pass: one GL_DEPTH_COMPONENT24 texture attached with
/// glFramebufferTexture2D, the whole scene drawn into it through the light's matrix; or a 2D
/// array with one framebuffer per layer (glFramebufferTextureLayer), each layer drawn like a
/// 2D map (the cascades).
pub struct DepthMap {
    gl: Gl,
    pub texture: Texture,
    framebuffers: Vec<Framebuffer>,
    /// Every layer attached at once (glFramebufferTexture), for one layered pass.
    layered: Option<Framebuffer>,
    program: Program,
}

impl DepthMap {
    pub fn new(gpu: &Gpu, size: u32) -> anyhow::Result<DepthMap> {
        let what = format!("a {size}² depth map and its readback");
        let size = super::shadow_map_side(gpu, size, 4 + super::readback_bytes(glow::DEPTH_COMPONENT24), &what)?;
        let gl = &gpu.gl;
        let texture = Texture::new_2d(gl, glow::DEPTH_COMPONENT24, size, size);
        let framebuffer = Framebuffer::builder(gl, size, size).depth(&texture).build()?;
        let program = shader::program(gl, "common/depth.vert", "common/depth.frag", &[])?;
        Ok(DepthMap { gl: gl.clone(), texture, framebuffers: vec![framebuffer], layered: None, program })
    }

    /// `layers` maps of `size`² in one GL_TEXTURE_2D_ARRAY (one sampler2DArrayShadow reads
    /// them all), each layer its own framebuffer; with `layered`, also one framebuffer
    /// holding every layer, for [`DepthMap::draw_layered`].
    pub fn new_array(gpu: &Gpu, size: u32, layers: u32, layered: bool) -> anyhow::Result<DepthMap> {
        let what = format!("{layers} {size}² depth layers and a readback");
        let size =
            super::shadow_map_side(gpu, size, 4 * layers as u64 + super::readback_bytes(ARRAY_DEPTH_FORMAT), &what)?;
        let gl = &gpu.gl;
        let texture = Texture::new_2d_array(gl, ARRAY_DEPTH_FORMAT, size, size, layers as i32);
        let framebuffers = (0..layers as i32)
            .map(|layer| Framebuffer::builder(gl, size, size).depth_layer(&texture, layer).build())
            .collect::<Result<Vec<_>, _>>()?;
        let layered =
            if layered { Some(Framebuffer::builder(gl, size, size).depth_layered(&texture).build()?) } else { None };
        let program = shader::program(gl, "common/depth.vert", "common/depth.frag", &[])?;
        Ok(DepthMap { gl: gl.clone(), texture, framebuffers, layered, program })
    }

    /// Every layer of an array map in one pass: `program` (bound, its uniforms set) has a
    /// geometry shader that sends each triangle to the layers through gl_Layer.
    pub fn draw_layered(&self, frame: &Frame, program: &Program, bias: &BiasParams) {
        let Some(framebuffer) = &self.layered else {
            return crate::gl::report_error(&self.gl, "draw_layered on a depth map made without a layered framebuffer");
        };
        framebuffer
            .begin(RenderState::SCENE.with_polygon_offset(bias.bias_slope, bias.bias_constant).with_clip_distance0());
        program.bind();
        unsafe { self.gl.clear(glow::DEPTH_BUFFER_BIT) };
        frame.mesh.draw();
    }

    /// Layer `layer` of an array map, drawn as [`DepthMap::draw`] draws a 2D one.
    pub fn draw_layer(&self, frame: &Frame, layer: usize, view_projection: &Mat4, bias: &BiasParams) {
        self.draw_on(&self.framebuffers[layer], frame, view_projection, bias, false, glam::Vec4::W);
    }

    /// Layer `layer` of an array map cleared to the far plane and nothing drawn: a cascade
    /// that sees none of the scene.
    pub fn clear_layer(&self, layer: usize) {
        self.framebuffers[layer].begin(RenderState::SCENE);
        unsafe { self.gl.clear(glow::DEPTH_BUFFER_BIT) };
    }

    /// The scene's depth through `view_projection`, pushed back by the polygon offset.
    pub fn draw(&self, frame: &Frame, view_projection: &Mat4, bias: &BiasParams) {
        self.draw_ordered(frame, view_projection, bias, false);
    }

    /// As [`DepthMap::draw`]; `inverted` keeps the greatest depth instead (clear to 0,
    /// GL_GREATER, the offset pulled the other way): PSM with the light behind the camera.
    pub fn draw_ordered(&self, frame: &Frame, view_projection: &Mat4, bias: &BiasParams, inverted: bool) {
        self.draw_clipped(frame, view_projection, bias, inverted, glam::Vec4::W);
    }

    /// [`DepthMap::draw_ordered`], keeping only the geometry in front of a world-space plane
    /// (gl_ClipDistance[0]): PSM's w > 0.
    pub fn draw_clipped(
        &self,
        frame: &Frame,
        view_projection: &Mat4,
        bias: &BiasParams,
        inverted: bool,
        clip_plane: glam::Vec4,
    ) {
        self.draw_on(&self.framebuffers[0], frame, view_projection, bias, inverted, clip_plane);
    }

    fn draw_on(
        &self,
        framebuffer: &Framebuffer,
        frame: &Frame,
        view_projection: &Mat4,
        bias: &BiasParams,
        inverted: bool,
        clip_plane: glam::Vec4,
    ) {
        let gl = &self.gl;
        let sign = if inverted { -1.0 } else { 1.0 };
        unsafe {
            framebuffer.begin(
                RenderState::SCENE
                    .with_depth(if inverted { DepthTest::Greater } else { DepthTest::Less })
                    .with_polygon_offset(sign * bias.bias_slope, sign * bias.bias_constant)
                    .with_clip_distance0(),
            );
            self.program.bind();
            gl.clear_depth_f32(if inverted { 0.0 } else { 1.0 });
            gl.clear(glow::DEPTH_BUFFER_BIT);
            gl.clear_depth_f32(1.0);
            self.program.set_mat4("uViewProjection", view_projection);
            self.program.set_vec4("uClipPlane", clip_plane);
        }
        frame.mesh.draw();
    }

    /// The map as the light sees it, top row first, at most 1024² (debug view).
    pub fn image(&self) -> image::RgbaImage {
        let n = self.texture.width as u32;
        let tile = n.min(1024);
        let step = (n / tile).max(1);
        let depth = read_texture_depth(&self.gl, &self.texture, glow::TEXTURE_2D);
        // GL's row 0 is the bottom.
        let values: Vec<f32> = (0..tile * tile)
            .map(|i| depth[(((tile - 1 - i / tile) * step) * n + (i % tile) * step) as usize])
            .collect();
        gray_image(&values, tile, tile)
    }
}

/// The direction of the directional light a technique needs, or the sentence saying so.
pub fn require_directional(light: Light, technique: &str) -> anyhow::Result<Vec3> {
    match light {
        Light::Directional { direction } => Ok(direction.normalize()),
        Light::Point { .. } => anyhow::bail!("{technique} needs a directional light (--light-dir), not a point light"),
    }
}

/// report.json's `light` for a directional light shadowed through the fitted box `fit`.
pub fn directional_light_report(direction: Vec3, fit: &OrthoFit) -> serde_json::Value {
    serde_json::json!({
        "kind": "directional",
        "direction": direction.to_array(),
        "center": fit.center.to_array(),
        "axes": { "x": fit.axes.x.to_array(), "y": fit.axes.y.to_array(), "z": fit.axes.z.to_array() },
        "half_extents": fit.half.to_array(),
        "near": -fit.half.z,
        "far": fit.half.z,
        "view": mat4_json(&fit.view()),
        "projection": mat4_json(&fit.projection()),
    })
}

/// Binds `program` and sets the uniforms of glsl/common/directional.glsl.
pub fn bind_directional(program: &Program, fit: &OrthoFit, direction: Vec3, size: u32) {
    bind_directional_matrix(program, &fit.view_projection(), direction, size);
}

/// As [`bind_directional`] for any world-to-clip matrix (a warped one too).
pub fn bind_directional_matrix(program: &Program, view_projection: &Mat4, direction: Vec3, size: u32) {
    program.bind();
    program.set_mat4("uLightViewProjection", view_projection);
    program.set_vec3("uLightDir", direction);
    program.set_f32("uShadowSize", size as f32);
}
