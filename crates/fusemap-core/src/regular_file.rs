//! Whether a path users give is a file to read: a device (`/dev/zero`, directly or through a
//! link) would be read until memory runs out, and a FIFO blocks until something writes to it,
//! so both are refused before anything is opened.

use std::path::Path;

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
