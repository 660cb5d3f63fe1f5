//! Tests of `fusemap_radar_imager::stolt` (src/stolt.rs).

use fusemap_radar_imager::axis_fft::{AxisTransform, signed};
use fusemap_radar_imager::cpu::Build;
use fusemap_radar_imager::interp::cubic;
use fusemap_radar_imager::stolt::*;
use num_complex::Complex32;

/// A small slab set: `nz` nodes of `n` samples for three `k_y`, `nkz` outputs of a z
/// transform of period `plan` (a direct sum or an FFT, as its cost decides), the physical
/// steering `exp(j k_z dz)` to two heights.
fn case(plan: usize, run: impl Fn(&Stolt, &[Complex32])) {
    let (nz, n, nkz, heights, spacing) = (4, 32, 16, 2, 0.002);
    let data: Vec<Complex32> = (0..3 * nz * n)
        .map(|i| Complex32::new((i as f32 * 0.3).sin(), (i as f32 * 0.7).cos()))
        .collect();
    let z_transform = AxisTransform::new(nz, plan, nkz);
    let kz: Vec<f64> = (0..nkz)
        .map(|q| std::f64::consts::TAU * signed(q, nkz) as f64 / (plan as f64 * spacing))
        .collect();
    let steering = kz
        .iter()
        .flat_map(|k| [0.003, -0.011].map(|dz| Complex32::from_polar(1.0, (k * dz) as f32)))
        .collect();
    let stolt = Stolt {
        data: &data,
        samples: n,
        ky: vec![0.0, 50.0, -50.0],
        kz,
        k0: 1000.0,
        dk: 10.0,
        k_last: 1310.0,
        kx_min: 1990.0,
        dkx: 20.0,
        band: 40,
        r0: 0.3,
        xc: 0.5,
        steering,
        heights,
        z_transform: &z_transform,
    };
    run(&stolt, &data);
}

/// The mapping written out plainly: each `(k_y, k_z)` line formed by the DFT over the
/// nodes, `sum_a s_a exp(-j 2 pi f a / plan)`, interpolated at every k_x sample whose `k`
/// lies in the sweep, rotated, weighted and steered to each height.
fn reference(stolt: &Stolt, data: &[Complex32], plan: usize) -> Vec<Complex32> {
    let (n, nkz, band, heights) = (stolt.samples, stolt.kz.len(), stolt.band, stolt.heights);
    let nz = data.len() / (3 * n);
    let mut out = vec![Complex32::new(0.0, 0.0); 3 * heights * band];
    for (qy, ky) in stolt.ky.iter().enumerate() {
        for (qz, kz) in stolt.kz.iter().enumerate() {
            let f = signed(qz, nkz) as f64;
            let line: Vec<Complex32> = (0..n)
                .map(|k| {
                    (0..nz)
                        .map(|a| {
                            let p = -std::f64::consts::TAU * f * a as f64 / plan as f64;
                            data[(qy * nz + a) * n + k] * Complex32::from_polar(1.0, p as f32)
                        })
                        .sum()
                })
                .collect();
            // Every k_x cell overlapping the support [sqrt(4 k0^2 - kappa^2),
            // sqrt(4 k1^2 - kappa^2)], weighted by its overlap, the line read at the
            // nearest k of the sweep.
            let kappa2 = ky * ky + kz * kz;
            let lo = (4.0 * stolt.k0 * stolt.k0 - kappa2).max(0.0).sqrt();
            let hi = (4.0 * stolt.k_last * stolt.k_last - kappa2).max(0.0).sqrt();
            for m in 0..band {
                let kx = stolt.kx_min + m as f64 * stolt.dkx;
                let cell = (kx - 0.5 * stolt.dkx, kx + 0.5 * stolt.dkx);
                let overlap = (cell.1.min(hi) - cell.0.max(lo)) / stolt.dkx;
                if overlap <= 0.0 {
                    continue;
                }
                let k = 0.5 * (kx * kx + kappa2).sqrt();
                let at = (((k - stolt.k0) / stolt.dk) as f32).clamp(0.0, (n - 1) as f32);
                let phase = kx * stolt.r0 - 2.0 * k * stolt.xc;
                let weight = kx / (2.0 * k) * overlap.min(1.0);
                let rotation = Complex32::from_polar(weight as f32, phase as f32);
                let v = cubic(&line, at).unwrap() * rotation;
                for zq in 0..heights {
                    out[(qy * heights + zq) * band + m] += v * stolt.steering[qz * heights + zq];
                }
            }
        }
    }
    out
}

/// Both z transforms (the FFT of a period of 16 and the direct sum over a period of 64,
/// with its mirrored pairs and the unpaired zero and Nyquist outputs) map as the plain
/// sum does, in every build this CPU runs (to f32 rounding: the phases are f32, and FMA
/// rounds once where the portable build rounds twice).
#[test]
fn every_path_and_build_maps_as_the_plain_sum() {
    for (plan, direct) in [(16, false), (64, true)] {
        case(plan, |stolt, data| {
            assert_eq!(stolt.z_transform.direct_weights().is_some(), direct);
            let want = reference(stolt, data, plan);
            let scale = want.iter().map(|v| v.norm()).fold(0.0, f32::max);
            assert!(scale > 1.0, "the slabs map to something");
            for build in [Build::Portable, Build::detect()] {
                let got = stolt.spectrum(build);
                for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                    assert!(
                        (g - w).norm() < 2e-4 * scale,
                        "{plan} {build:?} {i}: {g} vs {w}"
                    );
                }
            }
        });
    }
}
