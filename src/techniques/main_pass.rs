//! The main pass every technique shares: the scene seen from the camera, lit by Blinn-Phong
//! with an ambient term, the direct light multiplied by the technique's shadow factor
//! (glsl/common/lighting.glsl). It runs twice a frame: lean, the lit image alone, as an
//! application renders it (the pass `timing_ms` times), then, untimed, the analysis build of
//! the same shader over the same state, which also keeps what the ground truth needs: the
//! shadow factor, the world normal and the depth buffer of the very pixels that were shaded.

use glam::{Mat4, Vec3};
use glow::HasContext;

use crate::gl::{
    read_depth, read_rgba8, read_rgba_f32, Framebuffer, FramebufferError, Gl, Program, RenderState, Texture,
};
use crate::reference::Receivers;
use crate::scene::View;
use crate::shader::ShaderError;

use crate::report::percentile;

use super::{Frame, Technique};

/// Which outputs a main pass writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outputs {
    /// The lit colour (and depth) only: what a frame of an application writes, and what is timed.
    Lean,
    /// Also the shadow factor, the world normal and the technique's measures (ANALYSIS).
    Analysis,
}

/// A technique's main-pass shader built for both [`Outputs`]: the same source, with
/// `ANALYSIS` defined for the second.
pub struct MainProgram {
    lean: Program,
    analysis: Program,
}

impl MainProgram {
    pub fn new(gl: &Gl, vert: &str, frag: &str, defines: &[(&str, String)]) -> Result<MainProgram, ShaderError> {
        let mut with_analysis = defines.to_vec();
        with_analysis.push(("ANALYSIS", "1".into()));
        Ok(MainProgram {
            lean: crate::shader::program(gl, vert, frag, defines)?,
            analysis: crate::shader::program(gl, vert, frag, &with_analysis)?,
        })
    }

    /// The build writing `outputs`, bound.
    pub fn bind(&self, outputs: Outputs) -> &Program {
        let p = match outputs {
            Outputs::Lean => &self.lean,
            Outputs::Analysis => &self.analysis,
        };
        p.bind();
        p
    }
}

pub struct MainPass {
    gl: Gl,
    /// Every output attached: the analysis pass draws here.
    pub framebuffer: Framebuffer,
    /// The lit colour and the depth buffer alone (the same textures): the lean pass.
    lean: Framebuffer,
    _color: Texture,
    _visibility: Texture,
    _normal: Texture,
    _aux: Texture,
    _depth: Texture,
}

/// The sky behind the scene.
const BACKGROUND: [f32; 4] = [0.60, 0.70, 0.84, 1.0];

impl MainPass {
    pub fn new(gl: &Gl, width: i32, height: i32) -> Result<MainPass, FramebufferError> {
        let color = Texture::new_2d(gl, glow::RGBA8, width, height);
        // The shadow factor in full float: the score and the golden buffers read what the
        // shader computed, not an 8-bit rounding of it.
        let visibility = Texture::new_2d(gl, glow::R32F, width, height);
        let normal = Texture::new_2d(gl, glow::RGBA16F, width, height);
        let aux = Texture::new_2d(gl, glow::RGBA32F, width, height);
        let depth = Texture::new_2d(gl, glow::DEPTH_COMPONENT32F, width, height);
        let framebuffer = Framebuffer::builder(gl, width, height)
            .color(&color)
            .color(&visibility)
            .color(&normal)
            .color(&aux)
            .depth(&depth)
            .build()?;
        let lean = Framebuffer::builder(gl, width, height).color(&color).depth(&depth).build()?;
        Ok(MainPass {
            gl: gl.clone(),
            framebuffer,
            lean,
            _color: color,
            _visibility: visibility,
            _normal: normal,
            _aux: aux,
            _depth: depth,
        })
    }

    /// Draws the scene with `technique`'s main-pass program built for `outputs` (bound with
    /// its textures and uniforms) and render state, through the technique's own vertex
    /// stream if it has one, else the scene's.
    pub fn draw(&self, frame: &Frame, technique: &dyn Technique, outputs: Outputs) {
        let gl = &self.gl;
        let target = match outputs {
            Outputs::Lean => &self.lean,
            Outputs::Analysis => &self.framebuffer,
        };
        target.begin(technique.main_state());
        let program = technique.bind_main(frame, outputs);
        unsafe {
            gl.clear_buffer_f32_slice(glow::COLOR, 0, &BACKGROUND);
            if outputs == Outputs::Analysis {
                // Nothing there is nothing in shadow: the background counts as lit.
                gl.clear_buffer_f32_slice(glow::COLOR, 1, &[1.0, 1.0, 1.0, 1.0]);
                gl.clear_buffer_f32_slice(glow::COLOR, 2, &[0.0; 4]);
                gl.clear_buffer_f32_slice(glow::COLOR, 3, &[0.0; 4]);
            }
            gl.clear_buffer_f32_slice(glow::DEPTH, 0, &[1.0]);
        }
        program.set_mat4("uViewProjection", &frame.view.view_projection());
        program.set_vec3("uEyePos", frame.view.eye());
        technique.main_mesh().unwrap_or(frame.mesh).draw();
    }

