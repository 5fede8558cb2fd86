//! Every picture the README and docs/ show, made again: `cargo run --release --example gallery`.
//!
//! Each row of [`ROWS`] runs one program (an example, `compare`, `bench` or `lecture`) with
//! its flags into a scratch folder and writes the picture it names into assets/gallery/,
//! scaled to the width the page shows it at; then assets/gallery/README.md lists every
//! picture with the command that made it and the date. The viewer's window pictures need an X
//! display (one is started with `xvfb-run` where none is set); the lecture page's are
//! Chromium's screenshots of the page at 1400 px. `--only NAME,NAME` makes those pictures alone.
//!
//! A tool, not a technique's example: it lives in tools/ like `lecture`.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// How a row's picture is taken.
enum Take {
    /// The program's output files, side by side when several.
    Files(&'static [&'static str]),
    /// The viewer's screenshot after a few frames in a window (`--window --frames 3`).
    Window(&'static str),
    /// Chromium's screenshot of the lecture page at 1400 px wide, this tall, at this anchor.
    Page(u32, &'static str),
}

struct Row {
    picture: &'static str,
    program: &'static str,
    args: &'static [&'static str],
    take: Take,
    /// The width the picture is kept at (the page shows it no wider).
    width: u32,
}

const fn row(
    picture: &'static str,
    program: &'static str,
    args: &'static [&'static str],
    take: Take,
    width: u32,
) -> Row {
    Row { picture, program, args, take, width }
}

