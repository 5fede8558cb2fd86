//! Shaders from glsl/: every GLSL line lives there, embedded at build time. A source gets a
//! `#version 330 core` line and `#define`s prepended here, `#include "common/..."` lines
//! are replaced by the file they name, and `#line` directives keep line numbers true, so a
//! compile or link error names the GLSL file and line it came from.

use glow::HasContext;

use crate::gl::{Gl, Program};

mod embedded {
    include!(concat!(env!("OUT_DIR"), "/glsl_files.rs"));
}

/// A shader that does not compile or link; the message names file:line.
#[derive(Debug, thiserror::Error)]
pub enum ShaderError {
    #[error("glsl/{0} does not exist (it is not embedded in this binary)")]
    NotFound(String),
    #[error("glsl/{file} includes itself through {chain}")]
    Recursive { file: String, chain: String },
    #[error("shader compile error:\n{0}")]
    Compile(String),
    #[error("shader link error ({0}):\n{1}")]
    Link(String, String),
}

/// When set (the viewer's hot reload), shaders are read from this directory instead of the
/// copies embedded in the binary.
static DISK: std::sync::RwLock<Option<std::path::PathBuf>> = std::sync::RwLock::new(None);

/// Read shaders from `dir` (a checkout's glsl/) from now on, or from the binary again.
pub fn read_from_disk(dir: Option<std::path::PathBuf>) {
    if let Ok(mut d) = DISK.write() {
        *d = dir;
    }
}

/// The text of `glsl/<path>`: from disk when hot reload is on, else embedded.
pub fn file(path: &str) -> Result<std::borrow::Cow<'static, str>, ShaderError> {
    if let Some(dir) = DISK.read().ok().and_then(|d| d.clone()) {
        if let Ok(text) = std::fs::read_to_string(dir.join(path)) {
            return Ok(std::borrow::Cow::Owned(text));
        }
    }
    embedded::FILES
        .iter()
        .find(|(p, _)| *p == path)
        .map(|(_, s)| std::borrow::Cow::Borrowed(*s))
        .ok_or_else(|| ShaderError::NotFound(path.to_string()))
}

/// The embedded files' names (the viewer watches these on disk).
pub fn files() -> impl Iterator<Item = &'static str> {
    embedded::FILES.iter().map(|(p, _)| *p)
}

/// A preprocessed source and the files its `#line` source numbers refer to.
pub struct Source {
    pub text: String,
    pub files: Vec<String>,
}

/// `#version 330 core`, the defines, then `path` with its includes expanded.
pub fn preprocess(path: &str, defines: &[(&str, String)]) -> Result<Source, ShaderError> {
    let mut text = String::from("#version 330 core\n");
    for (name, value) in defines {
        text += &format!("#define {name} {value}\n");
    }
    let mut files = Vec::new();
    expand(path, &mut text, &mut files, &mut Vec::new())?;
    Ok(Source { text, files })
}

