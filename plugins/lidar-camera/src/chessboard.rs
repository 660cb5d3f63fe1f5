//! Finding a chessboard's inner corners in an image, in order. Corners are detected with the
//! `chess-corners` crate (ChESS response, sub-pixel refinement); the board is then grown as a
//! grid from the strongest corner: the nearest detections give the two local axes, and each
//! grid neighbour is looked for where the axes predict it (within a third of a square),
//! updating the axes as it goes. A board that does not grow to exactly `cols x rows` corners
//! is reported as not found. Corners come out row by row, `cols` per row, oriented so that
//! the column axis turns clockwise into the row axis on the image (x right, y down): the
//! target frame `(i s, j s, 0)` is then right-handed with its z axis away from the camera.

use chess_corners::{Detector, DetectorConfig};
use fusemap_core::image::{Image, PixelData};
use fusemap_core::{CoreError, Result};
use nalgebra::{Point2, Vector2};
use std::collections::{HashMap, VecDeque};

/// The grey levels of an 8-bit image (the mean of its channels).
fn grey(image: &Image) -> Result<Vec<u8>> {
    if !matches!(image.data(), PixelData::U8(_)) {
        return Err(CoreError::invalid("chessboard", "the image is not 8-bit"));
    }
    Ok(image.grey8())
}

/// The `cols x rows` inner corners of a chessboard in `image`, row by row.
pub fn find_chessboard(image: &Image, cols: usize, rows: usize) -> Result<Vec<Point2<f64>>> {
    let gray = grey(image)?;
    let (w, h) = (image.width() as u32, image.height() as u32);
    let config = DetectorConfig::chess_multiscale();
    let mut detector =
        Detector::new(config).map_err(|e| CoreError::invalid("chessboard", e.to_string()))?;
    let mut corners = detector
        .detect_u8(&gray, w, h)
        .map_err(|e| CoreError::invalid("chessboard", e.to_string()))?;
    corners.sort_by(|a, b| b.response.total_cmp(&a.response));
    let pts: Vec<Point2<f64>> = corners
        .iter()
        .map(|c| Point2::new(f64::from(c.x), f64::from(c.y)))
        .collect();
    if pts.len() < cols * rows {
        return Err(CoreError::invalid(
            "chessboard",
            format!("{} corners detected, {} needed", pts.len(), cols * rows),
        ));
    }
    // Try the strongest few corners as seeds: the first inside the board grows it.
    for seed in 0..pts.len().min(8) {
        if let Some(grid) = grow(&pts, seed, cols, rows) {
            return Ok(grid);
        }
    }
    Err(CoreError::invalid(
        "chessboard",
        format!(
            "no {cols} x {rows} grid of corners found among {} detections",
            pts.len()
        ),
    ))
}

fn nearest(pts: &[Point2<f64>], at: Point2<f64>, radius: f64) -> Option<usize> {
    pts.iter()
        .enumerate()
        .map(|(i, p)| (i, (p - at).norm()))
        .filter(|(_, d)| *d <= radius)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// Grows the grid from detection `seed`; `None` unless it becomes exactly `cols x rows`.
fn grow(pts: &[Point2<f64>], seed: usize, cols: usize, rows: usize) -> Option<Vec<Point2<f64>>> {
    let s = pts[seed];
    // The four nearest other detections give two axes (and their opposites).
    let mut near: Vec<(usize, f64)> = pts
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != seed)
        .map(|(i, p)| (i, (p - s).norm()))
        .collect();
    near.sort_by(|a, b| a.1.total_cmp(&b.1));
    let a: Vector2<f64> = pts[near.first()?.0] - s;
    let b: Vector2<f64> = near
        .iter()
        .take(6)
        .map(|&(i, _)| pts[i] - s)
        .find(|v| (v.normalize().dot(&a.normalize())).abs() < 0.5)?;
    let mut grid: HashMap<(i32, i32), usize> = HashMap::new();
    let mut axes: HashMap<(i32, i32), (Vector2<f64>, Vector2<f64>)> = HashMap::new();
    grid.insert((0, 0), seed);
    axes.insert((0, 0), (a, b));
    let mut queue = VecDeque::from([(0i32, 0i32)]);
    while let Some((i, j)) = queue.pop_front() {
        let (ai, bj) = axes[&(i, j)];
        let p = pts[grid[&(i, j)]];
        for (di, dj, step) in [(1, 0, ai), (-1, 0, -ai), (0, 1, bj), (0, -1, -bj)] {
            let key = (i + di, j + dj);
            if grid.contains_key(&key) {
                continue;
            }
            let radius = step.norm() / 3.0;
            let Some(k) = nearest(pts, p + step, radius) else {
                continue;
            };
            if grid.values().any(|&v| v == k) {
                continue;
            }
            let found = pts[k] - p;
            let (na, nb) = if di != 0 {
                (found * f64::from(di), bj)
            } else {
                (ai, found * f64::from(dj))
            };
            grid.insert(key, k);
            axes.insert(key, (na, nb));
            queue.push_back(key);
            if grid.len() > cols * rows {
                return None;
            }
        }
    }
    let (imin, imax) = grid
        .keys()
        .fold((i32::MAX, i32::MIN), |m, k| (m.0.min(k.0), m.1.max(k.0)));
    let (jmin, jmax) = grid
        .keys()
        .fold((i32::MAX, i32::MIN), |m, k| (m.0.min(k.1), m.1.max(k.1)));
    let (ni, nj) = ((imax - imin + 1) as usize, (jmax - jmin + 1) as usize);
    if grid.len() != cols * rows {
        return None;
    }
    // Columns along the axis with `cols` corners.
    let swap = if (ni, nj) == (cols, rows) {
        false
    } else if (ni, nj) == (rows, cols) {
        true
    } else {
        return None;
    };
    let at = |c: usize, r: usize| -> Option<Point2<f64>> {
        let key = if swap {
            (imin + r as i32, jmin + c as i32)
        } else {
            (imin + c as i32, jmin + r as i32)
        };
        grid.get(&key).map(|&k| pts[k])
    };
    let mut out = Vec::with_capacity(cols * rows);
    for r in 0..rows {
        for c in 0..cols {
            out.push(at(c, r)?);
        }
    }
    // Orientation: the column axis must turn clockwise (on the image) into the row axis.
    let di = out[1] - out[0];
    let dj = out[cols] - out[0];
    if di.x * dj.y - di.y * dj.x < 0.0 {
        for r in 0..rows {
            out[r * cols..(r + 1) * cols].reverse();
        }
    }
    Some(out)
}
