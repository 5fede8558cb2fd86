//! The interactive viewer (`--window`) and the split compare view (`compare --window`): a
//! resizable window (winit + glutin, GL 3.3+ core, vsync) with an egui panel, the camera
//! under the mouse (drag to orbit, wheel to zoom). `--frames N` closes the window by itself
//! after N frames and leaves a screenshot behind (what CI runs under Xvfb).
//!
//! One shell for both apps — the window and its context, egui's input and painting, the
//! screenshot, the close with its GL-error check, the orbit camera — and each app's frame in
//! the order Sascha Willems' samples keep: present the render, lay out the panel (which only
//! collects actions), act on them, finish (swap, count down).

mod single;
mod split;

pub use single::run;
pub use split::run_compare;

use std::num::NonZeroU32;
use std::path::Path;
use std::process::ExitCode;
use std::rc::Rc;

use glam::Vec3;
use glow::HasContext;
use glutin::config::{Api, ConfigTemplateBuilder, GlConfig};
use glutin::context::{ContextApi, ContextAttributesBuilder, GlProfile, PossiblyCurrentContext, Version};
use glutin::display::{GetGlDisplay, GlDisplay};
use glutin::prelude::{GlSurface, NotCurrentGlContext};
use glutin::surface::{Surface, SwapInterval, WindowSurface};
use glutin_winit::{DisplayBuilder, GlWindow};
use winit::event::{MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::Window;

use crate::context::{Backend, NativeContext};
use crate::gl::{Framebuffer, Gpu, RenderState};
use crate::scene::Camera;

/// The event loop, or the sentence for a machine without a display (issue 42, M7: winit's
/// own error named its source file in the crate registry).
fn event_loop() -> anyhow::Result<EventLoop<()>> {
    let set = |name: &str| std::env::var_os(name).is_some_and(|v| !v.is_empty());
    if !set("DISPLAY") && !set("WAYLAND_DISPLAY") && !set("WAYLAND_SOCKET") {
        anyhow::bail!("--window needs a display, and none is set (DISPLAY, WAYLAND_DISPLAY): run under xvfb-run -a, or leave out --window for the headless run");
    }
    EventLoop::new().map_err(|e| {
        // winit's os errors read "os error at FILE:LINE: what"; the what is the sentence.
        let e = e.to_string();
        let what = e.rsplit_once(": ").map(|(_, what)| what.trim_end_matches([')', '.'])).unwrap_or(&e);
        anyhow::anyhow!(
            "cannot open a window: {what}; is the display server running (DISPLAY set, e.g. under xvfb-run -a)?"
        )
    })
}

/// A viewer's window and GL as `opened`, or, where they failed, None with the failure kept
/// for the exit code and the event loop ended.
fn opened_or_exit<L>(el: &ActiveEventLoop, opened: anyhow::Result<L>, failure: &mut Option<String>) -> Option<L> {
    match opened {
        Ok(live) => Some(live),
        Err(e) => {
            *failure = Some(super::cli::sentence(&e));
            el.exit();
            None
        }
    }
}

/// How a viewer run ends: its failure (a GL error, a window that would not open) or success.
fn exit_code(failure: Option<String>) -> anyhow::Result<ExitCode> {
    match failure {
        Some(e) => Err(anyhow::anyhow!(e)),
        None => Ok(ExitCode::SUCCESS),
    }
}

/// The camera as yaw/pitch/distance about a target.
#[derive(Clone, Copy)]
struct Orbit {
    target: Vec3,
    yaw: f32,
    pitch: f32,
    distance: f32,
    base: Camera,
}

impl Orbit {
    fn from(c: &Camera) -> Orbit {
        let d = c.eye - c.target;
        Orbit {
            target: c.target,
            yaw: d.x.atan2(d.z),
            pitch: (d.y / d.length()).asin(),
            distance: d.length(),
            base: *c,
        }
    }

    fn camera(&self) -> Camera {
        let dir = Vec3::new(self.yaw.sin() * self.pitch.cos(), self.pitch.sin(), self.yaw.cos() * self.pitch.cos());
        Camera { eye: self.target + dir * self.distance, target: self.target, ..self.base }
    }

    /// A mouse drag of (dx, dy) pixels turns the camera about its target.
    fn drag(&mut self, dx: f64, dy: f64) {
        self.yaw -= (dx * 0.01) as f32;
        self.pitch = (self.pitch + (dy * 0.01) as f32).clamp(-1.5, 1.5);
    }

    /// The mouse wheel moves the camera towards or away from its target.
    fn wheel(&mut self, delta: MouseScrollDelta) {
        let lines = match delta {
            MouseScrollDelta::LineDelta(_, y) => y,
            MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
        };
        self.distance = (self.distance * (1.0 - 0.1 * lines)).max(0.2);
    }
}

/// The window, its GL context and egui: what both apps draw with. Fields drop in order: the
/// painter's GL objects (destroyed in `close`) before the context, the context before the
/// window.
struct Shell {
    painter: egui_glow::Painter,
    egui: egui_winit::State,
    gpu: Rc<Gpu>,
    surface: Surface<WindowSurface>,
    context: PossiblyCurrentContext,
    window: Window,
    /// Frames until a `--frames` run closes (None: until the user does).
    frames_left: Option<u32>,
}

impl Shell {
    /// A window with a current GL 3.3+ core context (4.5 asked), vsync on, the GPU wrapped,
    /// and egui ready to paint into it.
    fn open(el: &ActiveEventLoop, (w, h): (u32, u32), title: &str, frames: Option<u32>) -> anyhow::Result<Shell> {
        let attrs = Window::default_attributes().with_title(title).with_inner_size(winit::dpi::PhysicalSize::new(w, h));
        let template = ConfigTemplateBuilder::new().with_api(Api::OPENGL).with_depth_size(24);
        let (window, config) = DisplayBuilder::new()
            .with_window_attributes(Some(attrs))
            .build(el, template, |configs| {
                configs
                    .reduce(|a, b| if b.num_samples() < a.num_samples() { b } else { a })
                    .expect("at least one GL config")
            })
            .map_err(|e| anyhow::anyhow!("no OpenGL config for a window: {e}"))?;
        let window = window.ok_or_else(|| anyhow::anyhow!("the window could not be created"))?;
        let display = config.display();
        let raw =
            raw_window_handle::HasWindowHandle::window_handle(&window).map_err(|e| anyhow::anyhow!("{e}"))?.as_raw();
        let mut context = None;
        for (major, minor) in [(4, 5), (3, 3)] {
            let a = ContextAttributesBuilder::new()
                .with_profile(GlProfile::Core)
                .with_debug(true)
                .with_context_api(ContextApi::OpenGl(Some(Version::new(major, minor))))
                .build(Some(raw));
            if let Ok(c) = unsafe { display.create_context(&config, &a) } {
                context = Some(c);
                break;
            }
        }
        let context = context.ok_or_else(|| anyhow::anyhow!("no OpenGL 3.3 core context for the window"))?;
        let surface_attrs = window.build_surface_attributes(Default::default()).map_err(|e| anyhow::anyhow!("{e}"))?;
        let surface =
            unsafe { display.create_window_surface(&config, &surface_attrs) }.map_err(|e| anyhow::anyhow!("{e}"))?;
        let context = context.make_current(&surface).map_err(|e| anyhow::anyhow!("{e}"))?;
        // Without vsync the loop only runs faster; nothing to report.
        let _ = surface.set_swap_interval(&context, SwapInterval::Wait(NonZeroU32::MIN));
        let gl = unsafe { glow::Context::from_loader_function_cstr(|s| display.get_proc_address(s)) };
        let gpu = Rc::new(Gpu::wrap(gl, NativeContext::Window, Backend::Window, "window".into())?);
        let painter =
            egui_glow::Painter::new(gpu.gl.clone(), "", None, false).map_err(|e| anyhow::anyhow!("egui_glow: {e}"))?;
        let egui = egui_winit::State::new(
            egui::Context::default(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            None,
        );
        Ok(Shell { painter, egui, gpu, surface, context, window, frames_left: frames })
    }

    /// The window's size in pixels.
    fn size(&self) -> (i32, i32) {
        let s = self.window.inner_size();
        (s.width as i32, s.height as i32)
    }

    /// Starts drawing into the window: its framebuffer bound, cleared to the backdrop.
    fn begin(&self) {
        let gl = &self.gpu.gl;
        let (w, h) = self.size();
        unsafe {
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            gl.viewport(0, 0, w, h);
            RenderState::FULLSCREEN.apply(gl);
            gl.clear_color(0.1, 0.1, 0.12, 1.0);
            gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
        }
    }

    /// Copies columns `src` (x0, x1) of `framebuffer`'s lit colour, scaled, onto columns `dst`
    /// of the whole window height.
    fn blit(&self, framebuffer: &Framebuffer, src: (i32, i32), dst: (i32, i32)) {
        let gl = &self.gpu.gl;
        let (_, h) = self.size();
        unsafe {
            gl.bind_framebuffer(glow::READ_FRAMEBUFFER, Some(framebuffer.raw));
            gl.read_buffer(glow::COLOR_ATTACHMENT0);
            gl.blit_framebuffer(
                src.0,
                0,
                src.1,
                framebuffer.height,
                dst.0,
                0,
                dst.1,
                h,
                glow::COLOR_BUFFER_BIT,
                glow::LINEAR,
            );
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
        }
    }

    /// Lays the panel out with `ui` (which collects the user's actions) and paints it over
    /// what is drawn.
    fn panel(&mut self, ui: impl FnMut(&mut egui::Ui)) {
        let input = self.egui.take_egui_input(&self.window);
        let ctx = self.egui.egui_ctx().clone();
        let full = ctx.run_ui(input, ui);
        self.egui.handle_platform_output(&self.window, full.platform_output);
        let primitives = ctx.tessellate(full.shapes, full.pixels_per_point);
        let mut textures = full.textures_delta;
        let size = self.window.inner_size();
        self.painter.paint_and_update_textures(
            [size.width, size.height],
            full.pixels_per_point,
            &primitives,
            &mut textures,
        );
    }

    /// Shows frame number `frame`. On a `--frames` run's last frame, first reads the window
    /// back and saves it as `screenshot`; true when that run is over and the window should
    /// close.
    fn finish(&mut self, screenshot: &Path, frame: u64) -> anyhow::Result<bool> {
        let last = self.frames_left == Some(1);
        let (w, h) = self.size();
        let shot = last.then(|| crate::gl::read_window_rgba8(&self.gpu.gl, w as u32, h as u32));
        self.surface.swap_buffers(&self.context).map_err(|e| anyhow::anyhow!("the window cannot show a frame: {e}"))?;
        if let Some(n) = &mut self.frames_left {
            *n = n.saturating_sub(1);
        }
        if let Some(shot) = shot {
            if let Some(dir) = screenshot.parent() {
                std::fs::create_dir_all(dir)
                    .map_err(|e| anyhow::anyhow!("cannot create the output directory {}: {e}", dir.display()))?;
            }
            crate::report::save_png(screenshot, &shot)?;
            println!("viewer: {frame} frames, screenshot {}", screenshot.display());
        }
        Ok(last)
    }

    /// Passes a window event to egui; true when egui used it (a click on the panel).
    fn on_event(&mut self, event: &WindowEvent) -> bool {
        if let WindowEvent::Resized(size) = event {
            if let (Some(w), Some(h)) = (NonZeroU32::new(size.width), NonZeroU32::new(size.height)) {
                self.surface.resize(&self.context, w, h);
            }
        }
        self.egui.on_window_event(&self.window, event).consumed
    }

    /// Releases egui's GL objects; the GL errors of the whole run, as one sentence, if any.
    fn close(mut self) -> Option<String> {
        let errors = self.gpu.errors();
        self.painter.destroy();
        (!errors.is_empty())
            .then(|| format!("the driver reported {} GL error(s), the first: {}", errors.len(), errors[0].message))
    }
}
