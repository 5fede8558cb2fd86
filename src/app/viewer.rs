//! The interactive viewer (`--window`): the technique live in a resizable window (winit +
//! glutin, GL 3.3+ core, vsync) with the egui panel of `ui` — the parameter widgets generated
//! from the technique's own flags, the debug views, the pass times — and the camera under
//! the mouse: drag to orbit, wheel to zoom, WASD to move, R to reset. Shaders reload when a
//! file under glsl/ changes; a compile error keeps the old programs and shows file:line.
//! `--frames N` closes the window by itself after N frames (what CI runs under Xvfb).

use std::num::NonZeroU32;
use std::path::PathBuf;
use std::process::ExitCode;
use std::rc::Rc;
use std::time::{Instant, SystemTime};

use clap::FromArgMatches;
use glam::Vec3;
use glow::HasContext;
use glutin::config::{Api, ConfigTemplateBuilder, GlConfig};
use glutin::context::{ContextApi, ContextAttributesBuilder, GlProfile, PossiblyCurrentContext, Version};
use glutin::display::{GetGlDisplay, GlDisplay};
use glutin::prelude::{GlSurface, NotCurrentGlContext};
use glutin::surface::{Surface, SwapInterval, WindowSurface};
use glutin_winit::{DisplayBuilder, GlWindow};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

use crate::context::{Backend, NativeContext};
use crate::gl::{FullscreenTriangle, Gpu, Program, RenderState};
use crate::scene::{Camera, Light, Scene};
use crate::shader;
use crate::techniques::{Technique, TechniqueBuild};

use super::cli::{light_for, sentence};
use super::output::write_outputs;
use super::renderer::Renderer;
use super::ui::{ParamPanel, PANEL_WIDTH};
use super::CommonArgs;

/// Opens the viewer for technique `T`; returns when the window closes.
pub fn run<T: TechniqueBuild>(
    common: CommonArgs,
    matches: clap::ArgMatches,
    scene: Scene,
    light: Light,
    out: PathBuf,
) -> anyhow::Result<ExitCode> {
    let event_loop = EventLoop::new().map_err(|e| {
        anyhow::anyhow!("cannot open a window ({e}); is a display server running (DISPLAY set, e.g. under xvfb-run)?")
    })?;
    let params_cmd = crate::techniques::params_command::<T>();
    let panel = ParamPanel::from_command(T::INFO.name, &params_cmd, &matches);
    let frames =
        matches.value_source("frames").filter(|s| *s != clap::parser::ValueSource::DefaultValue).map(|_| common.frames);
    let orbit = Orbit::from(&scene.camera);
    let mut app = App::<T> {
        common,
        matches,
        scene,
        light,
        out,
        params_cmd,
        panel,
        live: None,
        error: None,
        frames_left: frames,
        failure: None,
        orbit,
        home: orbit,
        drag: None,
        show_visibility: false,
        animate_light: false,
        light_turn: [0.0, 0.0],
        insets: Vec::new(),
        inset: 0,
        started: Instant::now(),
        shader_stamp: None,
        frame: 0,
        _t: std::marker::PhantomData,
    };
    event_loop.run_app(&mut app).map_err(|e| anyhow::anyhow!("the window's event loop failed: {e}"))?;
    match app.failure {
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
}

/// The window, its context and everything drawn with it; fields drop in order, GL objects
/// before the context and the context before the window.
struct Live {
    painter: egui_glow::Painter,
    egui: egui_winit::State,
    present: Program,
    triangle: FullscreenTriangle,
    renderer: Renderer,
    surface: Surface<WindowSurface>,
    context: PossiblyCurrentContext,
    window: Window,
}

struct App<T: TechniqueBuild> {
    common: CommonArgs,
    matches: clap::ArgMatches,
    scene: Scene,
    light: Light,
    out: PathBuf,
    params_cmd: clap::Command,
    panel: ParamPanel,
    live: Option<Live>,
    error: Option<String>,
    frames_left: Option<u32>,
    failure: Option<String>,
    orbit: Orbit,
    home: Orbit,
    drag: Option<(f64, f64)>,
    show_visibility: bool,
    animate_light: bool,
    /// The light turned about the vertical and tilted, degrees (dragged in the panel).
    light_turn: [f32; 2],
    /// The technique's debug images and the error view, as textures for the panel's inset.
    insets: Vec<(String, egui::TextureHandle)>,
    inset: usize,
    started: Instant,
    shader_stamp: Option<SystemTime>,
    frame: u64,
    _t: std::marker::PhantomData<T>,
}

/// A window with a current GL 3.3+ core context (4.5 asked), vsync on, and the GPU wrapped.
fn open_window(
    el: &ActiveEventLoop,
    (w, h): (u32, u32),
    title: &str,
) -> anyhow::Result<(Window, Surface<WindowSurface>, PossiblyCurrentContext, Rc<Gpu>)> {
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
    let raw = raw_window_handle::HasWindowHandle::window_handle(&window).map_err(|e| anyhow::anyhow!("{e}"))?.as_raw();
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
    let _ = surface.set_swap_interval(&context, SwapInterval::Wait(NonZeroU32::MIN));
    let gl = unsafe { glow::Context::from_loader_function_cstr(|s| display.get_proc_address(s)) };
    let gpu = Rc::new(Gpu::wrap(gl, NativeContext::Window, Backend::Window, "window".into())?);
    Ok((window, surface, context, gpu))
}

/// The newest modification time of the checkout's glsl/ files, when there is a checkout.
fn shader_stamp() -> Option<SystemTime> {
    let dir = glsl_dir()?;
    shader::files().filter_map(|f| std::fs::metadata(dir.join(f)).and_then(|m| m.modified()).ok()).max()
}

fn glsl_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("glsl");
    dir.is_dir().then_some(dir)
}

