//! `compare --window`: two registry entries side by side from one orbit camera, a selector
//! for each half and a divider to drag.

use std::path::PathBuf;
use std::process::ExitCode;
use std::rc::Rc;

use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, WindowEvent};
use winit::event_loop::ActiveEventLoop;
use winit::window::WindowId;

use crate::gl::Gpu;
use crate::scene::Scene;

use super::super::cli::{light_for, sentence};
use super::super::renderer::Renderer;
use super::super::CommonArgs;
use super::{Orbit, Shell};

/// One side of the split view.
struct Side {
    entry: usize,
    renderer: Option<Renderer>,
    error: Option<String>,
}

/// The two sides and the shell; the sides' GL objects drop before the shell's context.
struct SplitLive {
    sides: [Side; 2],
    shell: Shell,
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
    frames: Option<u32>,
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
    let event_loop = super::event_loop()?;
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
        frames,
        failure: None,
        out,
        frame: 0,
    };
    event_loop.run_app(&mut app).map_err(|e| anyhow::anyhow!("the window's event loop failed: {e}"))?;
    super::exit_code(app.failure)
}

impl SplitApp {
    fn build(&self, gpu: &Rc<Gpu>, entry: usize) -> Side {
        let e = self.entries[entry];
        let light = light_for(e.light, &self.common);
        match Renderer::new(gpu.clone(), self.scene.clone(), self.common.size, |gpu, scene| {
            e.build(gpu, scene, light, &e.flags_it_takes(&self.extra))
        }) {
            Ok(r) => Side { entry, renderer: Some(r), error: None },
            Err(err) => Side { entry, renderer: None, error: Some(sentence(&err)) },
        }
    }

    /// One frame: present both sides, the panel (the entries chosen), finish, then rebuild a
    /// side whose entry changed.
    fn redraw(&mut self, el: &ActiveEventLoop) {
        self.frame += 1;
        self.present();
        let chosen = self.panel();
        let Some(live) = &mut self.live else { return };
        let screenshot = self.out.join("compare_window.png");
        let last = live.shell.finish(&screenshot, self.frame).unwrap_or_else(|e| {
            self.failure = Some(sentence(&e));
            true
        });
        self.act(chosen);
        if last {
            self.close(el);
        } else if let Some(live) = &self.live {
            live.shell.window.request_redraw();
        }
    }

    /// Both sides rendered from the orbit camera, each showing its part of the same view,
    /// and the divider between them.
    fn present(&mut self) {
        let camera = self.orbit.camera();
        let Some(live) = &mut self.live else { return };
        for side in &mut live.sides {
            if let Some(r) = &mut side.renderer {
                r.start = camera;
                r.render_frame();
            }
        }
        live.shell.begin();
        let (width, height) = live.shell.size();
        let split = (self.divider * width as f32) as i32;
        for (i, side) in live.sides.iter().enumerate() {
            let Some(r) = &side.renderer else { continue };
            // The same view scaled to the window; each side shows its part of it.
            let (dx0, dx1) = if i == 0 { (0, split) } else { (split, width) };
            let sx = |x: i32| x * r.view.width / width.max(1);
            live.shell.blit(&r.main_pass.framebuffer, (sx(dx0), sx(dx1)), (dx0, dx1));
        }
        crate::gl::clear_rect(&live.shell.gpu.gl, [split - 1, 0, 3, height], [1.0; 4]);
    }

    /// The selectors, the divider and each side's frame time (or error); the entries chosen.
    fn panel(&mut self) -> [usize; 2] {
        let Some(live) = &mut self.live else { return self.start };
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
        live.shell.panel(|ui| {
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
        chosen
    }

    /// Rebuilds each side whose selector changed.
    fn act(&mut self, chosen: [usize; 2]) {
        let Some(live) = &self.live else { return };
        let gpu = live.shell.gpu.clone();
        let current = [live.sides[0].entry, live.sides[1].entry];
        for side in 0..2 {
            if chosen[side] != current[side] {
                let new = self.build(&gpu, chosen[side]);
                if let Some(live) = &mut self.live {
                    live.sides[side] = new;
                }
            }
        }
    }

    fn close(&mut self, el: &ActiveEventLoop) {
        if let Some(SplitLive { sides, shell }) = self.live.take() {
            drop(sides);
            if let Some(e) = shell.close() {
                self.failure.get_or_insert(e);
            }
        }
        el.exit();
    }
}

impl ApplicationHandler for SplitApp {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.live.is_some() {
            return;
        }
        let opened = Shell::open(el, self.common.size, "shadowlab: compare", self.frames).map(|shell| {
            let sides = [self.build(&shell.gpu, self.start[0]), self.build(&shell.gpu, self.start[1])];
            SplitLive { sides, shell }
        });
        if let Some(live) = super::opened_or_exit(el, opened, &mut self.failure) {
            live.shell.window.request_redraw();
            self.live = Some(live);
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let (consumed, width) = match &mut self.live {
            Some(live) => (live.shell.on_event(&event), live.shell.size().0 as f64),
            None => return,
        };
        match event {
            WindowEvent::CloseRequested => self.close(el),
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
                    self.orbit.drag(position.x - x, position.y - y);
                    self.drag = Some((position.x, position.y));
                }
                self.cursor = (position.x, position.y);
            }
            WindowEvent::MouseWheel { delta, .. } => self.orbit.wheel(delta),
            _ => {}
        }
    }
}
