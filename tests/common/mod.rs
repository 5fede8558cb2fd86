//! Helpers shared by the headless-GL tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Mutex, MutexGuard};

use image::RgbaImage;
use shadowlab::context::Backend;
use shadowlab::gl::Gpu;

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
    use std::io::Read;
    let mut child = command.stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped()).spawn().expect("the example binary runs");
    // Drain both pipes on threads, so a chatty child never blocks on a full pipe.
    let drain = |mut r: Box<dyn Read + Send>| std::thread::spawn(move || { let mut s = Vec::new(); let _ = r.read_to_end(&mut s); s });
    let (out, err) = (drain(Box::new(child.stdout.take().unwrap())), drain(Box::new(child.stderr.take().unwrap())));
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("waiting for the example") {
            break status;
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{command:?} ran past {timeout:?} and was killed");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    let text = String::from_utf8_lossy(&out.join().unwrap()).into_owned() + &String::from_utf8_lossy(&err.join().unwrap());
    (status.code().unwrap_or(-1), text)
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

/// Compares `actual` with tests/golden/NAME.png by FLIP (mean and 99th percentile); on
/// failure writes tests/actual/NAME.png and NAME.diff.png. A missing golden fails unless
/// UPDATE_GOLDEN=1, which writes it.
pub fn check_golden(name: &str, actual: &RgbaImage, max_mean: f32, max_p99: f32) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let golden = root.join("golden").join(format!("{name}.png"));
    if std::env::var("UPDATE_GOLDEN").is_ok_and(|v| v == "1") {
        assert!(!std::env::var("CI").is_ok_and(|v| v == "true"), "UPDATE_GOLDEN=1 is refused under CI=true: goldens are updated by hand, with the figures read");
        // Old against new, so whoever updates sees what changed.
        match image::open(&golden).map(|g| g.to_rgba8()) {
            Ok(old) if old.dimensions() == actual.dimensions() => {
                let (mean, p99, _) = flip(&old, actual);
                eprintln!("{name}: old vs new golden: FLIP mean {mean:.4}, p99 {p99:.4}");
            }
            Ok(_) => eprintln!("{name}: the old golden has another size"),
            Err(_) => eprintln!("{name}: no old golden"),
        }
        actual.save(&golden).unwrap();
        eprintln!("wrote {}", golden.display());
        return;
    }
    let Ok(expected) = image::open(&golden) else {
        panic!("{} is missing; run with UPDATE_GOLDEN=1 to write it", golden.display());
    };
    let expected = expected.to_rgba8();
    let (mean, p99, diff) = if expected.dimensions() == actual.dimensions() { flip(&expected, actual) } else { (1.0, 1.0, actual.clone()) };
    if mean > max_mean || p99 > max_p99 {
        let dir = root.join("actual");
        std::fs::create_dir_all(&dir).unwrap();
        actual.save(dir.join(format!("{name}.png"))).unwrap();
        diff.save(dir.join(format!("{name}.diff.png"))).unwrap();
        panic!("{name}: FLIP mean {mean:.4} (max {max_mean}), p99 {p99:.4} (max {max_p99}); see tests/actual/");
    }
}
