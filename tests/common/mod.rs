//! Helpers shared by the headless-GL tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Mutex, MutexGuard};

use glam::Vec3;
use image::RgbaImage;
use shadowlab::app::Renderer;
use shadowlab::context::Backend;
use shadowlab::gl::{Gpu, MeshBuffers};
use shadowlab::scene::View;
use shadowlab::scene::{Camera, Light, LoadOptions, Mesh, MeshBuilder, Scene};
use shadowlab::techniques::{Frame, Technique, TechniqueBuild};

static GL_LOCK: Mutex<()> = Mutex::new(());

/// One GL context at a time in a test binary: llvmpipe already uses every core per context.
pub fn gl_lock() -> MutexGuard<'static, ()> {
    GL_LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

pub fn egl() -> Gpu {
    Gpu::headless(Backend::Egl, None).unwrap_or_else(|e| panic!("headless EGL is required for the GL tests: {e}"))
}

/// Asserts that the driver reported no GL error through KHR_debug or glGetError.
pub fn assert_no_gl_errors(gpu: &Gpu) {
    let errors = gpu.errors();
    assert!(errors.is_empty(), "GL errors: {:#?}", errors);
}

/// The example binary `name`, built by `cargo test` next to the test binaries.
pub fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().unwrap().parent().unwrap().join("examples").join(name);
    assert!(dir.exists(), "{} is missing: cargo test builds the examples first", dir.display());
    dir
}

/// How long an example may run in a test before it is killed and the test fails: a hung
/// example must not stall CI (the slowest, `bench --quick`, takes about 45 s here).
pub const EXAMPLE_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(300);

/// Runs an example; returns (exit code, stdout + stderr). Panics if it runs past
/// [`EXAMPLE_TIMEOUT`].
pub fn run_example(name: &str, args: &[&str]) -> (i32, String) {
    run_command(Command::new(example(name)).args(args))
}

/// Runs `command` to completion within [`EXAMPLE_TIMEOUT`]; (exit code, stdout + stderr).
pub fn run_command(command: &mut Command) -> (i32, String) {
    run_command_within(command, EXAMPLE_TIMEOUT)
}

/// Runs `command` to completion; kills it and panics past `timeout`.
pub fn run_command_within(command: &mut Command, timeout: std::time::Duration) -> (i32, String) {
    try_run_command_within(command, timeout)
        .unwrap_or_else(|| panic!("{command:?} ran past {timeout:?} and was killed"))
}

/// Runs `command` to completion; None if it ran past `timeout` (it is killed).
pub fn try_run_command_within(command: &mut Command, timeout: std::time::Duration) -> Option<(i32, String)> {
    use std::io::Read;
    let mut child = command
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the example binary runs");
    // Drain both pipes on threads, so a chatty child never blocks on a full pipe.
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut s = Vec::new();
            let _ = r.read_to_end(&mut s);
            s
        })
    };
    let (out, err) = (drain(Box::new(child.stdout.take().unwrap())), drain(Box::new(child.stderr.take().unwrap())));
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("waiting for the example") {
            break status;
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    let text =
        String::from_utf8_lossy(&out.join().unwrap()).into_owned() + &String::from_utf8_lossy(&err.join().unwrap());
    Some((status.code().unwrap_or(-1), text))
}

/// Says that the running test skipped, and why, where `cargo test` shows it: libtest captures
/// what `eprintln!` prints for a test that passes, so a skip would read as a pass; a direct
/// write to the process's stderr is not captured, and the run's output lists every skip.
pub fn skipped(why: &str) {
    use std::io::Write as _;
    let test = std::thread::current().name().unwrap_or("a test").to_string();
    let _ = writeln!(std::io::stderr().lock(), "SKIPPED {test}: {why}");
}

/// Whether Debian's libosmesa6 is installed. On CI (CI=true) it must be: there the OSMesa
/// tests run, never skip.
pub fn osmesa_available() -> bool {
    let found = unsafe { libloading::Library::new("libOSMesa.so.8") }.is_ok();
    if !found && std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("CI installs libosmesa6, but libOSMesa.so.8 cannot be loaded");
    }
    found
}

