//! For the coarse search: the squared distance from every pixel to the nearest edge pixel of
//! each orientation bin, by the exact Euclidean distance transform of imageproc (Felzenszwalb
//! and Huttenlocher's lower envelope of parabolas, linear in the pixels). A lookup then scores
//! a projected point against only the edges that run its way, in constant time, where a
//! tree query per orientation bin would cost a dozen searches per point and pose.

use image::{GrayImage, Luma};

/// One squared-distance map per orientation bin (`None` for a bin without edge pixels).
pub struct EdgeDistanceMaps {
    width: usize,
    height: usize,
    maps: Vec<Option<Vec<f32>>>,
}

impl EdgeDistanceMaps {
    /// The maps of `pixels` (sub-pixel positions; each counts at its nearest whole pixel)
    /// whose bin is `bin_of(i)` of `bins` (`None`: no orientation), on a `width` x `height`
    /// grid (pixels outside it are left out).
    pub fn new(
        pixels: &[[f64; 2]],
        bin_of: impl Fn(usize) -> Option<usize>,
        bins: usize,
        width: usize,
        height: usize,
    ) -> Self {
        let mut masks: Vec<Option<GrayImage>> = vec![None; bins];
        for (i, p) in pixels.iter().enumerate() {
            let (x, y) = (p[0].round(), p[1].round());
            let Some(b) = bin_of(i).filter(|&b| b < bins) else {
                continue;
            };
            if x >= 0.0 && y >= 0.0 && (x as usize) < width && (y as usize) < height {
                masks[b]
                    .get_or_insert_with(|| GrayImage::new(width as u32, height as u32))
                    .put_pixel(x as u32, y as u32, Luma([255]));
            }
        }
        let maps = masks
            .into_iter()
            .map(|mask| {
                mask.map(|m| {
                    imageproc::distance_transform::euclidean_squared_distance_transform(&m)
                        .into_raw()
                        .into_iter()
                        .map(|d| d as f32)
                        .collect()
                })
            })
            .collect();
        EdgeDistanceMaps {
            width,
            height,
            maps,
        }
    }

    /// The smallest squared distance, pixels squared, from the whole pixel nearest `(x, y)`
    /// to an edge pixel of a bin `take` accepts; infinite outside the grid or when no such
    /// bin has edges.
    pub fn squared(&self, x: f64, y: f64, take: impl Fn(usize) -> bool) -> f64 {
        let (x, y) = (x.round(), y.round());
        if !(x >= 0.0 && y >= 0.0 && (x as usize) < self.width && (y as usize) < self.height) {
            return f64::INFINITY;
        }
        let at = y as usize * self.width + x as usize;
        self.maps
            .iter()
            .enumerate()
            .filter(|(b, _)| take(*b))
            .filter_map(|(_, m)| m.as_ref().map(|m| f64::from(m[at])))
            .fold(f64::INFINITY, f64::min)
    }
}
