//! Multistatic-to-monostatic conversion (seed 001 section 4.2.1) and the equalisation of
//! overlapping virtual positions (seed 002 section 4.1).
//!
//! Each TX-RX pair is replaced by a monostatic transceiver at its midpoint `A = (TX + RX) / 2`.
//! The bistatic path `|P - TX| + |P - RX|` exceeds the monostatic `2 |P - A|` by
//! `delta = |Q - TX| + |Q - RX| - 2 d_ref` for a point `Q = A + d_ref x` straight ahead; removing
//! that extra delay, `s(t) exp(-j 2 pi (f0 + S t) delta / c)`, makes the conversion exact at the
//! reference distance `d_ref` and leaves an error of order `|TX - RX|^2 (1/d - 1/d_ref)` elsewhere.
//! The monostatic samples are then placed on a regular grid in the aperture plane (x constant);
//! where several pairs and scan positions land on the same node they are averaged, dividing by
//! the multiplicity as FUSEN does for the cascade's overlapping channels.

use crate::range::delay_removal;
use fusemap_core::radar::SarCapture;
use fusemap_core::{CoreError, Result};
use nalgebra::{Point3, Vector3};
use num_complex::Complex32;

/// Monostatic samples on a regular `(y, z)` grid in the plane `x = plane_x`.
#[derive(Debug, Clone, PartialEq)]
pub struct MonostaticGrid {
    pub plane_x: f64,
    /// First node and spacing along y and z; a single node along an axis has spacing 0.
    pub y0: f64,
    pub dy: f64,
    pub ny: usize,
    pub z0: f64,
    pub dz: f64,
    pub nz: usize,
    /// Fast-time samples per node.
    pub samples: usize,
    /// `[iy][iz][sample]`; empty nodes are zero.
    pub data: Vec<Complex32>,
    /// How many pairs were averaged at each node, `[iy][iz]`.
    pub multiplicity: Vec<u32>,
}

/// The regular axis through sorted coordinates: first value, spacing and count, if every value
/// lies within `tol` of a node.
pub fn regular_axis(values: &[f64], tol: f64) -> Option<(f64, f64, usize)> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let mut unique: Vec<f64> = Vec::new();
    for x in v {
        if unique.last().is_none_or(|u| x - u > tol) {
            unique.push(x);
        }
    }
    let first = unique[0];
    if unique.len() == 1 {
        return Some((first, 0.0, 1));
    }
    let step = unique
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    let count = ((unique[unique.len() - 1] - first) / step).round() as usize + 1;
    let on_grid = unique.iter().all(|u| {
        let i = ((u - first) / step).round();
        (u - (first + i * step)).abs() <= tol
    });
    (on_grid && count <= 1 << 16).then_some((first, step, count))
}

/// Converts a capture to a gridded monostatic aperture, exact at `reference_distance` metres.
pub fn to_monostatic(capture: &SarCapture, reference_distance: f64) -> Result<MonostaticGrid> {
    capture.validate()?;
    if !(reference_distance.is_finite() && reference_distance > 0.0) {
        return Err(CoreError::invalid(
            "reference distance",
            format!("{reference_distance} m must be finite and > 0"),
        ));
    }
    let chirp = capture.chirp;
    let lambda = chirp.centre_wavelength_m();
    let tol = lambda / 20.0;
    let a = &capture.array;
    let mut pairs: Vec<(usize, usize, usize, Point3<f64>, f64)> = Vec::new();
    for (k, pos) in capture.aperture.positions.iter().enumerate() {
        for (t, tx) in a.tx.iter().enumerate() {
            for (r, rx) in a.rx.iter().enumerate() {
                let (tx, rx) = (pos + tx.coords, pos + rx.coords);
                let mid = nalgebra::center(&tx, &rx);
                let q = mid + Vector3::x() * reference_distance;
                let delta = (q - tx).norm() + (q - rx).norm() - 2.0 * reference_distance;
                pairs.push((k, t, r, mid, delta));
            }
        }
    }
    let xs: Vec<f64> = pairs.iter().map(|p| p.3.x).collect();
    let plane_x = xs.iter().sum::<f64>() / xs.len() as f64;
    if xs.iter().any(|x| (x - plane_x).abs() > tol) {
        return Err(CoreError::invalid(
            "SAR capture",
            "the virtual aperture is not planar (x varies by more than lambda/20); use backprojection",
        ));
    }
    let ys: Vec<f64> = pairs.iter().map(|p| p.3.y).collect();
    let zs: Vec<f64> = pairs.iter().map(|p| p.3.z).collect();
    let irregular = |axis: &str| {
        CoreError::invalid(
            "SAR capture",
            format!(
                "the virtual positions along {axis} are not on a regular grid (within lambda/20); use backprojection"
            ),
        )
    };
    let (y0, dy, ny) = regular_axis(&ys, tol).ok_or_else(|| irregular("y"))?;
    let (z0, dz, nz) = regular_axis(&zs, tol).ok_or_else(|| irregular("z"))?;
    let n = chirp.samples;
    let mut data = vec![Complex32::new(0.0, 0.0); ny * nz * n];
    let mut multiplicity = vec![0u32; ny * nz];
    let node = |v: f64, v0: f64, d: f64| {
        if d > 0.0 {
            ((v - v0) / d).round() as usize
        } else {
            0
        }
    };
    for &(k, t, r, mid, delta) in &pairs {
        let (iy, iz) = (node(mid.y, y0, dy), node(mid.z, z0, dz));
        let cell = iy * nz + iz;
        multiplicity[cell] += 1;
        let Some(s) = capture.cube.scan_samples(k, t, r) else {
            continue;
        };
        let out = &mut data[cell * n..(cell + 1) * n];
        for ((o, v), w) in out.iter_mut().zip(s).zip(delay_removal(&chirp, delta)) {
            *o += v * Complex32::new(w.re as f32, w.im as f32);
        }
    }
    for (cell, &m) in multiplicity.iter().enumerate() {
        if m > 1 {
            for v in &mut data[cell * n..(cell + 1) * n] {
                *v /= m as f32;
            }
        }
    }
    Ok(MonostaticGrid {
        plane_x,
        y0,
        dy,
        ny,
        z0,
        dz,
        nz,
        samples: n,
        data,
        multiplicity,
    })
}
