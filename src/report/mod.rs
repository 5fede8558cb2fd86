//! What a run leaves behind: timing statistics, PNGs (with labelled grids for side-by-side
//! pictures) and the pieces of `report.json` that every example shares.

mod error_views;
mod image_grid;
pub mod plot;

pub use error_views::{
    diverging_key, heaviest_window, inset_window, inset_zoom, signed_difference_image, view_with_inset, ErrorOverlay,
    FALSE_SHADOW, INSET_ZOOM, MISSING_SHADOW,
};
pub use image_grid::{
    density_legend_image, draw_label, gray_image, grid, header_band, heat_color, note_text, shrink, stack,
    take_smallest_text, take_texts, Tile,
};

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use anyhow::Context as _;
use glam::Mat4;

use crate::gl::Gpu;

/// Writes `bytes` to `path` the way a finished file should appear: under a temporary name in
/// the same folder, then renamed over `path`, so a full disk or a crash never leaves a
/// truncated file under the real name.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    use anyhow::Context as _;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let temp = path.with_file_name(format!(".{name}.{}.partial", std::process::id()));
    let written = std::fs::File::create(&temp).and_then(|mut f| {
        use std::io::Write as _;
        f.write_all(bytes)?;
        f.sync_all()
    });
    let result = written.and_then(|()| std::fs::rename(&temp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    } else if let Some(dir) = path.parent() {
        sweep_stale_partials(dir);
    }
    result.with_context(|| format!("cannot write {}", path.display()))
}

/// Removes the temporary files of [`write_atomic`] (`.NAME.PID.partial`) that a killed run
/// left in `dir`: those whose process is gone. A live run's are left alone.
fn sweep_stale_partials(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix('.').and_then(|n| n.strip_suffix(".partial")) else { continue };
        let Some(pid) = rest.rsplit('.').next().and_then(|p| p.parse::<u32>().ok()) else { continue };
        if pid != std::process::id() && !Path::new("/proc").join(pid.to_string()).exists() {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// The name of the lock file a run holds in its output folder.
pub const LOCK_FILE: &str = ".shadowlab.lock";

/// An output folder held by this run (issue 28, item 11): two runs into one `--out` mixed
/// their files (one's report.json beside the other's PNGs). The lock is the OS's advisory
/// lock on `LOCK_FILE`, so a killed run's lock goes with its process; the empty file stays.
pub struct OutLock {
    _file: std::fs::File,
}

impl OutLock {
    /// Creates `out` and locks it, or says which run holds it.
    pub fn take(out: &Path) -> anyhow::Result<OutLock> {
        std::fs::create_dir_all(out)
            .with_context(|| format!("cannot create the output directory {}", out.display()))?;
        let path = out.join(LOCK_FILE);
        let file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .with_context(|| format!("cannot create the lock file {}", path.display()))?;
        match file.try_lock() {
            Ok(()) => Ok(OutLock { _file: file }),
            Err(std::fs::TryLockError::WouldBlock) => anyhow::bail!(
                "another run is writing into {} (it holds {LOCK_FILE} there): wait for it to finish or give another --out",
                out.display()
            ),
            Err(std::fs::TryLockError::Error(e)) => {
                Err(e).with_context(|| format!("cannot lock the output directory {}", out.display()))
            }
        }
    }
}

/// How often a run without a terminal says how far it is.
const PROGRESS_LINE_EVERY: std::time::Duration = std::time::Duration::from_secs(5);

/// A progress bar of `total` steps drawn with `template` (indicatif's), named `what`. Where
/// stderr is not a terminal indicatif draws nothing, so a line `what: pos/len (p%), s` is
/// printed every 5 seconds instead until the bar finishes: a long bake or trace in CI or
/// under a pipe shows it is alive.
pub fn progress(total: u64, what: &str, template: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total).with_message(what.to_string());
    bar.set_style(
        indicatif::ProgressStyle::with_template(template).unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    if bar.is_hidden() {
        let watched = bar.downgrade();
        let what = what.to_string();
        std::thread::spawn(move || {
            let start = Instant::now();
            loop {
                std::thread::sleep(PROGRESS_LINE_EVERY);
                // Gone (dropped) or finished: nothing more to say.
                let Some(bar) = watched.upgrade().filter(|b| !b.is_finished()) else { break };
                let (pos, len) = (bar.position(), bar.length().unwrap_or(0).max(1));
                let pct = 100.0 * pos as f64 / len as f64;
                eprintln!("{what}: {pos}/{len} ({pct:.0}%), {:.0} s", start.elapsed().as_secs_f64());
            }
        });
    }
    bar
}

/// A PNG through [`write_atomic`].
pub fn save_png(path: &Path, img: &image::RgbaImage) -> anyhow::Result<()> {
    let mut bytes = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)?;
    write_atomic(path, &bytes)
}

/// `frames` as an animated PNG looping forever, `frame_ms` each (frames of one size; the
/// first is what a viewer without APNG shows).
pub fn save_apng(path: &Path, frames: &[image::RgbaImage], frame_ms: u16) -> anyhow::Result<()> {
    let first = frames.first().context("an animation needs a frame")?;
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, first.width(), first.height());
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_animated(frames.len() as u32, 0)?;
        encoder.set_frame_delay(frame_ms, 1000)?;
        let mut writer = encoder.write_header()?;
        for f in frames {
            anyhow::ensure!(f.dimensions() == first.dimensions(), "an animation's frames differ in size");
            writer.write_image_data(f.as_raw())?;
        }
        writer.finish()?;
    }
    write_atomic(path, &bytes)
}

/// The longest stem [`unique_file_names`] gives.
pub const MAX_STEM: usize = 200;

