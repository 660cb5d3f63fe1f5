//! Tests of `fusemap_pipeline::staging::carry` (src/staging/carry.rs).

use fusemap_pipeline::staging::carry::*;
use std::path::Path;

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