impl<T: TechniqueBuild> App<T> {
    fn open(&mut self, el: &ActiveEventLoop) -> anyhow::Result<Live> {
        let (window, surface, context, gpu) =
            open_window(el, self.common.size, &format!("shadowlab: {}", T::INFO.name))?;
        let renderer = self.build_renderer(&gpu)?;
        let painter =
            egui_glow::Painter::new(gpu.gl.clone(), "", None, false).map_err(|e| anyhow::anyhow!("egui_glow: {e}"))?;
        let ctx = egui::Context::default();
        let egui = egui_winit::State::new(
            ctx,
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            None,
        );
        Ok(Live {
            painter,
            egui,
            present: shader::program(&gpu.gl, "common/fullscreen.vert", "common/present.frag", &[])?,
            triangle: FullscreenTriangle::new(&gpu.gl),
            renderer,
            surface,
            context,
            window,
        })
    }

    /// A renderer for the panel's current parameters.
    fn build_renderer(&self, gpu: &Rc<Gpu>) -> anyhow::Result<Renderer> {
        let m = self
            .params_cmd
            .clone()
            .try_get_matches_from(self.panel.args())
            .map_err(|e| anyhow::anyhow!("{}", e.to_string().lines().next().unwrap_or("bad value")))?;
        let params = T::Params::from_arg_matches(&m)?;
        let light = self.current_light();
        Renderer::new(gpu.clone(), self.scene.clone(), self.common.size, move |gpu, scene| {
            Ok(Box::new(T::new(gpu, scene, light, params)?) as Box<dyn Technique>)
        })
    }