/// File names (without extension) from object names: characters a file name should not have
/// become `_`, and a name seen before gets `_2`, `_3`, ... so no file overwrites another.
pub fn unique_file_names(names: impl IntoIterator<Item = String>) -> Vec<String> {
    let mut seen = std::collections::HashSet::new();
    names
        .into_iter()
        .map(|name| {
            let clean: String = name
                .chars()
                .map(|c| if c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.' { c } else { '_' })
                .collect();
            // A file name is at most 255 bytes: a 400-character object name failed the run on
            // "File name too long" after seven files. Room is left for the suffix and ".png".
            let clean: String = clean.trim_start_matches('.').chars().take(MAX_STEM).collect();
            let mut file = clean.clone();
            let mut n = 1;
            while !seen.insert(file.to_ascii_lowercase()) {
                n += 1;
                file = format!("{clean}_{n}");
            }
            file
        })
        .collect()
}

/// Per-pass CPU times, each measured with glFinish before and after the pass (none, for a
/// frame timed whole: [`Timings::unseparated`]).
#[derive(Default, Debug, Clone)]
pub struct Timings {
    samples: BTreeMap<String, Vec<f64>>,
    /// Passes run without a glFinish around each and are not recorded: the frame is timed
    /// whole (`--timing frame`), as an application or a tutorial times it.
    unseparated: bool,
}

impl Timings {
    /// A sink for passes inside a frame timed whole: [`Timings::time`] runs each pass with
    /// no glFinish around it and records nothing (CPU work, [`Timings::time_cpu`], is kept).
    pub fn unseparated() -> Timings {
        Timings { unseparated: true, ..Timings::default() }
    }

    /// How many samples are recorded, over every name: whether a step timed anything.
    pub fn count(&self) -> usize {
        self.samples.values().map(Vec::len).sum()
    }
}

/// median, min and max in milliseconds.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Stats {
    pub median: f64,
    pub min: f64,
    pub max: f64,
    pub samples: usize,
}

impl Timings {
    /// Runs `pass` between two glFinish calls and records its wall time under `name`.
    pub fn time<R>(&mut self, gpu: &Gpu, name: &str, pass: impl FnOnce() -> R) -> R {
        if self.unseparated {
            return pass();
        }
        gpu.finish();
        let start = Instant::now();
        let r = pass();
        gpu.finish();
        self.record(name, start.elapsed().as_secs_f64() * 1e3);
        r
    }

    /// Times CPU work (a fit, a bake), with no glFinish around it.
    pub fn time_cpu<R>(&mut self, name: &str, work: impl FnOnce() -> R) -> R {
        let start = Instant::now();
        let r = work();
        self.record(name, start.elapsed().as_secs_f64() * 1e3);
        r
    }

    pub fn record(&mut self, name: &str, ms: f64) {
        self.samples.entry(name.to_string()).or_default().push(ms);
    }

    /// The latest sample of `name`.
    pub fn last(&self, name: &str) -> Option<f64> {
        self.samples.get(name)?.last().copied()
    }

    pub fn stats(&self, name: &str) -> Option<Stats> {
        let mut v = self.samples.get(name)?.clone();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) };
        Some(Stats { median, min: v[0], max: v[n - 1], samples: n })
    }

    /// The names of the passes recorded, in name order.
    pub fn samples_of(&self, name: &str) -> &[f64] {
        self.samples.get(name).map(Vec::as_slice).unwrap_or_default()
    }

    pub fn passes(&self) -> impl Iterator<Item = &str> {
        self.samples.keys().map(String::as_str)
    }

    pub fn to_json(&self) -> serde_json::Value {
        let map: serde_json::Map<String, serde_json::Value> =
            self.samples.keys().filter_map(|k| Some((k.clone(), serde_json::to_value(self.stats(k)?).ok()?))).collect();
        serde_json::Value::Object(map)
    }
}

/// The `q` quantile (0..1) of `values` (sorted in place), nearest rank.
pub fn percentile(values: &mut [f32], q: f32) -> f32 {
    if values.is_empty() {
        return f32::NAN;
    }
    values.sort_by(f32::total_cmp);
    let i = ((values.len() - 1) as f32 * q.clamp(0.0, 1.0)).round() as usize;
    values[i]
}

/// A matrix as 16 column-major floats, as GL takes it.
pub fn mat4_json(m: &Mat4) -> serde_json::Value {
    serde_json::json!(m.to_cols_array())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_are_unique_and_safe() {
        let names = ["ao_bunny", "ao_bunny", "ao_a/b c", "ao_bunny_2", "ao_bunny"].map(String::from);
        assert_eq!(unique_file_names(names), ["ao_bunny", "ao_bunny_2", "ao_a_b_c", "ao_bunny_2_2", "ao_bunny_3"]);
        // 400 characters: cut to a name the file system takes, still one file per object.
        let long = unique_file_names(["x".repeat(400), "x".repeat(401)]);
        assert!(long.iter().all(|n| n.len() <= MAX_STEM + 4), "{long:?}");
        assert_ne!(long[0], long[1]);
    }

    #[test]
    fn stats_are_median_min_max() {
        let mut t = super::Timings::default();
        for ms in [5.0, 1.0, 3.0, 100.0] {
            t.record("p", ms);
        }
        let s = t.stats("p").unwrap();
        assert_eq!((s.median, s.min, s.max, s.samples), (4.0, 1.0, 100.0, 4));
    }

    #[test]
    fn percentiles() {
        let mut v: Vec<f32> = (1..=101).rev().map(|i| i as f32).collect();
        assert_eq!(super::percentile(&mut v, 0.5), 51.0);
        assert_eq!(super::percentile(&mut v, 0.95), 96.0);
    }
}
