//! The crate's layering: no two modules import each other, directly or around a loop. A module
//! is a folder under `src/` (or a top-level file), and each file of `src/app/` on its own,
//! because the app layer is ordered file by file (README: "Each layer imports only those before
//! it"). Imports are the `crate::a::b` and (inside `app/`) `super::x` paths outside comments and
//! `#[cfg(test)] mod` blocks: a test may look upward; it is not the layering.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Graph = BTreeMap<String, BTreeSet<String>>;

/// The layer a file belongs to: `app/<file>` inside the app layer, else its top folder or file.
fn unit(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    match parts.as_slice() {
        [app, sub, ..] if app == "app" => format!("app/{sub}"),
        [first, ..] => first.clone(),
        [] => unreachable!(),
    }
}

/// The text without `//` comments and without `#[cfg(test)] mod name { … }` blocks.
fn layering_text(text: &str) -> String {
    let code: String = text.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n");
    let mut out = String::new();
    let mut rest = code.as_str();
    while let Some(at) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..at]);
        let after = &rest[at + "#[cfg(test)]".len()..];
        let is_module = after.trim_start().starts_with("mod ") && after.find('{') < after.find(';');
        if !is_module {
            out.push_str("#[cfg(test)]");
            rest = after;
            continue;
        }
        let open = after.find('{').unwrap();
        let mut depth = 0usize;
        let mut end = after.len();
        for (i, c) in after[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + i + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

fn identifier(text: &str) -> &str {
    let end = text.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(text.len());
    &text[..end]
}

/// The layers `text` (a file of layer `me`) imports.
fn imports(text: &str, me: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (at, _) in text.match_indices("crate::") {
        let path = &text[at + "crate::".len()..];
        let top = identifier(path);
        let sub = path[top.len()..].strip_prefix("::").map(identifier).unwrap_or("");
        out.insert(if top == "app" && !sub.is_empty() { format!("app/{sub}") } else { top.to_string() });
    }
    if me.starts_with("app/") {
        for (at, _) in text.match_indices("super::") {
            let before = text[..at].chars().next_back();
            if !before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                out.insert(format!("app/{}", identifier(&text[at + "super::".len()..])));
            }
        }
    }
    out.retain(|r| r != me && r != "lib" && !r.is_empty());
    out
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

fn graph(src: &Path) -> Graph {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut g = Graph::new();
    for file in files {
        let me = unit(src, &file);
        let text = layering_text(&std::fs::read_to_string(&file).unwrap());
        g.entry(me.clone()).or_default().extend(imports(&text, &me));
    }
    g
}

/// The import loops of `g`: its strongly connected components of more than one layer (Tarjan).
fn cycles(g: &Graph) -> Vec<Vec<String>> {
    struct Walk<'a> {
        g: &'a Graph,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        found: Vec<Vec<String>>,
    }
    fn visit<'a>(w: &mut Walk<'a>, v: &'a str) {
        let n = w.index.len();
        w.index.insert(v, n);
        w.low.insert(v, n);
        w.stack.push(v);
        for next in w.g.get(v).into_iter().flatten() {
            let next = next.as_str();
            if !w.index.contains_key(next) {
                visit(w, next);
                let l = w.low[v].min(w.low[next]);
                w.low.insert(v, l);
            } else if w.stack.contains(&next) {
                let l = w.low[v].min(w.index[next]);
                w.low.insert(v, l);
            }
        }
        if w.low[v] == w.index[v] {
            let at = w.stack.iter().rposition(|&s| s == v).unwrap();
            let component: Vec<String> = w.stack.split_off(at).into_iter().map(String::from).collect();
            if component.len() > 1 {
                w.found.push(component);
            }
        }
    }
    let mut w = Walk { g, index: BTreeMap::new(), low: BTreeMap::new(), stack: Vec::new(), found: Vec::new() };
    for v in g.keys() {
        if !w.index.contains_key(v.as_str()) {
            visit(&mut w, v);
        }
    }
    w.found
}

#[test]
fn no_module_imports_one_that_imports_it_back() {
    let g = graph(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    assert!(g.len() > 10 && g.contains_key("app/lecture"), "the walk found only {:?}", g.keys());
    let found = cycles(&g);
    assert!(found.is_empty(), "import cycles: {found:?}");
}

/// The check itself can fail: a loop planted in a small graph is found, a chain is not.
#[test]
fn a_planted_loop_is_found() {
    let mut g = Graph::new();
    let edge = |g: &mut Graph, a: &str, b: &str| g.entry(a.into()).or_default().insert(b.into());
    edge(&mut g, "gl", "scene");
    edge(&mut g, "app/run", "gl");
    assert!(cycles(&g).is_empty());
    edge(&mut g, "scene", "app/run");
    assert_eq!(cycles(&g), vec![vec!["app/run".to_string(), "gl".into(), "scene".into()]]);
    let text = "use crate::app::cli::Common;\n// crate::report\n#[cfg(test)]\nmod tests { use crate::app::run; }\n";
    assert_eq!(imports(&layering_text(text), "app/lecture"), BTreeSet::from(["app/cli".to_string()]));
}