    /// The shadow-factor texture (the viewer shows it).
    pub fn visibility_texture(&self) -> &Texture {
        &self._visibility
    }

    /// The lit image (top row first).
    pub fn lit(&self) -> image::RgbaImage {
        read_rgba8(&self.gl, &self.framebuffer, 0)
    }
    /// The lit image at half its size in each direction: a tile of a side-by-side picture.
    pub fn half_size_lit(&self) -> image::RgbaImage {
        let (w, h) = (self.framebuffer.width as u32 / 2, self.framebuffer.height as u32 / 2);
        image::imageops::resize(&self.lit(), w, h, image::imageops::FilterType::Triangle)
    }

    /// The shadow factor per pixel, 1 = lit (top row first).
    pub fn visibility(&self) -> Vec<f32> {
        read_rgba_f32(&self.gl, &self.framebuffer, 1).chunks_exact(4).map(|p| p[0]).collect()
    }
    /// World normals per pixel, zero where nothing was drawn (top row first).
    pub fn normals(&self) -> Vec<Vec3> {
        read_rgba_f32(&self.gl, &self.framebuffer, 2).chunks_exact(4).map(|p| Vec3::new(p[0], p[1], p[2])).collect()
    }
    /// The technique's per-pixel measures (see glsl/common/lighting.glsl): r = screen pixels
    /// per shadow-map texel (0 where the technique has no such measure), g = 1 where the
    /// receiver lies inside the shadow map (top row first).
    pub fn aux(&self) -> Vec<[f32; 4]> {
        read_rgba_f32(&self.gl, &self.framebuffer, 3).chunks_exact(4).map(|p| [p[0], p[1], p[2], p[3]]).collect()
    }

    /// D3's effective resolution over the receiver pixels inside the shadow map: median and
    /// 95th percentile of screen pixels per shadow-map texel, and the per-pixel values (0
    /// where none), if the technique measures it.
    pub fn texel_density(&self) -> Option<(f32, f32, Vec<f32>)> {
        let (aux, depth) = (self.aux(), self.depth());
        let per_pixel: Vec<f32> =
            aux.iter().zip(&depth).map(|(a, d)| if *d < 1.0 && a[1] > 0.5 { a[0] } else { 0.0 }).collect();
        let mut values: Vec<f32> = per_pixel.iter().copied().filter(|v| *v > 0.0 && v.is_finite()).collect();
        if values.is_empty() {
            return None;
        }
        Some((percentile(&mut values, 0.5), percentile(&mut values, 0.95), per_pixel))
    }

    /// Renders one whole frame of `technique` (its shadow passes, then this main pass), for
    /// side-by-side pictures of several variants.
    pub fn render(&self, frame: &Frame, technique: &mut dyn Technique) {
        self.render_seen_from(frame, frame, technique);
    }

    /// The shadow passes fitted to `frame`'s camera, the main pass seen from `seen`'s: a
    /// close-up of the shadow map the main view gets.
    pub fn render_seen_from(&self, frame: &Frame, seen: &Frame, technique: &mut dyn Technique) {
        technique.render_shadows(frame, &mut crate::report::Timings::default());
        self.draw(seen, technique, Outputs::Analysis);
    }

    /// Median time of `frames` lean main passes of `technique` (its shadow passes run once
    /// first), each between glFinish calls: for per-mode cost tables.
    pub fn time_main(&self, frame: &Frame, technique: &mut dyn Technique, frames: usize) -> f64 {
        let mut timings = crate::report::Timings::default();
        technique.render_shadows(frame, &mut timings);
        let mut t = crate::report::Timings::default();
        for _ in 0..frames {
            t.time(frame.gpu, "main", || {
                self.draw(frame, technique, Outputs::Lean);
            });
        }
        t.stats("main").map(|s| s.median).unwrap_or(0.0)
    }

