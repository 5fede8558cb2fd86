//! Where GL comes from. Every example renders headless by default: EGL on the device platform
//! (no display server, no window, no environment variables) or OSMesa, loaded at run time.
//! Either way the result is a current OpenGL core context (3.3 or newer) wrapped in a
//! [`crate::gl::Gpu`]. A machine that cannot make one gets a [`ContextError`] whose message
//! names the Debian package to install, never a raw EGL code.

mod egl;
mod osmesa;

use std::fmt;

/// Which library provides the GL context.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// EGL device platform with a surfaceless context (Mesa's libEGL).
    Egl,
    /// Mesa's off-screen library `libOSMesa.so.8`.
    Osmesa,
    /// The interactive viewer's window (`--window`), not a headless backend.
    #[value(skip)]
    Window,
}

impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Backend::Egl => "egl",
            Backend::Osmesa => "osmesa",
            Backend::Window => "window",
        })
    }
}

/// Why no GL context could be made; each message is one sentence a user can act on.
#[derive(Debug, thiserror::Error)]
pub enum ContextError {
    #[error("{0}")]
    Missing(String),
    #[error("{0}")]
    Unsupported(String),
}

/// The smallest GL version the renderer needs (core profile).
pub const MIN_GL: (u32, u32) = (3, 3);

/// Environment variable that forces an EGL device by index (same as `--device N`).
pub const DEVICE_ENV: &str = "SHADOWLAB_EGL_DEVICE";

/// Keeps whichever native context is current alive for as long as GL is used.
pub enum NativeContext {
    Egl(egl::EglContext),
    Osmesa(osmesa::OsmesaContext),
    /// A window's context, owned by the viewer (it must outlive every GL object).
    Window,
}

/// Makes a current headless context and returns the GL function table loaded for it.
/// `device` picks an EGL device by index (`--device N`, or `SHADOWLAB_EGL_DEVICE`); without
/// it a hardware device is preferred and Mesa's software device is the fallback.
pub fn create_headless(
    backend: Backend,
    device: Option<usize>,
) -> Result<(glow::Context, NativeContext, String), ContextError> {
    let from_env = std::env::var(DEVICE_ENV).ok().filter(|v| !v.trim().is_empty());
    match backend {
        Backend::Egl => {
            let env_device = match &from_env {
                Some(v) => Some(v.trim().parse::<usize>().map_err(|_| {
                    ContextError::Unsupported(format!("{DEVICE_ENV}='{v}' is not an EGL device number (0, 1, ...)"))
                })?),
                None => None,
            };
            let (gl, ctx, name) = egl::create(device.or(env_device))?;
            Ok((gl, NativeContext::Egl(ctx), name))
        }
        Backend::Osmesa if device.is_some() => Err(ContextError::Unsupported(
            "--device picks an EGL device; OSMesa has none (leave out --device, or use --backend egl)".into(),
        )),
        Backend::Osmesa => {
            if from_env.is_some() {
                eprintln!("warning: {DEVICE_ENV} picks an EGL device and does nothing with --backend osmesa");
            }
            let (gl, ctx) = osmesa::create()?;
            Ok((gl, NativeContext::Osmesa(ctx), "OSMesa".to_string()))
        }
        Backend::Window => {
            Err(ContextError::Unsupported("a window context is made by the viewer (--window), not headless".into()))
        }
    }
}

/// Parses "4.5 (Core Profile) Mesa 22.3.6" or "OpenGL ES 3.2 ..." into (major, minor).
pub fn parse_gl_version(version: &str) -> Option<(u32, u32)> {
    let start = version.find(|c: char| c.is_ascii_digit())?;
    let mut parts = version[start..].split(|c: char| !c.is_ascii_digit());
    let major = parts.next()?.parse().ok()?;
    let minor = parts.next()?.parse().ok()?;
    Some((major, minor))
}

#[cfg(test)]
mod tests {
    #[test]
    fn parses_mesa_version_strings() {
        assert_eq!(super::parse_gl_version("4.5 (Core Profile) Mesa 22.3.6"), Some((4, 5)));
        assert_eq!(super::parse_gl_version("3.3.0 NVIDIA 535.1"), Some((3, 3)));
        assert_eq!(super::parse_gl_version("garbage"), None);
    }
}
