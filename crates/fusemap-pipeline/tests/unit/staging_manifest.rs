//! Tests of `fusemap_pipeline::staging::manifest` (src/staging/manifest.rs).

use fusemap_pipeline::staging::manifest::*;
use std::collections::BTreeSet;

fn set(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|s| s.to_string()).collect()
}

#[test]
fn a_rerun_owns_only_its_new_names_and_other_jobs_keep_theirs() {
    let mut old = Manifest::default();
    old.0.insert("run".into(), set(&["map.glb", "calibration"]));
    old.0.insert(
        "odometry".into(),
        set(&["trajectory.tum", "map.glb", "gone.csv"]),
    );
    let new = old.replaced("run", &set(&["map.glb", "metrics.json"]), |n| {
        n != "gone.csv"
    });
    assert!(!new.owned_by("run", "calibration"));
    assert!(new.owned_by("run", "metrics.json") && new.owned_by("run", "map.glb"));
    assert_eq!(new.0["odometry"], set(&["trajectory.tum"]));
}
