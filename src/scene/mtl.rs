//! Material libraries (.mtl) through tobj, made safe (issue 28, item 1; issue 42, M4): the
//! file is read as [`super::text::decode`] reads an OBJ (UTF-16, Latin-1, a BOM), the colour
//! statements the format allows and tobj does not read are written out for it (`Kd r` is
//! r = g = b; `Kd xyz x y z` is CIE XYZ; `Kd spectral file` is left out, with a warning), and
//! every statement it still refuses is named by its line.

use std::path::Path;

/// The .mtl file's size limit: a material library is a few kilobytes, and `mtllib /dev/zero`
/// must not read forever.
const MTL_LIMIT: u64 = 16 << 20;

/// Why a material library gave no materials: missing or unreadable (the colours are lost,
/// with a warning), or broken (the import stops, naming the file and the line).
pub enum MtlError {
    Unread,
    Broken(String),
}

pub fn load(path: &Path) -> Result<tobj::MTLLoadResult, MtlError> {
    use std::io::Read;
    let warn = |why: &str| {
        eprintln!("warning: material library {} {why}; using the default colour", path.display());
        Err(MtlError::Unread)
    };
    match std::fs::metadata(path) {
        Ok(m) if !m.is_file() => return warn("is not a regular file"),
        Ok(m) if m.len() > MTL_LIMIT => return warn("is larger than 16 MiB"),
        Ok(_) => {}
        Err(_) => return Err(MtlError::Unread),
    }
    let mut bytes = Vec::new();
    let read = std::fs::File::open(path).and_then(|f| f.take(MTL_LIMIT + 1).read_to_end(&mut bytes));
    if read.is_err() || bytes.len() as u64 > MTL_LIMIT {
        return warn("cannot be read within 16 MiB");
    }
    let (text, _) = super::text::decode(&bytes).map_err(MtlError::Broken)?;
    super::text::overlong(&text, &["Ka", "Kd", "Ks", "Ke", "Tf", "Ns", "Ni", "d", "Tr", "illum"])
        .map_err(MtlError::Broken)?;
    let text = colours_for_tobj(&text, path).map_err(MtlError::Broken)?;
    parse(&text).map_err(|why| {
        // tobj does not say where: the first line whose prefix it refuses is the one.
        let lines: Vec<&str> = text.split('\n').collect();
        let (mut ok, mut bad) = (0, lines.len());
        while bad - ok > 1 {
            let mid = (ok + bad) / 2;
            if parse(&lines[..mid].join("\n")).is_ok() {
                ok = mid;
            } else {
                bad = mid;
            }
        }
        MtlError::Broken(format!("line {bad}: '{}' is a statement tobj cannot read ({why})", lines[bad - 1].trim()))
    })
}

/// tobj's reading of `text`, or why it refused it. It panics on some malformed lines (a
/// colour of fewer than three numbers, which [`colours_for_tobj`] rewrites or refuses); any
/// other panic is caught here, quietly.
fn parse(text: &str) -> Result<tobj::MTLLoadResult, String> {
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let parsed = std::panic::catch_unwind(|| tobj::load_mtl_buf(&mut text.as_bytes()));
    std::panic::set_hook(hook);
    match parsed {
        Ok(Ok(m)) => Ok(Ok(m)),
        Ok(Err(e)) => Err(e.to_string()),
        Err(_) => Err("its parser gave up".into()),
    }
}

/// The colour statements (Ka, Kd, Ks, Ke, Tf) written as tobj reads them, three numbers:
/// `K r` as `K r r r` (the format's g and b default to r), `K xyz x [y z]` converted from CIE
/// XYZ to linear sRGB, `K spectral file [factor]` left out with a warning (a spectral curve
/// file is not read here). A colour of two numbers, or none, is refused with its line.
fn colours_for_tobj(text: &str, path: &Path) -> Result<String, String> {
    let mut out = String::with_capacity(text.len());
    for (i, line) in text.split('\n').enumerate() {
        let mut words = line.split_whitespace();
        let key = words.next().unwrap_or("");
        if !matches!(key, "Ka" | "Kd" | "Ks" | "Ke" | "Tf") {
            out.push_str(line);
            out.push('\n');
            continue;
        }
        let rest: Vec<&str> = words.collect();
        let numbers = |words: &[&str]| -> Vec<f32> { words.iter().map_while(|w| w.parse::<f32>().ok()).collect() };
        let rgb = match rest.first() {
            Some(&"spectral") => {
                eprintln!(
                    "warning: {} line {}: the spectral colour {key} is not read; using the default colour",
                    path.display(),
                    i + 1
                );
                out.push('\n');
                continue;
            }
            Some(&"xyz") => grey_or_three(&numbers(&rest[1..])).map(xyz_to_linear_srgb),
            _ => grey_or_three(&numbers(&rest)),
        };
        let Some([r, g, b]) = rgb else {
            return Err(format!(
                "line {}: the colour {key} needs three numbers (r g b) or one (r = g = b), it has {}: '{}'",
                i + 1,
                numbers(rest.strip_prefix(&["xyz"]).unwrap_or(&rest)).len(),
                line.trim()
            ));
        };
        out.push_str(&format!("{key} {r} {g} {b}\n"));
    }
    out.pop();
    Ok(out)
}

/// One number for all three channels, or three; anything else is no colour.
fn grey_or_three(v: &[f32]) -> Option<[f32; 3]> {
    match v {
        [x] => Some([*x; 3]),
        [r, g, b, ..] => Some([*r, *g, *b]),
        _ => None,
    }
}

/// CIE XYZ (D65) to linear sRGB, IEC 61966-2-1's matrix.
fn xyz_to_linear_srgb([x, y, z]: [f32; 3]) -> [f32; 3] {
    [3.2406 * x - 1.5372 * y - 0.4986 * z, -0.9689 * x + 1.8758 * y + 0.0415 * z, 0.0557 * x - 0.2040 * y + 1.0570 * z]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grey_colour_is_three_equal_channels_and_xyz_is_converted() {
        let p = Path::new("m.mtl");
        assert_eq!(colours_for_tobj("newmtl a\nKd 0.25\n", p).unwrap(), "newmtl a\nKd 0.25 0.25 0.25\n");
        assert_eq!(colours_for_tobj("Kd 0.1 0.2 0.3", p).unwrap(), "Kd 0.1 0.2 0.3");
        // D65 white, XYZ (0.9505, 1, 1.089), is sRGB white.
        let white = colours_for_tobj("Kd xyz 0.9505 1.0 1.089", p).unwrap();
        let rgb: Vec<f32> = white.split_whitespace().skip(1).map(|w| w.parse().unwrap()).collect();
        assert!(rgb.iter().all(|c| (c - 1.0).abs() < 2e-3), "{white}");
        assert!(colours_for_tobj("Kd 0.5 0.5", p).unwrap_err().starts_with("line 1: the colour Kd needs three"));
        assert_eq!(colours_for_tobj("Ks spectral steel.rfl", p).unwrap(), "");
    }
}
