//! PCSS's hierarchical blocker search (issue 16): a chain of planes over the depth map, so the
//! main pass skips the blocker taps where a coarse texel shows no blocker can lie.

use crate::gl::{FullscreenTriangle, Gpu, Program, RenderState, Texture};

/// Planes over the depth map, level k's texels 2^k map texels a side, in the mips of one
/// RGBA32F texture (mip k − 2 holds level k, from 2): each texel's plane through the depths under it
/// and how far below it the map may lie. Rebuilt after every shadow pass, one draw a level.
pub(super) struct BlockerChain {
    pub texture: Texture,
    /// One per mip, each drawing that mip.
    pub framebuffers: Vec<crate::gl::Framebuffer>,
    from_depth: Program,
    from_chain: Program,
    triangle: FullscreenTriangle,
}

impl BlockerChain {
    pub fn new(gpu: &Gpu, map_size: i32) -> anyhow::Result<BlockerChain> {
        let gl = &gpu.gl;
        // Level 2 is the map rounded up to a power of two over 4, so every level halves exactly.
        let top = ((map_size as u32).next_power_of_two() / 4).max(1) as i32;
        let bytes = (top as u64).pow(2) * crate::gl::bytes_per_texel(glow::RGBA32F) * 4 / 3;
        crate::gl::reserve(bytes, &format!("the hierarchical blocker search's chain over a {map_size}² map"))?;
        let texture = Texture::new_2d(gl, glow::RGBA32F, top, top);
        texture.allocate_mipmaps();
        let levels = (top as u32).ilog2() as i32 + 1;
        let framebuffers = (0..levels)
            .map(|mip| {
                let side = (top >> mip).max(1);
                crate::gl::Framebuffer::builder(gl, side, side).color_level(&texture, mip).build()
            })
            .collect::<Result<Vec<_>, _>>()?;
        let program = |defines: &[(&str, String)]| {
            crate::shader::program(gl, "common/fullscreen.vert", "pcss/chain.frag", defines)
        };
        Ok(BlockerChain {
            from_depth: program(&[("FROM_DEPTH", "1".into())])?,
            from_chain: program(&[])?,
            texture,
            framebuffers,
            triangle: FullscreenTriangle::new(gl),
        })
    }

    /// Every level from `depth` (the map, read raw), each from the one before.
    pub fn build(&self, depth: &Texture) {
        for (mip, framebuffer) in self.framebuffers.iter().enumerate() {
            framebuffer.begin(RenderState::FULLSCREEN);
            if mip == 0 {
                self.from_depth.bind();
                self.from_depth.set_texture("uDepth", depth);
                self.from_depth.set_i32("uMapSize", depth.width);
            } else {
                // Only the level before is readable while this one is drawn: no feedback loop.
                self.texture.set_level_range(mip as i32 - 1, mip as i32 - 1);
                self.from_chain.bind();
                self.from_chain.set_texture("uChain", &self.texture);
                // The children are level mip + 1's texels: 2^(mip + 1) map texels a side.
                self.from_chain.set_f32("uChildSide", (2u32 << mip) as f32 / depth.width as f32);
            }
            self.triangle.draw();
        }
        self.texture.set_level_range(0, self.framebuffers.len() as i32 - 1);
    }
}
