//! # Screen-space ambient occlusion (slides A3–A10)
//!
//! **What it does.** Ambient light comes from everywhere (A1), and SSAO (Crytek, Mittring
//! 2007) shadows it on the fly from what reaches the screen only (A3, A4): the volume of a
//! sphere or hemisphere around the pixel that the depth buffer's surfaces fill (A5), by Monte
//! Carlo over a fixed set of points (A6) passed as a small texture (A7). Passes: a G-buffer
//! (view-space position and normal), the SSAO pass, an optional blur, the composite
//! (ambient × AO, A2).
//!
//! **Banding to noise to blur (A8–A10).** The same N points everywhere give K/N, N + 1 values:
//! bands (`--rotation off`). Turning the set about the normal by a per-pixel angle — from a
//! 4×4 noise texture (`texture`) or a hash of the pixel (`hash`) — trades the bands for noise
//! (A9), which a blur the size of the noise tile removes (`--blur box`), or a depth-aware one
//! (`--blur bilateral`). `banding.png`, `noise.png`, `blurred.png` are the slide's three.
//!
//! **What it costs.** N texture reads per pixel per frame, a blur, and parameters tuned to the
//! scene (radius, bias): the ray-traced AO at the same radius scores it (`--reference`).

use glam::{Vec2, Vec3};
use glow::HasContext;
use serde::Serialize;

use crate::gl::{read_texture_red, Framebuffer, FullscreenTriangle, Gl, Gpu, Program, RenderState, Texture};
use crate::params::{Ranged, LENGTH};
use crate::report::{gray_image, Timings};
use crate::scene::{Light, Scene};
use crate::shader;

use super::depth_map::require_directional;
use super::{Frame, LightKind, MainProgram, MapInfo, Outputs, Technique, TechniqueBuild, TechniqueInfo};

/// What the technique is, in the lecture's words: its registry entry's name, slides and light.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "ssao",
    slides: &["A3", "A4", "A5", "A6", "A7", "A8", "A9", "A10"],
    light: LightKind::Ambient,
    summary: "screen-space ambient occlusion: a fixed point set tested against the depth buffer, rotated and blurred",
};

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Variant {
    /// Points in the normal-oriented hemisphere (A5, A6).
    Hemisphere,
    /// Crytek's original: points in the whole sphere, no normals (A4).
    Crytek,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Rotation {
    /// The same set everywhere: banding (A8).
    Off,
    /// A tiled 4x4 texture of random angles (A9).
    Texture,
    /// A hash of the pixel's coordinates (A9).
    Hash,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Blur {
    Off,
    /// The mean over the 4x4 noise tile.
    Box,
    /// Depth-aware 5x5 Gaussian.
    Bilateral,
}

/// The side of the rotation noise tile.
pub const NOISE_TILE: i32 = 4;

/// A6's N: the kernel texture holds at most 256 points.
const SAMPLES: Ranged<u32> = Ranged::whole(1, 256, 1, "points per pixel").logarithmic();
const BIAS: Ranged<f32> = Ranged::real(0.0, 1e6, 0.0, "scene units").logarithmic();
const SEED: Ranged<u32> = Ranged::whole(0, u32::MAX, 1, "");

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct SsaoParams {
    /// hemisphere (normal-oriented, A5) or crytek (whole sphere, no normals, A4)
    #[arg(long, value_enum, default_value_t = Variant::Hemisphere)]
    pub variant: Variant,
    /// Points per pixel N (A6)
    #[arg(long, default_value_t = 16, value_parser = SAMPLES, add = SAMPLES)]
    pub samples: u32,
    /// Radius of the sphere/hemisphere, scene units
    #[arg(long, default_value_t = 0.5, value_parser = LENGTH, add = LENGTH, allow_negative_numbers = true)]
    pub radius: f32,
    /// Depth bias against self-occlusion, scene units
    #[arg(long, default_value_t = 0.02, value_parser = BIAS, add = BIAS, allow_negative_numbers = true)]
    pub bias: f32,
    /// Per-pixel rotation of the point set: off (banding, A8), texture or hash (noise, A9)
    #[arg(long, value_enum, default_value_t = Rotation::Texture)]
    pub rotation: Rotation,
    /// Blur of the AO buffer: off, box (the noise tile) or bilateral (depth-aware)
    #[arg(long, value_enum, default_value_t = Blur::Box)]
    pub blur: Blur,
    /// Fade out occluders much nearer the camera than the radius (so distant depth discontinuities do not darken); off counts every occluded point fully
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set, value_name = "BOOL")]
    pub range_check: bool,
    /// Seed of the fixed point set (A7)
    #[arg(long, value_parser = SEED, add = SEED, default_value_t = 7)]
    pub seed: u32,
}

