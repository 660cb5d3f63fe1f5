//! Tests of `fusemap_radar_imager::backprojection` (src/backprojection.rs).

use fusemap_radar_imager::backprojection::*;
use fusemap_radar_imager::cpu::Build;
use num_complex::Complex32;

/// Every build this CPU runs sums what the portable one sums, on 203 voxels (not a whole
/// number of vectors), some of whose paths fall outside the profiles, with and without the
/// element pattern.
#[test]
fn every_build_sums_as_the_portable_one() {
    let chans: Vec<Channel> = (0..6)
        .map(|c| Channel {
            tx: [0.0, 0.01 * c as f32, 0.0],
            rx: [0.0, 0.01 * c as f32 + 0.004, 0.002],
            profile: (0..300)
                .map(|k| Complex32::from_polar(1.0 + (k % 7) as f32, 0.37 * k as f32 + c as f32))
                .collect(),
        })
        .collect();
    let focus = Focus {
        bins_per_metre: 200.0,
        pa: 201.3,
        pb: 0.4,
        spread: 1.0,
        pattern: 0.0,
        min_cos: 0.0,
    };
    let n = 203;
    let patterned = Focus {
        pattern: 1.5,
        min_cos: 0.1f32.powf(1.0 / 1.5),
        ..focus
    };
    let image = |build: Build, focus: Focus| {
        let mut scratch = Scratch::new(n);
        for (v, ((x, y), z)) in scratch.voxels(n).enumerate() {
            // Paths from 0.4 m to 1.9 m: bins 80 to 380, past the profiles for the last voxels.
            (*x, *y, *z) = (0.2 + 0.0037 * v as f32, 0.001 * (v % 11) as f32, 0.02);
        }
        let mut out = vec![Complex32::new(0.5, -0.5); n];
        build.accumulate(&chans, focus, &mut scratch, &mut out);
        out
    };
    for focus in [focus, patterned] {
        let want = image(Build::Portable, focus);
        assert!(
            want.iter().any(|v| *v == Complex32::new(0.5, -0.5)),
            "some voxels see nothing"
        );
        let mut builds = vec![Build::detect()];
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            builds.push(Build::Avx2);
        }
        for &build in &builds {
            let got = image(build, focus);
            for (v, (g, w)) in got.iter().zip(&want).enumerate() {
                // FMA rounds once where the portable build rounds twice; the phase polynomial
                // is good to 4e-6 either way: relative 1e-4 of a sum of 6 unit-size terms.
                assert!(
                    (g - w).norm() < 1e-4 * (1.0 + w.norm()),
                    "{build:?} voxel {v}: {g} vs {w}"
                );
            }
            println!("{build:?} agrees");
        }
    }
}
