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
