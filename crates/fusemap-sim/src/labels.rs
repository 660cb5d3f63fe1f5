//! Training annotations from a label mask: for each material, a few square polygons of pixels
//! that all see that material, as a person would draw them in LabelMe.

use fusemap_io::labelme::{Annotation, Shape};

/// Side of a candidate square, pixels (a multiple of the 3 x 3 filter cell).
const CELL: usize = 12;
/// Squares kept per material.
const PER_MATERIAL: usize = 3;

/// LabelMe annotation of `mask` (material id per pixel, row-major) for `image_path`; `name`
/// gives each material id's label. Squares are picked from the first, middle and last of the
/// fully covered cells in reading order, so they spread over the region.
pub fn annotate(
    mask: &[u8],
    width: usize,
    height: usize,
    image_path: &str,
    name: impl Fn(u8) -> Option<String>,
) -> Annotation {
    let mut cells: std::collections::BTreeMap<u8, Vec<(usize, usize)>> = Default::default();
    for cy in 0..height / CELL {
        for cx in 0..width / CELL {
            let first = mask[cy * CELL * width + cx * CELL];
            let uniform = (0..CELL).all(|dy| {
                (0..CELL).all(|dx| mask[(cy * CELL + dy) * width + cx * CELL + dx] == first)
            });
            if uniform && first != 0 {
                cells.entry(first).or_default().push((cx, cy));
            }
        }
    }
    let mut shapes = Vec::new();
    for (id, list) in cells {
        let Some(label) = name(id) else { continue };
        let n = list.len();
        let mut picks: Vec<usize> = [0, n / 2, n - 1].into_iter().take(PER_MATERIAL).collect();
        picks.dedup();
        for k in picks {
            let (cx, cy) = list[k];
            let (x0, y0) = ((cx * CELL) as f64, (cy * CELL) as f64);
            let s = CELL as f64;
            shapes.push(Shape {
                label: label.clone(),
                points: vec![[x0, y0], [x0 + s, y0], [x0 + s, y0 + s], [x0, y0 + s]],
                group_id: None,
                shape_type: "polygon".into(),
                flags: Default::default(),
            });
        }
    }
    Annotation {
        version: "5.2.1".into(),
        flags: Default::default(),
        shapes,
        image_path: image_path.to_owned(),
        image_data: None,
        image_height: height as u32,
        image_width: width as u32,
    }
}