/// Every picture of assets/gallery/, and how it is made (tests/docs.rs checks that every
/// picture the README and docs show is one of these).
const ROWS: &[Row] = &[
    row("compare_grid.png", "compare", &[], Take::Files(&["grid.png"]), 1280),
    row("compare_pareto.png", "compare", &[], Take::Files(&["pareto.png"]), 1400),
    row("compare_tune_pareto.png", "compare", &["--tune"], Take::Files(&["pareto.png"]), 1400),
    row("scenario_large.png", "compare", &["--scenario", "large"], Take::Files(&["large/grid.png"]), 1920),
    row("point_shadows.png", "point_shadows", &[], Take::Files(&["point_shadows.png"]), 640),
    row("point_shadows_cube_cross.png", "point_shadows", &[], Take::Files(&["cube_cross.png"]), 512),
    row("directional_fits.png", "directional_shadows", &[], Take::Files(&["fits.png"]), 640),
    row("directional_texel_density.png", "directional_shadows", &[], Take::Files(&["texel_density.png"]), 480),
    row("pcf_filters.png", "pcf", &[], Take::Files(&["filters.png"]), 1000),
    row("esm_blur_compare.png", "esm", &[], Take::Files(&["blur_compare.png"]), 640),
    row("esm_precision.png", "esm", &[], Take::Files(&["precision.png"]), 640),
    row("vsm_bleeding.png", "vsm", &[], Take::Files(&["bleeding.png"]), 640),
    row("evsm_overflow.png", "evsm", &[], Take::Files(&["overflow.png"]), 640),
    row("msm_quantization.png", "msm", &[], Take::Files(&["quantization.png"]), 960),
    row("pcss_contact.png", "pcss", &[], Take::Files(&["contact.png"]), 512),
    row("bias_sweep.png", "bias", &["--sweep"], Take::Files(&["bias_sweep.png"]), 1260),
    row("convolution_ringing.png", "convolution_shadows", &[], Take::Files(&["ringing.png"]), 500),
    row("psm.png", "psm", &[], Take::Files(&["psm_variants.png"]), 960),
    row("cascades.png", "cascaded_shadows", &[], Take::Files(&["cascades.png"]), 480),
    row("ao_bake_compare.png", "ao_bake", &[], Take::Files(&["bake_compare.png"]), 960),
    row("ao_bake_move.png", "ao_bake", &["--move", "boxes"], Take::Files(&["ao_bake.png"]), 400),
    row("ssao_a10.png", "ssao", &[], Take::Files(&["banding.png", "noise.png", "blurred.png"]), 960),
    row("ui_panel.png", "point_shadows", &["--ui"], Take::Files(&["point_shadows.png"]), 640),
    row("bench_shadow_size.png", "bench", &[], Take::Files(&["shadow_size.png"]), 1600),
    row("bench_filter_size.png", "bench", &[], Take::Files(&["filter_size.png"]), 1000),
    row("viewer.png", "point_shadows", &["--size", "640x480"], Take::Window("point_shadows_window.png"), 640),
    row("compare_window.png", "compare", &["--size", "640x360"], Take::Window("compare_window.png"), 640),
    row("lecture.png", "lecture", &[], Take::Page(1000, ""), 1400),
    row("lecture_v7.png", "lecture", &[], Take::Page(1350, "#V7"), 1400),
];

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gallery: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let only: Option<Vec<String>> = match args.as_slice() {
        [] => None,
        [flag, names] if flag == "--only" => Some(names.split(',').map(str::to_string).collect()),
        _ => anyhow::bail!("usage: gallery [--only PICTURE,PICTURE] (pictures of assets/gallery/, e.g. psm.png)"),
    };
    if let Some(unknown) = only.iter().flatten().find(|n| !ROWS.iter().any(|r| r.picture == n.as_str())) {
        anyhow::bail!("--only {unknown}: no such picture (assets/gallery/ has {})", names().join(", "));
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let gallery = root.join("assets/gallery");
    // The sibling programs, built as this one was (`cargo run` builds only the example asked for).
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let built = Command::new(&cargo).args(["build", "--release", "--examples"]).current_dir(root).status()?;
    anyhow::ensure!(built.success(), "`cargo build --release --examples` failed");
    let bin = std::env::current_exe()?.parent().map(Path::to_path_buf).unwrap_or_default();
    let scratch = tempdir()?;
    let started = std::time::Instant::now();
    // One run per program and flags: compare's default run gives two pictures, bench two.
    let mut runs: Vec<(String, PathBuf)> = Vec::new();
    let mut made = Vec::new();
    for (i, r) in ROWS.iter().enumerate() {
        if only.as_ref().is_some_and(|o| !o.iter().any(|n| n == r.picture)) {
            continue;
        }
        let key = format!("{} {} {}", r.program, r.args.join(" "), matches!(r.take, Take::Window(_)));
        let out = match runs.iter().find(|(k, _)| *k == key) {
            Some((_, out)) => out.clone(),
            None => {
                let out = scratch.join(format!("run{i}"));
                make(&bin, r, &out)?;
                runs.push((key, out.clone()));
                out
            }
        };
        let image = take(r, &out, &scratch)?;
        let image = if image.width() > r.width {
            let height = (image.height() as u64 * r.width as u64 / image.width() as u64) as u32;
            image::imageops::resize(&image, r.width, height.max(1), image::imageops::FilterType::Triangle)
        } else {
            image
        };
        image.save(gallery.join(r.picture))?;
        made.push(r.picture);
        println!("gallery: {} ({}x{})", r.picture, image.width(), image.height());
    }
    write_index(&gallery, &made)?;
    let seconds = started.elapsed().as_secs_f64();
    println!("gallery: wrote {} pictures and README.md to {} in {seconds:.0} s", made.len(), gallery.display());
    let _ = std::fs::remove_dir_all(&scratch);
    Ok(())
}

fn names() -> Vec<&'static str> {
    ROWS.iter().map(|r| r.picture).collect()
}

/// The command a row runs, as a reader would type it.
fn command(r: &Row) -> String {
    let mut args: Vec<&str> = r.args.to_vec();
    if matches!(r.take, Take::Window(_)) {
        args.extend(["--window", "--frames", "3"]);
    }
    let tail = if args.is_empty() { String::new() } else { format!(" -- {}", args.join(" ")) };
    format!("cargo run --release --example {}{tail}", r.program)
}

