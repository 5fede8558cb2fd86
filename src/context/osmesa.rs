//! OSMesa: Mesa's off-screen renderer, dlopened at run time so that the binary neither links
//! nor needs it unless `--backend osmesa` is asked for. No maintained crate wraps it; the four
//! entry points used here are from Mesa's `GL/osmesa.h`.

use std::ffi::{c_char, c_int, c_uint, c_void, CString};

use libloading::Library;

use super::{ContextError, MIN_GL};

// GL/osmesa.h
const OSMESA_FORMAT: c_int = 0x22;
const OSMESA_RGBA: c_int = 0x1908;
const OSMESA_DEPTH_BITS: c_int = 0x30;
const OSMESA_STENCIL_BITS: c_int = 0x31;
const OSMESA_ACCUM_BITS: c_int = 0x32;
const OSMESA_PROFILE: c_int = 0x33;
const OSMESA_CORE_PROFILE: c_int = 0x34;
const OSMESA_CONTEXT_MAJOR_VERSION: c_int = 0x36;
const OSMESA_CONTEXT_MINOR_VERSION: c_int = 0x37;
const GL_UNSIGNED_BYTE: c_uint = 0x1401;

type CreateContextAttribs = unsafe extern "C" fn(*const c_int, *mut c_void) -> *mut c_void;
type MakeCurrent = unsafe extern "C" fn(*mut c_void, *mut c_void, c_uint, c_int, c_int) -> u8;
type GetProcAddress = unsafe extern "C" fn(*const c_char) -> *const c_void;
type DestroyContext = unsafe extern "C" fn(*mut c_void);

/// The default framebuffer OSMesa renders into; every pass here draws into FBOs instead,
/// so it only has to exist.
const BACKBUFFER: usize = 16;

pub struct OsmesaContext {
    ctx: *mut c_void,
    destroy: DestroyContext,
    _buffer: Vec<u8>,
    _lib: Library,
}

impl Drop for OsmesaContext {
    fn drop(&mut self) {
        unsafe { (self.destroy)(self.ctx) };
    }
}

pub fn create() -> Result<(glow::Context, OsmesaContext), ContextError> {
    let lib = unsafe { Library::new("libOSMesa.so.8") }.map_err(|_| {
        ContextError::Missing(
            "libOSMesa.so.8 could not be loaded; install the Debian package libosmesa6 (or use --backend egl)".into(),
        )
    })?;
    let missing = |name: &str| {
        ContextError::Unsupported(format!(
            "libOSMesa.so.8 lacks {name}; it is older than Mesa 12, install a current libosmesa6"
        ))
    };
    unsafe {
        let create: CreateContextAttribs =
            *lib.get(b"OSMesaCreateContextAttribs\0").map_err(|_| missing("OSMesaCreateContextAttribs"))?;
        let make_current: MakeCurrent = *lib.get(b"OSMesaMakeCurrent\0").map_err(|_| missing("OSMesaMakeCurrent"))?;
        let get_proc: GetProcAddress =
            *lib.get(b"OSMesaGetProcAddress\0").map_err(|_| missing("OSMesaGetProcAddress"))?;
        let destroy: DestroyContext =
            *lib.get(b"OSMesaDestroyContext\0").map_err(|_| missing("OSMesaDestroyContext"))?;

        let mut ctx = std::ptr::null_mut();
        for (major, minor) in [(4, 5), (3, 3)] {
            let attribs = [
                OSMESA_FORMAT,
                OSMESA_RGBA,
                OSMESA_DEPTH_BITS,
                24,
                OSMESA_STENCIL_BITS,
                8,
                OSMESA_ACCUM_BITS,
                0,
                OSMESA_PROFILE,
                OSMESA_CORE_PROFILE,
                OSMESA_CONTEXT_MAJOR_VERSION,
                major,
                OSMESA_CONTEXT_MINOR_VERSION,
                minor,
                0,
            ];
            ctx = create(attribs.as_ptr(), std::ptr::null_mut());
            if !ctx.is_null() {
                break;
            }
        }
        if ctx.is_null() {
            return Err(ContextError::Unsupported(format!(
                "OSMesa cannot create an OpenGL {}.{} core context; install a current libosmesa6",
                MIN_GL.0, MIN_GL.1
            )));
        }
        let mut buffer = vec![0u8; BACKBUFFER * BACKBUFFER * 4];
        if make_current(ctx, buffer.as_mut_ptr().cast(), GL_UNSIGNED_BYTE, BACKBUFFER as c_int, BACKBUFFER as c_int)
            == 0
        {
            destroy(ctx);
            return Err(ContextError::Unsupported("OSMesaMakeCurrent failed".into()));
        }
        let gl = glow::Context::from_loader_function(|name| {
            let name = CString::new(name).unwrap_or_default();
            get_proc(name.as_ptr())
        });
        Ok((gl, OsmesaContext { ctx, destroy, _buffer: buffer, _lib: lib }))
    }
}
