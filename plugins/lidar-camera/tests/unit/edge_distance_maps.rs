//! Tests of `fusemap_lidar_camera::edge_distance_maps` (src/edge_distance_maps.rs).

use fusemap_lidar_camera::edge_distance_maps::*;

#[test]
fn distances_are_to_the_nearest_pixel_of_the_bins_taken() {
    // Bin 0 at (2, 3), bin 1 at (10, 3) and (10.4, 7.6) (at (10, 8)), one without a bin.
    let pixels = [[2.0, 3.0], [10.0, 3.0], [10.4, 7.6], [5.0, 5.0]];
    let bins = [Some(0), Some(1), Some(1), None];
    let m = EdgeDistanceMaps::new(&pixels, |i| bins[i], 3, 16, 12);
    assert_eq!(m.squared(5.0, 3.0, |b| b == 0), 9.0);
    assert_eq!(m.squared(5.0, 3.0, |b| b == 1), 25.0);
    assert_eq!(m.squared(5.2, 2.9, |_| true), 9.0);
    assert_eq!(m.squared(10.0, 9.0, |b| b == 1), 1.0);
    // Bin 2 has no pixels, and nothing lies outside the grid.
    assert!(m.squared(5.0, 3.0, |b| b == 2).is_infinite());
    assert!(m.squared(-3.0, 3.0, |_| true).is_infinite());
    assert!(m.squared(f64::NAN, 3.0, |_| true).is_infinite());
}
