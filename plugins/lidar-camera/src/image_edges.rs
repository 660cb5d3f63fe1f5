//! Edges of a camera image for the extrinsic refinement: Canny's detector (imageproc) on the
//! grey image, each edge pixel moved to its sub-pixel position along the gradient, the edge
//! points in a kiddo 2-D tree, and the local edge line near a query
//! point: the principal axis of its nearest edge pixels (Yuan et al. 2021 fit a line to the
//! k nearest Canny pixels of each projected LiDAR edge point).

use fusemap_core::image::Image;
use fusemap_core::{CoreError, Result};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::{Matrix2, Point2, Vector2};
use std::num::NonZero;

/// Canny's hysteresis thresholds on the Sobel gradient magnitude of the 8-bit grey image
/// (after imageproc's Gaussian blur, sigma 1.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CannySettings {
    pub low: f32,
    pub high: f32,
}

impl Default for CannySettings {
    fn default() -> Self {
        CannySettings {
            low: 6.0,
            high: 20.0,
        }
    }
}

/// A straight stretch of image edge: a point on it and its unit direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeLine {
    pub point: Point2<f64>,
    pub direction: Vector2<f64>,
}

impl EdgeLine {
    /// Signed distance of `q` from the line, pixels.
    pub fn distance(&self, q: &Point2<f64>) -> f64 {
        let d = q - self.point;
        self.direction.x * d.y - self.direction.y * d.x
    }
}

/// The edge pixels of one image.
pub struct ImageEdges {
    pixels: Vec<[f64; 2]>,
    tree: ImmutableKdTree<f64, 2>,
}

impl ImageEdges {
    /// Canny edges of `image` (grey, RGB or any channel count, 8 or 16 bit; channels are
    /// averaged). Fails, naming `what`, when the image has no edges.
    pub fn detect(image: &Image, canny: CannySettings, what: &str) -> Result<Self> {
        let grey = image.grey8();
        let (w, h) = (image.width() as u32, image.height() as u32);
        let grey = image::GrayImage::from_raw(w, h, grey)
            .ok_or_else(|| CoreError::invalid(what, "the image buffer does not match its size"))?;
        if !(canny.low >= 0.0 && canny.high >= canny.low) {
            return Err(CoreError::invalid(
                what,
                format!(
                    "Canny thresholds must satisfy 0 <= low <= high (got {} and {})",
                    canny.low, canny.high
                ),
            ));
        }
        let edges = imageproc::edges::canny(&grey, canny.low, canny.high);
        let blurred = Blurred::new(&grey);
        let pixels: Vec<[f64; 2]> = edges
            .enumerate_pixels()
            .filter(|(_, _, p)| p.0[0] > 0)
            .map(|(x, y, _)| subpixel(&blurred, x as usize, y as usize))
            .collect();
        Self::from_pixels(pixels, what)
    }

    /// Edges from a list of edge pixel positions (`what` names them in errors).
    pub fn from_pixels(pixels: Vec<[f64; 2]>, what: &str) -> Result<Self> {
        if pixels.is_empty() {
            return Err(CoreError::invalid(what, "the image has no edges"));
        }
        let tree = ImmutableKdTree::new_from_slice(&pixels)
            .map_err(|e| CoreError::invalid(what, format!("edge index: {e}")))?;
        Ok(ImageEdges { pixels, tree })
    }

    /// The edge pixels.
    pub fn pixels(&self) -> &[[f64; 2]] {
        &self.pixels
    }

    /// Squared distance from `q` to the nearest edge pixel.
    pub fn nearest_squared(&self, q: &Point2<f64>) -> f64 {
        self.tree
            .query(&[q.x, q.y])
            .nearest_one::<SquaredEuclidean<f64>>()
            .execute()
            .distance
    }

    /// The edge line through the `k` edge pixels nearest `q`, when all lie within `radius`
    /// pixels and spread along a line (the smaller principal spread under a quarter of the
    /// larger one).
    pub fn line_near(&self, q: &Point2<f64>, radius: f64, k: NonZero<usize>) -> Option<EdgeLine> {
        let near = self
            .tree
            .query(&[q.x, q.y])
            .nearest_n::<SquaredEuclidean<f64>>(k)
            .within(radius * radius)
            .execute();
        if near.len() < k.get() {
            return None;
        }
        let n = near.len() as f64;
        let pts: Vec<Vector2<f64>> = near
            .iter()
            .map(|r| Vector2::from(self.pixels[r.item as usize]))
            .collect();
        let mean = pts.iter().sum::<Vector2<f64>>() / n;
        let cov = pts.iter().fold(Matrix2::zeros(), |a, p| {
            let d = p - mean;
            a + d * d.transpose()
        }) / n;
        let eig = cov.symmetric_eigen();
        let (big, small) = if eig.eigenvalues[0] >= eig.eigenvalues[1] {
            (0, 1)
        } else {
            (1, 0)
        };
        if eig.eigenvalues[small] > eig.eigenvalues[big] / 16.0 {
            return None;
        }
        Some(EdgeLine {
            point: Point2::from(mean),
            direction: eig.eigenvectors.column(big).into_owned(),
        })
    }
}

