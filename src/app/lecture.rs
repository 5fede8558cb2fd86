//! `lecture`: the lecture as one self-contained page, `out/lecture/index.html`. One section
//! per slide point (P1 … A10) and per point of BEYOND.md (B1 … B5), in the lecture's order:
//! the point in the project's words, the command that reruns its experiment, the pictures,
//! the measured numbers and the verdict with the threshold that judged it. The experiments
//! are [`super::claims`], the functions the tests call.

use std::ffi::OsString;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context as _;
use clap::{Args, FromArgMatches};

use super::claims::{sections, Finding, Lab, Picture, Verdict};
use super::cli::{exit_with, parse};
use crate::context::Backend;
use crate::report::{save_apng, save_png, write_atomic};

#[derive(clap::Args, Clone, Debug)]
pub struct LectureArgs {
    /// Directory for index.html and its pictures (default out/lecture)
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Only the sections that take seconds (the others are listed, not run)
    #[arg(long)]
    pub quick: bool,
    /// Only these sections, comma-separated ids (e.g. V7,B1)
    #[arg(long)]
    pub only: Option<String>,
    /// Where GL comes from: egl (headless device platform) or osmesa (libOSMesa)
    #[arg(long, value_enum, default_value_t = Backend::Egl)]
    pub backend: Backend,
}

pub fn main() -> ExitCode {
    exit_with(run)
}

pub fn command() -> clap::Command {
    LectureArgs::augment_args(clap::Command::new("lecture"))
        .about("lecture: every slide's claim with its experiment, pictures, numbers and verdict, as one page")
        .after_help("Writes index.html, style.css and the pictures into --out (default out/lecture).")
}

