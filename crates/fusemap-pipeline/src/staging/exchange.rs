//! The one atomic step of a commit: `renameat2(2)` with `RENAME_EXCHANGE` swaps two directory
//! entries in one system call, so a reader (or a process killed at any moment) sees the whole
//! old output directory or the whole new one, never a mixture. Linux only (3.15 and later, on
//! ext4, xfs, btrfs, tmpfs and most local file systems); elsewhere, or where the file system
//! refuses, the caller falls back to moving files one by one.

use std::path::Path;

/// Swaps the directory entries `a` and `b` (both must exist, on one file system).
#[cfg(target_os = "linux")]
pub fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| {
        CString::new(p.as_os_str().as_bytes())
            .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e))
    };
    let (a, b) = (c(a)?, c(b)?);
    // SAFETY: both paths are NUL-terminated strings that outlive the call.
    let rc = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            a.as_ptr(),
            libc::AT_FDCWD,
            b.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// Swaps the directory entries `a` and `b`: not available on this system.
#[cfg(not(target_os = "linux"))]
pub fn exchange(_a: &Path, _b: &Path) -> std::io::Result<()> {
    Err(std::io::Error::from(std::io::ErrorKind::Unsupported))
}
