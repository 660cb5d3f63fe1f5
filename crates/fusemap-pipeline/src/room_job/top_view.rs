//! Orthographic top views of the map: each pixel (`cell_m` square, x to the right, y up)
//! shows the highest point below the ceiling cut (points within `ceiling_cut_m` of the
//! highest are left out, so the floor, furniture and wall tops show instead of the ceiling),
//! in the colour a caller picks per point.

use crate::Result;
use fusemap_core::image::{Image, PixelData};

/// The top view of `positions`, coloured by `colour(i)`; `None` for an empty map.
pub fn top_view(
    positions: &[[f32; 3]],
    colour: impl Fn(usize) -> [u8; 3],
    cell_m: f32,
    ceiling_cut_m: f32,
) -> Result<Option<Image>> {
    let Some(first) = positions.first() else {
        return Ok(None);
    };
    let (mut lo, mut hi) = (*first, *first);
    for p in positions {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let w = (((hi[0] - lo[0]) / cell_m) as usize + 1).min(4096);
    let h = (((hi[1] - lo[1]) / cell_m) as usize + 1).min(4096);
    let cut = hi[2] - ceiling_cut_m;
    let mut top = vec![f32::NEG_INFINITY; w * h];
    let mut rgb = vec![255u8; w * h * 3];
    for (i, p) in positions.iter().enumerate() {
        if p[2] > cut {
            continue;
        }
        let x = (((p[0] - lo[0]) / cell_m) as usize).min(w - 1);
        let y = h - 1 - (((p[1] - lo[1]) / cell_m) as usize).min(h - 1);
        let k = y * w + x;
        if p[2] > top[k] {
            top[k] = p[2];
            rgb[k * 3..k * 3 + 3].copy_from_slice(&colour(i));
        }
    }
    Ok(Some(Image::new(w, h, 3, PixelData::U8(rgb))?))
}