    /// The light, turning about the vertical when animated (F2: snapping cannot help then).
    fn current_light(&self) -> Light {
        let spin = if self.animate_light { self.started.elapsed().as_secs_f32() * 0.3 } else { 0.0 };
        let [turn, tilt] = self.light_turn;
        let q = glam::Quat::from_rotation_y(spin + turn.to_radians());
        let tilted = |d: Vec3| {
            // Tilt about the horizontal axis across the direction.
            let axis = Vec3::Y.cross(d).try_normalize().unwrap_or(Vec3::X);
            glam::Quat::from_axis_angle(axis, tilt.to_radians()) * d
        };
        match self.light {
            Light::Directional { direction } => Light::Directional { direction: q * tilted(direction) },
            Light::Point { position } => Light::Point { position: q * tilted(position) },
        }
    }

    fn rebuild(&mut self) {
        let Some(live) = &self.live else { return };
        match self.build_renderer(&live.renderer.gpu) {
            Ok(r) => {
                self.live.as_mut().unwrap().renderer = r;
                self.error = None;
            }
            Err(e) => self.error = Some(sentence(&e)),
        }
    }

    fn redraw(&mut self, el: &ActiveEventLoop) {
        self.frame += 1;
        // Hot reload: a changed glsl/ file rebuilds the technique from the files on disk.
        if self.frame % 20 == 0 {
            let stamp = shader_stamp();
            if stamp.is_some() && self.shader_stamp.is_some() && stamp != self.shader_stamp {
                shader::read_from_disk(glsl_dir());
                self.rebuild();
            }
            self.shader_stamp = stamp;
        } else if self.shader_stamp.is_none() {
            self.shader_stamp = shader_stamp();
        }
        if self.animate_light {
            self.rebuild();
        }
        let camera = self.orbit.camera();
        let Some(live) = &mut self.live else { return };
        live.renderer.start = camera;
        live.renderer.render_frame();
        let size = live.window.inner_size();
        let gl = live.renderer.gpu.gl.clone();
        unsafe {
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            gl.viewport(0, 0, size.width as i32, size.height as i32);
            RenderState::FULLSCREEN.apply(&gl);
            gl.clear_color(0.1, 0.1, 0.12, 1.0);
            gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
            let (w, h) = (live.renderer.view.width, live.renderer.view.height);
            if self.show_visibility {
                live.present.bind();
                live.present.set_texture("uImage", live.renderer.main_pass.visibility_texture());
                live.triangle.draw();
            } else {
                gl.bind_framebuffer(glow::READ_FRAMEBUFFER, Some(live.renderer.main_pass.framebuffer.raw));
                gl.read_buffer(glow::COLOR_ATTACHMENT0);
                gl.blit_framebuffer(
                    0,
                    0,
                    w,
                    h,
                    0,
                    0,
                    size.width as i32,
                    size.height as i32,
                    glow::COLOR_BUFFER_BIT,
                    glow::LINEAR,
                );
                gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            }
        }
        // The panel.
        let input = live.egui.take_egui_input(&live.window);
        let ctx = live.egui.egui_ctx().clone();
        let (mut changed, mut save, mut reset) = (false, false, false);
        let timings: Vec<(String, f64, Option<f64>)> =
            ["fit", "shadow", "prefilter", "gbuffer", "ssao", "blur", "main", "frame"]
                .iter()
                .filter_map(|p| {
                    live.renderer.timings.last(p).map(|ms| (p.to_string(), ms, live.renderer.gpu_timer.last(p)))
                })
                .collect();
        let software = live.renderer.gpu.info.software;
        let (mut want_debug, mut want_error) = (false, false);
        let bytes = crate::techniques::MapInfo::total_bytes(&live.renderer.technique.shadow_maps());
        let (panel, error) = (&mut self.panel, &self.error);
        let (show_visibility, animate_light) = (&mut self.show_visibility, &mut self.animate_light);
        let (light_turn, insets, inset) = (&mut self.light_turn, &self.insets, &mut self.inset);
        let full = ctx.run_ui(input, |ui| {
            egui::Panel::left("shadowlab").exact_size(PANEL_WIDTH).resizable(false).show(ui, |ui| {
                ui.heading(T::INFO.name);
                ui.label(format!("slides {}", T::INFO.slides.join(" ")));
                ui.separator();
                egui::ScrollArea::vertical().show(ui, |ui| {
                    changed |= panel.show(ui);
                    if let Some(e) = error {
                        ui.colored_label(egui::Color32::from_rgb(240, 90, 80), e);
                    }
                    ui.separator();
                    ui.checkbox(show_visibility, "show visibility (shadow factor / AO)");
                    changed |= ui.checkbox(animate_light, "animate the light").changed();
                    ui.horizontal(|ui| {
                        ui.label("light: turn");
                        changed |= ui.add(egui::DragValue::new(&mut light_turn[0]).speed(1.0).suffix("°")).changed();
                        ui.label("tilt");
                        changed |= ui
                            .add(egui::DragValue::new(&mut light_turn[1]).speed(0.5).range(-60.0..=60.0).suffix("°"))
                            .changed();
                    });
                    ui.separator();
                    ui.horizontal(|ui| {
                        want_debug = ui.button("debug images").clicked();
                        want_error = ui
                            .button("error view")
                            .on_hover_text("ray-trace the ground truth for this frame")
                            .clicked();
                    });
                    if !insets.is_empty() {
                        let i = (*inset).min(insets.len() - 1);
                        egui::ComboBox::from_id_salt("inset").selected_text(insets[i].0.as_str()).show_ui(ui, |ui| {
                            for (k, (name, _)) in insets.iter().enumerate() {
                                ui.selectable_value(inset, k, name.as_str());
                            }
                        });
                        let t = &insets[(*inset).min(insets.len() - 1)].1;
                        let [w, h] = t.size();
                        let width = PANEL_WIDTH - 16.0;
                        ui.image(egui::load::SizedTexture::new(
                            t.id(),
                            egui::vec2(width, width * h as f32 / w.max(1) as f32),
                        ));
                    }
                    ui.separator();
                    ui.label(if software {
                        "last frame (CPU, glFinish; GPU timer under-reports on llvmpipe)"
                    } else {
                        "last frame (CPU, glFinish; GPU timer)"
                    });
                    for (pass, ms, gpu) in &timings {
                        match gpu {
                            Some(g) => ui.label(format!("  {pass}: {ms:.2} ms (GPU {g:.2})")),
                            None => ui.label(format!("  {pass}: {ms:.2} ms")),
                        };
                    }
                    ui.label(format!("shadow maps: {:.1} MB", bytes as f64 / (1024.0 * 1024.0)));
                    ui.separator();
                    ui.horizontal(|ui| {
                        save = ui.button("save").clicked();
                        reset = ui.button("reset camera (R)").clicked();
                    });
                    ui.label("drag: orbit, wheel: zoom, WASD: move");
                });
            });
        });
        live.egui.handle_platform_output(&live.window, full.platform_output);
        let primitives = ctx.tessellate(full.shapes, full.pixels_per_point);
        let mut textures = full.textures_delta;
        live.painter.paint_and_update_textures(
            [size.width, size.height],
            full.pixels_per_point,
            &primitives,
            &mut textures,
        );
        let shot = (self.frames_left == Some(1)).then(|| crate::gl::read_window_rgba8(&gl, size.width, size.height));
        let _ = live.surface.swap_buffers(&live.context);
        if save {
            match write_outputs::<T>(&live.renderer, &self.common, &self.matches, &self.out) {
                Ok(n) => self.error = Some(format!("saved {n} files to {}", self.out.display())),
                Err(e) => self.error = Some(sentence(&e)),
            }
        }
        if reset {
            self.orbit = self.home;
        }
        // A --frames run (CI, docs) opens the inset once before its last frame, so the
        // screenshot shows every part of the panel.
        if self.frames_left == Some(2) && self.insets.is_empty() {
            want_debug = true;
        }
        if want_debug || want_error {
            if let Some(live) = &self.live {
                let r = &live.renderer;
                // A picture that cannot be made is said in the panel, not dropped.
                let mut images = match want_debug {
                    true => r.technique.debug_images(&r.frame()).unwrap_or_else(|e| {
                        self.error = Some(format!("no debug pictures: {}", sentence(&e)));
                        Vec::new()
                    }),
                    false => Vec::new(),
                };
                if want_error {
                    let (w, h) = (r.view.width as u32, r.view.height as u32);
                    match r.reference(crate::reference::LightModel::Hard) {
                        Ok(truth) => images.push((
                            "error.png".into(),
                            crate::reference::metrics::error_image(
                                &r.main_pass.visibility(),
                                &truth.reference,
                                &truth.mask,
                                w,
                                h,
                            ),
                        )),
                        Err(e) => self.error = Some(format!("no error inset: {}", sentence(&e))),
                    }
                }
                let ctx = live.egui.egui_ctx().clone();
                let start = self.insets.len();
                for (name, img) in images {
                    let color = egui::ColorImage::from_rgba_unmultiplied(
                        [img.width() as usize, img.height() as usize],
                        img.as_raw(),
                    );
                    let handle = ctx.load_texture(name.clone(), color, egui::TextureOptions::LINEAR);
                    self.insets.retain(|(n, _)| n != &name);
                    self.insets.push((name, handle));
                }
                self.inset = start.min(self.insets.len().saturating_sub(1));
            }
        }
        if changed {
            self.rebuild();
        }
        if let Some(n) = &mut self.frames_left {
            *n = n.saturating_sub(1);
            if *n == 0 {
                // Leave a screenshot of the window behind (what --frames runs are for: CI, docs).
                if let Some(shot) = &shot {
                    let path = self.out.join(format!("{}_window.png", T::INFO.name));
                    let _ = std::fs::create_dir_all(&self.out);
                    if crate::report::save_png(&path, shot).is_ok() {
                        println!("viewer: {} frames, screenshot {}", self.frame, path.display());
                    }
                }
                self.close(el);
            }
        }
        if let Some(live) = &self.live {
            live.window.request_redraw();
        }
    }

