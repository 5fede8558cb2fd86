//! The `lecture` page: written by `lecture --quick`, opened in a real browser (headless
//! Chromium, Debian's `chromium`), every picture loaded, every slide id of docs/LECTURE.md and
//! docs/BEYOND.md a section, no link out of the folder; the claims no other test file calls.

mod common;

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;
use std::time::Duration;

use shadowlab::app::claims;
use shadowlab::app::claims::sections;

/// The ids of a slide document: every `**ID**` that opens a point (`- **P1**`) or heading
/// (`## B1.`).
fn ids_in(doc: &str) -> Vec<String> {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs").join(doc)).unwrap();
    let mut ids = Vec::new();
    for line in text.lines() {
        let rest = line.strip_prefix("- **").or_else(|| line.strip_prefix("## "));
        let Some(rest) = rest else { continue };
        let id: String = rest.chars().take_while(|c| c.is_ascii_alphanumeric()).collect();
        let letter = id.chars().next().is_some_and(|c| c.is_ascii_uppercase());
        if letter && id.len() >= 2 && id[1..].chars().all(|c| c.is_ascii_digit()) {
            ids.push(id);
        }
    }
    ids
}

#[test]
fn every_slide_id_has_a_section_in_the_lectures_order() {
    let lecture = ids_in("LECTURE.md");
    let beyond = ids_in("BEYOND.md");
    assert_eq!(lecture.len(), 53, "{lecture:?}");
    assert_eq!(beyond, ["B1", "B2", "B3", "B4", "B5", "B6"]);
    let ours: Vec<&str> = sections().map(|s| s.id).collect();
    let theirs: Vec<String> = lecture.into_iter().chain(beyond).collect();
    assert_eq!(ours, theirs, "the page's sections are not the documents' ids in order");
}

/// Every `href="…"` and `src="…"` of `html`.
fn links(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for attr in ["href=\"", "src=\""] {
        for (i, _) in html.match_indices(attr) {
            let rest = &html[i + attr.len()..];
            out.push(rest[..rest.find('"').unwrap()].to_string());
        }
    }
    out
}

/// Chromium, headless, with nothing of its own to fetch or remember: an empty profile, no
/// GPU, no network services.
fn chromium(profile: &Path) -> Option<Command> {
    let found = Command::new("chromium").arg("--version").output().is_ok_and(|o| o.status.success());
    if !found {
        assert!(
            !std::env::var("CI").is_ok_and(|v| v == "true"),
            "CI installs Debian's chromium, but `chromium --version` fails"
        );
        common::skipped("no chromium (apt-get install chromium)");
        return None;
    }
    let mut c = Command::new("chromium");
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        "--virtual-time-budget=15000",
    ])
    .arg(format!("--user-data-dir={}", profile.display()));
    Some(c)
}

