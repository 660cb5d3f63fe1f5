//! Reading the files users give: regular files only ([`fusemap_core::regular_file`]), the
//! error naming the path and what it is.

use crate::{IoError, Result};
use std::path::Path;

/// Fails unless `path` is (or links to) a regular file.
pub fn check_regular(path: &Path) -> Result<()> {
    fusemap_core::regular_file::check_regular(path).map_err(|what| IoError::format(path, what))
}

/// The bytes of the regular file at `path`.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    check_regular(path)?;
    std::fs::read(path).map_err(|e| IoError::os(path, e))
}

/// The text of the regular file at `path` (UTF-8); bytes that are not UTF-8 are an error at
/// their offset, line and column.
pub fn read_text(path: &Path) -> Result<String> {
    fusemap_core::regular_file::utf8(read_bytes(path)?).map_err(|e| IoError::format(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_fifos_and_directories_are_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let e = read_bytes(Path::new("/dev/zero")).unwrap_err().to_string();
        assert!(
            e.contains("/dev/zero") && e.contains("not a regular file"),
            "{e}"
        );
        #[cfg(unix)]
        {
            let link = dir.path().join("zero.ply");
            std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
            let e = read_bytes(&link).unwrap_err().to_string();
            assert!(
                e.contains("zero.ply") && e.contains("not a regular file"),
                "{e}"
            );
            let fifo = dir.path().join("pipe.pcd");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status();
            if made.is_ok_and(|s| s.success()) {
                let e = read_text(&fifo).unwrap_err().to_string();
                assert!(e.contains("pipe.pcd") && e.contains("FIFO"), "{e}");
            }
        }
        let e = read_text(dir.path()).unwrap_err().to_string();
        assert!(e.contains("a directory"), "{e}");
        let f = dir.path().join("a.txt");
        std::fs::write(&f, "x").unwrap();
        assert_eq!(read_text(&f).unwrap(), "x");
        std::fs::write(&f, b"x y\nz \xff").unwrap();
        let e = read_text(&f).unwrap_err().to_string();
        assert!(
            e.contains("a.txt: at byte 6: line 2, column 3: not UTF-8"),
            "{e}"
        );
    }
}