    fn close(&mut self, el: &ActiveEventLoop) {
        if let Some(mut live) = self.live.take() {
            let errors = live.renderer.gpu.errors();
            if !errors.is_empty() && self.failure.is_none() {
                self.failure =
                    Some(format!("the driver reported {} GL error(s), the first: {}", errors.len(), errors[0].message));
            }
            live.painter.destroy();
        }
        el.exit();
    }
}

impl<T: TechniqueBuild> ApplicationHandler for App<T> {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.live.is_some() {
            return;
        }
        match self.open(el) {
            Ok(live) => {
                live.window.request_redraw();
                self.live = Some(live);
            }
            Err(e) => {
                self.failure = Some(sentence(&e));
                el.exit();
            }
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let consumed = match &mut self.live {
            Some(live) => live.egui.on_window_event(&live.window, &event).consumed,
            None => return,
        };
        match event {
            WindowEvent::CloseRequested => self.close(el),
            WindowEvent::Resized(size) => {
                if let Some(live) = &self.live {
                    if let (Some(w), Some(h)) = (NonZeroU32::new(size.width), NonZeroU32::new(size.height)) {
                        live.surface.resize(&live.context, w, h);
                    }
                }
            }
            WindowEvent::RedrawRequested => self.redraw(el),
            _ if consumed => {}
            WindowEvent::MouseInput { state, button: MouseButton::Left, .. } => {
                if state == ElementState::Released {
                    self.drag = None;
                } else {
                    self.drag = Some((f64::NAN, f64::NAN));
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let Some((x, y)) = self.drag {
                    if x.is_finite() {
                        self.orbit.yaw -= ((position.x - x) * 0.01) as f32;
                        self.orbit.pitch = (self.orbit.pitch + ((position.y - y) * 0.01) as f32).clamp(-1.5, 1.5);
                    }
                    self.drag = Some((position.x, position.y));
                }
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.orbit.distance = (self.orbit.distance * (1.0 - 0.1 * lines)).max(0.2);
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                let cam = self.orbit.camera();
                let forward = Vec3::new(cam.target.x - cam.eye.x, 0.0, cam.target.z - cam.eye.z).normalize_or_zero();
                let right = forward.cross(Vec3::Y);
                let step = self.orbit.distance * 0.05;
                match event.physical_key {
                    PhysicalKey::Code(KeyCode::KeyW) => self.orbit.target += forward * step,
                    PhysicalKey::Code(KeyCode::KeyS) => self.orbit.target -= forward * step,
                    PhysicalKey::Code(KeyCode::KeyA) => self.orbit.target -= right * step,
                    PhysicalKey::Code(KeyCode::KeyD) => self.orbit.target += right * step,
                    PhysicalKey::Code(KeyCode::KeyR) => self.orbit = self.home,
                    PhysicalKey::Code(KeyCode::Escape) => self.close(el),
                    _ => {}
                }
            }
            _ => {}
        }
    }
}

// ---------------------------------------------------------------------------------------------
// compare --window: two registry entries side by side with a draggable divider
// ---------------------------------------------------------------------------------------------

/// One side of the split view.
struct Side {
    entry: usize,
    renderer: Option<Renderer>,
    error: Option<String>,
}

struct SplitLive {
    painter: egui_glow::Painter,
    egui: egui_winit::State,
    sides: [Side; 2],
    gpu: Rc<Gpu>,
    surface: Surface<WindowSurface>,
    context: PossiblyCurrentContext,
    window: Window,
}

struct SplitApp {
    common: CommonArgs,
    scene: Scene,
    entries: Vec<&'static crate::techniques::Entry>,
    extra: Vec<String>,
    live: Option<SplitLive>,
    start: [usize; 2],
    divider: f32,
    dragging_divider: bool,
    cursor: (f64, f64),
    drag: Option<(f64, f64)>,
    orbit: Orbit,
    frames_left: Option<u32>,
    failure: Option<String>,
    out: PathBuf,
    frame: u64,
}

/// `compare --window`: a technique selector for each half and a divider to drag.
pub fn run_compare(
    common: CommonArgs,
    frames: Option<u32>,
    scene: Scene,
    entries: Vec<&'static crate::techniques::Entry>,
    extra: Vec<String>,
    out: PathBuf,
) -> anyhow::Result<ExitCode> {
    let event_loop = EventLoop::new().map_err(|e| {
        anyhow::anyhow!("cannot open a window ({e}); is a display server running (DISPLAY set, e.g. under xvfb-run)?")
    })?;
    let second = if entries.len() > 1 { 1 } else { 0 };
    let orbit = Orbit::from(&scene.camera);
    let mut app = SplitApp {
        common,
        scene,
        entries,
        extra,
        live: None,
        start: [0, second],
        divider: 0.5,
        dragging_divider: false,
        cursor: (0.0, 0.0),
        drag: None,
        orbit,
        frames_left: frames,
        failure: None,
        out,
        frame: 0,
    };
    event_loop.run_app(&mut app).map_err(|e| anyhow::anyhow!("the window's event loop failed: {e}"))?;
    match app.failure {
        Some(e) => Err(anyhow::anyhow!(e)),
        None => Ok(ExitCode::SUCCESS),
    }
}

impl SplitApp {
    fn build(&self, gpu: &Rc<Gpu>, entry: usize) -> Side {
        let e = self.entries[entry];
        let light = light_for(e.info.light, &self.common);
        match Renderer::new(gpu.clone(), self.scene.clone(), self.common.size, |gpu, scene| {
            e.build(gpu, scene, light, &self.extra)
        }) {
            Ok(r) => Side { entry, renderer: Some(r), error: None },
            Err(err) => Side { entry, renderer: None, error: Some(sentence(&err)) },
        }
    }

