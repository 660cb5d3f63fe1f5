//! Whether a path users give is a file to read: a device (`/dev/zero`, directly or through a
//! link) would be read until memory runs out, and a FIFO blocks until something writes to it,
//! so both are refused before anything is opened. Text files are read here too, so that every
//! reader names the first byte that is not UTF-8 by its offset, line and column.

use std::path::Path;

/// The line and column (both from 1; the column counts bytes) of byte `offset` of `text`.
pub fn line_column(text: &[u8], offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let column = before.len()
        - before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1)
        + 1;
    (line, column)
}

/// Why `bytes` are not UTF-8 text, with the offset, line and column of the first bad byte.
pub fn utf8(bytes: Vec<u8>) -> Result<String, String> {
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let (line, column) = line_column(e.as_bytes(), at);
        format!("at byte {at}: line {line}, column {column}: not UTF-8 text")
    })
}

/// The text of the regular file at `path`, or what is wrong: not a regular file, the
/// operating system's refusal, or the first byte that is not UTF-8 ([`utf8`]).
pub fn read_text(path: &Path) -> Result<String, String> {
    check_regular(path)?;
    utf8(std::fs::read(path).map_err(|e| e.to_string())?)
}

/// `Err` with what the path is, unless it is (or links to) a regular file; a path that cannot
/// be inspected is left for the read to report.
pub fn check_regular(path: &Path) -> Result<(), String> {
    let Ok(meta) = std::fs::metadata(path) else {
        return Ok(());
    };
    if meta.is_file() {
        Ok(())
    } else if meta.is_dir() {
        Err("a directory: a file is expected".into())
    } else {
        Err("not a regular file (a device, FIFO or socket): a file is expected".into())
    }
}
