//! Tests of `fusemap_radar_imager::backprojection_x86` (src/backprojection_x86.rs).

use fusemap_radar_imager::backprojection_x86::*;
use num_complex::Complex32;

/// The vector pass adds what the portable one adds, for bins inside the profile, at its
/// last interval, past it, negative and NaN, on a count that is not a multiple of eight.
#[test]
fn the_vector_pass_adds_what_sample_at_gives() {
    if !(is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")) {
        println!("no AVX2 and FMA here: the portable pass alone runs");
        return;
    }
    let profile: Vec<Complex32> = (0..40)
        .map(|k| {
            Complex32::new(
                (k as f32 * 0.7).sin(),
                (k as f32 * 0.3).cos() + 0.1 * k as f32,
            )
        })
        .collect();
    let mut bin: Vec<f32> = (0..77).map(|k| k as f32 * 0.531 - 1.3).collect();
    bin.extend([
        f32::NAN,
        38.999,
        39.0,
        38.0,
        0.0,
        -0.0,
        f32::INFINITY,
        -1e-7,
    ]);
    let n = bin.len();
    let wr: Vec<f32> = (0..n).map(|k| (k as f32 * 0.11).cos()).collect();
    let wi: Vec<f32> = (0..n).map(|k| (k as f32 * 0.17).sin()).collect();
    let start: Vec<Complex32> = (0..n).map(|k| Complex32::new(k as f32, -0.5)).collect();
    let mut want = start.clone();
    for v in 0..n {
        want[v] +=
            fusemap_radar_imager::range::sample_at(&profile, bin[v]) * Complex32::new(wr[v], wi[v]);
    }
    let mut got = start.clone();
    // SAFETY: AVX2 and FMA were found above.
    unsafe { accumulate(&profile, &bin, &wr, &wi, &mut got) };
    let mut builds = vec![got];
    if is_x86_feature_detected!("avx512f") {
        let mut wide = start;
        // SAFETY: AVX-512F was found.
        unsafe { accumulate_512(&profile, &bin, &wr, &wi, &mut wide) };
        builds.push(wide);
    }
    for got in builds {
        for v in 0..n {
            // FMA rounds once where the portable loop rounds twice: a few ulps of the sums.
            assert!(
                (got[v] - want[v]).norm() < 1e-5 * (1.0 + want[v].norm()),
                "voxel {v} bin {}: {} vs {}",
                bin[v],
                got[v],
                want[v]
            );
        }
    }
}
