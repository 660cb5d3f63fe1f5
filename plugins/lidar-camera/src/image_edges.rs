//! Edges of a camera image for the extrinsic refinement: Canny's detector (imageproc) on the
//! grey image (its thresholds raised while texture makes too much of it edges), each edge
//! pixel moved to its sub-pixel position along the gradient and given the direction of the
//! edge there, the edge points in kiddo 2-D trees by direction, and the local edge line near
//! a query point running a given way: the principal axis of its nearest such edge pixels
//! (Yuan et al. 2021 fit a line to the k nearest Canny pixels of each projected LiDAR edge
//! point).

use crate::edge_distance_maps::EdgeDistanceMaps;
use fusemap_core::image::Image;
use fusemap_core::{CoreError, Result};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::{Matrix2, Point2, Vector2};
use std::f64::consts::PI;
use std::num::NonZero;

/// Canny's hysteresis thresholds on the Sobel gradient magnitude of the 8-bit grey image
/// (after imageproc's Gaussian blur, sigma 1.4), and the largest share of the image's pixels
/// that may be edges: while more are, both thresholds rise by half. The outlines and creases
/// of a scene's structure are a few percent of an image; far more is texture (foliage, paving,
/// tiles), which offers every projected LiDAR edge point a wrong edge to match.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CannySettings {
    pub low: f32,
    pub high: f32,
    pub max_edge_fraction: f64,
}

