//! Tests of `fusemap_pipeline::radar_folders` (src/radar_folders.rs).

use fusemap_pipeline::radar_folders::*;

#[test]
fn names_sort_naturally() {
    let mut v = vec!["radar10", "radar2", "radar1", "front"];
    v.sort_by_key(|n| natural_key(n));
    assert_eq!(v, ["front", "radar1", "radar2", "radar10"]);
}
