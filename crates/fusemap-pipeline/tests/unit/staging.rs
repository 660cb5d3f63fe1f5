//! Tests of `fusemap_pipeline::staging` (src/staging/mod.rs).

use fusemap_pipeline::staging::*;
use std::path::Path;

fn names(dir: &Path) -> Vec<String> {
    let mut n: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    n.sort();
    n
}

#[test]
fn a_rerun_replaces_its_own_set_and_keeps_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("keep.txt"), b"mine").unwrap();

    let first = Staging::new(&out, "run").unwrap();
    std::fs::create_dir_all(first.path("calibration")).unwrap();
    std::fs::write(first.path("calibration/c.json"), b"{}").unwrap();
    std::fs::write(first.path("map.ply"), b"old").unwrap();
    assert_eq!(first.commit().unwrap(), ["calibration", "map.ply"]);

    let other = Staging::new(&out, "odometry").unwrap();
    std::fs::write(other.path("trajectory.tum"), b"t").unwrap();
    other.commit().unwrap();

    let rerun = Staging::new(&out, "run").unwrap();
    std::fs::write(rerun.path("map.ply"), b"new").unwrap();
    rerun.commit().unwrap();
    assert_eq!(
        names(&out),
        [manifest::FILE, "keep.txt", "map.ply", "trajectory.tum"]
    );
    assert_eq!(std::fs::read(out.join("map.ply")).unwrap(), b"new");
    assert_eq!(std::fs::read(out.join("keep.txt")).unwrap(), b"mine");
    // Nothing is left beside the output directory.
    assert_eq!(names(dir.path()), ["out"]);
}

/// On Linux the commit swaps in a new directory (a new inode), not moves files one by one.
#[cfg(target_os = "linux")]
#[test]
fn the_commit_swaps_the_directory() {
    use std::os::unix::fs::MetadataExt;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    let before = std::fs::metadata(&out).unwrap().ino();
    let s = Staging::new(&out, "run").unwrap();
    std::fs::write(s.path("map.ply"), b"ply").unwrap();
    s.commit().unwrap();
    assert_ne!(std::fs::metadata(&out).unwrap().ino(), before);
}

#[test]
fn a_failed_job_leaves_the_directory_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let s = Staging::new(&out, "run").unwrap();
    std::fs::write(s.path("map.glb"), b"whole").unwrap();
    s.commit().unwrap();
    let failed = Staging::new(&out, "run").unwrap();
    std::fs::write(failed.path("map.glb"), b"half").unwrap();
    drop(failed);
    assert_eq!(std::fs::read(out.join("map.glb")).unwrap(), b"whole");
    assert_eq!(names(dir.path()), ["out"]);
}

#[test]
fn a_second_job_on_the_same_directory_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let _held = Staging::new(&out, "run").unwrap();
    let e = Staging::new(&out, "run").err().unwrap().to_string();
    assert!(
        e.contains("another fusemap process") && e.contains("out"),
        "{e}"
    );
}

#[test]
fn an_output_path_that_is_a_file_is_refused_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("out");
    std::fs::write(&file, b"x").unwrap();
    for out in [file.clone(), file.join("sub")] {
        let e = Staging::new(&out, "run").err().unwrap().to_string();
        assert!(e.contains("is a file"), "{e}");
    }
    assert_eq!(std::fs::read(&file).unwrap(), b"x");
}

#[test]
fn stale_staging_of_dead_processes_is_removed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    // Left by a killed run: one beside the directory (this version), one inside (earlier).
    let beside = dir.path().join(format!(".out{STAGING}4000000001"));
    let inside = out.join(format!("{STAGING}4000000002"));
    std::fs::create_dir_all(&beside).unwrap();
    std::fs::create_dir_all(&inside).unwrap();
    let s = Staging::new(&out, "run").unwrap();
    assert!(!beside.exists() && !inside.exists());
    drop(s);
    assert_eq!(names(dir.path()), ["out"]);
}
