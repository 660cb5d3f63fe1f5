//! Tests of `fusemap_pipeline::kitti_import` (src/kitti_import.rs).

use fusemap_pipeline::kitti_import::*;

#[test]
fn raw_time_stamps_are_nanoseconds_since_1970() {
    // 2011-09-26 is day 15243 of the Unix epoch.
    let ns = parse_stamp("2011-09-26 13:02:25.964389445").unwrap();
    assert_eq!(
        ns,
        ((15_243 * 24 + 13) * 60 + 2) * 60_000_000_000 + 25_964_389_445
    );
    assert_eq!(parse_stamp("1970-01-01 00:00:00"), Some(0));
    assert_eq!(
        parse_stamp("2000-03-01 00:00:00.5"),
        Some(951_868_800_500_000_000)
    );
    assert!(parse_stamp("2011-13-26 13:02:25.9").is_none());
    assert!(parse_stamp("yesterday").is_none());
}