/// What the test asks of the page as the browser lays it out in a 1400-pixel window, run
/// in the page once everything has loaded; the problems found go into `data-problems` on
/// the body as JSON (the test's own script, loaded by a copy of the page, not the page's).
const CHECK_JS: &str = r#"
window.addEventListener('load', function () {
  var problems = [];
  var main = document.querySelector('main').getBoundingClientRect();
  var outside = function (el, what) {
    var r = el.getBoundingClientRect();
    if (r.right > main.right + 0.5 || r.left < main.left - 0.5) {
      problems.push(what + ' overflows the column (' + Math.round(r.left) + '..' + Math.round(r.right) + ' against ' + Math.round(main.left) + '..' + Math.round(main.right) + ')');
    }
  };
  var images = document.querySelectorAll('main img');
  for (var i = 0; i < images.length; i++) {
    var img = images[i], name = img.getAttribute('src');
    if (!(img.complete && img.naturalWidth > 0)) { problems.push(name + ' did not load'); continue; }
    var k = img.clientWidth / img.naturalWidth, kh = img.clientHeight / img.naturalHeight;
    if (k < 1 || Math.abs(k - Math.round(k)) > 1e-6 || Math.abs(kh - k) > 1e-6) {
      problems.push(name + ' is shown at ' + k.toFixed(3) + ' x ' + kh.toFixed(3) + ' of its size, not a whole factor');
    }
    if (getComputedStyle(img).imageRendering !== 'pixelated') {
      problems.push(name + ' is smoothed (image-rendering ' + getComputedStyle(img).imageRendering + ')');
    }
    var text = parseFloat(img.getAttribute('data-text-px'));
    if (text && text * k < 11) {
      problems.push(name + ': its smallest text is ' + (text * k).toFixed(1) + ' CSS px tall as shown');
    }
    outside(img, name);
  }
  var boxes = document.querySelectorAll('main table, main pre, main figure, main p');
  for (var i = 0; i < boxes.length; i++) {
    var b = boxes[i], what = b.tagName.toLowerCase() + ' in ' + b.closest('section').id;
    outside(b, what);
    if (b.scrollWidth > b.clientWidth + 1 && getComputedStyle(b).overflowX !== 'visible') {
      problems.push(what + ' scrolls sideways (' + b.scrollWidth + ' > ' + b.clientWidth + ')');
    }
  }
  if (document.documentElement.scrollWidth > window.innerWidth) {
    problems.push('the page is ' + document.documentElement.scrollWidth + ' px wide in a ' + window.innerWidth + ' px window');
  }
  var badges = document.querySelectorAll('nav .badge');
  for (var i = 0; i < badges.length; i++) {
    var rects = badges[i].getClientRects(), line = parseFloat(getComputedStyle(badges[i]).lineHeight) || 20;
    if (rects.length !== 1 || rects[0].height > 1.5 * line) {
      problems.push('the badge of ' + badges[i].parentNode.textContent.trim() + ' wraps');
    }
  }
  var sections = document.querySelectorAll('main section');
  for (var i = 0; i < sections.length; i++) {
    var badge = sections[i].querySelector('h2 .badge');
    var judged = badge.classList.contains('holds') || badge.classList.contains('fails');
    if (judged && sections[i].querySelectorAll('img').length === 0) {
      problems.push(sections[i].id + ' is judged and has no picture of its own');
    }
  }
  document.body.setAttribute('data-problems', JSON.stringify(problems));
});
"#;