/// The grey image after Canny's Gaussian blur (sigma 1.4); its gradient by central
/// differences, taken where it is asked for (only around edge pixels).
struct Blurred {
    width: usize,
    height: usize,
    v: Vec<f32>,
}

impl Blurred {
    fn new(grey: &image::GrayImage) -> Self {
        let f: image::ImageBuffer<image::Luma<f32>, Vec<f32>> =
            image::ImageBuffer::from_fn(grey.width(), grey.height(), |x, y| {
                image::Luma([f32::from(grey.get_pixel(x, y).0[0])])
            });
        let b = imageproc::filter::gaussian_blur_f32(&f, 1.4);
        Blurred {
            width: grey.width() as usize,
            height: grey.height() as usize,
            v: b.into_raw(),
        }
    }

    /// `(gx, gy)` at pixel `(x, y)` (inside the image).
    fn gradient(&self, x: usize, y: usize) -> [f32; 2] {
        let (w, h) = (self.width, self.height);
        let at = |x: usize, y: usize| self.v[y * w + x];
        [
            (at((x + 1).min(w - 1), y) - at(x.saturating_sub(1), y)) / 2.0,
            (at(x, (y + 1).min(h - 1)) - at(x, y.saturating_sub(1))) / 2.0,
        ]
    }

    fn magnitude(&self, x: usize, y: usize) -> f32 {
        let [gx, gy] = self.gradient(x, y);
        gx.hypot(gy)
    }

    /// Bilinear gradient magnitude at `(x, y)`, 0 outside.
    fn magnitude_at(&self, x: f64, y: f64) -> f64 {
        if !(x >= 0.0 && y >= 0.0) {
            return 0.0;
        }
        let (x0, y0) = (x.floor() as usize, y.floor() as usize);
        if x0 + 1 >= self.width || y0 + 1 >= self.height {
            return 0.0;
        }
        let (fx, fy) = ((x - x0 as f64) as f32, (y - y0 as f64) as f32);
        let m = |i: usize, j: usize| self.magnitude(i, j);
        let top = m(x0, y0) * (1.0 - fx) + m(x0 + 1, y0) * fx;
        let bottom = m(x0, y0 + 1) * (1.0 - fx) + m(x0 + 1, y0 + 1) * fx;
        f64::from(top * (1.0 - fy) + bottom * fy)
    }
}

/// The sub-pixel position of the edge at pixel `(x, y)`: the vertex of the parabola through
/// the gradient magnitude one pixel either side along the gradient (Devernay 1995), within
/// half a pixel of the pixel centre. Canny's whole pixels alone put a straight edge up to
/// half a pixel off, to the same side along its length.
fn subpixel(g: &Blurred, x: usize, y: usize) -> [f64; 2] {
    let [gx, gy] = g.gradient(x, y);
    let norm = gx.hypot(gy);
    let (px, py) = (x as f64, y as f64);
    if norm <= 0.0 {
        return [px, py];
    }
    let (nx, ny) = (f64::from(gx / norm), f64::from(gy / norm));
    let m0 = f64::from(g.magnitude(x, y));
    let before = g.magnitude_at(px - nx, py - ny);
    let after = g.magnitude_at(px + nx, py + ny);
    let curvature = before - 2.0 * m0 + after;
    if curvature >= 0.0 {
        return [px, py];
    }
    let delta = (0.5 * (before - after) / curvature).clamp(-0.5, 0.5);
    [px + delta * nx, py + delta * ny]
}

#[cfg(test)]
mod tests {
    use super::*;
    use fusemap_core::image::PixelData;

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
        // Near the middle of the left side (x = 19.5): a vertical line.
        let l = e.line_near(&Point2::new(22.0, 30.0), 6.0, k).unwrap();
        assert!(l.direction.y.abs() > 0.99, "{:?}", l.direction);
        assert!((l.point.x - 19.5).abs() <= 1.0, "{:?}", l.point);
        assert!(l.distance(&Point2::new(19.5, 0.0)).abs() <= 1.0);
        // Near the top side: horizontal.
        let l = e.line_near(&Point2::new(40.0, 12.0), 6.0, k).unwrap();
        assert!(l.direction.x.abs() > 0.99);
        // Far from every edge: nothing.
        assert!(e.line_near(&Point2::new(40.0, 30.0), 4.0, k).is_none());
    }

    #[test]
    fn a_flat_image_has_no_edges() {
        let flat = Image::new(30, 20, 3, PixelData::U8(vec![90; 30 * 20 * 3])).unwrap();
        let e = ImageEdges::detect(&flat, CannySettings::default(), "flat.png")
            .err()
            .unwrap();
        assert!(e.to_string().contains("no edges"), "{e}");
    }
}
