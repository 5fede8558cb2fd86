//! Framebuffers, checked for completeness when built.

use glow::HasContext;

use super::{Gl, RenderState, Texture};

pub struct Framebuffer {
    gl: Gl,
    pub raw: glow::Framebuffer,
    pub width: i32,
    pub height: i32,
}

/// Collects attachments; `build` checks completeness so a bad combination fails at set-up
/// with the GL status named, not as a black image later.
pub struct FramebufferBuilder {
    /// Bytes of the textures attached so far, whole (a cube face attached counts the cube:
    /// an 8192² cube was reported as its one face, 256 MiB, while it holds 1.5 GiB).
    bytes: u64,
    fb: Framebuffer,
    colors: Vec<u32>,
}

impl Framebuffer {
    pub fn builder(gl: &Gl, width: i32, height: i32) -> FramebufferBuilder {
        let raw = unsafe { gl.create_framebuffer() }.expect("glGenFramebuffers cannot fail on a live context");
        unsafe { gl.bind_framebuffer(glow::FRAMEBUFFER, Some(raw)) };
        FramebufferBuilder { fb: Framebuffer { gl: gl.clone(), raw, width, height }, colors: Vec::new(), bytes: 0 }
    }

    /// Starts a pass: binds for drawing, sets the viewport to the whole framebuffer and
    /// applies `state` (all of it, so nothing carries over from the pass before).
    pub fn begin(&self, state: RenderState) {
        unsafe {
            self.gl.bind_framebuffer(glow::FRAMEBUFFER, Some(self.raw));
            self.gl.viewport(0, 0, self.width, self.height);
        }
        state.apply(&self.gl);
    }

    /// Attaches one 2D image (a plain texture, or a cube face target such as
    /// GL_TEXTURE_CUBE_MAP_POSITIVE_X + i) with glFramebufferTexture2D (slide P3).
    pub fn attach_2d(&self, attachment: u32, target: u32, texture: &Texture) {
        self.attach_2d_level(attachment, target, texture, 0);
    }

    /// Attaches mip level `level` of a 2D texture (a reduction chain drawn level by level).
    pub fn attach_2d_level(&self, attachment: u32, target: u32, texture: &Texture, level: i32) {
        unsafe {
            self.gl.bind_framebuffer(glow::FRAMEBUFFER, Some(self.raw));
            self.gl.framebuffer_texture_2d(glow::FRAMEBUFFER, attachment, target, Some(texture.raw), level);
        }
    }

    /// Attaches layer `layer` of a 2D array texture with glFramebufferTextureLayer: one
    /// cascade of an array, drawn as if it were a 2D texture.
    pub fn attach_layer(&self, attachment: u32, texture: &Texture, layer: i32) {
        unsafe {
            self.gl.bind_framebuffer(glow::FRAMEBUFFER, Some(self.raw));
            self.gl.framebuffer_texture_layer(glow::FRAMEBUFFER, attachment, Some(texture.raw), 0, layer);
        }
    }

    /// Attaches every layer of an array texture at once (glFramebufferTexture): a layered
    /// framebuffer, whose layer each primitive picks with gl_Layer in a geometry shader.
    pub fn attach_layered(&self, attachment: u32, texture: &Texture) {
        unsafe {
            self.gl.bind_framebuffer(glow::FRAMEBUFFER, Some(self.raw));
            self.gl.framebuffer_texture(glow::FRAMEBUFFER, attachment, Some(texture.raw), 0);
        }
    }

    /// The completeness status, `Ok` when complete.
    pub fn status(&self) -> Result<(), FramebufferError> {
        let status = unsafe {
            self.gl.bind_framebuffer(glow::FRAMEBUFFER, Some(self.raw));
            self.gl.check_framebuffer_status(glow::FRAMEBUFFER)
        };
        match status {
            glow::FRAMEBUFFER_COMPLETE => Ok(()),
            glow::FRAMEBUFFER_INCOMPLETE_ATTACHMENT => Err(FramebufferError::NotRenderable),
            glow::FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT => Err(FramebufferError::NoAttachment),
            glow::FRAMEBUFFER_UNSUPPORTED => Err(FramebufferError::Unsupported),
            s => Err(FramebufferError::Incomplete(s)),
        }
    }
}

