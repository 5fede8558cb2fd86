//! Text files as the importers read them (issue 42, M4 and M5): UTF-8 with or without its
//! byte-order mark, UTF-16 of either byte order (with a BOM, or without one when the text is
//! ASCII with a zero beside every character), any other bytes as Latin-1 (whose 256 byte
//! values are the first 256 characters, so every file decodes); line endings of any system.
//! A file with NUL bytes that is not UTF-16 is binary, and a vertex or colour line of
//! kilobytes is no statement of either format: both get one sentence.

/// How the file was written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    Utf8,
    Utf16,
    Latin1,
}

/// The longest a statement of a fixed few numbers may be (a vertex's seven, a colour's
/// three): a 50 MB `v` line is no vertex, and tobj called it a "color parse error". Faces and
/// names have no such bound (a face of 600,000 corners is a valid OBJ).
pub const SHORT_STATEMENT: usize = 4096;

/// The first statement of `keys` longer than [`SHORT_STATEMENT`], named by its line.
pub fn overlong(text: &str, keys: &[&str]) -> Result<(), String> {
    let mut lines = text.split('\n').enumerate();
    let found =
        lines.find(|(_, l)| l.len() > SHORT_STATEMENT && keys.contains(&l.split_whitespace().next().unwrap_or("")));
    match found {
        Some((i, l)) => Err(format!(
            "line {}: a '{}' statement {} KiB long, where a vertex or a colour is a few numbers",
            i + 1,
            l.split_whitespace().next().unwrap_or(""),
            l.len() >> 10
        )),
        None => Ok(()),
    }
}

/// The file's text with `\n` line endings, and how it was written; or the sentence saying why
/// it is not text.
pub fn decode(bytes: &[u8]) -> Result<(String, Encoding), String> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let (text, encoding) = if let Some((little, units)) = utf16(bytes) {
        let units: Vec<u16> = units
            .chunks_exact(2)
            .map(|p| if little { u16::from_le_bytes([p[0], p[1]]) } else { u16::from_be_bytes([p[0], p[1]]) })
            .collect();
        let text = String::from_utf16(&units).map_err(|_| "it is UTF-16 text with a broken character".to_string())?;
        (text, Encoding::Utf16)
    } else if bytes.contains(&0) {
        return Err("it holds NUL bytes: it is a binary file, not text".into());
    } else {
        match std::str::from_utf8(bytes) {
            Ok(t) => (t.to_string(), Encoding::Utf8),
            Err(_) => (bytes.iter().map(|&b| b as char).collect(), Encoding::Latin1),
        }
    };
    let text = if text.contains('\r') { text.replace("\r\n", "\n").replace('\r', "\n") } else { text };
    Ok((text, encoding))
}

/// UTF-16's byte order and code units: from its byte-order mark, or, without one, from the
/// zero that stands beside every ASCII character (at odd offsets little-endian, even big).
fn utf16(bytes: &[u8]) -> Option<(bool, &[u8])> {
    if let Some(rest) = bytes.strip_prefix(b"\xFF\xFE") {
        return Some((true, rest));
    }
    if let Some(rest) = bytes.strip_prefix(b"\xFE\xFF") {
        return Some((false, rest));
    }
    let head = &bytes[..bytes.len().min(4096) & !1];
    if head.len() < 4 || !bytes.len().is_multiple_of(2) {
        return None;
    }
    let zero_at = |offset: usize| head.iter().skip(offset).step_by(2).all(|&b| b == 0);
    let some_at = |offset: usize| head.iter().skip(offset).step_by(2).any(|&b| b != 0);
    match (zero_at(1) && some_at(0), zero_at(0) && some_at(1)) {
        (true, _) => Some((true, bytes)),
        (_, true) => Some((false, bytes)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn utf16_bytes(text: &str, little: bool, bom: bool) -> Vec<u8> {
        let mut out = Vec::new();
        for unit in std::iter::once(0xFEFF).filter(|_| bom).chain(text.encode_utf16()) {
            out.extend(if little { unit.to_le_bytes() } else { unit.to_be_bytes() });
        }
        out
    }

    #[test]
    fn every_encoding_reads_as_the_same_text() {
        let text = "v 0 0 0\nv 1 0 0\nf 1 2 3\n";
        for (bytes, encoding) in [
            (text.as_bytes().to_vec(), Encoding::Utf8),
            ([b"\xEF\xBB\xBF".as_slice(), text.as_bytes()].concat(), Encoding::Utf8),
            (utf16_bytes(text, true, true), Encoding::Utf16),
            (utf16_bytes(text, false, true), Encoding::Utf16),
            (utf16_bytes(text, true, false), Encoding::Utf16),
            (utf16_bytes(text, false, false), Encoding::Utf16),
            (text.replace('\n', "\r\n").into_bytes(), Encoding::Utf8),
        ] {
            assert_eq!(decode(&bytes), Ok((text.to_string(), encoding)), "{bytes:?}");
        }
        assert_eq!(decode(b"o caf\xe9\n"), Ok(("o café\n".to_string(), Encoding::Latin1)));
    }

    #[test]
    fn binary_and_endless_lines_are_named() {
        assert!(decode(b"v 0\x00\x01\x02 0\n").unwrap_err().contains("binary"));
        let long = format!("f 1 2 3\nv {}\n", "1".repeat(8 << 10));
        assert!(overlong(&long, &["v"]).unwrap_err().starts_with("line 2: a 'v' statement 8 KiB long"));
        assert!(overlong(&long, &["vn"]).is_ok(), "only the keys named are bounded");
    }
}
