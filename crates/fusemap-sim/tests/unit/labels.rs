//! Tests of `fusemap_sim::labels` (src/labels.rs).

use fusemap_sim::labels::*;

#[test]
fn polygons_cover_only_their_material() {
    let (w, h) = (48, 36);
    let mask: Vec<u8> = (0..w * h).map(|i| if i % w < 30 { 1 } else { 2 }).collect();
    let a = annotate(&mask, w, h, "m.png", |id| Some(format!("m{id}")));
    assert!(a.shapes.iter().any(|s| s.label == "m1") && a.shapes.iter().any(|s| s.label == "m2"));
    for s in &a.shapes {
        let want = if s.label == "m1" { 1 } else { 2 };
        let [x0, y0] = s.points[0];
        let [x1, y1] = s.points[2];
        for y in y0 as usize..y1 as usize {
            for x in x0 as usize..x1 as usize {
                assert_eq!(mask[y * w + x], want);
            }
        }
    }
}
