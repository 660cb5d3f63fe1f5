//! Tests of `fusemap_multispectral::regions` (src/regions.rs).

use fusemap_core::plugin::MaterialImage;
use fusemap_multispectral::regions::*;

#[test]
fn speckle_is_removed_and_small_regions_merge() {
    // Left half 1, right half 2, salt of 3s, and a 2 x 2 island of 4 in the left half.
    let (w, h) = (20, 10);
    let mut labels: Vec<u16> = (0..w * h).map(|i| if i % w < 10 { 1 } else { 2 }).collect();
    for i in [23, 57, 91, 145, 166] {
        labels[i] = 3;
    }
    for (x, y) in [(3, 6), (4, 6), (3, 7), (4, 7)] {
        labels[y * w + x] = 4;
    }
    let img = MaterialImage {
        width: w,
        height: h,
        labels,
        confidence: vec![0.9; w * h],
    };
    let (out, regions) = regularise(&img, 1, 6);
    assert!(out.labels.iter().all(|&l| l == 1 || l == 2));
    assert_eq!(regions.len(), 2);
    assert_eq!(regions[0].pixels + regions[1].pixels, w * h);
    assert_eq!(out.labels[6 * w + 3], 1);
    assert_eq!(out.confidence[6 * w + 3], 0.0);
    assert_eq!(out.confidence[0], 0.9);
}
