//! The memory estimate against the measured peak (issue 42, B1): every shadow-map technique's
//! report.json says what its run reserved against the memory budget (`memory.estimate_mib`:
//! maps, targets, blur scratch, mip chains, readbacks) and the process's measured peak
//! (`memory.peak_resident_mib`, VmHWM). A budget is only a guard if the estimate covers what
//! the run really holds, so at a large map the estimate must cover the peak's growth over the
//! same run at a 64² map (what the maps cost; the rest, the driver and the program, is the
//! 64² run's peak), and not overstate it so far that honest runs are refused.

mod common;

use std::path::Path;

/// Every technique whose memory grows with `--shadow-size`.
const TECHNIQUES: [&str; 12] = [
    "directional_shadows",
    "pcf",
    "bias",
    "pcss",
    "point_shadows",
    "psm",
    "cascaded_shadows",
    "esm",
    "vsm",
    "evsm",
    "msm",
    "convolution_shadows",
];

/// The most the estimate may overstate the peak's growth. Measured on 2026-12-25 at 4096²
/// (this test, 2 cores, llvmpipe): the largest ratio was pcss's 2.11 (512 MiB reserved for
/// 243 MiB of growth; directional_shadows 1.95, bias 1.97: a readback's copies are counted as
/// if alive at once); the tightest was evsm's 1.005 (2880 MiB for 2862–2867 MiB over three
/// runs). Seen failing with the blur scratch left out of FilterableMap's count: evsm 2624
/// against 2866, convolution_shadows 1152 against 1156.
const MOST_OVERSTATED: f64 = 2.5;

/// (estimate, peak) in MiB of `technique` at `--shadow-size size`, or the refusal's text.
fn measure(technique: &str, size: u32, out: &Path) -> Result<(f64, f64), String> {
    let dir = out.join(format!("{technique}-{size}"));
    let size = size.to_string();
    let args = ["--size", "64x64", "--shadow-size", &size, "--out", dir.to_str().unwrap()];
    let (code, log) = common::run_example(technique, &args);
    if code != 0 {
        return Err(log);
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    let memory = &report["memory"];
    let peak = memory["peak_resident_mib"].as_f64().expect("this machine's /proc gives the peak");
    Ok((memory["estimate_mib"].as_f64().unwrap(), peak))
}

/// Checks every technique at `size`²: the estimate covers the growth, within
/// [`MOST_OVERSTATED`]; a run the budget refuses must say so in one sentence naming the size.
fn check(size: u32) {
    let _lock = common::gl_lock();
    let out = std::env::temp_dir().join(format!("shadowlab-memory-{}-{size}", std::process::id()));
    let mut failures = Vec::new();
    for technique in TECHNIQUES {
        let (_, base) = measure(technique, 64, &out).unwrap_or_else(|log| panic!("{technique} at 64²: {log}"));
        match measure(technique, size, &out) {
            Ok((estimate, peak)) => {
                let growth = peak - base;
                eprintln!(
                    "{technique} {size}²: estimate {estimate:.0} MiB, peak {peak:.0} MiB, growth {growth:.0} MiB"
                );
                if estimate < growth || estimate > MOST_OVERSTATED * growth {
                    failures.push(format!(
                        "{technique} at {size}²: estimate {estimate:.1} MiB against a growth of {growth:.1} MiB \
                         (peak {peak:.1}, {base:.1} at 64²)"
                    ));
                }
            }
            Err(log) => {
                // Refused by the budget before anything is made, or by the driver (llvmpipe
                // cannot attach a 6 GiB cube to one framebuffer), or by the technique's own limit
                // (convolution's targets): one sentence either way.
                let said = ["past this run's memory budget", "could not allocate", "is too large for"]
                    .iter()
                    .any(|s| log.contains(s));
                if !(said && log.trim().lines().count() == 1) {
                    failures.push(format!("{technique} at {size}²: not one sentence of refusal: {log}"));
                }
                eprintln!("{technique} {size}²: refused: {}", log.trim());
            }
        }
    }
    let _ = std::fs::remove_dir_all(&out);
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn the_estimate_covers_the_peak_at_4096() {
    check(4096);
}

/// The same at 16384², where most techniques are refused by the budget (half the machine's
/// memory, the driver, or the technique): about 3 minutes and up to 7 GB on 2 cores, so run by hand
/// (`cargo test --release --test memory -- --ignored --nocapture`); its last results are in
/// docs/PERFORMANCE.md.
#[test]
#[ignore]
fn the_estimate_covers_the_peak_at_16384() {
    check(16384);
}