    fn redraw(&mut self, el: &ActiveEventLoop) {
        self.frame += 1;
        let camera = self.orbit.camera();
        let Some(live) = &mut self.live else { return };
        let size = live.window.inner_size();
        let gl = live.gpu.gl.clone();
        for side in &mut live.sides {
            if let Some(r) = &mut side.renderer {
                r.start = camera;
                r.render_frame();
            }
        }
        let split = (self.divider * size.width as f32) as i32;
        unsafe {
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            gl.viewport(0, 0, size.width as i32, size.height as i32);
            RenderState::FULLSCREEN.apply(&gl);
            gl.clear_color(0.1, 0.1, 0.12, 1.0);
            gl.clear(glow::COLOR_BUFFER_BIT);
            for (i, side) in live.sides.iter().enumerate() {
                let Some(r) = &side.renderer else { continue };
                let (w, h) = (r.view.width, r.view.height);
                // The same view scaled to the window; each side shows its part of it.
                let (dx0, dx1) = if i == 0 { (0, split) } else { (split, size.width as i32) };
                let sx = |x: i32| x * w / size.width.max(1) as i32;
                gl.bind_framebuffer(glow::READ_FRAMEBUFFER, Some(r.main_pass.framebuffer.raw));
                gl.read_buffer(glow::COLOR_ATTACHMENT0);
                gl.blit_framebuffer(
                    sx(dx0),
                    0,
                    sx(dx1),
                    h,
                    dx0,
                    0,
                    dx1,
                    size.height as i32,
                    glow::COLOR_BUFFER_BIT,
                    glow::LINEAR,
                );
            }
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            // The divider.
            crate::gl::clear_rect(&gl, [split - 1, 0, 3, size.height as i32], [1.0; 4]);
        }
        let input = live.egui.take_egui_input(&live.window);
        let ctx = live.egui.egui_ctx().clone();
        let names: Vec<&str> = self.entries.iter().map(|e| e.name).collect();
        let mut chosen = [live.sides[0].entry, live.sides[1].entry];
        let info: Vec<String> = live
            .sides
            .iter()
            .map(|s| match (&s.renderer, &s.error) {
                (Some(r), _) => format!("{}: frame {:.1} ms", names[s.entry], r.timings.last("frame").unwrap_or(0.0)),
                (None, Some(e)) => format!("{}: {e}", names[s.entry]),
                _ => String::new(),
            })
            .collect();
        let divider = &mut self.divider;
        let full = ctx.run_ui(input, |ui| {
            egui::Panel::top("split").show(ui, |ui| {
                ui.horizontal(|ui| {
                    for (side, label) in [(0, "left"), (1, "right")] {
                        egui::ComboBox::from_label(label).selected_text(names[chosen[side]]).show_ui(ui, |ui| {
                            for (i, n) in names.iter().enumerate() {
                                ui.selectable_value(&mut chosen[side], i, *n);
                            }
                        });
                    }
                    ui.add(egui::Slider::new(divider, 0.05..=0.95).text("divider"));
                });
                ui.horizontal(|ui| {
                    for line in &info {
                        ui.label(line.as_str());
                        ui.separator();
                    }
                });
            });
        });
        live.egui.handle_platform_output(&live.window, full.platform_output);
        let primitives = ctx.tessellate(full.shapes, full.pixels_per_point);
        let mut textures = full.textures_delta;
        live.painter.paint_and_update_textures(
            [size.width, size.height],
            full.pixels_per_point,
            &primitives,
            &mut textures,
        );
        let shot = (self.frames_left == Some(1)).then(|| crate::gl::read_window_rgba8(&gl, size.width, size.height));
        let _ = live.surface.swap_buffers(&live.context);
        let current = [live.sides[0].entry, live.sides[1].entry];
        let gpu = live.gpu.clone();
        for side in 0..2 {
            if chosen[side] != current[side] {
                let new = self.build(&gpu, chosen[side]);
                if let Some(live) = &mut self.live {
                    live.sides[side] = new;
                }
            }
        }
        if let Some(n) = &mut self.frames_left {
            *n = n.saturating_sub(1);
            if *n == 0 {
                if let Some(shot) = &shot {
                    let _ = std::fs::create_dir_all(&self.out);
                    let path = self.out.join("compare_window.png");
                    if crate::report::save_png(&path, shot).is_ok() {
                        println!("viewer: {} frames, screenshot {}", self.frame, path.display());
                    }
                }
                self.close(el);
                return;
            }
        }
        if let Some(live) = &self.live {
            live.window.request_redraw();
        }
    }