/// A7: the fixed point set, from `seed`: N points in the unit hemisphere (z ≥ 0, around the
/// normal) or the unit ball, denser near the centre (scale lerp(0.1, 1, (i/N)²)) so near
/// geometry counts more.
pub fn kernel(n: usize, variant: Variant, seed: u32) -> Vec<Vec3> {
    let mut lcg = crate::scene::Lcg32(seed.wrapping_mul(747796405).wrapping_add(2891336453));
    let mut rand = || lcg.uniform();
    (0..n)
        .map(|i| {
            let mut p;
            loop {
                p = Vec3::new(rand() * 2.0 - 1.0, rand() * 2.0 - 1.0, rand() * 2.0 - 1.0);
                if variant == Variant::Hemisphere {
                    p.z = p.z.abs().max(0.05);
                }
                if p.length() <= 1.0 && p.length() > 0.05 {
                    break;
                }
            }
            let t = i as f32 / n as f32;
            p * (0.1 + 0.9 * t * t)
        })
        .collect()
}

/// The screen-sized buffers, made for the size of the first frame they serve.
struct ScreenTargets {
    size: (i32, i32),
    position: Texture,
    normal: Texture,
    _depth: Texture,
    gbuffer: Framebuffer,
    ao: Texture,
    ao_fb: Framebuffer,
    blurred: Texture,
    blurred_fb: Framebuffer,
}

impl ScreenTargets {
    fn new(gl: &Gl, w: i32, h: i32) -> Result<ScreenTargets, crate::gl::FramebufferError> {
        let position = Texture::new_2d(gl, glow::RGBA32F, w, h);
        let normal = Texture::new_2d(gl, glow::RGBA16F, w, h);
        let depth = Texture::new_2d(gl, glow::DEPTH_COMPONENT32F, w, h);
        let gbuffer = Framebuffer::builder(gl, w, h).color(&position).color(&normal).depth(&depth).build()?;
        let ao = Texture::new_2d(gl, glow::R32F, w, h);
        let ao_fb = Framebuffer::builder(gl, w, h).color(&ao).build()?;
        let blurred = Texture::new_2d(gl, glow::R32F, w, h);
        let blurred_fb = Framebuffer::builder(gl, w, h).color(&blurred).build()?;
        Ok(ScreenTargets { size: (w, h), position, normal, _depth: depth, gbuffer, ao, ao_fb, blurred, blurred_fb })
    }
}

/// The screen-space pipeline SSAO and GTAO share: the G-buffer of view-space positions and
/// normals (A3, A4), the technique's AO pass into a screen-size buffer, the blur (A9, A10)
/// and the composite (ambient × AO, A2).
pub struct ScreenPasses {
    gl: Gl,
    targets: Option<ScreenTargets>,
    gbuffer_program: Program,
    blur_program: Option<Program>,
    main_program: MainProgram,
    triangle: FullscreenTriangle,
}

