//! The GLB container (glTF 2.0 section 4.4): a 12-byte header (`glTF`, version 2, total
//! length), a JSON chunk (length, `JSON`, the text, space-padded to 4 bytes) and an optional
//! BIN chunk (length, `BIN\0`, the buffer). Checked here before the gltf crate parses it, so
//! that every container error names its byte offset, and JSON errors their line and column.

use crate::{IoError, Result};
use std::path::Path;

const JSON: u32 = 0x4E4F_534A;
const BIN: u32 = 0x004E_4942;

fn word(data: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([data[at], data[at + 1], data[at + 2], data[at + 3]])
}

/// Checks the header and chunk layout of `data` (read from `path`) and that the JSON chunk is
/// JSON; returns the JSON chunk's byte range.
pub fn check(data: &[u8], path: &Path) -> Result<std::ops::Range<usize>> {
    if data.len() < 20 {
        return Err(IoError::at(
            path,
            data.len() as u64,
            format!(
                "{} bytes: a GLB needs 20 for its header and JSON chunk header",
                data.len()
            ),
        ));
    }
    let version = word(data, 4);
    if version != 2 {
        return Err(IoError::at(
            path,
            4,
            format!("glTF version {version}, 2 expected"),
        ));
    }
    let total = word(data, 8) as usize;
    if total != data.len() {
        return Err(IoError::at(
            path,
            8,
            format!(
                "the header gives {total} bytes, the file has {}",
                data.len()
            ),
        ));
    }
    let json_len = word(data, 12) as usize;
    if word(data, 16) != JSON {
        return Err(IoError::at(path, 16, "the first chunk is not JSON"));
    }
    let json = 20..20usize.saturating_add(json_len);
    if json.end > data.len() {
        return Err(IoError::at(
            path,
            12,
            format!(
                "the JSON chunk's {json_len} bytes run past the end of the file ({} bytes)",
                data.len()
            ),
        ));
    }
    let mut at = json.end;
    while at < data.len() {
        if data.len() - at < 8 {
            return Err(IoError::at(
                path,
                at as u64,
                format!("{} stray bytes after the last chunk", data.len() - at),
            ));
        }
        let (len, kind) = (word(data, at) as usize, word(data, at + 4));
        if kind != BIN || at != json.end {
            return Err(IoError::at(
                path,
                at as u64 + 4,
                format!("chunk type {kind:#010x}: only one BIN chunk may follow the JSON"),
            ));
        }
        let end = (at + 8).saturating_add(len);
        if end > data.len() {
            return Err(IoError::at(
                path,
                at as u64,
                format!(
                    "the BIN chunk's {len} bytes run past the end of the file ({} bytes)",
                    data.len()
                ),
            ));
        }
        at = end;
    }
    let text = &data[json.clone()];
    if let Err(e) = serde_json::from_slice::<serde::de::IgnoredAny>(text) {
        let offset = offset_of(text, e.line(), e.column());
        return Err(IoError::at(
            path,
            (json.start + offset) as u64,
            format!("JSON chunk, line {}, column {}: {e}", e.line(), e.column()),
        ));
    }
    Ok(json)
}

/// The byte offset of `line`, `column` (from 1, as serde_json counts) in `text`.
fn offset_of(text: &[u8], line: usize, column: usize) -> usize {
    let start: usize = text
        .split(|&b| b == b'\n')
        .take(line.saturating_sub(1))
        .map(|l| l.len() + 1)
        .sum();
    (start + column.saturating_sub(1)).min(text.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
        let mut d = b"glTF".to_vec();
        d.extend(2u32.to_le_bytes());
        d.extend(((20 + json.len() + 8 + bin.len()) as u32).to_le_bytes());
        d.extend((json.len() as u32).to_le_bytes());
        d.extend(JSON.to_le_bytes());
        d.extend(json);
        d.extend((bin.len() as u32).to_le_bytes());
        d.extend(BIN.to_le_bytes());
        d.extend(bin);
        d
    }

    #[test]
    fn layout_errors_name_their_offsets() {
        let p = Path::new("m.glb");
        let good = glb(b"{\"a\": 1}", &[0; 4]);
        assert_eq!(check(&good, p).unwrap(), 20..28);
        let mut long = good.clone();
        long.push(0);
        let e = check(&long, p).unwrap_err().to_string();
        assert!(e.contains("at byte 8") && e.contains("41"), "{e}");
        let bad_json = glb(b"{\"a\":\n 1,}", &[0; 4]);
        let e = check(&bad_json, p).unwrap_err().to_string();
        assert!(
            e.contains("line 2, column 4") && e.contains("at byte 29"),
            "{e}"
        );
        let mut cut = glb(b"{}", &[0; 8]);
        let n = cut.len() as u32 - 4;
        cut.truncate(n as usize);
        cut[8..12].copy_from_slice(&n.to_le_bytes());
        let e = check(&cut, p).unwrap_err().to_string();
        assert!(e.contains("BIN chunk") && e.contains("at byte 22"), "{e}");
    }
}