/// What one section found: its findings, or why it was not run.
enum Outcome {
    Found(Vec<Finding>),
    Skipped(&'static str),
}

pub fn run(args: Vec<OsString>) -> anyhow::Result<ExitCode> {
    let matches = match parse(command(), args) {
        Ok(m) => m,
        Err(code) => return Ok(code),
    };
    let args = LectureArgs::from_arg_matches(&matches)?;
    let only: Option<Vec<String>> =
        args.only.as_ref().map(|s| s.split(',').map(|id| id.trim().to_uppercase()).collect());
    if let Some(ids) = &only {
        if ids.iter().any(String::is_empty) {
            let given = args.only.as_deref().unwrap_or("");
            anyhow::bail!(
                "--only {given:?} names an empty section id: give ids separated by commas, for example --only V7,B1"
            );
        }
        if let Some(bad) = ids.iter().find(|id| !sections().any(|s| s.id == id.as_str())) {
            anyhow::bail!("--only: there is no section {bad}; the ids are P1-P7, D1-D7, F1-F8, E1-E4, V1-V9, C1-C2, L1-L6, A1-A10 and B1-B6");
        }
        // --quick skips the slow sections: asked only for slow ones, it would run nothing.
        if args.quick && sections().filter(|s| ids.iter().any(|id| id == s.id)).all(|s| !s.quick) {
            anyhow::bail!(
                "--quick runs only the sections that take seconds, and none of --only {} is one: leave out --quick to run them",
                ids.join(",")
            );
        }
    }
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("out").join("lecture"));
    let _lock = crate::report::OutLock::take(&out)?;
    // index.html is written last: an earlier one beside this run's pictures would pass for it.
    super::output::remove_stale(&out, "index.html")?;
    let start = Instant::now();
    let lab = Lab::new(args.backend)?;
    let bar =
        crate::report::progress(sections().count() as u64, "lecture", "lecture [{bar:40}] {pos}/{len} {msg} {elapsed}");
    let mut outcomes = Vec::new();
    // Figures a picture prints that none of its section's numbers is (one number, one run).
    let mut strays = Vec::new();
    for s in sections() {
        bar.set_message(s.id);
        let outcome = if only.as_ref().is_some_and(|ids| !ids.iter().any(|id| id == s.id)) {
            Outcome::Skipped("not asked for (--only)")
        } else if args.quick && !s.quick {
            Outcome::Skipped("not run with --quick")
        } else {
            let mut found = Vec::new();
            for claim in s.claims {
                found.push(super::claims::run(&lab, *claim).with_context(|| format!("section {}", s.id))?);
            }
            strays.extend(figures_not_in_numbers(&found).into_iter().map(|m| format!("{}: {m}", s.id)));
            Outcome::Found(found)
        };
        outcomes.push(outcome);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let html = page(&out, &outcomes, seconds, &args, &lab)?;
    write_atomic(&out.join("style.css"), STYLE.as_bytes())?;
    write_atomic(&out.join("index.html"), html.as_bytes())?;
    let errors: usize = outcomes
        .iter()
        .filter_map(|o| match o {
            Outcome::Found(f) => Some(f.iter().map(|f| f.gl_errors).sum::<usize>()),
            Outcome::Skipped(_) => None,
        })
        .sum();
    println!("lecture: wrote {} in {seconds:.0} s ({errors} GL errors)", out.join("index.html").display());
    for m in &strays {
        eprintln!("lecture: a picture prints a figure none of its section's numbers is: {m}");
    }
    Ok(if errors == 0 && strays.is_empty() { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}

/// The figures a section's pictures print that are not its findings' own: every number in a
/// picture's labels, decimal or whole, must be one of the section's numbers at the digits
/// shown (in the same unit: a fraction printed as a percentage is a miss), or appear in its
/// verdicts' sentences (from the same run) or its caption, so a picture drawn at another size
/// or from another experiment than its numbers is found. Digits that end a name ("V7",
/// "EVSM4", "RG16F") are not figures, nor are a label's naming a variant it shows (its
/// settings, [`Picture::variants`]). Returns "file: figure (in \"label\")" per miss.
pub fn figures_not_in_numbers(findings: &[Finding]) -> Vec<String> {
    let sentences: Vec<Vec<String>> = findings.iter().map(|f| figures(&f.judged_by)).collect();
    let values: Vec<f64> = findings.iter().flat_map(|f| f.numbers.iter().map(|n| n.1)).collect();
    let matches = |figure: &str| {
        let printed = |v: &f64| match figure.split_once('e') {
            // "3e-5": the value in scientific notation at the mantissa's digits.
            Some((mantissa, _)) => {
                let digits = mantissa.split('.').nth(1).map_or(0, str::len);
                format!("{v:.digits$e}") == figure
            }
            None => {
                let digits = figure.split('.').nth(1).map_or(0, str::len);
                format!("{v:.digits$}") == figure
            }
        };
        values.iter().any(printed) || sentences.iter().any(|s| s.iter().any(|f| f == figure))
    };
    let mut out = Vec::new();
    for f in findings {
        for p in &f.pictures {
            let caption = figures(&p.caption);
            for text in p.texts.iter().filter(|t| !p.variants.iter().any(|v| t.starts_with(v.as_str()))) {
                for figure in figures(text) {
                    if !matches(&figure) && !caption.contains(&figure) {
                        out.push(format!("{}: {figure} (in \"{text}\")", p.file));
                    }
                }
            }
        }
    }
    out.sort();
    out.dedup();
    out
}

/// The numbers of `text` ("0.49", "12.5", "1024", "3e-5"), as written; digits that follow a
/// letter or an underscore belong to a name, and an animation's counter ("frame 3/8") is not
/// a figure of the run: both are left out.
pub fn figures(text: &str) -> Vec<String> {
    let chars: Vec<char> = text.chars().collect();
    let digits_from = |mut i: usize| {
        while i < chars.len() && chars[i].is_ascii_digit() {
            i += 1;
        }
        i
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let start = i;
        i = digits_from(i);
        if i == start {
            i += 1;
            continue;
        }
        if i + 1 < chars.len() && chars[i] == '.' && chars[i + 1].is_ascii_digit() {
            i = digits_from(i + 1);
        }
        // An exponent ("1e-12") is part of its number.
        let sign = usize::from(chars.get(i + 1).is_some_and(|c| *c == '-' || *c == '+'));
        if chars.get(i) == Some(&'e') && chars.get(i + 1 + sign).is_some_and(char::is_ascii_digit) {
            i = digits_from(i + 1 + sign);
        }
        let before: String = chars[..start].iter().collect();
        let named = start > 0 && (chars[start - 1].is_alphabetic() || chars[start - 1] == '_');
        if before.ends_with("frame ") && chars.get(i) == Some(&'/') {
            i = digits_from(i + 1);
        } else if !named {
            out.push(chars[start..i].iter().collect());
        }
    }
    out
}

/// A section's verdict over its findings: definition when none is judged, else holds only
/// if every judged one holds.
fn section_verdict(findings: &[Finding]) -> Verdict {
    let judged: Vec<_> = findings.iter().filter(|f| f.verdict != Verdict::Definition).collect();
    if judged.is_empty() {
        Verdict::Definition
    } else if judged.iter().all(|f| f.holds()) {
        Verdict::Holds
    } else {
        Verdict::DoesNotHold
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// "V3's picture", "E4's and V9's pictures", "C2's experiment": the id becomes a link to
/// its section, for the definitions that another section shows.
fn link_pictures(words: &str) -> String {
    let mut out = words.to_string();
    for s in sections() {
        let mention = format!("{}'s", s.id);
        if out.contains(&mention) {
            out = out.replace(&mention, &format!("<a href=\"#{0}\">{0}</a>'s", s.id));
        }
    }
    out
}

fn verdict_class(v: Option<Verdict>) -> &'static str {
    match v {
        Some(Verdict::Holds) => "holds",
        Some(Verdict::DoesNotHold) => "fails",
        Some(Verdict::Definition) => "definition",
        None => "skipped",
    }
}

/// A number as the page shows it: integers plainly, the rest with 4 significant digits.
fn show(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e12 {
        format!("{v:.0}")
    } else if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e6) {
        format!("{v:.3e}")
    } else {
        let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
        format!("{v:.digits$}")
    }
}

fn page(out: &Path, outcomes: &[Outcome], seconds: f64, args: &LectureArgs, lab: &Lab) -> anyhow::Result<String> {
    let verdicts: Vec<Option<Verdict>> = outcomes
        .iter()
        .map(|o| match o {
            Outcome::Found(f) => Some(section_verdict(f)),
            Outcome::Skipped(_) => None,
        })
        .collect();
    let count = |v: Verdict| verdicts.iter().filter(|x| **x == Some(v)).count();
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>shadowlab: the lecture, checked</title>\n<link rel=\"stylesheet\" href=\"style.css\">\n</head>\n<body>\n<header>\n<h1>Shadow maps and ambient occlusion: the lecture, checked</h1>\n<p>Every point of the lecture (P1 … A10) and of what the best engines add beyond it (B1 … B5), each with the experiment that checks it against a ray-traced ground truth, its pictures, its numbers and a verdict. The experiments are the functions the test suite calls (<code>src/app/claims/</code>, one module per section), so the page and the suite agree. Made by <code>cargo run --release --example lecture{}</code> in {seconds:.0} s on {} ({}): {} hold, {} do not hold, {} definitions{}.</p>\n</header>\n",
        if args.quick { " -- --quick" } else { "" },
        escape(&lab.gpu.info.renderer),
        escape(&lab.gpu.info.version),
        count(Verdict::Holds),
        count(Verdict::DoesNotHold),
        count(Verdict::Definition),
        match verdicts.iter().filter(|v| v.is_none()).count() {
            0 => String::new(),
            n => format!(", {n} not run"),
        }
    );
    h += "<nav>\n<h2>Contents</h2>\n<ul class=\"toc\">\n";
    for (s, v) in sections().zip(&verdicts) {
        let label = v.map_or("not run", Verdict::label);
        let _ = writeln!(
            h,
            "<li><a href=\"#{id}\"><b>{id}</b> {}</a> <span class=\"badge {}\">{label}</span></li>",
            escape(s.title),
            verdict_class(*v),
            id = s.id
        );
    }
    h += "</ul>\n</nav>\n<main>\n";
    for ((s, outcome), v) in sections().zip(outcomes).zip(&verdicts) {
        let _ = writeln!(
            h,
            "<section id=\"{id}\">\n<h2>{id}. {} <span class=\"badge {}\">{}</span></h2>\n<p class=\"words\">{}</p>",
            escape(s.title),
            verdict_class(*v),
            v.map_or("not run", Verdict::label),
            link_pictures(&escape(s.words)),
            id = s.id
        );
        let mut commands = String::new();
        if !s.claims.is_empty() {
            let _ = writeln!(commands, "cargo run --release --example lecture -- --only {}", s.id);
            let _ = writeln!(commands, "cargo test --release --test {}", s.test);
        }
        if !s.see.is_empty() {
            let _ = writeln!(commands, "{}", s.see);
        }
        if !commands.is_empty() {
            let _ = writeln!(h, "<p class=\"label\">Rerun it</p>\n<pre>{}</pre>", escape(commands.trim_end()));
        }
        match outcome {
            Outcome::Skipped(why) => {
                let _ = writeln!(h, "<p class=\"skipped\">Experiment {why}.</p>");
            }
            Outcome::Found(findings) => {
                for f in findings {
                    write_finding(&mut h, out, s.id, f)?;
                }
            }
        }
        h += "</section>\n";
    }
    h += "</main>\n<footer><p>Pictures: <span id=\"loaded\">not counted (scripts off)</span>.</p></footer>\n";
    // Counts the pictures that decoded, for the reader and for the headless-browser test.
    h += "<script>\nwindow.addEventListener('load', function () {\n  var all = document.images, ok = 0;\n  for (var i = 0; i < all.length; i++) { if (all[i].complete && all[i].naturalWidth > 0) ok++; }\n  document.body.setAttribute('data-images', ok + '/' + all.length);\n  document.getElementById('loaded').textContent = ok + ' of ' + all.length + ' loaded';\n});\n</script>\n</body>\n</html>\n";
    Ok(h)
}

/// The page's column, CSS pixels: a 1400-pixel window shows it whole, and every picture is
/// made at most this wide, so none is shrunk by the browser.
pub const COLUMN_PX: u32 = 1300;

/// The smallest text a picture may show, CSS pixels.
pub const SMALLEST_TEXT_PX: u32 = 11;

/// The whole factor a picture is shown magnified by: the least that makes its smallest text
/// 11 CSS pixels or more (nearest neighbour, `image-rendering: pixelated`).
fn magnification(p: &Picture) -> u32 {
    p.text_px.map_or(1, |t| SMALLEST_TEXT_PX.div_ceil(t.max(1)))
}

fn write_finding(h: &mut String, out: &Path, id: &str, f: &Finding) -> anyhow::Result<()> {
    if !f.pictures.is_empty() {
        *h += "<div class=\"figures\">\n";
    }
    for p in &f.pictures {
        let file = format!("{}-{}", id.to_lowercase(), p.file);
        if p.frames.is_empty() {
            save_png(&out.join(&file), &p.image)?;
        } else {
            let frames: Vec<_> = std::iter::once(p.image.clone()).chain(p.frames.iter().cloned()).collect();
            save_apng(&out.join(&file), &frames, p.frame_ms)?;
        }
        let k = magnification(p);
        let (w, ht) = (p.image.width() * k, p.image.height() * k);
        let _ = writeln!(
            h,
            "<figure style=\"width: {w}px\"><a href=\"{file}\"><img src=\"{file}\" alt=\"{cap}\" width=\"{w}\" height=\"{ht}\"{}></a><figcaption>{cap}{}</figcaption></figure>",
            p.text_px.map_or(String::new(), |t| format!(" data-text-px=\"{t}\"")),
            match k {
                1 => String::new(),
                k => format!(" (shown {k}x, nearest neighbour)"),
            },
            cap = escape(&p.caption)
        );
    }
    if !f.pictures.is_empty() {
        *h += "</div>\n";
    }
    if !f.numbers.is_empty() {
        *h += "<table class=\"numbers\">\n";
        for (what, value) in &f.numbers {
            let _ = writeln!(h, "<tr><td>{}</td><td>{}</td></tr>", escape(what), show(*value));
        }
        let _ = writeln!(h, "<tr><td>GL errors</td><td>{}</td></tr>\n</table>", f.gl_errors);
    }
    let _ = writeln!(
        h,
        "<p class=\"verdict {}\"><b>{}</b>: {}</p>",
        verdict_class(Some(f.verdict)),
        f.verdict.label(),
        escape(&f.judged_by)
    );
    Ok(())
}

const STYLE: &str = "body { font-family: sans-serif; max-width: 1300px; margin: 0 auto; padding: 1em; color: #222; line-height: 1.45; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 1.8em; border-bottom: 1px solid #ccc; }
nav h2 { border: none; }
ul.toc { columns: 3 18em; list-style: none; padding: 0; font-size: 0.92em; }
ul.toc li { break-inside: avoid; padding: 0.12em 0; }
ul.toc a { text-decoration: none; color: #1a3d8f; }
table { border-collapse: collapse; margin: 0.6em 0; }
td, th { border: 1px solid #ddd; padding: 0.2em 0.6em; text-align: left; vertical-align: top; }
table.numbers td { vertical-align: baseline; } table.numbers td:last-child { font-family: monospace; text-align: right; }
pre { background: #f4f4f4; padding: 0.6em; white-space: pre-wrap; overflow-wrap: anywhere; }
div.figures { display: flex; flex-wrap: wrap; gap: 0.8em; align-items: flex-start; overflow-x: auto; }
figure { margin: 0.4em 0; flex: 0 0 auto; }
img { display: block; image-rendering: pixelated; outline: 1px solid #ccc; }
figcaption { font-size: 0.9em; color: #555; }
.label { font-weight: bold; margin-bottom: 0.2em; }
.badge { font-size: 0.75em; padding: 0.1em 0.5em; border-radius: 0.3em; vertical-align: middle; white-space: nowrap; }
.holds { background: #dff3df; } .fails { background: #f8dcdc; } .definition { background: #e4e9f5; } .skipped { background: #eee; color: #666; }
p.verdict { padding: 0.4em 0.6em; }
";
