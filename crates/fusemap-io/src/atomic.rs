//! Atomic file writes: write a temporary file beside the target, then rename it into place,
//! so a failed or interrupted write never leaves a half-written file under the target name.

use crate::{IoError, Result};
use std::io::{BufWriter, Write};
use std::path::Path;

/// Buffer size of the writers: large enough that multi-gigabyte maps stream at disk speed.
const BUFFER: usize = 1 << 20;

/// Runs `write` on a buffered temporary file in the target's directory and renames it to
/// `path` once `write` succeeded and the data is flushed. On any error the temporary file is
/// removed and an existing file at `path` is left untouched.
pub fn write_atomic<F>(path: &Path, write: F) -> Result<()>
where
    F: FnOnce(&mut BufWriter<&mut std::fs::File>) -> Result<()>,
{
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".fusemap-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| IoError::os(path, folder_error(dir, e)))?;
    {
        let mut w = BufWriter::with_capacity(BUFFER, tmp.as_file_mut());
        write(&mut w)?;
        w.flush().map_err(|e| IoError::os(path, e))?;
    }
    // Temporary files are created owner-only; give the result the permissions of the file it
    // replaces, or the usual rw-r--r-- for a new file.
    let permissions = match std::fs::metadata(path) {
        Ok(m) => m.permissions(),
        Err(_) => default_permissions(tmp.as_file()).map_err(|e| IoError::os(path, e))?,
    };
    tmp.as_file()
        .set_permissions(permissions)
        .map_err(|e| IoError::os(path, e))?;
    tmp.as_file().sync_all().map_err(|e| IoError::os(path, e))?;
    tmp.persist(path).map_err(|e| IoError::os(path, e.error))?;
    Ok(())
}

/// Why no temporary file could be made in `dir`, in terms of the folder the user named:
/// tempfile's own error names the temporary file, which the user never asked for.
fn folder_error(dir: &Path, e: std::io::Error) -> std::io::Error {
    let what = if !dir.exists() {
        format!("the folder {} does not exist", dir.display())
    } else if !dir.is_dir() {
        format!("{} is not a folder", dir.display())
    } else {
        format!("no file can be created in {} ({})", dir.display(), e.kind())
    };
    std::io::Error::new(e.kind(), what)
}

#[cfg(unix)]
fn default_permissions(_: &std::fs::File) -> std::io::Result<std::fs::Permissions> {
    use std::os::unix::fs::PermissionsExt;
    Ok(std::fs::Permissions::from_mode(0o644))
}

#[cfg(not(unix))]
fn default_permissions(f: &std::fs::File) -> std::io::Result<std::fs::Permissions> {
    Ok(f.metadata()?.permissions())
}

/// Maps a `std::io::Error` of a write to `path` into an [`IoError`].
pub fn os_err(path: &Path) -> impl Fn(std::io::Error) -> IoError + '_ {
    move |e| IoError::os(path, e)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A missing folder or a file in the folder's place is named, and the temporary file's
    /// name (which the user never chose) is not.
    #[test]
    fn a_missing_folder_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let write = |path: &Path| write_atomic(path, |w| w.write_all(b"x").map_err(os_err(path)));
        let missing = dir.path().join("missing/map.ply");
        let message = write(&missing).unwrap_err().to_string();
        assert!(message.contains("missing/map.ply"), "{message}");
        assert!(message.contains("does not exist"), "{message}");
        assert!(!message.contains(".fusemap-"), "{message}");
        std::fs::write(dir.path().join("file"), b"").unwrap();
        let message = write(&dir.path().join("file/map.ply"))
            .unwrap_err()
            .to_string();
        assert!(message.contains("is not a folder"), "{message}");
        assert!(!message.contains(".fusemap-"), "{message}");
    }

    #[test]
    fn a_failed_write_keeps_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("map.ply");
        write_atomic(&path, |w| w.write_all(b"old").map_err(os_err(&path))).unwrap();
        let err = write_atomic(&path, |w| {
            w.write_all(b"half").map_err(os_err(&path))?;
            Err(IoError::format(&path, "stopped"))
        });
        assert!(err.is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        let leftovers = std::fs::read_dir(dir.path()).unwrap().count();
        assert_eq!(leftovers, 1);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode, 0o644);
        }
    }
}