impl Default for CannySettings {
    /// 6 / 20: low enough for the 5-grey-level step where two walls of one material meet
    /// under one lamp; at most 15 % edges (a KITTI street image is 18 % edges at 6 / 20, 14 %
    /// once raised to 13.5 / 45).
    fn default() -> Self {
        CannySettings {
            low: 6.0,
            high: 20.0,
            max_edge_fraction: 0.15,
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

/// Which image edge pixels a projected LiDAR edge point may take, by the angle between the
/// image edge there and a direction in the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Orientation {
    /// Within `max_rad` of `direction` (a crease, whose own direction is known).
    Along {
        direction: Vector2<f64>,
        max_rad: f64,
    },
    /// At least `min_rad` across `direction` (a silhouette, which crosses its laser ring).
    Across {
        direction: Vector2<f64>,
        min_rad: f64,
    },
}

impl Orientation {
    /// Whether an edge line running along `direction` is taken.
    pub fn accepts_line(&self, direction: &Vector2<f64>) -> bool {
        self.accepts(direction.y.atan2(direction.x).rem_euclid(PI), 0.0)
    }

    /// The angle of `direction` in `[0, pi)` and whether an edge at `angle` (also mod pi) is
    /// taken, allowing `slack` more.
    fn accepts(&self, angle: f64, slack: f64) -> bool {
        let between = |d: &Vector2<f64>| {
            let a = (d.y.atan2(d.x) - angle).rem_euclid(PI);
            a.min(PI - a)
        };
        match self {
            Orientation::Along { direction, max_rad } => between(direction) <= max_rad + slack,
            Orientation::Across { direction, min_rad } => between(direction) >= min_rad - slack,
        }
    }
}

/// Orientation bins of the edge pixels, each this wide (radians).
const BIN: f64 = PI / 12.0;

/// The edge pixels of one image, with the direction of the edge at each (the principal axis
/// of its nearest pixels; `NaN` where they do not line up), a 2-D tree of them per 15 deg of
/// direction, and each direction's distance map for the coarse search.
pub struct ImageEdges {
    pixels: Vec<[f64; 2]>,
    angles: Vec<f64>,
    bins: Vec<Option<(Vec<u64>, ImmutableKdTree<f64, 2>)>>,
    maps: EdgeDistanceMaps,
    thresholds: [f32; 2],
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
        if !(canny.max_edge_fraction > 0.0 && canny.max_edge_fraction <= 1.0) {
            return Err(CoreError::invalid(
                what,
                format!(
                    "the largest edge fraction must lie in (0, 1] (got {})",
                    canny.max_edge_fraction
                ),
            ));
        }
        let (mut low, mut high) = (canny.low, canny.high);
        let most = canny.max_edge_fraction * f64::from(w) * f64::from(h);
        let mut edges = imageproc::edges::canny(&grey, low, high);
        // The Sobel magnitude of 8-bit values stays under 1443 (4 sqrt(2) 255): beyond, no
        // pixel is an edge.
        while edges.pixels().filter(|p| p.0[0] > 0).count() as f64 > most && high < 1443.0 {
            (low, high) = (low * 1.5, high * 1.5);
            edges = imageproc::edges::canny(&grey, low, high);
        }

        let blurred = Blurred::new(&grey);
        let pixels: Vec<[f64; 2]> = edges
            .enumerate_pixels()
            .filter(|(_, _, p)| p.0[0] > 0)
            .map(|(x, y, _)| subpixel(&blurred, x as usize, y as usize))
            .collect();
        let mut found = Self::build(pixels, w as usize, h as usize, what)?;
        found.thresholds = [low, high];
        Ok(found)
    }

    /// Edges from a list of edge pixel positions (`what` names them in errors), in an image
    /// just large enough to hold them.
    pub fn from_pixels(pixels: Vec<[f64; 2]>, what: &str) -> Result<Self> {
        let extent = |k: usize| {
            pixels
                .iter()
                .map(|p| p[k])
                .filter(|v| v.is_finite())
                .fold(0.0f64, f64::max)
                .ceil() as usize
                + 1
        };
        let (w, h) = (extent(0), extent(1));
        Self::build(pixels, w, h, what)
    }

    /// The edges of a `width` x `height` image whose edge pixels lie at `pixels`.
    fn build(pixels: Vec<[f64; 2]>, width: usize, height: usize, what: &str) -> Result<Self> {
        if pixels.is_empty() {
            return Err(CoreError::invalid(what, "the image has no edges"));
        }
        let index = |pts: &[[f64; 2]]| {
            ImmutableKdTree::new_from_slice(pts)
                .map_err(|e| CoreError::invalid(what, format!("edge index: {e}")))
        };
        let tree = index(&pixels)?;
        let seven = NonZero::new(7).unwrap_or(NonZero::<usize>::MIN);
        let angles: Vec<f64> = pixels
            .iter()
            .map(|p| {
                let near = tree
                    .query(p)
                    .nearest_n::<SquaredEuclidean<f64>>(seven)
                    .within(16.0)
                    .execute();
                let pts: Vec<Vector2<f64>> = near
                    .iter()
                    .map(|r| Vector2::from(pixels[r.item as usize]))
                    .collect();
                principal_axis(&pts).map_or(f64::NAN, |(_, d)| d.y.atan2(d.x).rem_euclid(PI))
            })
            .collect();
        let mut bins = Vec::new();
        for b in 0..12 {
            let members: Vec<u64> = (0..pixels.len() as u64)
                .filter(|&i| {
                    let a = angles[i as usize];
                    a >= b as f64 * BIN && a < (b + 1) as f64 * BIN
                })
                .collect();
            let pts: Vec<[f64; 2]> = members.iter().map(|&i| pixels[i as usize]).collect();
            bins.push(if pts.is_empty() {
                None
            } else {
                Some((members, index(&pts)?))
            });
        }
        let bin_of = |a: f64| (a.is_finite()).then(|| ((a / BIN) as usize).min(11));
        let maps = EdgeDistanceMaps::new(&pixels, |i| bin_of(angles[i]), 12, width, height);
        Ok(ImageEdges {
            pixels,
            angles,
            bins,
            maps,
            thresholds: [0.0; 2],
        })
    }

    /// The edge pixels.
    pub fn pixels(&self) -> &[[f64; 2]] {
        &self.pixels
    }

    /// The Canny thresholds the edges were found with, low and high (0 for edges given as
    /// pixels).
    pub fn thresholds(&self) -> [f32; 2] {
        self.thresholds
    }

    /// Squared distance from the whole pixel nearest `q` to the nearest edge pixel (at its
    /// whole pixel) in an orientation bin `o` may take: the coarse search's fast form of
    /// [`Self::nearest_oriented_squared`] (infinite outside the image, or when no such edge
    /// exists).
    pub fn grid_oriented_squared(&self, q: &Point2<f64>, o: &Orientation) -> f64 {
        self.maps
            .squared(q.x, q.y, |b| o.accepts((b as f64 + 0.5) * BIN, BIN / 2.0))
    }

    /// Squared distance from `q` to the nearest edge pixel whose edge `o` accepts (infinite
    /// when there is none).
    pub fn nearest_oriented_squared(&self, q: &Point2<f64>, o: &Orientation) -> f64 {
        self.oriented_near(q, f64::INFINITY, NonZero::<usize>::MIN, o)
            .first()
            .map_or(f64::INFINITY, |(d, _)| *d)
    }

    /// The `k` pixels nearest `q` within `radius` whose edges `o` accepts, nearest first, as
    /// squared distance and index.
    fn oriented_near(
        &self,
        q: &Point2<f64>,
        radius: f64,
        k: NonZero<usize>,
        o: &Orientation,
    ) -> Vec<(f64, usize)> {
        let mut found: Vec<(f64, usize)> = Vec::new();
        for (b, bin) in self.bins.iter().enumerate() {
            let Some((members, tree)) = bin else {
                continue;
            };
            if !o.accepts((b as f64 + 0.5) * BIN, BIN / 2.0) {
                continue;
            }
            let at = [q.x, q.y];
            let query = tree.query(&at).nearest_n::<SquaredEuclidean<f64>>(k);
            let near = if radius.is_finite() {
                query.within(radius * radius).execute()
            } else {
                query.execute()
            };
            found.extend(
                near.iter()
                    .map(|r| (r.distance, members[r.item as usize] as usize))
                    .filter(|(_, i)| o.accepts(self.angles[*i], 0.0)),
            );
        }
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        found.truncate(k.get());
        found
    }

    /// The edge line through the `k` edge pixels nearest `q` whose edges `o` accepts, when
    /// all lie within `radius` pixels and spread along a line (the smaller principal spread
    /// under a quarter of the larger one).
    pub fn line_near(
        &self,
        q: &Point2<f64>,
        radius: f64,
        k: NonZero<usize>,
        o: &Orientation,
    ) -> Option<EdgeLine> {
        let near = self.oriented_near(q, radius, k, o);
        if near.len() < k.get() {
            return None;
        }
        let pts: Vec<Vector2<f64>> = near
            .iter()
            .map(|(_, i)| Vector2::from(self.pixels[*i]))
            .collect();
        principal_axis(&pts).map(|(mean, direction)| EdgeLine {
            point: Point2::from(mean),
            direction,
        })
    }
}

/// The mean of `pts` and the unit direction of their principal axis, when they spread along a
/// line (the smaller principal spread under a quarter of the larger; at least 3 points).
fn principal_axis(pts: &[Vector2<f64>]) -> Option<(Vector2<f64>, Vector2<f64>)> {
    if pts.len() < 3 {
        return None;
    }
    let mean = pts.iter().sum::<Vector2<f64>>() / pts.len() as f64;
    let cov = pts.iter().fold(Matrix2::zeros(), |a, p| {
        let d = p - mean;
        a + d * d.transpose()
    });
    let eig = cov.symmetric_eigen();
    let (big, small) = if eig.eigenvalues[0] >= eig.eigenvalues[1] {
        (0, 1)
    } else {
        (1, 0)
    };
    (eig.eigenvalues[small] <= eig.eigenvalues[big] / 16.0 && eig.eigenvalues[big] > 0.0)
        .then(|| (mean, eig.eigenvectors.column(big).into_owned()))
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
