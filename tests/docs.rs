//! The README and docs/ as a reader follows them: every picture they show and every file they
//! point to exists in the repository, relative to the document that names it, and nothing in
//! them points outside the repository (a clone has nothing beside it).

use std::path::{Path, PathBuf};

/// The documents a reader opens: the README and every Markdown file under docs/ (its own
/// folder of the lecture's original, docs/seed, aside).
fn documents() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut docs = vec![root.join("README.md")];
    for entry in std::fs::read_dir(root.join("docs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            docs.push(path);
        }
    }
    docs
}

/// The targets of `text`'s Markdown links and images, `](target)`, web addresses and anchors
/// left out.
fn targets(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (at, _) in text.match_indices("](") {
        let rest = &text[at + 2..];
        let Some(end) = rest.find(')') else { continue };
        let target = rest[..end].split('#').next().unwrap_or("").trim();
        if !target.is_empty() && !target.contains("://") && !target.starts_with("mailto:") {
            out.push(target.to_string());
        }
    }
    out
}

#[test]
fn every_picture_and_file_the_docs_name_exists() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).canonicalize().unwrap();
    let mut checked = 0;
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).unwrap();
        assert!(!text.contains("../shared"), "{} points outside the repository", doc.display());
        for target in targets(&text) {
            let path = doc.parent().unwrap().join(&target);
            let found = path.canonicalize().unwrap_or_else(|_| panic!("{} names {target}: missing", doc.display()));
            assert!(found.starts_with(&root), "{} names {target}, outside the repository", doc.display());
            checked += 1;
        }
    }
    // The README alone shows more than ten pictures: a parser that found none would pass.
    assert!(checked > 10, "only {checked} links found");
}

#[test]
fn a_missing_picture_is_found() {
    let text = "see ![a](assets/gallery/none.png) and [b](https://example.org) and [c](#top)";
    assert_eq!(targets(text), vec!["assets/gallery/none.png".to_string()]);
}

/// The gallery pictures a document shows (`assets/gallery/NAME.png`), by name.
fn gallery_pictures(text: &str) -> Vec<String> {
    targets(text)
        .into_iter()
        .filter_map(|t| t.split("assets/gallery/").nth(1).map(str::to_string))
        .filter(|name| name.ends_with(".png"))
        .collect()
}

/// The pictures tools/gallery.rs makes: its rows, `row("NAME.png", …)`.
fn made_by_the_gallery(source: &str) -> Vec<String> {
    source.match_indices("row(\"").map(|(at, _)| source[at + 5..].split('"').next().unwrap_or("").to_string()).collect()
}

/// Issue 43: every picture the README and docs show is one the gallery command makes again,
/// so none is left behind to drift from what the code draws; and assets/gallery/README.md
/// lists them with their commands and dates.
#[test]
fn every_gallery_picture_shown_is_made_by_the_gallery_command() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let made = made_by_the_gallery(&std::fs::read_to_string(root.join("tools/gallery.rs")).unwrap());
    let index = std::fs::read_to_string(root.join("assets/gallery/README.md")).unwrap();
    let mut shown = 0;
    for doc in documents() {
        for name in gallery_pictures(&std::fs::read_to_string(&doc).unwrap()) {
            assert!(
                made.contains(&name),
                "{} shows assets/gallery/{name}, which tools/gallery.rs does not make",
                doc.display()
            );
            assert!(index.contains(&format!("| {name} |")), "assets/gallery/README.md does not list {name}");
            shown += 1;
        }
    }
    assert!(shown > 10, "only {shown} gallery pictures found");
}

#[test]
fn a_picture_the_gallery_does_not_make_is_found() {
    let made = made_by_the_gallery(r#"row("psm.png", "psm", &[], Take::Files(&["psm_variants.png"]), 960),"#);
    assert_eq!(made, vec!["psm.png".to_string()]);
    assert_eq!(gallery_pictures("![x](../assets/gallery/stale.png)"), vec!["stale.png".to_string()]);
    assert!(!made.contains(&"stale.png".to_string()));
}