impl ScreenPasses {
    pub fn new(gl: &Gl, blur: Blur) -> anyhow::Result<ScreenPasses> {
        let blur_program = match blur {
            Blur::Off => None,
            Blur::Box => Some(shader::program(gl, "common/fullscreen.vert", "ssao/blur.frag", &[])?),
            Blur::Bilateral => {
                Some(shader::program(gl, "common/fullscreen.vert", "ssao/blur.frag", &[("BILATERAL", "1".into())])?)
            }
        };
        Ok(ScreenPasses {
            gl: gl.clone(),
            targets: None,
            gbuffer_program: shader::program(gl, "ssao/gbuffer.vert", "ssao/gbuffer.frag", &[])?,
            main_program: MainProgram::new(gl, "common/scene.vert", "ssao/main.frag", &[])?,
            blur_program,
            triangle: FullscreenTriangle::new(gl),
        })
    }

    /// The G-buffer, then the AO pass (timed as `pass`): `program` bound with the G-buffer's
    /// textures, `set` for its own uniforms, over the screen; then the blur.
    pub fn render(
        &mut self,
        frame: &Frame,
        timings: &mut Timings,
        pass: &str,
        program: &Program,
        set: impl FnOnce(&Program),
    ) {
        let gl = &self.gl;
        let size = (frame.view.width, frame.view.height);
        if self.targets.as_ref().is_none_or(|t| t.size != size) {
            match ScreenTargets::new(gl, size.0, size.1) {
                Ok(t) => self.targets = Some(t),
                Err(e) => {
                    // Inside a frame no Result can travel: the example fails on the debug log.
                    crate::gl::report_error(gl, &format!("the AO pass cannot make its screen-size buffers: {e}"));
                    return;
                }
            }
        }
        let Some(t) = &self.targets else { return };
        timings.time(frame.gpu, "gbuffer", || unsafe {
            t.gbuffer.begin(RenderState::SCENE);
            gl.clear_buffer_f32_slice(glow::COLOR, 0, &[0.0; 4]);
            gl.clear_buffer_f32_slice(glow::COLOR, 1, &[0.0; 4]);
            gl.clear_buffer_f32_slice(glow::DEPTH, 0, &[1.0]);
            self.gbuffer_program.bind();
            self.gbuffer_program.set_mat4("uView", &frame.view.view);
            self.gbuffer_program.set_mat4("uProjection", &frame.view.projection);
            frame.mesh.draw();
        });
        timings.time(frame.gpu, pass, || {
            t.ao_fb.begin(RenderState::FULLSCREEN);
            program.bind();
            program.set_texture("uPosition", &t.position);
            program.set_texture("uNormal", &t.normal);
            set(program);
            self.triangle.draw();
        });
        if let Some(blur) = &self.blur_program {
            timings.time(frame.gpu, "blur", || {
                t.blurred_fb.begin(RenderState::FULLSCREEN);
                blur.bind();
                blur.set_texture("uAo", &t.ao);
                blur.set_texture("uPosition", &t.position);
                blur.set_i32("uTile", NOISE_TILE);
                self.triangle.draw();
            });
        }
    }

    /// The composite with the AO term, direct light from `direction` unshadowed.
    pub fn bind_main(&self, outputs: Outputs, direction: Vec3) -> &Program {
        let p = self.main_program.bind(outputs);
        if let Some(ao) = self.final_ao() {
            p.set_texture("uAo", ao);
            p.set_vec2("uViewport", Vec2::new(ao.width as f32, ao.height as f32));
        }
        p.set_vec3("uLightDir", direction);
        p
    }

    fn final_ao(&self) -> Option<&Texture> {
        let t = self.targets.as_ref()?;
        Some(if self.blur_program.is_some() { &t.blurred } else { &t.ao })
    }

    /// The AO term the composite uses (after the blur, if any), GL row order; empty before
    /// the first frame.
    pub fn ao_buffer(&self) -> Vec<f32> {
        self.final_ao().map(|t| read_texture_red(&self.gl, t)).unwrap_or_default()
    }

    /// [`ScreenPasses::ao_buffer`] as a picture, top row first.
    pub fn ao_image(&self) -> image::RgbaImage {
        let Some(t) = self.final_ao() else { return image::RgbaImage::new(1, 1) };
        let (w, h) = (t.width as u32, t.height as u32);
        let ao = self.ao_buffer();
        // GL rows bottom-up: flip for the image.
        let flipped: Vec<f32> =
            (0..h).rev().flat_map(|y| ao[(y * w) as usize..((y + 1) * w) as usize].to_vec()).collect();
        gray_image(&flipped, w, h)
    }