    /// Window-space depth per pixel, 1 where nothing was drawn (top row first).
    pub fn depth(&self) -> Vec<f32> {
        read_depth(&self.gl, &self.framebuffer)
    }

    /// The receivers the ground truth traces from: this pass's depth buffer unprojected through
    /// `view`, with its normals.
    pub fn receivers(&self, view: &View) -> Receivers {
        Receivers::from_depth(
            &self.depth(),
            &self.normals(),
            view.width as usize,
            view.height as usize,
            view.view_projection(),
            view.eye(),
            view.camera.near,
        )
    }

    /// A close-up from `view`'s eye onto the shadow edge nearest the centre of this pass's
    /// image (a receiver pixel whose neighbour differs in shadow), with a field of view
    /// `zoom` times narrower: the slides' "texels" pictures. `None` without any edge.
    pub fn zoomed_on_shadow_edge(&self, view: &View, zoom: f32) -> Option<View> {
        let (w, h) = (view.width as usize, view.height as usize);
        let (vis, depth) = (self.visibility(), self.depth());
        let centre = Vec3::new(w as f32 * 0.5, h as f32 * 0.5, 0.0);
        let edge = (1..h - 1)
            .flat_map(|y| (1..w - 1).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let i = y * w + x;
                depth[i] < 1.0
                    && vis[i] < 0.5
                    && [i + 1, i - 1, i + w, i - w].iter().any(|&j| depth[j] < 1.0 && vis[j] >= 0.5)
            })
            .min_by(|a, b| {
                let d = |p: &(usize, usize)| Vec3::new(p.0 as f32, p.1 as f32, 0.0).distance(centre);
                d(a).total_cmp(&d(b))
            })?;
        let (x, y) = edge;
        let ndc = glam::Vec4::new(
            2.0 * (x as f32 + 0.5) / w as f32 - 1.0,
            1.0 - 2.0 * (y as f32 + 0.5) / h as f32,
            2.0 * depth[y * w + x] - 1.0,
            1.0,
        );
        let p = view.view_projection().inverse() * ndc;
        Some(view.looking_at(p.truncate() / p.w, zoom))
    }
}

/// The floor a shadow pass is measured against: plain depth-only draws of the scene (no
/// face re-attachment, no polygon offset, no colour) into 2D depth textures of the same
/// size, one per view, built once. One per view, not one reused: on llvmpipe six draws into
/// one 4096² image cost 82 ms and into six 108–117 ms, the point light's own 106–114 ms (the
/// cost is the memory written, not the attachment change).
pub struct DepthFloor {
    gl: Gl,
    /// One depth image per view drawn, each with its framebuffer.
    targets: Vec<(Texture, Framebuffer)>,
    program: Program,
}

impl DepthFloor {
    /// `images` depth textures of `size`² in the shadow map's `format`, drawn one after another.
    pub fn new(gl: &Gl, size: i32, format: u32, images: usize) -> anyhow::Result<DepthFloor> {
        DepthFloor::sized(gl, size, size, format, images)
    }

    /// `images` targets of `width` x `height` and `format`.
    pub fn sized(gl: &Gl, width: i32, height: i32, format: u32, images: usize) -> anyhow::Result<DepthFloor> {
        // Held beside the technique's own maps, so counted against the budget as they are.
        let bytes = width as u64 * height as u64 * crate::gl::bytes_per_texel(format) * images.max(1) as u64;
        crate::gl::reserve(bytes, &format!("the depth-only floor's {} image(s) of {width}x{height}", images.max(1)))?;
        let targets = (0..images.max(1))
            .map(|_| {
                let depth = Texture::new_2d(gl, format, width, height);
                let framebuffer = Framebuffer::builder(gl, width, height).depth(&depth).build()?;
                Ok((depth, framebuffer))
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let program = crate::shader::program(gl, "common/depth.vert", "common/depth.frag", &[])?;
        Ok(DepthFloor { gl: gl.clone(), targets, program })
    }

    /// What the last draw into the first image left (SDSM's camera depth pre-pass reads it).
    pub fn depth(&self) -> &Texture {
        &self.targets[0].0
    }

    /// One depth-only draw of the scene per matrix, the i-th into image i (modulo their count).
    pub fn draw(&self, frame: &Frame, view_projections: &[Mat4]) {
        self.program.bind();
        for (i, vp) in view_projections.iter().enumerate() {
            self.targets[i % self.targets.len()].1.begin(RenderState::SCENE);
            unsafe { self.gl.clear(glow::DEPTH_BUFFER_BIT) };
            self.program.set_mat4("uViewProjection", vp);
            frame.mesh.draw();
        }
    }
}
