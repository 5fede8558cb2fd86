//! `--window`: one technique live, with the egui panel of `ui` — the parameter widgets
//! generated from the technique's own flags, the debug views, the pass times — and the camera
//! under the mouse: drag to orbit, wheel to zoom, WASD to move, R to reset. Shaders reload
//! when a file under glsl/ changes; a compile error keeps the old programs and shows file:line.

use anyhow::Context as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::rc::Rc;
use std::time::{Instant, SystemTime};

use glam::Vec3;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, WindowEvent};
use winit::event_loop::ActiveEventLoop;
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::WindowId;

use crate::gl::{FullscreenTriangle, Gpu, Program};
use crate::scene::{Light, Scene};
use crate::shader;
use crate::techniques::{Technique, TechniqueBuild};

use super::super::claims::example_measurements;
use super::super::cli::sentence;
use super::super::output::write_outputs;
use super::super::renderer::Renderer;
use super::super::ui::{ParamPanel, PANEL_WIDTH};
use super::super::CommonArgs;
use super::{Orbit, Shell};

/// Opens the viewer for technique `T`; returns when the window closes.
pub fn run<T: TechniqueBuild>(
    common: CommonArgs,
    matches: clap::ArgMatches,
    scene: Scene,
    light: Light,
    out: PathBuf,
) -> anyhow::Result<ExitCode> {
    let event_loop = super::event_loop()?;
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
        frames,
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
    super::exit_code(app.failure)
}

/// What is drawn in the window; fields drop in order, the GL objects before the shell's
/// context (see `close`).
struct Live {
    present: Program,
    triangle: FullscreenTriangle,
    renderer: Renderer,
    shell: Shell,
}