/// The whole page, as a student reads it: written by `lecture`, opened in headless Chromium
/// (Debian's `chromium`) in a 1400-pixel window: every picture loads and is shown at a whole
/// factor of its size, nearest neighbour, with its smallest text 11 CSS px tall or more;
/// nothing overflows the column; the contents' badges do not wrap; every judged section has a
/// picture of its own; every slide id is a section; no link leaves the folder.
#[test]
fn the_page_reads_at_1400_px_in_chromium() {
    let _lock = common::gl_lock();
    let out = std::env::temp_dir().join(format!("shadowlab-lecture-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let (code, log) = common::run_example("lecture", &["--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "lecture failed: {log}");
    assert!(log.contains("(0 GL errors)"), "{log}");
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();

    for s in sections() {
        let at = html.find(&format!("<section id=\"{}\">", s.id)).unwrap_or_else(|| panic!("no section {}", s.id));
        let section = &html[at..];
        let section = &section[..section.find("</section>").unwrap()];
        if !s.claims.is_empty() {
            assert!(section.contains("<p class=\"verdict"), "{} ran but shows no verdict", s.id);
        }
    }

    let links = links(&html);
    let images: BTreeSet<&String> = links.iter().filter(|l| l.ends_with(".png")).collect();
    // 60 at the time of writing (every judged section has one; F2, L6 and A9 an animation and its still).
    assert!(images.len() >= 55, "{} pictures", images.len());
    for l in &links {
        assert!(
            !l.contains(':') && !l.starts_with('/') && !l.contains("..") && !l.contains('\\'),
            "a link points outside the folder: {l}"
        );
        let file = l.split('#').next().unwrap();
        assert!(file.is_empty() || out.join(file).is_file(), "{l} is not in the folder");
    }

    let profile = out.with_extension("chromium");
    let _ = std::fs::remove_dir_all(&profile);
    std::fs::create_dir_all(&profile).unwrap();
    let Some(mut dump) = chromium(&profile) else { return };
    let problems = read_in_chromium(&mut dump, &out, &html);
    assert!(problems.is_empty(), "as Chromium shows the page at 1400 px:\n{}", problems.join("\n"));

    let shot = common::actual_dir().join("lecture.png");
    let _ = std::fs::remove_file(&shot);
    let mut screenshot = chromium(&profile).unwrap();
    let url = format!("file://{}", out.join("index.html").display());
    screenshot.arg(format!("--screenshot={}", shot.display())).arg("--window-size=1400,2000").arg(&url);
    let (code, log) = common::run_command_within(&mut screenshot, Duration::from_secs(180));
    assert_eq!(code, 0, "chromium --screenshot failed: {log}");
    let img = image::open(&shot).expect("the screenshot is a PNG").to_rgba8();
    assert_eq!(img.dimensions(), (1400, 2000));
    let first = img.get_pixel(0, 0);
    assert!(img.pixels().any(|p| p != first), "the screenshot is blank");
    eprintln!(
        "{} sections, {} pictures read in Chromium; screenshot {}",
        sections().count(),
        images.len(),
        shot.display()
    );
    let _ = std::fs::remove_dir_all(&profile);
    let _ = std::fs::remove_dir_all(&out);
}

/// The problems [`CHECK_JS`] finds in `html` (the page in `out`), in Chromium at 1400 px.
fn read_in_chromium(dump: &mut Command, out: &Path, html: &str) -> Vec<String> {
    std::fs::write(out.join("check.js"), CHECK_JS).unwrap();
    let checked = html.replace("</body>", "<script src=\"check.js\"></script>\n</body>");
    std::fs::write(out.join("check.html"), checked).unwrap();
    let url = format!("file://{}", out.join("check.html").display());
    let (code, dom) = common::run_command_within(
        dump.arg("--window-size=1400,1000").arg("--dump-dom").arg(&url),
        Duration::from_secs(180),
    );
    assert_eq!(code, 0, "chromium --dump-dom failed: {dom}");
    let body = dom.lines().find(|l| l.contains("<body")).unwrap_or("no <body>");
    let at = body.find("data-problems=\"").unwrap_or_else(|| panic!("the check did not run: {body}"));
    let json = &body[at + "data-problems=\"".len()..];
    let json = json[..json.find('"').unwrap()]
        .replace("&quot;", "\"")
        .replace("&amp;", "&")
        .replace("&lt;", "<")
        .replace("&gt;", ">");
    serde_json::from_str(&json).unwrap_or_else(|e| panic!("{e}: {json}"))
}

/// A picture's figures are its section's numbers (one number, one run): a label printing
/// 0.49 beside a number measured as 1.961 (D5 until 12-22: the picture at 640x360, the
/// table at 1280x720) is found, and so is a percentage printed for a number kept as a fraction
/// (B6 until 12-22: 44.4% beside 0.4436); the same figure in the same unit is not.
#[test]
fn a_picture_printing_another_runs_figure_is_found() {
    use shadowlab::app::claims::Finding;
    use shadowlab::app::lecture::figures_not_in_numbers;
    let picture = |text: &str| {
        let mut img = image::RgbaImage::new(200, 20);
        shadowlab::report::draw_label(&mut img, 0, 0, text, 1);
        img
    };
    let stray = Finding::judged(true, "median 1.961").number("px per texel", 1.961).picture(
        "d5.png",
        "",
        picture("median 0.49"),
    );
    assert_eq!(figures_not_in_numbers(&[stray]), ["d5.png: 0.49 (in \"median 0.49\")"]);
    let fraction = Finding::judged(true, "x").number("acne", 0.4436).picture("b6.png", "", picture("acne 44.4%"));
    assert_eq!(figures_not_in_numbers(&[fraction]), ["b6.png: 44.4 (in \"acne 44.4%\")"]);
    let same = Finding::judged(true, "x").number("px per texel", 0.4912).number("acne %", 44.36).picture(
        "d5.png",
        "",
        picture("median 0.49, acne 44.4%"),
    );
    assert!(figures_not_in_numbers(&[same]).is_empty());
    // Whole numbers are figures too (a 1024² label beside a 512² run), and an exponent is part
    // of its number; names ("EVSM4") and an animation's counter are not.
    let side = Finding::judged(true, "x").number("map side", 512.0).picture("l1.png", "", picture("1024² map"));
    assert_eq!(figures_not_in_numbers(&[side]), ["l1.png: 1024 (in \"1024² map\")"]);
    let floor = Finding::judged(true, "x").number("floor", 1e-12).picture("v7.png", "", picture("floor 1e-11"));
    assert_eq!(figures_not_in_numbers(&[floor]), ["v7.png: 1e-11 (in \"floor 1e-11\")"]);
    let named =
        Finding::judged(true, "x").number("floor", 1e-12).picture("b2.png", "", picture("EVSM4 frame 3/8, 1e-12"));
    assert!(figures_not_in_numbers(&[named]).is_empty());
    // A colour bar's ticks are its scale, not what the picture says: only the unit is a label.
    shadowlab::report::take_texts();
    shadowlab::report::density_legend_image(&[1.0; 64 * 8], 64, 8);
    assert_eq!(shadowlab::report::take_texts(), ["screen px per texel (log scale)"]);
}

#[test]
fn an_unknown_section_is_named() {
    let (code, log) = common::run_example("lecture", &["--only", "Q9", "--out", "/nonexistent/never"]);
    assert_eq!(code, 1, "{log}");
    assert!(log.contains("there is no section Q9"), "{log}");
    assert!(!log.contains("panicked"), "{log}");
}

/// Every example command the page prints runs and exits 0, at a small size: `--size` and
/// `--shadow-size` set small (replacing the command's own values; a scenario keeps its own
/// maps), the output in a scratch
/// folder. (The page's other command per section, `lecture -- --only ID`, is the page itself:
/// the quick page test runs it.)
#[test]
fn every_command_the_page_prints_runs() {
    let out = std::env::temp_dir().join(format!("shadowlab-lecture-commands-{}", std::process::id()));
    let mut seen = std::collections::BTreeSet::new();
    for s in sections().filter(|s| !s.see.is_empty()) {
        if !seen.insert(s.see) {
            continue;
        }
        let words: Vec<&str> = s.see.split_whitespace().collect();
        let name = words[words.iter().position(|w| *w == "--example").unwrap() + 1];
        let own: Vec<&str> = words.iter().skip_while(|w| **w != "--").skip(1).copied().collect();
        let (_, help) = common::run_example(name, &["--help"]);
        let mut args: Vec<String> = Vec::new();
        let mut i = 0;
        while i < own.len() {
            args.push(own[i].to_string());
            if matches!(own[i], "--size" | "--shadow-size") {
                i += 1;
                args.push(small(own[i - 1]).to_string());
            }
            i += 1;
        }
        for flag in ["--size", "--shadow-size"] {
            // A scenario stages its own maps (--shadow-size is refused with it).
            let staged = own.contains(&"--scenario") && flag == "--shadow-size";
            if !own.contains(&flag) && help.contains(&format!("{flag} ")) && !staged {
                args.extend([flag.to_string(), small(flag).to_string()]);
            }
        }
        args.extend(["--out".to_string(), out.join(s.id).to_string_lossy().into_owned()]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, log) = common::run_example(name, &args);
        assert_eq!(code, 0, "{}: `{}` (run as {name} {}) failed: {log}", s.id, s.see, args.join(" "));
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// The printed command reproduces the printed number: for the sections whose example reports
/// the figures the page prints, the command under the section, run as printed (its own size
/// and maps), writes the same figures at the digits the page shows (broke: L1's command
/// without `--size 640x360`, as until 12-22, gives 16.36 where the page says 4.11).
#[test]
fn the_printed_commands_reproduce_the_pages_figures() {
    use claims::{beyond as b, directional_light as d, filtering as f, large_scenes as l, vsm as v};
    let _lock = common::gl_lock();
    let lab = common::lab();
    let out = std::env::temp_dir().join(format!("shadowlab-lecture-reruns-{}", std::process::id()));
    let density = |view: &'static str, variant: &'static str, what: &'static str| {
        move |r: &serde_json::Value| {
            let rows = r["measurements"]["texel_density_by_view"].as_array().unwrap().clone();
            let row = rows.iter().find(|v| v["view"].as_str().unwrap().starts_with(view) && v["variant"] == variant);
            row.unwrap()[what].as_f64().unwrap()
        }
    };
    type Read = Box<dyn Fn(&serde_json::Value) -> f64>;
    let median = |r: &serde_json::Value| r["texel_density"]["median"].as_f64().unwrap();
    let bleeding = |reduction: &'static str| {
        move |r: &serde_json::Value| {
            r["measurements"]["bleeding_in_stacked_occluder_region"][reduction]["excess_light"].as_f64().unwrap()
        }
    };
    type Case = (&'static str, claims::Claim, Vec<(&'static str, Read)>);
    let cases: Vec<Case> = vec![
        (
            "L1",
            l::l1_8k_is_not_enough,
            vec![
                ("px per texel, median, 8192²", Box::new(density("good", "uniform", "median"))),
                ("px per texel, p95, 8192²", Box::new(density("good", "uniform", "p95"))),
            ],
        ),
        (
            "L3",
            l::l3_psm_puts_texels_near_the_camera,
            vec![
                ("px per texel median, uniform", Box::new(density("good", "uniform", "median"))),
                ("px per texel median, PSM", Box::new(density("good", "psm", "median"))),
                ("px per texel median, LiSPSM", Box::new(density("good", "lispsm", "median"))),
            ],
        ),
        (
            "L4",
            l::l4_psm_worst_case,
            vec![
                ("px per texel median, uniform", Box::new(density("worst", "uniform", "median"))),
                ("px per texel median, PSM", Box::new(density("worst", "psm", "median"))),
            ],
        ),
        ("D5", d::d5_scene_fit_is_conservative, vec![("px per texel, scene box", Box::new(median))]),
        ("D7", d::d7_tight_axes, vec![("px per texel, tight axes", Box::new(median))]),
        (
            "D6",
            d::d6_visible_fit_keeps_the_casters,
            vec![(
                "missing shadow %, visible fit",
                Box::new(|r| r["reference"]["missing_shadow_pct"].as_f64().unwrap()),
            )],
        ),
        (
            "V8",
            v::v8_memory_and_bleeding,
            vec![("excess light under the stacked occluders, VSM", Box::new(bleeding("reduction_0")))],
        ),
        (
            "V9",
            v::v9_bleeding_reduction,
            vec![
                ("excess light, A = 0", Box::new(bleeding("reduction_0"))),
                ("excess light, A = 0.3", Box::new(bleeding("reduction_0.3"))),
            ],
        ),
        (
            "B1",
            b::b1_evsm_bleeds_less,
            vec![
                ("excess light EVSM4, A = 0", Box::new(bleeding("reduction_0"))),
                ("excess light EVSM4, A = 0.3", Box::new(bleeding("reduction_0.3"))),
            ],
        ),
        ("B2", b::b2_msm_bleeds_less_than_vsm, vec![("excess light MSM", Box::new(bleeding("as_configured")))]),
        (
            "F4",
            f::f4_filtering_depth_is_pointless,
            vec![("mismatch %, linear depth", Box::new(|r| r["reference"]["mismatch_pct"].as_f64().unwrap()))],
        ),
    ];
    for (id, claim, figures) in cases {
        let section = sections().find(|s| s.id == id).unwrap();
        let finding = claims::run(&lab, claim).unwrap();
        let words: Vec<&str> = section.see.split_whitespace().collect();
        let name = words[words.iter().position(|w| *w == "--example").unwrap() + 1];
        let mut args: Vec<&str> = words.iter().skip_while(|w| **w != "--").skip(1).copied().collect();
        let dir = out.join(id);
        args.extend(["--out", dir.to_str().unwrap()]);
        let (code, log) = common::run_example(name, &args);
        assert_eq!(code, 0, "{id}: `{}` failed: {log}", section.see);
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
        for (what, read) in figures {
            let (page, rerun) = (finding.value(what), read(&report));
            // At the digits the page prints: excess light four decimals (0.0121), the rest two.
            let digits = if what.starts_with("excess light") { 4 } else { 2 };
            eprintln!("{id}: {what}: page {page:.digits$}, `{}` {rerun:.digits$}", section.see);
            assert_eq!(
                format!("{page:.digits$}"),
                format!("{rerun:.digits$}"),
                "{id}: {what}: `{}` does not reproduce the page",
                section.see
            );
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}

fn small(flag: &str) -> &'static str {
    if flag == "--size" {
        "160x90"
    } else {
        "256"
    }
}

/// P5, P6, P7: the cube's projections on the CPU.
#[test]
fn the_cube_faces_tile_the_sphere_and_far_clips_nothing() {
    let _lock = common::gl_lock();
    let lab = common::lab();
    common::claim_holds(&lab, "P5", claims::point_light::p5_faces_tile_the_sphere);
    common::claim_holds(&lab, "P6", claims::point_light::p6_far_from_the_vertices);
    common::claim_holds(&lab, "P7", claims::point_light::p7_far_from_the_box);
}

/// F1 and L1: texels grow with the scene; even 8192² is not enough on the street.
#[test]
fn texels_grow_with_the_scene_and_8k_is_not_enough_on_the_street() {
    let _lock = common::gl_lock();
    let lab = common::lab();
    common::claim_holds(&lab, "F1", claims::filtering::f1_texels_grow_with_the_scene);
    common::claim_holds(&lab, "L1", claims::large_scenes::l1_8k_is_not_enough);
}

/// F6 and F8 are shown, not judged: their numbers and pictures are made, with no GL error.
#[test]
fn the_grid_cost_and_the_distributions_are_drawn() {
    let _lock = common::gl_lock();
    let lab = common::lab();
    let f6 = claims::run(&lab, claims::filtering::f6_grid_cost).unwrap();
    assert_eq!(f6.numbers.len(), 4);
    assert!(f6.numbers.iter().all(|(_, ms)| ms.is_finite() && *ms > 0.0), "{:?}", f6.numbers);
    let f8 = claims::run(&lab, claims::filtering::f8_distributions).unwrap();
    assert_eq!(f8.pictures.len(), 1);
    assert_eq!(f6.gl_errors + f8.gl_errors, 0);
}

/// A5 and A7: SSAO's hemisphere estimate follows ray-traced AO; the kernel texture holds the set.
#[test]
fn the_hemisphere_estimate_follows_the_truth_and_the_kernel_is_a_texture() {
    let _lock = common::gl_lock();
    let lab = common::lab();
    common::claim_holds(&lab, "A5", claims::ambient_occlusion::a5_hemisphere_estimate);
    common::claim_holds(&lab, "A7", claims::ambient_occlusion::a7_kernel_texture);
}
