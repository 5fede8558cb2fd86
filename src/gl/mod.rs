//! RAII wrappers over glow. Each object deletes itself on drop and holds the shared
//! [`Gl`] handle, so examples never juggle raw names. [`Gpu`] is the one current context:
//! the function table, what the driver says about itself, and the `KHR_debug` log that tests
//! read to assert zero GL errors.

mod debug;
mod framebuffer;
mod program;
mod readback;
mod state;
mod texture;
mod timer;
mod vertex_array;

pub use debug::{report_error, DebugLog, DebugMessage};
pub use framebuffer::{Framebuffer, FramebufferBuilder, FramebufferError};
pub use program::Program;
pub use readback::{
    read_depth, read_rgba8, read_rgba_f32, read_texture_channels, read_texture_depth, read_texture_red,
    read_window_rgba8,
};
pub use state::{clear_rect, DepthTest, PolygonOffset, RenderState};
pub use texture::{bytes_per_texel, memory_budget, memory_variable, peak_resident, reserve, reserved, Texture};
pub use timer::TimerQuery;
pub use vertex_array::{FullscreenTriangle, MeshBuffers};

use std::sync::Arc;

use glow::HasContext;

use crate::context::{create_headless, parse_gl_version, Backend, ContextError, NativeContext, MIN_GL};

/// The shared GL function table (an Arc, because egui_glow's painter takes one; it is only
/// ever used on the thread that made the context current).
pub type Gl = Arc<glow::Context>;

/// What the driver reports about itself (it goes into every report).
#[derive(Clone, Debug, serde::Serialize)]
pub struct GlInfo {
    pub renderer: String,
    pub vendor: String,
    pub version: String,
    pub glsl: String,
    pub device: String,
    pub max_texture_size: i32,
    pub max_cube_map_size: i32,
    /// llvmpipe's GL_TIME_ELAPSED under-reports, so its timer figures are only shown beside
    /// CPU times measured with glFinish.
    pub software: bool,
}

impl GlInfo {
    /// Whether the context's version is at least `major.minor`.
    pub fn at_least(&self, major: u32, minor: u32) -> bool {
        crate::context::parse_gl_version(&self.version).is_some_and(|v| v >= (major, minor))
    }
}

/// A current GL context with its debug log. Dropped last, after every object made from it.
pub struct Gpu {
    pub gl: Gl,
    pub info: GlInfo,
    pub backend: Backend,
    pub debug: DebugLog,
    /// Made by [`Gpu::headless`] (counted in LIVE_HEADLESS until dropped).
    headless: bool,
    _native: NativeContext,
}

thread_local! {
    /// Whether this thread holds a headless context (see [`Gpu::headless`]).
    static LIVE_HEADLESS: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

impl Drop for Gpu {
    fn drop(&mut self) {
        if self.headless {
            LIVE_HEADLESS.set(false);
        }
    }
}

impl Gpu {
    /// Makes a headless context on `backend` (EGL device `device`, if given). One at a time
    /// per thread: a context is current from when it is made and none is ever made current
    /// again, so with two alive every GL call — a readback of the older one's frame too —
    /// would go to the newer one, and comparing two frames would compare one with itself.
    pub fn headless(backend: Backend, device: Option<usize>) -> Result<Gpu, ContextError> {
        if LIVE_HEADLESS.get() {
            return Err(ContextError::Unsupported(
                "a headless GL context is already alive on this thread: drop it before making another (GL calls go to the newest)".into(),
            ));
        }
        let (gl, native, device_name) = create_headless(backend, device)?;
        let mut gpu = Gpu::wrap(gl, native, backend, device_name)?;
        LIVE_HEADLESS.set(true);
        gpu.headless = true;
        Ok(gpu)
    }

    /// A context made elsewhere (the viewer's window), current on this thread.
    pub fn wrap(
        mut gl: glow::Context,
        native: NativeContext,
        backend: Backend,
        device_name: String,
    ) -> Result<Gpu, ContextError> {
        let version = unsafe { gl.get_parameter_string(glow::VERSION) };
        match parse_gl_version(&version) {
            Some(v) if v >= MIN_GL => {}
            _ => {
                return Err(ContextError::Unsupported(format!(
                    "{backend} gives OpenGL \"{version}\" but {}.{} core or newer is needed; install a current Mesa (libgl1-mesa-dri)",
                    MIN_GL.0, MIN_GL.1
                )))
            }
        }
        let debug = DebugLog::install(&mut gl);
        let info = unsafe {
            let renderer = gl.get_parameter_string(glow::RENDERER);
            GlInfo {
                software: renderer.contains("llvmpipe") || renderer.contains("softpipe"),
                renderer,
                vendor: gl.get_parameter_string(glow::VENDOR),
                version,
                glsl: gl.get_parameter_string(glow::SHADING_LANGUAGE_VERSION),
                device: device_name,
                max_texture_size: gl.get_parameter_i32(glow::MAX_TEXTURE_SIZE),
                max_cube_map_size: gl.get_parameter_i32(glow::MAX_CUBE_MAP_TEXTURE_SIZE),
            }
        };
        Ok(Gpu { gl: Arc::new(gl), info, backend, debug, headless: false, _native: native })
    }

    /// Waits for the GPU (the timing convention of this project: glFinish around passes).
    pub fn finish(&self) {
        unsafe { self.gl.finish() };
    }

    /// Polls glGetError into the debug log (a backstop for drivers whose KHR_debug is quiet)
    /// and returns every error collected so far.
    pub fn errors(&self) -> Vec<DebugMessage> {
        self.debug.poll_get_error(&self.gl);
        self.debug.errors()
    }
}