/// What the user asked for in one frame's panel, acted on after it is painted.
#[derive(Default)]
struct Actions {
    changed: bool,
    save: bool,
    reset: bool,
    debug_images: bool,
    error_view: bool,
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
    /// `--frames`: close after this many.
    frames: Option<u32>,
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
        let title = format!("shadowlab: {}", T::INFO.name);
        let shell = Shell::open(el, self.common.size, &title, self.frames)?;
        let gl = &shell.gpu.gl;
        Ok(Live {
            present: shader::program(gl, "common/fullscreen.vert", "common/present.frag", &[])?,
            triangle: FullscreenTriangle::new(gl),
            renderer: self.build_renderer(&shell.gpu)?,
            shell,
        })
    }

    /// The panel's current parameters.
    fn panel_params(&self) -> anyhow::Result<T::Params> {
        let m = self
            .params_cmd
            .clone()
            .try_get_matches_from(self.panel.args())
            .map_err(|e| anyhow::anyhow!("{}", e.to_string().lines().next().unwrap_or("bad value")))?;
        Ok(T::params_from(&m)?)
    }

    /// A renderer for the panel's current parameters.
    fn build_renderer(&self, gpu: &Rc<Gpu>) -> anyhow::Result<Renderer> {
        let params = self.panel_params()?;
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

    /// One frame: present the render, the panel (collecting actions), finish (swap, the
    /// `--frames` countdown and screenshot), then act on what the panel asked.
    fn redraw(&mut self, el: &ActiveEventLoop) {
        self.frame += 1;
        self.reload_changed_shaders();
        if self.animate_light {
            self.rebuild();
        }
        self.present();
        let mut actions = self.panel();
        let Some(live) = &mut self.live else { return };
        let screenshot = self.out.join(format!("{}_window.png", T::INFO.name));
        let last = live.shell.finish(&screenshot, self.frame).unwrap_or_else(|e| {
            self.failure = Some(sentence(&e));
            true
        });
        // A --frames run opens the inset once before its last frame, so the screenshot shows
        // every part of the panel.
        if live.shell.frames_left == Some(1) && self.insets.is_empty() {
            actions.debug_images = true;
        }
        self.act(actions);
        if last {
            self.close(el);
        } else if let Some(live) = &self.live {
            live.shell.window.request_redraw();
        }
    }

    /// Hot reload: a changed glsl/ file rebuilds the technique from the files on disk.
    fn reload_changed_shaders(&mut self) {
        if self.frame.is_multiple_of(20) {
            let stamp = shader_stamp();
            if stamp.is_some() && self.shader_stamp.is_some() && stamp != self.shader_stamp {
                shader::read_from_disk(glsl_dir());
                self.rebuild();
            }
            self.shader_stamp = stamp;
        } else if self.shader_stamp.is_none() {
            self.shader_stamp = shader_stamp();
        }
    }

    /// Renders the frame from the orbit camera and puts it (or its shadow factor) in the window.
    fn present(&mut self) {
        let camera = self.orbit.camera();
        let Some(live) = &mut self.live else { return };
        live.renderer.start = camera;
        live.renderer.render_frame();
        live.shell.begin();
        if self.show_visibility {
            live.present.bind();
            live.present.set_texture("uImage", live.renderer.main_pass.visibility_texture());
            live.triangle.draw();
        } else {
            let (w, _) = live.shell.size();
            live.shell.blit(&live.renderer.main_pass.framebuffer, (0, live.renderer.view.width), (0, w));
        }
    }

    /// The panel over the frame: the parameters, the views, the inset, the pass times.
    fn panel(&mut self) -> Actions {
        let mut a = Actions::default();
        let Some(live) = &mut self.live else { return a };
        let r = &live.renderer;
        let timings: Vec<(String, f64, Option<f64>)> =
            ["fit", "shadow", "prefilter", "gbuffer", "ssao", "blur", "main", "frame"]
                .iter()
                .filter_map(|p| r.timings.last(p).map(|ms| (p.to_string(), ms, r.gpu_timer.last(p))))
                .collect();
        let software = r.gpu.info.software;
        let bytes = crate::techniques::MapInfo::total_bytes(&r.technique.shadow_maps());
        let (panel, error) = (&mut self.panel, &self.error);
        let (show_visibility, animate_light) = (&mut self.show_visibility, &mut self.animate_light);
        let (light_turn, insets, inset) = (&mut self.light_turn, &self.insets, &mut self.inset);
        live.shell.panel(|ui| {
            egui::Panel::left("shadowlab").exact_size(PANEL_WIDTH).resizable(false).show(ui, |ui| {
                ui.heading(T::INFO.name);
                ui.label(format!("slides {}", T::INFO.slides.join(" ")));
                ui.separator();
                egui::ScrollArea::vertical().show(ui, |ui| {
                    a.changed |= panel.show(ui);
                    if let Some(e) = error {
                        ui.colored_label(egui::Color32::from_rgb(240, 90, 80), e);
                    }
                    ui.separator();
                    ui.checkbox(show_visibility, "show visibility (shadow factor / AO)");
                    a.changed |= ui.checkbox(animate_light, "animate the light").changed();
                    ui.horizontal(|ui| {
                        ui.label("light: turn");
                        a.changed |= ui.add(egui::DragValue::new(&mut light_turn[0]).speed(1.0).suffix("°")).changed();
                        ui.label("tilt");
                        a.changed |= ui
                            .add(egui::DragValue::new(&mut light_turn[1]).speed(0.5).range(-60.0..=60.0).suffix("°"))
                            .changed();
                    });
                    ui.separator();
                    ui.horizontal(|ui| {
                        a.debug_images = ui.button("debug images").clicked();
                        a.error_view = ui
                            .button("error view")
                            .on_hover_text("ray-trace the ground truth for this frame")
                            .clicked();
                    });
                    show_inset(ui, insets, inset);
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
                        a.save = ui.button("save").clicked();
                        a.reset = ui.button("reset camera (R)").clicked();
                    });
                    ui.label("drag: orbit, wheel: zoom, WASD: move");
                });
            });
        });
        a
    }

    /// What the panel asked for: save the outputs, reset the camera, make insets, rebuild.
    fn act(&mut self, a: Actions) {
        if a.save {
            if let Some(live) = &self.live {
                let measurements = self
                    .panel_params()
                    .and_then(|p| example_measurements::<T>(&live.renderer, &p, &self.out).context("the measurements"));
                let written = measurements
                    .and_then(|m| write_outputs::<T>(&live.renderer, &self.common, &self.matches, &self.out, m));
                self.error = Some(match written {
                    Ok(n) => format!("saved {n} files to {}", self.out.display()),
                    Err(e) => sentence(&e),
                });
            }
        }
        if a.reset {
            self.orbit = self.home;
        }
        if a.debug_images || a.error_view {
            self.make_insets(a.debug_images, a.error_view);
        }
        if a.changed {
            self.rebuild();
        }
    }

    /// The technique's debug pictures and/or the error view against the ray-traced truth,
    /// as textures for the panel's inset. A picture that cannot be made is said in the
    /// panel, not dropped.
    fn make_insets(&mut self, debug_images: bool, error_view: bool) {
        let Some(live) = &self.live else { return };
        let r = &live.renderer;
        let mut images = Vec::new();
        if debug_images {
            match r.technique.debug_images(&r.frame()) {
                Ok(found) => images = found,
                Err(e) => self.error = Some(format!("no debug pictures: {}", sentence(&e))),
            }
        }
        if error_view {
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
        let ctx = live.shell.egui.egui_ctx().clone();
        let start = self.insets.len();
        for (name, img) in images {
            let color =
                egui::ColorImage::from_rgba_unmultiplied([img.width() as usize, img.height() as usize], img.as_raw());
            let handle = ctx.load_texture(name.clone(), color, egui::TextureOptions::LINEAR);
            self.insets.retain(|(n, _)| n != &name);
            self.insets.push((name, handle));
        }
        self.inset = start.min(self.insets.len().saturating_sub(1));
    }

    fn close(&mut self, el: &ActiveEventLoop) {
        if let Some(Live { present, triangle, renderer, shell }) = self.live.take() {
            // The technique's and the presenter's GL objects go while the context lives.
            drop((present, triangle, renderer));
            if let Some(e) = shell.close() {
                self.failure.get_or_insert(e);
            }
        }
        el.exit();
    }
}

