//! Material regions: the per-pixel labels regularised into a clustering of the image by
//! material (seed 002 Fig. 19c). A majority (mode) filter over a `(2r + 1)^2` window removes
//! isolated wrong pixels; then 4-connected regions smaller than a minimum area are merged into
//! the label that borders them most.

use fusemap_core::plugin::MaterialImage;
use rayon::prelude::*;

/// One region of the result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Region {
    pub material: u16,
    pub pixels: usize,
}

/// The regularised labels (confidence kept per pixel, set to 0 where the label changed) and
/// the regions, largest first.
pub fn regularise(
    img: &MaterialImage,
    radius: usize,
    min_area: usize,
) -> (MaterialImage, Vec<Region>) {
    let (w, h) = (img.width, img.height);
    let mut labels = majority(&img.labels, w, h, radius);
    let (comp, sizes) = components(&labels, w, h);
    // Merge small regions into their most frequent neighbour label, smallest first.
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); sizes.len()];
    for (i, &c) in comp.iter().enumerate() {
        members[c as usize].push(i);
    }
    let mut order: Vec<usize> = (0..sizes.len()).collect();
    order.sort_by_key(|&c| sizes[c]);
    for c in order {
        if sizes[c] >= min_area {
            continue;
        }
        let mut border: std::collections::BTreeMap<u16, usize> = Default::default();
        for &i in &members[c] {
            for (nx, ny) in neighbours(i % w, i / w, w, h) {
                let j = ny * w + nx;
                if comp[j] != c as u32 {
                    *border.entry(labels[j]).or_default() += 1;
                }
            }
        }
        if let Some((&to, _)) = border.iter().max_by_key(|(_, n)| **n) {
            for &i in &members[c] {
                labels[i] = to;
            }
        }
    }
    let (comp, sizes) = components(&labels, w, h);
    let mut material = vec![0u16; sizes.len()];
    for (c, l) in comp.iter().zip(&labels) {
        material[*c as usize] = *l;
    }
    let mut regions: Vec<Region> = sizes
        .iter()
        .zip(&material)
        .map(|(&pixels, &material)| Region { material, pixels })
        .collect();
    regions.sort_by_key(|r| std::cmp::Reverse(r.pixels));
    let confidence = img
        .confidence
        .iter()
        .zip(&labels)
        .zip(&img.labels)
        .map(|((c, new), old)| if new == old { *c } else { 0.0 })
        .collect();
    (
        MaterialImage {
            width: w,
            height: h,
            labels,
            confidence,
        },
        regions,
    )
}

fn neighbours(x: usize, y: usize, w: usize, h: usize) -> impl Iterator<Item = (usize, usize)> {
    [(-1isize, 0isize), (1, 0), (0, -1), (0, 1)]
        .into_iter()
        .map(move |(dx, dy)| (x as isize + dx, y as isize + dy))
        .filter(move |&(a, b)| a >= 0 && b >= 0 && (a as usize) < w && (b as usize) < h)
        .map(|(a, b)| (a as usize, b as usize))
}

/// The most frequent label in each pixel's window (ties keep the pixel's own label, and among
/// others the smaller id wins). Rows run in parallel; a window holds few distinct labels, so
/// they are counted in a short list.
fn majority(labels: &[u16], w: usize, h: usize, r: usize) -> Vec<u16> {
    let mut out = labels.to_vec();
    out.par_chunks_mut(w.max(1)).enumerate().for_each_init(
        Vec::<(u16, u32)>::new,
        |counts, (y, row)| {
            for (x, o) in row.iter_mut().enumerate() {
                counts.clear();
                for sy in y.saturating_sub(r)..(y + r + 1).min(h) {
                    for sx in x.saturating_sub(r)..(x + r + 1).min(w) {
                        let l = labels[sy * w + sx];
                        match counts.iter_mut().find(|(k, _)| *k == l) {
                            Some((_, n)) => *n += 1,
                            None => counts.push((l, 1)),
                        }
                    }
                }
                let own = *o;
                let own_n = counts.iter().find(|(k, _)| *k == own).map_or(0, |c| c.1);
                if let Some(&(best, n)) = counts.iter().max_by_key(|(l, n)| (*n, u16::MAX - *l))
                    && n > own_n
                {
                    *o = best;
                }
            }
        },
    );
    out
}

/// 4-connected components of equal labels: each pixel's component and each component's size.
fn components(labels: &[u16], w: usize, h: usize) -> (Vec<u32>, Vec<usize>) {
    let mut comp = vec![u32::MAX; w * h];
    let mut sizes = Vec::new();
    let mut stack = Vec::new();
    for start in 0..w * h {
        if comp[start] != u32::MAX {
            continue;
        }
        let id = sizes.len() as u32;
        let mut n = 0;
        comp[start] = id;
        stack.push(start);
        while let Some(i) = stack.pop() {
            n += 1;
            for (nx, ny) in neighbours(i % w, i / w, w, h) {
                let j = ny * w + nx;
                if comp[j] == u32::MAX && labels[j] == labels[start] {
                    comp[j] = id;
                    stack.push(j);
                }
            }
        }
        sizes.push(n);
    }
    (comp, sizes)
}