/// Runs the row's program into `out`.
fn make(bin: &Path, r: &Row, out: &Path) -> anyhow::Result<()> {
    let program = bin.join(r.program);
    let mut cmd = match r.take {
        // A window needs a display: Xvfb's where none is set.
        Take::Window(_) if std::env::var_os("DISPLAY").is_none() => {
            let mut c = Command::new("xvfb-run");
            c.args(["-a", "-s", "-screen 0 1280x800x24"]).arg(&program);
            c
        }
        _ => Command::new(&program),
    };
    cmd.args(r.args).arg("--out").arg(out);
    if matches!(r.take, Take::Window(_)) {
        cmd.args(["--window", "--frames", "3"]);
    }
    println!("gallery: {}", command(r));
    let status = cmd.status().map_err(|e| anyhow::anyhow!("{}: cannot start it: {e}", program.display()))?;
    anyhow::ensure!(status.success(), "`{}` failed ({status})", command(r));
    Ok(())
}

/// The row's picture from the run in `out`.
fn take(r: &Row, out: &Path, scratch: &Path) -> anyhow::Result<image::RgbaImage> {
    let open = |name: &str| -> anyhow::Result<image::RgbaImage> {
        let path = out.join(name);
        Ok(image::open(&path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?.to_rgba8())
    };
    match r.take {
        Take::Files(files) => {
            let tiles = files.iter().map(|f| open(f)).collect::<anyhow::Result<Vec<_>>>()?;
            let width = tiles.iter().map(|t| t.width()).sum();
            let height = tiles.iter().map(|t| t.height()).max().unwrap_or(1);
            let mut strip = image::RgbaImage::new(width, height);
            let mut x = 0;
            for t in &tiles {
                image::imageops::overlay(&mut strip, t, x, 0);
                x += t.width() as i64;
            }
            Ok(strip)
        }
        Take::Window(file) => open(file),
        Take::Page(height, anchor) => {
            let shot = scratch.join(format!("page{height}.png"));
            let url = format!("file://{}{anchor}", out.join("index.html").display());
            let status = Command::new("chromium")
                .args(["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars"])
                .arg(format!("--user-data-dir={}", scratch.join("chromium").display()))
                .arg(format!("--window-size=1400,{height}"))
                .arg(format!("--screenshot={}", shot.display()))
                .arg(url)
                .status()
                .map_err(|e| anyhow::anyhow!("chromium: cannot start it ({e}); apt-get install chromium"))?;
            anyhow::ensure!(status.success(), "chromium's screenshot of the lecture page failed ({status})");
            Ok(image::open(&shot)?.to_rgba8())
        }
    }
}

/// assets/gallery/README.md: each picture, the command that made it, and when.
fn write_index(gallery: &Path, made_now: &[&str]) -> anyhow::Result<()> {
    let date = Command::new("date").arg("+%Y-%m-%d").output().ok().and_then(|o| String::from_utf8(o.stdout).ok());
    let date = date.map(|d| d.trim().to_string()).unwrap_or_else(|| "unknown".into());
    let mut md = String::from("# The gallery\n\nEvery picture the README and docs/ show, made by `cargo run --release --example gallery` (tools/gallery.rs); `-- --only NAME.png` makes one again. Each was made on the date beside it, by the command beside it, at its program's default size unless the command says otherwise, then scaled to the width the page shows.\n\n| picture | command | made |\n|---|---|---|\n");
    let old = std::fs::read_to_string(gallery.join("README.md")).unwrap_or_default();
    for r in ROWS {
        // A picture not made this time keeps its row's date.
        let made = if made_now.contains(&r.picture) {
            date.clone()
        } else {
            let line = old.lines().find(|l| l.starts_with(&format!("| {} |", r.picture)));
            line.and_then(|l| l.rsplit('|').nth(1)).map(|d| d.trim().to_string()).unwrap_or_else(|| "not yet".into())
        };
        md.push_str(&format!("| {} | `{}` | {made} |\n", r.picture, command(r)));
    }
    std::fs::write(gallery.join("README.md"), md)?;
    Ok(())
}

fn tempdir() -> anyhow::Result<PathBuf> {
    let dir = std::env::temp_dir().join(format!("shadowlab-gallery-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    Ok(dir)
}