fn expand(path: &str, out: &mut String, files: &mut Vec<String>, stack: &mut Vec<String>) -> Result<(), ShaderError> {
    if stack.iter().any(|p| p == path) {
        return Err(ShaderError::Recursive { file: path.into(), chain: stack.join(" -> ") });
    }
    let src = file(path)?;
    let index = files.iter().position(|f| f == path).unwrap_or_else(|| {
        files.push(path.to_string());
        files.len() - 1
    });
    stack.push(path.to_string());
    // GLSL 330's #line takes a source-string number, not a name: the number indexes `files`.
    out.push_str(&format!("#line 1 {index}\n"));
    for (n, line) in src.lines().enumerate() {
        let t = line.trim_start();
        if let Some(rest) = t.strip_prefix("#include") {
            let name = rest.trim().trim_matches('"');
            expand(name, out, files, stack)?;
            out.push_str(&format!("#line {} {index}\n", n + 2));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    stack.pop();
    Ok(())
}

/// Rewrites the driver's "S:L(C)" (Mesa) or "S(L)" (NVIDIA) source:line prefixes into
/// "glsl/file:line".
fn name_lines(log: &str, files: &[String]) -> String {
    log.lines()
        .map(|line| {
            let digits: String = line.chars().take_while(|c| c.is_ascii_digit()).collect();
            let rest = &line[digits.len()..];
            let (Ok(index), true) = (digits.parse::<usize>(), rest.starts_with(':') || rest.starts_with('(')) else {
                return line.to_string();
            };
            let Some(file) = files.get(index) else { return line.to_string() };
            let num: String = rest[1..].chars().take_while(|c| c.is_ascii_digit()).collect();
            let after = rest[1 + num.len()..].trim_start_matches(|c: char| c == ')' || c == '(' || c.is_ascii_digit());
            format!("glsl/{file}:{num}{after}")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The uniform names `text` declares (`uniform TYPE NAME;`, `uniform TYPE NAME[N];`, several
/// names in one declaration), whether or not the compiler keeps them.
pub fn declared_uniforms(text: &str) -> std::collections::HashSet<String> {
    let mut names = std::collections::HashSet::new();
    for line in text.lines() {
        let Some(rest) = line.trim_start().strip_prefix("uniform ") else { continue };
        let rest = rest.split(';').next().unwrap_or("");
        // Past the type (and a precision qualifier): the comma-separated names.
        let mut words = rest.split_whitespace();
        let mut ty = words.next().unwrap_or("");
        if matches!(ty, "highp" | "mediump" | "lowp") {
            ty = words.next().unwrap_or("");
        }
        let names_part = rest.split_once(ty).map(|(_, names)| names).unwrap_or("");
        for n in names_part.split(',') {
            let n = n.trim().split(['[', ' ', '=']).next().unwrap_or("");
            if !n.is_empty() {
                names.insert(n.to_string());
            }
        }
    }
    names
}

fn compile(gl: &Gl, stage: u32, path: &str, defines: &[(&str, String)]) -> Result<(glow::Shader, String), ShaderError> {
    let source = preprocess(path, defines)?;
    unsafe {
        let shader = gl.create_shader(stage).map_err(ShaderError::Compile)?;
        gl.shader_source(shader, &source.text);
        gl.compile_shader(shader);
        if !gl.get_shader_compile_status(shader) {
            let log = gl.get_shader_info_log(shader);
            gl.delete_shader(shader);
            return Err(ShaderError::Compile(name_lines(log.trim_end(), &source.files)));
        }
        Ok((shader, source.text))
    }
}

/// Compiles `glsl/<vert>` and `glsl/<frag>` with `defines` and links them.
pub fn program(gl: &Gl, vert: &str, frag: &str, defines: &[(&str, String)]) -> Result<Program, ShaderError> {
    link(gl, &[(glow::VERTEX_SHADER, vert), (glow::FRAGMENT_SHADER, frag)], defines)
}

/// As [`program`], with a geometry shader `glsl/<geom>` between the two (layered rendering).
pub fn program_with_geometry(
    gl: &Gl,
    vert: &str,
    geom: &str,
    frag: &str,
    defines: &[(&str, String)],
) -> Result<Program, ShaderError> {
    link(gl, &[(glow::VERTEX_SHADER, vert), (glow::GEOMETRY_SHADER, geom), (glow::FRAGMENT_SHADER, frag)], defines)
}

fn link(gl: &Gl, stages: &[(u32, &str)], defines: &[(&str, String)]) -> Result<Program, ShaderError> {
    let mut shaders = Vec::new();
    for (stage, path) in stages {
        match compile(gl, *stage, path, defines) {
            Ok(s) => shaders.push(s),
            Err(e) => {
                shaders.iter().for_each(|(s, _)| unsafe { gl.delete_shader(*s) });
                return Err(e);
            }
        }
    }
    let label = stages.iter().map(|(_, p)| format!("glsl/{p}")).collect::<Vec<_>>().join(" + ");
    unsafe {
        let raw = gl.create_program().map_err(|e| ShaderError::Link(label.clone(), e))?;
        let mut declared = std::collections::HashSet::new();
        for (shader, text) in &shaders {
            gl.attach_shader(raw, *shader);
            declared.extend(declared_uniforms(text));
        }
        gl.link_program(raw);
        for (shader, _) in &shaders {
            gl.detach_shader(raw, *shader);
            gl.delete_shader(*shader);
        }
        let program = Program::from_raw(gl, raw, label.clone(), declared);
        if !gl.get_program_link_status(raw) {
            return Err(ShaderError::Link(label, gl.get_program_info_log(raw)));
        }
        Ok(program)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn declared_uniforms_are_read_from_the_source() {
        let text = "uniform sampler2D uMap;\n  uniform vec3 uPoints[64];\nuniform float uA, uB;\nuniform highp mat4 uM;\nvoid f() {}\n";
        let names = declared_uniforms(text);
        for n in ["uMap", "uPoints", "uA", "uB", "uM"] {
            assert!(names.contains(n), "{n} in {names:?}");
        }
        assert_eq!(names.len(), 5, "{names:?}");
    }

    #[test]
    fn every_embedded_shader_preprocesses() {
        for (path, _) in embedded::FILES {
            let src = preprocess(path, &[("X", "1".into())]).unwrap();
            assert!(src.text.starts_with("#version 330 core\n#define X 1\n"));
            assert!(!src.text.contains("#include"), "{path} still has an #include");
        }
    }

    /// Hot reload: with a directory set, a file there wins over the embedded copy; files
    /// missing there still come from the binary.
    #[test]
    fn files_are_read_from_disk_when_asked() {
        let dir = std::env::temp_dir().join(format!("shadowlab-glsl-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("test")).unwrap();
        let edited = "// edited on disk\nuniform samplerCube uCube;\nuniform vec3 uDirections[64];\nout vec4 outDirection;\nvoid main() { outDirection = vec4(1.0); }\n";
        std::fs::write(dir.join("test/sample_cube.frag"), edited).unwrap();
        read_from_disk(Some(dir.clone()));
        assert_eq!(file("test/sample_cube.frag").unwrap(), edited);
        assert!(file("common/lighting.glsl").unwrap().contains("shadeAndWrite"));
        read_from_disk(None);
        assert_ne!(file("test/sample_cube.frag").unwrap(), edited);
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn errors_name_the_file_and_line() {
        let files = vec!["main.frag".to_string(), "common/lighting.glsl".to_string()];
        assert_eq!(
            name_lines("1:12(5): error: x undeclared", &files),
            "glsl/common/lighting.glsl:12: error: x undeclared"
        );
        assert_eq!(name_lines("0(7) : error C1008: bad", &files), "glsl/main.frag:7 : error C1008: bad");
    }
}
