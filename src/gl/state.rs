//! Render state as a value (three-d's `RenderStates`): a pass names the whole fixed-function
//! state it draws with, and [`RenderState::apply`] sets every part of it, so no pass inherits
//! what the one before left behind — a polygon offset, a clip plane, a seamless-cube-map
//! switch, or the blending and scissor egui's painter leaves on.

use glow::HasContext;

use super::Gl;

/// The depth test; with a test on, depth writes are on too (no pass here tests without
/// writing). `Off` neither tests nor writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DepthTest {
    Off,
    Less,
    /// Reversed depth (PSM's inverted map, cleared to 0).
    Greater,
}

/// glPolygonOffset(slope, constant): the rasteriser's slope-scaled depth bias.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolygonOffset {
    pub slope: f32,
    pub constant: f32,
}

/// Everything a draw depends on beyond its program, textures and framebuffer.
///
/// Blending and the scissor test are always off: none of the passes blend (the shadow
/// factor and lit colour are written, never accumulated), and the only thing that uses
/// them — egui's painter — sets its own and is followed by a pass that applies a state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderState {
    pub depth: DepthTest,
    /// Back-face culling (off everywhere today: the stages have open, one-sided meshes).
    pub cull_back: bool,
    pub polygon_offset: Option<PolygonOffset>,
    /// gl_ClipDistance[0] enabled (PSM keeps only what is in front of the camera's plane).
    pub clip_distance0: bool,
    /// GL_TEXTURE_CUBE_MAP_SEAMLESS: filtering across cube faces, for passes that
    /// sample a cube map (the point light's main pass).
    pub seamless_cube_map: bool,
}

impl RenderState {
    /// Opaque geometry: depth test and writes with LESS, nothing else.
    pub const SCENE: RenderState = RenderState {
        depth: DepthTest::Less,
        cull_back: false,
        polygon_offset: None,
        clip_distance0: false,
        seamless_cube_map: false,
    };

    /// A fullscreen triangle (blurs, reductions, presenting an image): no depth at all.
    pub const FULLSCREEN: RenderState = RenderState { depth: DepthTest::Off, ..RenderState::SCENE };

    pub const fn with_depth(self, depth: DepthTest) -> RenderState {
        RenderState { depth, ..self }
    }

    pub const fn with_polygon_offset(self, slope: f32, constant: f32) -> RenderState {
        RenderState { polygon_offset: Some(PolygonOffset { slope, constant }), ..self }
    }

    pub const fn with_clip_distance0(self) -> RenderState {
        RenderState { clip_distance0: true, ..self }
    }

    pub const fn with_seamless_cube_map(self) -> RenderState {
        RenderState { seamless_cube_map: true, ..self }
    }

    /// Sets every part of the state, whatever was set before.
    pub fn apply(&self, gl: &Gl) {
        unsafe {
            set(gl, glow::DEPTH_TEST, self.depth != DepthTest::Off);
            gl.depth_func(if self.depth == DepthTest::Greater { glow::GREATER } else { glow::LESS });
            // Also what glClear of the depth buffer obeys: a pass that clears depth after
            // one that masked it must still clear.
            gl.depth_mask(true);
            set(gl, glow::CULL_FACE, self.cull_back);
            gl.cull_face(glow::BACK);
            match self.polygon_offset {
                Some(o) => {
                    gl.enable(glow::POLYGON_OFFSET_FILL);
                    gl.polygon_offset(o.slope, o.constant);
                }
                None => {
                    gl.disable(glow::POLYGON_OFFSET_FILL);
                    gl.polygon_offset(0.0, 0.0);
                }
            }
            set(gl, glow::CLIP_DISTANCE0, self.clip_distance0);
            set(gl, glow::TEXTURE_CUBE_MAP_SEAMLESS, self.seamless_cube_map);
            gl.disable(glow::BLEND);
            gl.disable(glow::SCISSOR_TEST);
            gl.color_mask(true, true, true, true);
        }
    }
}

fn set(gl: &Gl, capability: u32, on: bool) {
    unsafe {
        if on {
            gl.enable(capability)
        } else {
            gl.disable(capability)
        }
    }
}

/// Clears one rectangle of the bound framebuffer's colour to `rgba` (the split view's
/// divider) with the scissor test, which is off again afterwards.
pub fn clear_rect(gl: &Gl, [x, y, w, h]: [i32; 4], rgba: [f32; 4]) {
    unsafe {
        gl.enable(glow::SCISSOR_TEST);
        gl.scissor(x, y, w, h);
        gl.clear_color(rgba[0], rgba[1], rgba[2], rgba[3]);
        gl.clear(glow::COLOR_BUFFER_BIT);
        gl.disable(glow::SCISSOR_TEST);
    }
}
