//! Tests of `fusemap_radar_lidar::radar_peaks` (src/radar_peaks.rs).

use fusemap_core::plugin::RadarVolume;
use fusemap_core::plugin::VoxelGrid;
use fusemap_radar_lidar::radar_peaks::*;
use nalgebra::Point3;
use num_complex::Complex32;

/// A volume of Gaussian blobs `(centre, amplitude, width)`.
fn blobs(grid: VoxelGrid, blobs: &[(Point3<f64>, f64, f64)]) -> RadarVolume {
    let [nx, ny, nz] = grid.dims;
    let data = (0..nx * ny * nz)
        .map(|n| {
            let p = grid.centre(n % nx, n / nx % ny, n / (nx * ny));
            let v: f64 = blobs
                .iter()
                .map(|(c, a, w)| a * (-(p - c).norm_squared() / (2.0 * w * w)).exp())
                .sum();
            Complex32::new(v as f32 + 1e-6, 0.0)
        })
        .collect();
    RadarVolume::new(grid, data).unwrap()
}

#[test]
fn peaks_are_found_strongest_first_and_refined_below_the_voxel() {
    let grid = VoxelGrid {
        origin: Point3::new(1.0, -0.3, -0.2),
        voxel: 0.01,
        dims: [40, 60, 40],
    };
    let a = Point3::new(1.2037, -0.1012, 0.0044);
    let b = Point3::new(1.3121, 0.1568, -0.0533);
    let v = blobs(grid, &[(a, 1.0, 0.02), (b, 0.5, 0.015)]);
    let p = radar_peaks(&v, &PeakSettings::default()).unwrap();
    assert_eq!(p.len(), 2);
    // A Gaussian's log is a parabola: the vertex is exact up to float rounding.
    assert!((p[0].position - a).norm() < 1e-4, "{:?}", p[0]);
    assert!((p[1].position - b).norm() < 1e-4, "{:?}", p[1]);
    assert!((p[0].level_db - p[1].level_db - 6.0).abs() < 0.5);
}

#[test]
fn weak_and_crowded_peaks_are_dropped_and_bad_volumes_refused() {
    let grid = VoxelGrid {
        origin: Point3::origin(),
        voxel: 0.01,
        dims: [30, 30, 30],
    };
    let v = blobs(
        grid,
        &[
            (Point3::new(0.1, 0.1, 0.1), 1.0, 0.01),
            // 40 dB down: below the dynamic range.
            (Point3::new(0.2, 0.2, 0.2), 0.01, 0.01),
            // 3 cm from the first: within the separation.
            (Point3::new(0.13, 0.1, 0.1), 0.5, 0.005),
        ],
    );
    let p = radar_peaks(&v, &PeakSettings::default()).unwrap();
    assert_eq!(p.len(), 1, "{p:?}");
    let flat = VoxelGrid {
        dims: [30, 30, 2],
        ..grid
    };
    let v = RadarVolume::new(flat, vec![Complex32::new(1.0, 0.0); 1800]).unwrap();
    assert!(radar_peaks(&v, &PeakSettings::default()).is_err());
    let mut data = vec![Complex32::new(1.0, 0.0); 27_000];
    data[5] = Complex32::new(f32::NAN, 0.0);
    let v = RadarVolume::new(grid, data).unwrap();
    assert!(radar_peaks(&v, &PeakSettings::default()).is_err());
}
