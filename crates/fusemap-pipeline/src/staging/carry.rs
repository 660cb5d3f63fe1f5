//! Carrying entries that a job does not own (the user's files, other jobs' outputs) from the
//! old output directory into the new one before the two are swapped. Files are hard-linked, so
//! nothing is copied and both directories hold them; folders are recreated and filled the same
//! way; symbolic links are recreated as links. Where a hard link is refused the file is copied.

use std::path::Path;

/// Recreates `from` (a file, folder or link) at `to`.
pub fn carry(from: &Path, to: &Path) -> std::io::Result<()> {
    let kind = std::fs::symlink_metadata(from)?.file_type();
    if kind.is_symlink() {
        link(&std::fs::read_link(from)?, to)
    } else if kind.is_dir() {
        std::fs::create_dir(to)?;
        std::fs::set_permissions(to, std::fs::metadata(from)?.permissions())?;
        for entry in std::fs::read_dir(from)? {
            let entry = entry?;
            carry(&entry.path(), &to.join(entry.file_name()))?;
        }
        Ok(())
    } else {
        std::fs::hard_link(from, to).or_else(|_| std::fs::copy(from, to).map(|_| ()))
    }
}

#[cfg(unix)]
fn link(target: &Path, at: &Path) -> std::io::Result<()> {
    std::os::unix::fs::symlink(target, at)
}

#[cfg(not(unix))]
fn link(target: &Path, at: &Path) -> std::io::Result<()> {
    std::fs::copy(target, at).map(|_| ())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_of_files_and_links_is_recreated() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a");
        std::fs::create_dir_all(a.join("sub")).unwrap();
        std::fs::write(a.join("sub/f.txt"), b"mine").unwrap();
        #[cfg(unix)]
        std::os::unix::fs::symlink("sub/f.txt", a.join("l")).unwrap();
        carry(&a, &dir.path().join("b")).unwrap();
        assert_eq!(
            std::fs::read(dir.path().join("b/sub/f.txt")).unwrap(),
            b"mine"
        );
        #[cfg(unix)]
        assert_eq!(
            std::fs::read_link(dir.path().join("b/l")).unwrap(),
            Path::new("sub/f.txt")
        );
    }
}
