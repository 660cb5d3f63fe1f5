//! Tests of `fusemap_multispectral::demosaic` (src/demosaic.rs).

use fusemap_multispectral::demosaic::*;
use fusemap_multispectral::mosaic::Mosaic;
use fusemap_multispectral::reflectance::ReflectanceMosaic;

/// A cube whose bands share an edge (a vertical step at x = 20) on smooth spectra.
fn scene(w: usize, h: usize) -> Vec<f32> {
    let mut cube = vec![0f32; w * h * 9];
    for y in 0..h {
        for x in 0..w {
            for b in 0..9 {
                let smooth =
                    0.3 + 0.1 * ((x as f32 * 0.05 + y as f32 * 0.03 + b as f32 * 0.4).sin());
                let step = if x >= 20 { 0.25 + 0.01 * b as f32 } else { 0.0 };
                cube[(y * w + x) * 9 + b] = smooth + step;
            }
        }
    }
    cube
}

fn mosaic_of(cube: &[f32], w: usize, h: usize, m: &Mosaic) -> ReflectanceMosaic {
    let values = (0..w * h)
        .map(|i| cube[i * 9 + m.band_at(i % w, i / w)])
        .collect();
    ReflectanceMosaic {
        width: w,
        height: h,
        values,
    }
}

/// PSNR (peak 1) over the pixels `keep` selects, away from the image border.
fn psnr(a: &[f32], b: &[f32], w: usize, h: usize, keep: impl Fn(usize, usize) -> bool) -> f64 {
    let (mut se, mut n) = (0f64, 0usize);
    for y in 3..h - 3 {
        for x in 3..w - 3 {
            if !keep(x, y) {
                continue;
            }
            for k in 0..9 {
                let i = (y * w + x) * 9 + k;
                se += f64::from(a[i] - b[i]).powi(2);
                n += 1;
            }
        }
    }
    10.0 * (n as f64 / se).log10()
}

/// Smooth areas come back above 40 dB with either method (the bilinear error of a
/// sinusoid of period 125 px sampled every 3 px is below 1e-3; PPID's refinement adds a
/// little high-pass noise: 49 dB); at the edge PPID, which keeps the edge at full
/// resolution, is at least 6 dB better than bilinear (measured 29.8 against 20.2 dB).
#[test]
fn bilinear_and_ppid_reproduce_a_cube_and_ppid_wins_at_edges() {
    let (w, h) = (48, 36);
    let m = Mosaic::nine_band();
    let truth = scene(w, h);
    let raw = mosaic_of(&truth, w, h, &m);
    let bil = demosaic(&raw, &m, Method::Bilinear);
    let ppid = demosaic(&raw, &m, Method::Ppid);
    let flat = |x: usize, _| !(16..=24).contains(&x);
    let edge = |x: usize, _| (18..=21).contains(&x);
    let (sb, sp) = (
        psnr(&bil, &truth, w, h, flat),
        psnr(&ppid, &truth, w, h, flat),
    );
    let (eb, ep) = (
        psnr(&bil, &truth, w, h, edge),
        psnr(&ppid, &truth, w, h, edge),
    );
    println!(
        "smooth: bilinear {sb:.1} dB, PPID {sp:.1} dB; edge: bilinear {eb:.1} dB, PPID {ep:.1} dB"
    );
    assert!(sb > 40.0 && sp > 40.0);
    assert!(ep > eb + 6.0);
}

#[test]
fn masked_samples_are_skipped() {
    let m = Mosaic::nine_band();
    let mut raw = ReflectanceMosaic {
        width: 9,
        height: 9,
        values: vec![0.5; 81],
    };
    raw.values[40] = f32::NAN;
    let cube = demosaic(&raw, &m, Method::Bilinear);
    // Pixel (4, 4) carries band 4 and is the only band-4 sample within two pixels of
    // itself: that one value stays unknown, every other one is the flat 0.5.
    for (i, v) in cube.iter().enumerate() {
        if i == 40 * 9 + 4 {
            assert!(v.is_nan());
        } else {
            assert!((v - 0.5).abs() < 1e-6, "{i}: {v}");
        }
    }
}
