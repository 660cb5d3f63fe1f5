//! Tests of `fusemap_pipeline::room_job::top_view` (src/room_job/top_view.rs).

use fusemap_core::image::PixelData;
use fusemap_pipeline::room_job::top_view::*;

#[test]
fn the_highest_point_under_the_cut_shows() {
    let pts = [
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, 3.0],
        [1.0, 1.0, 0.0],
    ];
    let img = top_view(&pts, |i| [i as u8, 0, 0], 0.5, 1.0)
        .unwrap()
        .unwrap();
    assert_eq!((img.width(), img.height()), (3, 3));
    let PixelData::U8(px) = img.data() else {
        panic!()
    };
    // (0, 0) is the bottom-left pixel: point 1 (z = 1) under the cut at 2 m.
    assert_eq!(px[(2 * 3) * 3], 1);
    // (1, 1) is the top-right pixel: point 3.
    assert_eq!(px[2 * 3], 3);
}