/// The chosen inset picture with its selector, as wide as the panel.
fn show_inset(ui: &mut egui::Ui, insets: &[(String, egui::TextureHandle)], inset: &mut usize) {
    if insets.is_empty() {
        return;
    }
    let i = (*inset).min(insets.len() - 1);
    egui::ComboBox::from_id_salt("inset").selected_text(insets[i].0.as_str()).show_ui(ui, |ui| {
        for (k, (name, _)) in insets.iter().enumerate() {
            ui.selectable_value(inset, k, name.as_str());
        }
    });
    let t = &insets[(*inset).min(insets.len() - 1)].1;
    let [w, h] = t.size();
    let width = PANEL_WIDTH - 16.0;
    ui.image(egui::load::SizedTexture::new(t.id(), egui::vec2(width, width * h as f32 / w.max(1) as f32)));
}

impl<T: TechniqueBuild> ApplicationHandler for App<T> {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.live.is_some() {
            return;
        }
        let opened = self.open(el);
        if let Some(live) = super::opened_or_exit(el, opened, &mut self.failure) {
            live.shell.window.request_redraw();
            self.live = Some(live);
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let consumed = match &mut self.live {
            Some(live) => live.shell.on_event(&event),
            None => return,
        };
        match event {
            WindowEvent::CloseRequested => self.close(el),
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
                        self.orbit.drag(position.x - x, position.y - y);
                    }
                    self.drag = Some((position.x, position.y));
                }
            }
            WindowEvent::MouseWheel { delta, .. } => self.orbit.wheel(delta),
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
