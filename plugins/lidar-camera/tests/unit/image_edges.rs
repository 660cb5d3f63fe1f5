//! Tests of `fusemap_lidar_camera::image_edges` (src/image_edges.rs).

use fusemap_core::image::Image;
use fusemap_core::image::PixelData;
use fusemap_lidar_camera::image_edges::*;
use nalgebra::{Point2, Vector2};
use std::num::NonZero;

/// A dark square on a light ground: its four sides are edges.
fn square() -> Image {
    let (w, h) = (80, 60);
    let data = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            if (20..60).contains(&x) && (15..45).contains(&y) {
                40
            } else {
                200
            }
        })
        .collect();
    Image::new(w, h, 1, PixelData::U8(data)).unwrap()
}

#[test]
fn the_sides_of_a_square_are_edge_lines() {
    let e = ImageEdges::detect(&square(), CannySettings::default(), "square").unwrap();
    let k = NonZero::new(5).unwrap();
    let any = Orientation::Across {
        direction: Vector2::x(),
        min_rad: 0.0,
    };
    // Near the middle of the left side (x = 19.5): a vertical line.
    let l = e.line_near(&Point2::new(22.0, 30.0), 6.0, k, &any).unwrap();
    assert!(l.direction.y.abs() > 0.99, "{:?}", l.direction);
    assert!((l.point.x - 19.5).abs() <= 1.0, "{:?}", l.point);
    assert!(l.distance(&Point2::new(19.5, 0.0)).abs() <= 1.0);
    // Near the top side: horizontal.
    let l = e.line_near(&Point2::new(40.0, 12.0), 6.0, k, &any).unwrap();
    assert!(l.direction.x.abs() > 0.99);
    // Far from every edge: nothing.
    assert!(
        e.line_near(&Point2::new(40.0, 30.0), 4.0, k, &any)
            .is_none()
    );
    // Near the corner (19.5, 14.5), only the edge running the asked way is taken.
    let corner = Point2::new(21.0, 16.0);
    let vertical = Orientation::Along {
        direction: Vector2::y(),
        max_rad: 0.2,
    };
    let l = e.line_near(&corner, 8.0, k, &vertical).unwrap();
    assert!(l.direction.y.abs() > 0.99, "{:?}", l.direction);
    let across_rows = Orientation::Across {
        direction: Vector2::y(),
        min_rad: 1.2,
    };
    let l = e.line_near(&corner, 8.0, k, &across_rows).unwrap();
    assert!(l.direction.x.abs() > 0.99, "{:?}", l.direction);
    assert!(e.nearest_oriented_squared(&Point2::new(40.0, 12.0), &vertical) > 100.0);
}

#[test]
fn a_flat_image_has_no_edges() {
    let flat = Image::new(30, 20, 3, PixelData::U8(vec![90; 30 * 20 * 3])).unwrap();
    let e = ImageEdges::detect(&flat, CannySettings::default(), "flat.png")
        .err()
        .unwrap();
    assert!(e.to_string().contains("no edges"), "{e}");
}