    pub fn shadow_maps(&self) -> Vec<MapInfo> {
        let Some(t) = &self.targets else { return Vec::new() };
        [("g-buffer position", &t.position, 1), ("g-buffer normal", &t.normal, 1), ("ao and blurred ao", &t.ao, 2)]
            .into_iter()
            .map(|(kind, texture, layers)| MapInfo {
                bytes: texture.bytes() * layers as u64,
                ..MapInfo::of(kind, texture, layers)
            })
            .collect()
    }
}

/// A screen-space AO technique: its parameters `P`, the directional light of the composite,
/// the passes every one shares ([`ScreenPasses`]: G-buffer, blur, composite), the program that
/// computes its AO term, and what else it keeps `S`. Ssao and gtao are this with their own.
pub struct ScreenAo<P, S = ()> {
    pub params: P,
    /// The direction the composite's direct light travels (the AO term shades the ambient).
    pub direction: Vec3,
    pub screen: ScreenPasses,
    pub program: Program,
    pub keeps: S,
}

impl<P: Serialize, S> ScreenAo<P, S> {
    pub fn ambient_light(&self) -> Light {
        Light::Directional { direction: self.direction }
    }

    /// report.json's `params` and `light`.
    pub fn ambient_report(&self) -> serde_json::Value {
        serde_json::json!({
            "params": self.params,
            "light": { "kind": "ambient (direct light from the directional light, unshadowed)", "direction": self.direction.to_array() },
        })
    }
}

/// What SSAO keeps beyond the shared passes: A7's point set and A9's rotation tile.
pub struct SsaoTextures {
    kernel: Texture,
    noise: Texture,
}

/// The technique: its parameters on the AO family's plumbing ([`ScreenAo`]).
pub type Ssao = ScreenAo<SsaoParams, SsaoTextures>;

impl TechniqueBuild for Ssao {
    type Params = SsaoParams;
    const INFO: TechniqueInfo = INFO;

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: SsaoParams) -> anyhow::Result<Self> {
        let direction = require_directional(light, "ssao")?;
        let _ = scene;
        let gl = &gpu.gl;
        // A7: the points as the texels of an N×1 float texture.
        let points = kernel(params.samples as usize, params.variant, params.seed);
        let kernel_tex = Texture::new_2d(gl, glow::RGBA32F, points.len() as i32, 1);
        upload(gl, &kernel_tex, &points.iter().flat_map(|p| [p.x, p.y, p.z, 0.0]).collect::<Vec<_>>());
        // A9: a 4x4 tile of random rotations (cos, sin), repeated over the screen.
        let noise = Texture::new_2d(gl, glow::RGBA32F, NOISE_TILE, NOISE_TILE);
        let angles = kernel((NOISE_TILE * NOISE_TILE) as usize, Variant::Crytek, params.seed ^ 0x9e37);
        upload(
            gl,
            &noise,
            &angles
                .iter()
                .flat_map(|a| {
                    let t = a.x.atan2(a.y) * 2.0;
                    [t.cos(), t.sin(), 0.0, 0.0]
                })
                .collect::<Vec<_>>(),
        );
        unsafe {
            gl.bind_texture(glow::TEXTURE_2D, Some(noise.raw));
            gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_WRAP_S, glow::REPEAT as i32);
            gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_WRAP_T, glow::REPEAT as i32);
        }
        let mut defines = vec![
            ("SAMPLES", params.samples.to_string()),
            (
                "ROTATION",
                match params.rotation {
                    Rotation::Off => "0",
                    Rotation::Texture => "1",
                    Rotation::Hash => "2",
                }
                .to_string(),
            ),
        ];
        if params.variant == Variant::Hemisphere {
            defines.push(("HEMISPHERE", "1".into()));
        }
        defines.push(("RANGE_CHECK", if params.range_check { "1" } else { "0" }.into()));
        Ok(Ssao {
            program: shader::program(gl, "common/fullscreen.vert", "ssao/ssao.frag", &defines)?,
            screen: ScreenPasses::new(gl, params.blur)?,
            params,
            direction,
            keeps: SsaoTextures { kernel: kernel_tex, noise },
        })
    }
}