    fn close(&mut self, el: &ActiveEventLoop) {
        if let Some(mut live) = self.live.take() {
            let errors = live.gpu.errors();
            if !errors.is_empty() && self.failure.is_none() {
                self.failure =
                    Some(format!("the driver reported {} GL error(s), the first: {}", errors.len(), errors[0].message));
            }
            live.painter.destroy();
        }
        el.exit();
    }
}

impl ApplicationHandler for SplitApp {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.live.is_some() {
            return;
        }
        let opened = (|| -> anyhow::Result<SplitLive> {
            let (window, surface, context, gpu) = open_window(el, self.common.size, "shadowlab: compare")?;
            let sides = [self.build(&gpu, self.start[0]), self.build(&gpu, self.start[1])];
            let painter = egui_glow::Painter::new(gpu.gl.clone(), "", None, false)
                .map_err(|e| anyhow::anyhow!("egui_glow: {e}"))?;
            let egui = egui_winit::State::new(
                egui::Context::default(),
                egui::ViewportId::ROOT,
                &window,
                Some(window.scale_factor() as f32),
                None,
                None,
            );
            Ok(SplitLive { painter, egui, sides, gpu, surface, context, window })
        })();
        match opened {
            Ok(live) => {
                live.window.request_redraw();
                self.live = Some(live);
            }
            Err(e) => {
                self.failure = Some(sentence(&e));
                el.exit();
            }
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let (consumed, width) = match &mut self.live {
            Some(live) => {
                (live.egui.on_window_event(&live.window, &event).consumed, live.window.inner_size().width as f64)
            }
            None => return,
        };
        match event {
            WindowEvent::CloseRequested => self.close(el),
            WindowEvent::Resized(size) => {
                if let (Some(live), Some(w), Some(h)) =
                    (&self.live, NonZeroU32::new(size.width), NonZeroU32::new(size.height))
                {
                    live.surface.resize(&live.context, w, h);
                }
            }
            WindowEvent::RedrawRequested => self.redraw(el),
            _ if consumed => {}
            WindowEvent::MouseInput { state, button: MouseButton::Left, .. } => {
                if state == ElementState::Released {
                    (self.drag, self.dragging_divider) = (None, false);
                } else if (self.cursor.0 - self.divider as f64 * width).abs() < 8.0 {
                    self.dragging_divider = true;
                } else {
                    self.drag = Some(self.cursor);
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                if self.dragging_divider {
                    self.divider = ((position.x / width) as f32).clamp(0.05, 0.95);
                } else if let Some((x, y)) = self.drag {
                    self.orbit.yaw -= ((position.x - x) * 0.01) as f32;
                    self.orbit.pitch = (self.orbit.pitch + ((position.y - y) * 0.01) as f32).clamp(-1.5, 1.5);
                    self.drag = Some((position.x, position.y));
                }
                self.cursor = (position.x, position.y);
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.orbit.distance = (self.orbit.distance * (1.0 - 0.1 * lines)).max(0.2);
            }
            _ => {}
        }
    }
}