/// Why a framebuffer cannot be drawn into, in one sentence each.
#[derive(Debug, thiserror::Error)]
pub enum FramebufferError {
    #[error("framebuffer incomplete: an attachment is not renderable")]
    NotRenderable,
    /// An image the driver could not allocate (a size past its memory) shows only as an
    /// incomplete attachment, so the sentence says how big it was.
    #[error("the driver could not allocate a {width}x{height} render target ({mib:.0} MiB of textures attached to one framebuffer; framebuffer incomplete: an attachment is not renderable): try a smaller --size or --shadow-size")]
    NotAllocated { width: i32, height: i32, mib: f64 },
    #[error("framebuffer incomplete: no attachment")]
    NoAttachment,
    #[error("framebuffer unsupported: this driver cannot render to these formats")]
    Unsupported,
    #[error("framebuffer incomplete (status 0x{0:04X})")]
    Incomplete(u32),
}

impl FramebufferBuilder {
    pub fn color(self, texture: &Texture) -> Self {
        self.color_target(glow::TEXTURE_2D, texture)
    }

    pub fn color_target(mut self, target: u32, texture: &Texture) -> Self {
        let attachment = glow::COLOR_ATTACHMENT0 + self.colors.len() as u32;
        self.fb.attach_2d(attachment, target, texture);
        self.colors.push(attachment);
        self.bytes += texture.bytes();
        self
    }

    /// Mip level `level` of a 2D texture as the next colour attachment; the framebuffer's
    /// size is that level's.
    pub fn color_level(mut self, texture: &Texture, level: i32) -> Self {
        let attachment = glow::COLOR_ATTACHMENT0 + self.colors.len() as u32;
        self.fb.attach_2d_level(attachment, glow::TEXTURE_2D, texture, level);
        self.colors.push(attachment);
        self
    }

    pub fn depth(self, texture: &Texture) -> Self {
        self.depth_target(glow::TEXTURE_2D, texture)
    }

    pub fn depth_target(mut self, target: u32, texture: &Texture) -> Self {
        self.fb.attach_2d(glow::DEPTH_ATTACHMENT, target, texture);
        self.bytes += texture.bytes();
        self
    }

    /// Layer `layer` of an array texture as the next colour attachment.
    pub fn color_layer(mut self, texture: &Texture, layer: i32) -> Self {
        let attachment = glow::COLOR_ATTACHMENT0 + self.colors.len() as u32;
        self.fb.attach_layer(attachment, texture, layer);
        self.colors.push(attachment);
        self.bytes += texture.bytes();
        self
    }

    /// Layer `layer` of a depth array texture as the depth attachment.
    pub fn depth_layer(mut self, texture: &Texture, layer: i32) -> Self {
        self.fb.attach_layer(glow::DEPTH_ATTACHMENT, texture, layer);
        self.bytes += texture.bytes();
        self
    }

    /// Every layer of an array texture as the next colour attachment (layered rendering).
    pub fn color_layered(mut self, texture: &Texture) -> Self {
        let attachment = glow::COLOR_ATTACHMENT0 + self.colors.len() as u32;
        self.fb.attach_layered(attachment, texture);
        self.colors.push(attachment);
        self.bytes += texture.bytes();
        self
    }

    /// Every layer of a depth array texture as the depth attachment (layered rendering).
    pub fn depth_layered(mut self, texture: &Texture) -> Self {
        self.fb.attach_layered(glow::DEPTH_ATTACHMENT, texture);
        self.bytes += texture.bytes();
        self
    }

    /// The completeness of what is attached so far.
    pub fn status(&self) -> Result<(), FramebufferError> {
        unsafe {
            self.fb.gl.bind_framebuffer(glow::FRAMEBUFFER, Some(self.fb.raw));
            if self.colors.is_empty() {
                // Depth-only: no colour buffer to draw or read.
                self.fb.gl.draw_buffer(glow::NONE);
                self.fb.gl.read_buffer(glow::NONE);
            } else {
                self.fb.gl.draw_buffers(&self.colors);
            }
        }
        // An image the driver could not allocate (a size past its memory) shows only as an
        // incomplete attachment, so the sentence says how big it was.
        self.fb.status().map_err(|e| match e {
            FramebufferError::NotRenderable => FramebufferError::NotAllocated {
                width: self.fb.width,
                height: self.fb.height,
                mib: self.bytes as f64 / (1024.0 * 1024.0),
            },
            e => e,
        })
    }

    pub fn build(self) -> Result<Framebuffer, FramebufferError> {
        self.status()?;
        Ok(self.fb)
    }
}

impl Drop for Framebuffer {
    fn drop(&mut self) {
        unsafe { self.gl.delete_framebuffer(self.raw) };
    }
}