fn upload(gl: &Gl, texture: &Texture, data: &[f32]) {
    let bytes: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
    unsafe {
        gl.bind_texture(glow::TEXTURE_2D, Some(texture.raw));
        gl.tex_sub_image_2d(
            glow::TEXTURE_2D,
            0,
            0,
            0,
            texture.width,
            texture.height,
            glow::RGBA,
            glow::FLOAT,
            glow::PixelUnpackData::Slice(Some(&bytes)),
        );
    }
}

impl Ssao {
    /// The AO term the composite uses (after the blur, if any), GL row order; empty before
    /// the first frame.
    pub fn ao_buffer(&self) -> Vec<f32> {
        self.screen.ao_buffer()
    }

    /// A7's point set as the shader reads it: one RGBA32F texel per point (xyz, 0).
    pub fn kernel_texture(&self) -> &Texture {
        &self.keeps.kernel
    }

    fn variant(&self, gpu: &Gpu, scene: &Scene, p: SsaoParams) -> anyhow::Result<Ssao> {
        Ssao::new(gpu, scene, self.light(), p)
    }
}

impl Technique for Ssao {
    fn light(&self) -> Light {
        self.ambient_light()
    }

    fn ao_radius(&self) -> Option<f32> {
        Some(self.params.radius)
    }

    // -----------------------------------------------------------------------------------------
    // G-buffer, SSAO pass, blur: everything from what reaches the screen (A4)
    // -----------------------------------------------------------------------------------------
    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings) {
        let (kernel, noise, params) = (&self.keeps.kernel, &self.keeps.noise, &self.params);
        self.screen.render(frame, timings, "ssao", &self.program, |p| {
            p.set_texture("uKernel", kernel);
            p.set_texture("uNoise", noise);
            p.set_mat4("uProjection", &frame.view.projection);
            p.set_f32("uRadius", params.radius);
            p.set_f32("uBias", params.bias);
        });
    }

    // -----------------------------------------------------------------------------------------
    // Composite: ambient × AO (A2)
    // -----------------------------------------------------------------------------------------
    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        self.screen.bind_main(outputs, self.direction)
    }

    /// A10's three pictures of the AO term.
    fn debug_images(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        let mut out = Vec::new();
        for (file, rotation, blur, samples) in [
            ("banding.png", Rotation::Off, Blur::Off, 8),
            ("noise.png", Rotation::Texture, Blur::Off, self.params.samples),
            ("blurred.png", Rotation::Texture, Blur::Box, self.params.samples),
        ] {
            let p = SsaoParams { rotation, blur, samples, ..self.params.clone() };
            let mut v = self.variant(frame.gpu, frame.scene, p)?;
            v.render_shadows(frame, &mut Timings::default());
            out.push((file.to_string(), v.screen.ao_image()));
        }
        Ok(out)
    }

    fn shadow_maps(&self) -> Vec<MapInfo> {
        self.screen.shadow_maps()
    }

    fn report(&self) -> serde_json::Value {
        self.ambient_report()
    }

    fn shadow_floor(&self) -> Option<(i32, Vec<glam::Mat4>)> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kernel_lies_in_its_hemisphere_or_sphere() {
        for variant in [Variant::Hemisphere, Variant::Crytek] {
            let k = kernel(64, variant, 3);
            assert_eq!(k.len(), 64);
            assert!(k.iter().all(|p| p.length() <= 1.0 + 1e-6));
            if variant == Variant::Hemisphere {
                assert!(k.iter().all(|p| p.z > 0.0));
            } else {
                assert!(k.iter().any(|p| p.z < 0.0));
            }
            assert_eq!(k, kernel(64, variant, 3), "the set is fixed by its seed");
        }
    }
}