/// Mean FLIP error and its 99th (weighted) percentile between two images of one size.
pub fn flip(reference: &RgbaImage, test: &RgbaImage) -> (f32, f32, RgbaImage) {
    assert_eq!(reference.dimensions(), test.dimensions());
    let rgb = |img: &RgbaImage| {
        let data: Vec<u8> = img.pixels().flat_map(|p| [p.0[0], p.0[1], p.0[2]]).collect();
        nv_flip::FlipImageRgb8::with_data(img.width(), img.height(), &data)
    };
    let error = nv_flip::flip(rgb(reference), rgb(test), nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let mut pool = nv_flip::FlipPool::from_image(&error);
    let mean = pool.mean();
    let p99 = pool.get_percentile(0.99, true);
    let diff = error.apply_color_lut(&nv_flip::magma_lut());
    let (w, h, v) = (diff.width(), diff.height(), diff.to_vec());
    let diff = RgbaImage::from_fn(w, h, |x, y| {
        let i = ((y * w + x) * 3) as usize;
        image::Rgba([v[i], v[i + 1], v[i + 2], 255])
    });
    (mean, p99, diff)
}

/// The default stage.
pub fn default_scene() -> Scene {
    Scene::load("default", LoadOptions::default()).unwrap()
}

/// A scene of `meshes` for tests with a known answer, seen from (0, 5, 10) towards the
/// origin, the point light 5 m up and the directional light straight down.
pub fn scene_of(name: &str, meshes: Vec<Mesh>) -> Scene {
    let camera = Camera::looking_at(Vec3::new(0.0, 5.0, 10.0), Vec3::ZERO, 45.0, 50.0);
    Scene::new(name, meshes, camera, Vec3::Y * 5.0, -Vec3::Y)
}

/// A ground plane y = 0, |x|, |z| ≤ `half`, subdivided `n`×`n`, facing up.
pub fn ground(half: f32, n: u32) -> Mesh {
    MeshBuilder::new("ground", Vec3::ONE)
        .quad(Vec3::new(-half, 0.0, half), Vec3::X * 2.0 * half, -Vec3::Z * 2.0 * half, n)
        .finish()
}

/// The default stage uploaded, seen by its camera at `width`×`height`: for tests that run a
/// technique's shadow passes alone and read its maps back. Fields drop in order, the
/// context last.
pub struct Stage {
    pub mesh: MeshBuffers,
    pub scene: Scene,
    pub view: View,
    pub gpu: Gpu,
}

impl Stage {
    pub fn new(width: i32, height: i32) -> Stage {
        let (gpu, scene) = (egl(), default_scene());
        let mesh = scene.upload(&gpu.gl);
        Stage { mesh, view: View::new(scene.camera, width, height), scene, gpu }
    }

    pub fn frame(&self) -> Frame<'_> {
        Frame { gpu: &self.gpu, scene: &self.scene, mesh: &self.mesh, view: &self.view }
    }
}

/// The one fixture: technique `T` built from `params` on the default stage with its default
/// light, one frame rendered at `size`, checked for GL errors.
pub fn render<T: TechniqueBuild>(size: (u32, u32), params: T::Params) -> Renderer {
    render_in::<T>(default_scene(), None, size, params)
}

/// [`render`] on `scene`, lit by `light` (or `T`'s default light for the scene).
pub fn render_in<T: TechniqueBuild>(
    scene: Scene,
    light: Option<Light>,
    size: (u32, u32),
    params: T::Params,
) -> Renderer {
    first_frame(renderer::<T>(scene, light, size, params))
}

/// [`render_in`] before its first frame (to set a camera path first).
pub fn renderer<T: TechniqueBuild>(
    scene: Scene,
    light: Option<Light>,
    size: (u32, u32),
    params: T::Params,
) -> Renderer {
    let light = light.unwrap_or_else(|| T::default_light(&scene));
    let r = Renderer::new(egl(), scene, size, |gpu, scene| {
        Ok(Box::new(T::new(gpu, scene, light, params)?) as Box<dyn Technique>)
    });
    r.unwrap_or_else(|e| panic!("{}: {e}", T::INFO.name))
}

/// Registry entry `name` with `extra` flags after its own, on `scene` (its default light
/// unless `light`), one frame at `size`, checked for GL errors.
pub fn render_entry(name: &str, scene: Scene, light: Option<Light>, size: (u32, u32), extra: &[&str]) -> Renderer {
    let entry = shadowlab::techniques::entry(name).unwrap_or_else(|| panic!("no registry entry {name}"));
    let extra: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    let r = Renderer::new(egl(), scene, size, |gpu, scene| entry.build(gpu, scene, light, &extra));
    first_frame(r.unwrap_or_else(|e| panic!("{name} {extra:?}: {e}")))
}

fn first_frame(mut r: Renderer) -> Renderer {
    r.render_frame();
    let errors = r.gpu.errors();
    assert!(errors.is_empty(), "{}: GL errors {errors:#?}", r.technique.info().name);
    r
}

