//! Tests of `fusemap_lidar_camera::chessboard` (src/chessboard.rs).

use fusemap_core::image::{Image, PixelData};
use fusemap_lidar_camera::chessboard::*;
use nalgebra::Point2;

/// A rendered 9 x 7 board (8 x 6 inner corners) of 24-pixel squares on grey.
fn board() -> Image {
    let (w, h) = (320usize, 240usize);
    let mut data = vec![128u8; w * h];
    for y in 0..7 * 24 {
        for x in 0..9 * 24 {
            let v = if (x / 24 + y / 24) % 2 == 0 { 20 } else { 230 };
            data[(y + 30) * w + x + 50] = v;
        }
    }
    Image::new(w, h, 1, PixelData::U8(data)).unwrap()
}

#[test]
fn the_inner_corners_of_a_board_come_out_in_order() {
    let corners = find_chessboard(&board(), 8, 6).unwrap();
    assert_eq!(corners.len(), 48);
    // Inner corner (c, r) sits at (50 + 24 (c + 1), 30 + 24 (r + 1)) minus half a pixel
    // (pixel edges), up to the detector's sub-pixel error.
    for (k, p) in corners.iter().enumerate() {
        let (c, r) = ((k % 8) as f64, (k / 8) as f64);
        let want = Point2::new(50.0 + 24.0 * (c + 1.0) - 0.5, 30.0 + 24.0 * (r + 1.0) - 0.5);
        assert!((p - want).norm() < 0.6, "corner {k}: {p} vs {want}");
    }
    let blank = Image::new(64, 64, 1, PixelData::U8(vec![100; 64 * 64])).unwrap();
    assert!(find_chessboard(&blank, 8, 6).is_err());
}
