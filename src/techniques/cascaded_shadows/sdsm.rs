//! SDSM's depth pre-pass and min/max reduction (B4): the camera's depth drawn first, reduced on
//! the GPU to the nearest and farthest depth anything in view has, which the splits divide.

use glam::Vec3;

use crate::gl::{
    read_texture_channels, read_texture_depth, Framebuffer, FullscreenTriangle, Gl, Gpu, Program, RenderState, Texture,
};
use crate::projection::cascades::{clamp_range, shadow_distance};
use crate::report::Timings;
use crate::scene::View;
use crate::shader;
use crate::techniques::{DepthFloor, Frame};

/// This frame's depth range as the camera sees it, clamped to the near plane and the shadow
/// distance (None where nothing is in view), and with `tight` every drawn pixel's world
/// position; `camera_depth` is made (again) at the view's size when it has none of that size.
pub(super) fn measure(
    camera_depth: &mut Option<CameraDepth>,
    frame: &Frame,
    timings: &mut Timings,
    distance: Option<f32>,
    tight: bool,
) -> (Option<(f32, f32)>, Vec<Vec3>) {
    let (w, h) = (frame.view.width, frame.view.height);
    if camera_depth.as_ref().is_none_or(|d| (d.width, d.height) != (w, h)) {
        match CameraDepth::new(frame.gpu, w, h) {
            Ok(d) => *camera_depth = Some(d),
            // Inside a frame no Result can travel: the example fails on the debug log.
            Err(e) => crate::gl::report_error(&frame.gpu.gl, &format!("no SDSM depth pre-pass: {e}")),
        }
    }
    let Some(depth) = camera_depth.as_ref() else { return (None, Vec::new()) };
    timings.time(frame.gpu, "depth_prepass", || depth.draw(frame));
    let cam = &frame.view.camera;
    let distance = shadow_distance(distance, cam.near, cam.far);
    let measured = timings.time(frame.gpu, "depth_reduce", || depth.reduce()).and_then(|(lo, hi)| {
        let (lo, hi) = (frame.view.view_depth(lo), frame.view.view_depth(hi));
        clamp_range(lo, hi, cam.near, distance)
    });
    (measured, if tight { depth.samples(frame.view) } else { Vec::new() })
}

/// The camera's depth buffer and the chain that reduces it to (nearest, farthest): each level
/// keeps the min and max of 4x4 texels of the one before, until one texel is left.
pub(super) struct CameraDepth {
    gl: Gl,
    width: i32,
    height: i32,
    /// The depth pre-pass: the same depth-only draw the shadow passes are timed against.
    prepass: DepthFloor,
    levels: Vec<(Texture, Framebuffer)>,
    reduce_program: Program,
    triangle: FullscreenTriangle,
}

impl CameraDepth {
    fn new(gpu: &Gpu, width: i32, height: i32) -> anyhow::Result<CameraDepth> {
        let gl = &gpu.gl;
        let prepass = DepthFloor::sized(gl, width, height, glow::DEPTH_COMPONENT32F, 1)?;
        // At least one level, so even a 1x1 view is read back as (min, max).
        let mut levels = Vec::new();
        let (mut w, mut h) = (width, height);
        loop {
            (w, h) = ((w + 3) / 4, (h + 3) / 4);
            let t = Texture::new_2d(gl, glow::RG32F, w, h);
            let fb = Framebuffer::builder(gl, w, h).color(&t).build()?;
            levels.push((t, fb));
            if w == 1 && h == 1 {
                break;
            }
        }
        Ok(CameraDepth {
            gl: gl.clone(),
            width,
            height,
            prepass,
            levels,
            reduce_program: shader::program(gl, "common/fullscreen.vert", "cascaded_shadows/reduce.frag", &[])?,
            triangle: FullscreenTriangle::new(gl),
        })
    }

    /// The depth pre-pass: the scene from the camera, depth only.
    fn draw(&self, frame: &Frame) {
        self.prepass.draw(frame, &[frame.view.view_projection()]);
    }

    /// The nearest and farthest window depth of anything drawn; None if nothing was.
    fn reduce(&self) -> Option<(f32, f32)> {
        self.reduce_program.bind();
        let mut source = self.prepass.depth();
        for (i, (target, fb)) in self.levels.iter().enumerate() {
            fb.begin(RenderState::FULLSCREEN);
            self.reduce_program.set_texture("uSource", source);
            self.reduce_program.set_i32("uFromDepth", (i == 0) as i32);
            self.triangle.draw();
            source = target;
        }
        let v = read_texture_channels(&self.gl, source, glow::RG, 2);
        (v[0] <= v[1]).then_some((v[0], v[1]))
    }

    /// World positions of every pixel the pre-pass drew (for the tight partition).
    fn samples(&self, view: &View) -> Vec<Vec3> {
        let depth = read_texture_depth(&self.gl, self.prepass.depth(), glow::TEXTURE_2D);
        let inverse = view.view_projection().inverse();
        let (w, h) = (self.width as usize, self.height as usize);
        depth
            .iter()
            .enumerate()
            .filter(|(_, d)| **d < 1.0)
            .map(|(i, d)| {
                let ndc = Vec3::new(
                    ((i % w) as f32 + 0.5) / w as f32 * 2.0 - 1.0,
                    ((i / w) as f32 + 0.5) / h as f32 * 2.0 - 1.0,
                    d * 2.0 - 1.0,
                );
                inverse.project_point3(ndc)
            })
            .collect()
    }
}