/// What a golden image test allows.
#[derive(Clone, Copy, Debug)]
pub struct GoldenBounds {
    /// The lit PNG, a coarse check: FLIP mean and 99th percentile.
    pub lit_mean: f32,
    pub lit_p99: f32,
    /// The float shadow factor, per pixel: a pixel whose value moved by more than
    /// `tolerance` is an outlier, and at most `outliers` of them are allowed.
    pub tolerance: f32,
    pub outliers: usize,
}

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests").join("golden")
}

fn updating_goldens() -> bool {
    let update = std::env::var("UPDATE_GOLDEN").is_ok_and(|v| v == "1");
    if update {
        assert!(
            !std::env::var("CI").is_ok_and(|v| v == "true"),
            "UPDATE_GOLDEN=1 is refused under CI=true: goldens are updated by hand, with the figures read"
        );
    }
    update
}

/// A float buffer stored losslessly: each f32's four little-endian bytes are one RGBA8
/// pixel of a PNG (deflate packs the large lit and shadowed areas well).
pub fn save_f32_png(path: &Path, values: &[f32], width: u32, height: u32) {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    RgbaImage::from_raw(width, height, bytes).expect("width × height values").save(path).unwrap();
}

/// Reads what [`save_f32_png`] wrote: (values, width, height).
pub fn load_f32_png(path: &Path) -> Option<(Vec<f32>, u32, u32)> {
    let img = image::open(path).ok()?.to_rgba8();
    let (w, h) = img.dimensions();
    Some((img.as_raw().chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect(), w, h))
}

/// Pixels where `a` and `b` differ by more than `tolerance` (a NaN always counts), and the
/// largest difference.
pub fn outliers(a: &[f32], b: &[f32], tolerance: f32) -> (usize, f32) {
    assert_eq!(a.len(), b.len());
    let d: Vec<f32> = a
        .iter()
        .zip(b)
        .map(|(x, y)| if x.is_finite() && y.is_finite() { (x - y).abs() } else { f32::INFINITY })
        .collect();
    (d.iter().filter(|d| **d > tolerance).count(), d.iter().copied().fold(0.0, f32::max))
}

/// The golden buffer tests/golden/NAME.visibility.png, if there is one.
pub fn golden_visibility(name: &str) -> Option<(Vec<f32>, u32, u32)> {
    load_f32_png(&golden_dir().join(format!("{name}.visibility.png")))
}

/// Compares a frame with its goldens: the float shadow factor per pixel with
/// tests/golden/NAME.visibility.png, the lit image by FLIP with tests/golden/NAME.png. On
/// failure writes both to tests/actual/ with the FLIP map. UPDATE_GOLDEN=1 rewrites both and
/// prints what changed (refused under CI=true).
pub fn check_golden_frame(name: &str, r: &Renderer, bounds: GoldenBounds) {
    let (w, h) = (r.view.width as u32, r.view.height as u32);
    let (lit, vis) = (r.main_pass.lit(), r.main_pass.visibility());
    let (lit_path, vis_path) =
        (golden_dir().join(format!("{name}.png")), golden_dir().join(format!("{name}.visibility.png")));
    if updating_goldens() {
        match load_f32_png(&vis_path) {
            Some((old, ow, oh)) if (ow, oh) == (w, h) => {
                let (n, max) = outliers(&old, &vis, bounds.tolerance);
                eprintln!(
                    "{name}: old vs new shadow factor: {n} pixels off by more than {}, largest {max:.4}",
                    bounds.tolerance
                );
            }
            _ => eprintln!("{name}: no old shadow-factor golden of this size"),
        }
        report_lit_update(name, &lit_path, &lit);
        save_f32_png(&vis_path, &vis, w, h);
        lit.save(&lit_path).unwrap();
        return;
    }
    let Some((expected, ew, eh)) = load_f32_png(&vis_path) else {
        panic!("{} is missing; run with UPDATE_GOLDEN=1 to write it", vis_path.display());
    };
    assert_eq!((ew, eh), (w, h), "{name}: the golden is {ew}x{eh}, the frame {w}x{h}");
    let (n, max) = outliers(&expected, &vis, bounds.tolerance);
    let (mean, p99, diff) = flip_against(&lit_path, &lit);
    if n > bounds.outliers || mean > bounds.lit_mean || p99 > bounds.lit_p99 {
        let dir = save_actual(name, &lit, &diff);
        save_f32_png(&dir.join(format!("{name}.visibility.png")), &vis, w, h);
        panic!(
            "{name}: {n} pixels of the shadow factor off by more than {} (max {}), largest {max:.4}; lit FLIP mean {mean:.4} (max {}), p99 {p99:.4} (max {}); see tests/actual/",
            bounds.tolerance, bounds.outliers, bounds.lit_mean, bounds.lit_p99
        );
    }
}

