//! Headless EGL: `EGL_EXT_platform_device` gives a display without any window system, and a
//! surfaceless current context renders into framebuffer objects only (glutin's `egl_device`
//! path). Mesa exposes llvmpipe here as a device with `EGL_MESA_device_software`.

use std::ffi::CStr;

use glutin::api::egl::{context::PossiblyCurrentContext, device::Device, display::Display};
use glutin::config::{Api, ConfigSurfaceTypes, ConfigTemplateBuilder};
use glutin::context::{ContextApi, ContextAttributesBuilder, GlProfile, Version};
use glutin::prelude::*;

use super::{ContextError, MIN_GL};

const EGL_PACKAGES: &str = "libegl1 libegl-mesa0 libgl1-mesa-dri";

pub struct EglContext {
    // Field order matters: the context is released before the display that owns it.
    _context: PossiblyCurrentContext,
    _display: Display,
}

pub fn create(forced: Option<usize>) -> Result<(glow::Context, EglContext, String), ContextError> {
    let devices: Vec<Device> = Device::query_devices()
        .map_err(|e| {
            if matches!(e.error_kind(), glutin::error::ErrorKind::NotFound) {
                ContextError::Missing(format!(
                    "libEGL.so.1 could not be loaded; install the Debian packages {EGL_PACKAGES} (or use --backend osmesa)"
                ))
            } else {
                ContextError::Unsupported(format!(
                    "this EGL cannot list devices (EGL_EXT_device_enumeration is missing); install Mesa's EGL with {EGL_PACKAGES} or use --backend osmesa"
                ))
            }
        })?
        .collect();
    if devices.is_empty() {
        return Err(ContextError::Missing(format!(
            "EGL lists no devices; install the Debian packages {EGL_PACKAGES} for Mesa's software renderer"
        )));
    }
    let is_software = |d: &Device| d.extensions().contains("EGL_MESA_device_software");
    let order: Vec<usize> = match forced {
        Some(i) if i < devices.len() => vec![i],
        Some(i) => {
            return Err(ContextError::Unsupported(format!(
                "EGL device {i} does not exist: this machine has {} (0..={})",
                devices.len(),
                devices.len() - 1
            )))
        }
        // Hardware first, then the software device, each in EGL's order.
        None => {
            let mut v: Vec<usize> = (0..devices.len()).filter(|&i| !is_software(&devices[i])).collect();
            v.extend((0..devices.len()).filter(|&i| is_software(&devices[i])));
            v
        }
    };
    let mut last = String::new();
    for i in order {
        match try_device(&devices[i]) {
            Ok((gl, ctx)) => {
                let name = format!("EGL device {i}{}", if is_software(&devices[i]) { " (software)" } else { "" });
                return Ok((gl, ctx, name));
            }
            Err(e) => last = e,
        }
    }
    Err(ContextError::Unsupported(format!(
        "no EGL device gives an OpenGL {}.{} core context ({last}); install {EGL_PACKAGES} or use --backend osmesa",
        MIN_GL.0, MIN_GL.1
    )))
}

fn try_device(device: &Device) -> Result<(glow::Context, EglContext), String> {
    // SAFETY: no native display handle is passed; EGL owns the display it returns.
    let display = unsafe { Display::with_device(device, None) }.map_err(|e| e.to_string())?;
    let template =
        ConfigTemplateBuilder::new().with_surface_type(ConfigSurfaceTypes::empty()).with_api(Api::OPENGL).build();
    let config =
        unsafe { display.find_configs(template) }.map_err(|e| e.to_string())?.next().ok_or("no OpenGL config")?;
    // Ask for 4.5 (debug, so KHR_debug reports everything); accept anything from 3.3 up.
    let mut context = None;
    for (major, minor) in [(4, 5), (4, 3), (3, 3)] {
        let attrs = ContextAttributesBuilder::new()
            .with_profile(GlProfile::Core)
            .with_debug(true)
            .with_context_api(ContextApi::OpenGl(Some(Version::new(major, minor))))
            .build(None);
        if let Ok(c) = unsafe { display.create_context(&config, &attrs) } {
            context = Some(c);
            break;
        }
    }
    let context = context.ok_or("context creation failed")?.make_current_surfaceless().map_err(|e| e.to_string())?;
    let gl = unsafe { glow::Context::from_loader_function_cstr(|name: &CStr| display.get_proc_address(name)) };
    Ok((gl, EglContext { _context: context, _display: display }))
}
