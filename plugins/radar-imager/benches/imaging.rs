//! Imaging speed: range migration on seed 001's aperture, back projection's voxel-channel rate,
//! and CS-AMP on one frame of seed 003's size. The NumPy comparison of the range migration is
//! `bench/rma_vs_numpy.py`.

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fusemap_core::plugin::{RadarImager, VoxelGrid};
use fusemap_core::radar::SarCapture;
use fusemap_radar_imager::backprojection::BackProjection;
use fusemap_radar_imager::cs_amp::{Amp, AmpSettings};
use fusemap_radar_imager::rma::Rma;
use fusemap_sim::radar::arrays::iwr6843isk_vertical;
use fusemap_sim::radar::signal::add_noise;
use nalgebra::Point3;
use num_complex::Complex32;
use rand::SeedableRng;
use rayon::prelude::*;

/// Seed 001's scan: 325 positions 2 mm apart, 8 vertical virtual elements, three targets in
/// unit-variance noise.
fn seed001_capture() -> SarCapture {
    let array = iwr6843isk_vertical();
    let targets = [(0.75, 0.32, 0.0), (0.6, 0.15, 0.02), (0.9, 0.5, -0.02)]
        .map(|(x, y, z)| (Point3::new(x, y, z), 1000.0));
    common::capture(
        &common::seed001_chirp(),
        &array,
        &common::rail(325, 0.002),
        &targets,
        &common::no_errors(&array),
        1.0,
        1,
    )
}

fn bench(c: &mut Criterion) {
    let capture = seed001_capture();
    // The volume of bench/rma_vs_numpy.py: 101 x 151 x 17 voxels of 5 mm.
    let volume = VoxelGrid {
        origin: Point3::new(0.5, -0.05, -0.04),
        voxel: 0.005,
        dims: [101, 151, 17],
    };
    let mut group = c.benchmark_group("seed001_aperture");
    group.sample_size(10);
    group.bench_function("rma_325x8x256_to_101x151x17", |b| {
        b.iter(|| Rma::default().image(&capture, &volume).expect("rma"))
    });
    // Back projection: voxels x channels per second on a smaller volume.
    let small = VoxelGrid {
        origin: Point3::new(0.6, 0.1, -0.04),
        voxel: 0.005,
        dims: [40, 40, 17],
    };
    let voxel_channels = small.voxel_count().expect("grid") * 325 * 8;
    group.throughput(Throughput::Elements(voxel_channels as u64));
    group.bench_function("backprojection_voxel_channels", |b| {
        b.iter(|| {
            BackProjection::default()
                .image(&capture, &small)
                .expect("bp")
        })
    });
    group.finish();

    // CS-AMP on one frame: 256 range bins of 86 virtual channels on a 128-point grid.
    let (m, n, bins) = (86, 128, 256);
    let amp = Amp::new(m, n, AmpSettings::for_channels(m)).expect("amp");
    let mut rng = rand::rngs::StdRng::seed_from_u64(2);
    let frame: Vec<Vec<Complex32>> = (0..bins)
        .map(|b| {
            let mut y: Vec<Complex32> = (0..m)
                .map(|e| {
                    let f = 0.1 + 0.3 * (b % 7) as f64 / 7.0;
                    let p = std::f64::consts::TAU * f * e as f64;
                    Complex32::new(p.cos() as f32, p.sin() as f32) * 10.0
                })
                .collect();
            add_noise(&mut y, 1.0, &mut rng);
            y
        })
        .collect();
    let iterations: usize = frame.iter().map(|y| amp.solve(y).iterations).sum();
    println!(
        "cs_amp: {:.1} iterations per bin",
        iterations as f64 / bins as f64
    );
    let mut group = c.benchmark_group("cs_amp");
    group.sample_size(20);
    group.bench_function("frame_256_bins_86_channels_grid_128", |b| {
        b.iter(|| {
            frame
                .par_iter()
                .map(|y| amp.solve(y).iterations)
                .sum::<usize>()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