/// Compares `actual` with the golden tests/golden/NAME.png by FLIP (mean and 99th
/// percentile), for pictures with no shadow-factor buffer (the panel); UPDATE_GOLDEN=1
/// rewrites it.
pub fn check_golden(name: &str, actual: &RgbaImage, max_mean: f32, max_p99: f32) {
    let golden = golden_dir().join(format!("{name}.png"));
    if updating_goldens() {
        report_lit_update(name, &golden, actual);
        actual.save(&golden).unwrap();
        return;
    }
    let (mean, p99, diff) = flip_against(&golden, actual);
    if mean > max_mean || p99 > max_p99 {
        save_actual(name, actual, &diff);
        panic!("{name}: FLIP mean {mean:.4} (max {max_mean}), p99 {p99:.4} (max {max_p99}); see tests/actual/");
    }
}

/// tests/actual/ (made if missing), where image tests leave what they saw.
pub fn actual_dir() -> PathBuf {
    let dir = golden_dir().parent().unwrap().join("actual");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Leaves a failing image and its FLIP map in tests/actual/ (NAME.png, NAME.diff.png).
fn save_actual(name: &str, image: &RgbaImage, diff: &RgbaImage) -> PathBuf {
    let dir = actual_dir();
    image.save(dir.join(format!("{name}.png"))).unwrap();
    diff.save(dir.join(format!("{name}.diff.png"))).unwrap();
    dir
}

/// FLIP of `actual` against the PNG at `golden` (1, 1 for a golden of another size).
fn flip_against(golden: &Path, actual: &RgbaImage) -> (f32, f32, RgbaImage) {
    let Ok(expected) = image::open(golden) else {
        panic!("{} is missing; run with UPDATE_GOLDEN=1 to write it", golden.display());
    };
    let expected = expected.to_rgba8();
    if expected.dimensions() == actual.dimensions() {
        flip(&expected, actual)
    } else {
        (1.0, 1.0, actual.clone())
    }
}

/// Old against new, so whoever updates a golden sees what changed.
fn report_lit_update(name: &str, path: &Path, new: &RgbaImage) {
    match image::open(path).map(|g| g.to_rgba8()) {
        Ok(old) if old.dimensions() == new.dimensions() => {
            let (mean, p99, _) = flip(&old, new);
            eprintln!("{name}: old vs new lit image: FLIP mean {mean:.4}, p99 {p99:.4}");
        }
        Ok(_) => eprintln!("{name}: the old lit golden has another size"),
        Err(_) => eprintln!("{name}: no old lit golden"),
    }
    eprintln!("wrote {}", path.display());
}

/// A large open plane seen from above at a slant: nothing within an AO radius but the plane.
pub fn open_plane() -> Scene {
    let ground = MeshBuilder::new("ground", Vec3::splat(0.7))
        .quad(Vec3::new(-50.0, 0.0, 50.0), Vec3::X * 100.0, -Vec3::Z * 100.0, 8)
        .finish();
    let camera = Camera::looking_at(Vec3::new(0.0, 4.0, 6.0), Vec3::ZERO, 50.0, 100.0);
    Scene::new("open plane", vec![ground], camera, Vec3::Y * 5.0, Vec3::new(-0.3, -1.0, -0.2))
}

/// Runs the lecture's claim `id` (`claims::…`) in `lab` and asserts it holds with no GL error;
/// the finding, for any further check.
pub fn claim_holds(
    lab: &shadowlab::app::claims::Lab,
    id: &str,
    claim: fn(&shadowlab::app::claims::Lab) -> anyhow::Result<shadowlab::app::claims::Finding>,
) -> shadowlab::app::claims::Finding {
    let f = shadowlab::app::claims::run(lab, claim).unwrap_or_else(|e| panic!("{id}: {e:#}"));
    eprintln!("{id}: {}", f.judged_by);
    assert!(f.holds(), "{id}: {}", f.judged_by);
    assert_eq!(f.gl_errors, 0, "{id}: GL errors");
    f
}

/// A test that the lecture's claim holds ([`claim_holds`] in a fresh lab, under the GL lock):
/// `claim_test!(/// what it checks, name, "SLIDE", claims::module::claim);`.
#[macro_export]
macro_rules! claim_test {
    ($(#[$attr:meta])* $name:ident, $id:literal, $claim:path) => {
        $(#[$attr])*
        #[test]
        fn $name() {
            let _lock = common::gl_lock();
            common::claim_holds(&common::lab(), $id, $claim);
        }
    };
}

/// A lab on headless EGL for the lecture's claims.
pub fn lab() -> shadowlab::app::claims::Lab {
    shadowlab::app::claims::Lab::new(Backend::Egl).expect("headless EGL is required for the GL tests")
}
