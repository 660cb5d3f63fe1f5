//! Tests of `fusemap_pipeline::demo` (src/demo.rs).

use fusemap_io::read_map;
use fusemap_pipeline::demo::*;

#[test]
fn the_bundled_sample_is_what_its_generator_makes() {
    // datasets/sample-room/README.md: 30,000 points, seed 2026.
    let bundled = read_map(&default_sample()).unwrap();
    let fresh = fusemap_pipeline::sample_room::generate(30_000, 2026).unwrap();
    assert_eq!(bundled.points.positions(), fresh.points.positions());
    assert_eq!(bundled.points.material(), fresh.points.material());
    assert_eq!(bundled.mesh, fresh.mesh);
}

#[test]
fn the_demo_dataset_is_bundled() {
    assert!(default_dataset().join("dataset.toml").is_file());
}
