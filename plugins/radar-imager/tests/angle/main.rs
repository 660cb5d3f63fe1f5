//! Angle processing: bicubic range-azimuth peaks (seed 000) and CS-AMP super-resolution
//! (seed 003) with its clarabel reference.

#[path = "../common/mod.rs"]
mod common;
mod l1_reference;

use common::*;
use fusemap_core::radar::Aperture;
use fusemap_radar_imager::cs_amp::cs_map;
use fusemap_radar_imager::cs_amp::{Amp, AmpSettings};
use fusemap_radar_imager::range::{RangeCompressor, RangeOptions};
use fusemap_radar_imager::range_azimuth::{linear_snapshot, range_azimuth_map};
use fusemap_radar_imager::window::Window;
use fusemap_sim::radar::arrays::iwr6843isk_azimuth;
use l1_reference::lasso;
use nalgebra::Point3;
use num_complex::{Complex32, Complex64};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};

/// 100 random targets between 0.5 and 2 m and +-40 degrees in front of seed 000's 2 TX x 4 RX
/// array: the raw 2D-FFT peak is quantised to a range bin (c / 2B = 3.8 cm) and an azimuth bin
/// (2/64 in sin theta); the bicubic peak must be at least 3 times closer on average.
#[test]
fn bicubic_peaks_beat_the_raw_fft_peak() {
    let chirp = seed001_chirp();
    let array = iwr6843isk_azimuth();
    let one = Aperture {
        positions: vec![Point3::origin()],
    };
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let (mut raw, mut fine) = (0.0, 0.0);
    for i in 0..100 {
        let r = rng.gen_range(0.5..2.0);
        let th: f64 = rng.gen_range(-40f64..40.0).to_radians();
        let t = Point3::new(r * th.cos(), r * th.sin(), -0.0012);
        let cap = capture(
            &chirp,
            &array,
            &one,
            &[(t, 1000.0)],
            &no_errors(&array),
            1.0,
            i,
        );
        let map = range_azimuth_map(&cap, 0, 64, Window::Hann).unwrap();
        let err = |p: fusemap_radar_imager::range_azimuth::Peak| (p.x - t.x).hypot(p.y - t.y);
        raw += err(map.raw_peak());
        fine += err(map.bicubic_peak());
    }
    println!(
        "mean error: raw FFT {:.2} mm, bicubic {:.2} mm",
        raw * 10.0,
        fine * 10.0
    ); // sums of 100, in m: x10 gives mm
    assert!(fine * 3.0 <= raw, "bicubic {fine} vs raw {raw}");
}

/// The AMP map and the FFT map of one capture put an off-axis target on the same side, at its
/// true position within one angle cell of the AMP grid (8 channels on 8 atoms: 2/8 in sin).
#[test]
fn amp_and_fft_maps_agree_on_an_off_axis_target() {
    let chirp = seed001_chirp();
    let array = iwr6843isk_azimuth();
    let one = Aperture {
        positions: vec![Point3::origin()],
    };
    let th = 0.5f64;
    let t = Point3::new(1.2 * th.cos(), 1.2 * th.sin(), -0.0012);
    let cap = capture(
        &chirp,
        &array,
        &one,
        &[(t, 1000.0)],
        &no_errors(&array),
        1.0,
        3,
    );
    let fft = range_azimuth_map(&cap, 0, 64, Window::Hann)
        .unwrap()
        .bicubic_peak();
    let snap = linear_snapshot(&cap, 0).unwrap();
    let rc = RangeCompressor::new(
        &chirp,
        RangeOptions {
            upsample: 1,
            ..Default::default()
        },
    )
    .unwrap();
    let amp = cs_map(
        &snap,
        &rc,
        8,
        AmpSettings::for_channels(8),
        chirp.centre_wavelength_m(),
    )
    .unwrap()
    .raw_peak();
    assert!((fft.azimuth - th).abs() < 0.02, "FFT {:?}", fft);
    assert!((amp.azimuth.sin() - th.sin()).abs() < 0.25, "AMP {:?}", amp);
}

const M: usize = 86;
const N: usize = 512;

/// Unit-amplitude channels of targets at grid frequencies `f` (bins of N) with phases `ph`.
fn channels(f: &[(f64, f64)], snr_db: f64, rng: &mut impl Rng) -> Vec<Complex32> {
    let sd = 10f64.powf(-snr_db / 20.0) / std::f64::consts::SQRT_2;
    let noise = Normal::new(0.0, sd).unwrap();
    (0..M)
        .map(|m| {
            let s: Complex64 = f
                .iter()
                .map(|&(fr, ph)| {
                    Complex64::from_polar(
                        1.0,
                        std::f64::consts::TAU * fr * m as f64 / N as f64 + ph,
                    )
                })
                .sum();
            Complex32::new(
                (s.re + noise.sample(rng)) as f32,
                (s.im + noise.sample(rng)) as f32,
            )
        })
        .collect()
}

/// Two local maxima, each within a quarter resolution of its target, with a dip of at least
/// 3 dB below the weaker between them.
fn resolved(img: &[f32], f1: f64, f2: f64) -> bool {
    let res = N as f64 / M as f64;
    let db: Vec<f64> = img
        .iter()
        .map(|v| 10.0 * (f64::from(*v) + 1e-20).log10())
        .collect();
    let top = db.iter().cloned().fold(f64::MIN, f64::max);
    let maxima: Vec<usize> = (1..N - 1)
        .filter(|&i| db[i] >= db[i - 1] && db[i] >= db[i + 1] && db[i] > top - 15.0)
        .collect();
    let best = |f: f64| {
        maxima
            .iter()
            .copied()
            .filter(|&i| (i as f64 - f).abs() <= 0.25 * res)
            .max_by(|a, b| db[*a].total_cmp(&db[*b]))
    };
    let (Some(a), Some(c)) = (best(f1), best(f2)) else {
        return false;
    };
    if a == c {
        return false;
    }
    let dip = db[a.min(c)..=a.max(c)]
        .iter()
        .cloned()
        .fold(f64::MAX, f64::min);
    db[a].min(db[c]) - dip >= 3.0
}

/// Two equal targets half the FFT resolution (N / M bins) apart, 60 degrees out of phase, at
/// 20 dB SNR per channel, over 100 noise draws. (On-grid l1 is sensitive to where the targets
/// fall between atoms: with the pair at 200.3 instead of 205.1 AMP resolves 13 of 100; see
/// docs/algorithms/radar-imaging.md.)
#[test]
fn amp_resolves_targets_the_fft_cannot() {
    let amp = Amp::new(
        M,
        N,
        AmpSettings {
            tolerance: 0.0,
            ..AmpSettings::for_channels(M)
        },
    )
    .unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let (f1, f2) = (205.1, 205.1 + 0.5 * N as f64 / M as f64);
    let (mut by_amp, mut by_fft) = (0, 0);
    let mut buf = vec![Complex32::new(0.0, 0.0); N];
    for _ in 0..100 {
        let y = channels(
            &[(f1, 0.0), (f2, std::f64::consts::FRAC_PI_3)],
            20.0,
            &mut rng,
        );
        let x = amp.solve(&y).x;
        // Atom n of A is the tone at frequency n (A is the inverse DFT).
        by_amp += usize::from(resolved(
            &x.iter().map(|v| v.norm_sqr()).collect::<Vec<_>>(),
            f1,
            f2,
        ));
        amp.adjoint(&y, &mut buf);
        by_fft += usize::from(resolved(
            &buf.iter().map(|v| v.norm_sqr()).collect::<Vec<_>>(),
            f1,
            f2,
        ));
    }
    println!("resolved: AMP {by_amp}/100, FFT {by_fft}/100");
    assert!(by_amp >= 90 && by_fft < 10, "AMP {by_amp}, FFT {by_fft}");
}

/// AMP on a 24-channel, 64-point problem with three targets, and the largest difference of
/// its estimate from clarabel's LASSO solution at `epsilon = tau (1 - s / M)`, `s` the
/// support of the returned estimate (entries over 1e-6 of its peak: the damped remnant of an
/// entry the threshold zeroed halves every iteration), with the LASSO solution's peak.
fn amp_against_lasso(
    settings: AmpSettings,
) -> (f64, f64, fusemap_radar_imager::cs_amp::AmpSolution) {
    let (m, n) = (24, 64);
    let amp = Amp::new(m, n, settings).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(9);
    let noise = Normal::new(0.0, 0.05).unwrap();
    let y: Vec<Complex32> = (0..m)
        .map(|k| {
            let s: Complex64 = [(10.0, 1.0), (30.0, 0.6), (47.0, 0.8)]
                .iter()
                .map(|&(f, a)| {
                    Complex64::from_polar(a, std::f64::consts::TAU * f * k as f64 / n as f64)
                })
                .sum();
            Complex32::new(
                (s.re + noise.sample(&mut rng)) as f32,
                (s.im + noise.sample(&mut rng)) as f32,
            )
        })
        .collect();
    let sol = amp.solve(&y);
    let peak = sol.x.iter().map(|v| v.norm()).fold(0.0f32, f32::max);
    let support = sol.x.iter().filter(|v| v.norm() > 1e-6 * peak).count();
    let eps = f64::from(sol.tau) * (1.0 - support as f64 / m as f64);
    // The dense A: A[k][j] = exp(j 2 pi k j / n) / sqrt(m).
    let a: Vec<Complex64> = (0..m * n)
        .map(|i| {
            Complex64::from_polar(
                1.0 / (m as f64).sqrt(),
                std::f64::consts::TAU * ((i / n) * (i % n)) as f64 / n as f64,
            )
        })
        .collect();
    let yd: Vec<Complex64> = y
        .iter()
        .map(|v| Complex64::new(v.re.into(), v.im.into()))
        .collect();
    let reference = lasso(&a, m, n, &yd, eps).unwrap();
    let scale = reference.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let worst = sol
        .x
        .iter()
        .zip(&reference)
        .map(|(p, q)| (Complex64::new(p.re.into(), p.im.into()) - q).norm())
        .fold(0.0, f64::max);
    println!(
        "AMP ({} iterations) vs clarabel: largest difference {worst:.2e} of the peak {scale:.3}",
        sol.iterations
    );
    (worst, scale, sol)
}

/// AMP's fixed point solves the LASSO with epsilon = tau (1 - b): run to convergence, it
/// matches clarabel to 1e-4 of the peak (2e-7 seen: f32 arithmetic and the interior point's
/// own tolerance).
#[test]
fn amp_agrees_with_the_interior_point_lasso() {
    let settings = AmpSettings {
        max_iterations: 2000,
        tolerance: 1e-7,
        ..AmpSettings::for_channels(24)
    };
    let (worst, scale, sol) = amp_against_lasso(settings);
    assert!(sol.iterations < 2000, "AMP did not converge");
    assert!(
        worst < 1e-4 * scale,
        "AMP differs from clarabel by {worst} (peak {scale})"
    );
}

/// With its default stopping rule (36 iterations here) AMP must already sit within 1e-3 of
/// the peak of a LASSO solution: the Onsager term counts the support of the thresholded
/// estimate, not of the damped iterate, whose zeroed entries halve every iteration and would
/// keep counting for about 150 of them (counted so, `b` was 5 / 24 against a support of 3,
/// and the estimate 6e-3 of the peak from the LASSO's).
#[test]
fn amp_at_its_default_iterations_solves_the_lasso() {
    let settings = AmpSettings::for_channels(24);
    let (worst, scale, sol) = amp_against_lasso(settings);
    assert!(sol.iterations < settings.max_iterations, "AMP hit its cap");
    assert!(
        worst < 1e-3 * scale,
        "AMP after {} iterations differs from clarabel by {worst} (peak {scale})",
        sol.iterations
    );
}

/// Targets `(range m, azimuth rad)` in the x-y plane of the array.
const MAP_TARGETS: [(f64, f64); 3] = [(0.9, -0.45), (1.6, 0.1), (2.7, 0.5)];

/// The detected peak nearest each target must be within half a range bin (`c / 2B`) and half
/// an azimuth bin (`lambda / (64 d)` in sine for the element spacing `d`) of it; the targets'
/// azimuth sidelobes are not reported.
fn check_map_peaks(
    peaks: &[fusemap_radar_imager::range_azimuth_peaks::MapPeak],
    chirp: &fusemap_core::radar::ChirpConfig,
) {
    let rx = iwr6843isk_azimuth().rx;
    let bin = chirp.range_resolution_m();
    let sine_bin = chirp.centre_wavelength_m() / (64.0 * (rx[1] - rx[0]).norm());
    for &(r, az) in &MAP_TARGETS {
        let p = peaks
            .iter()
            .map(|m| m.peak)
            .min_by(|a, b| {
                let e = |p: &fusemap_radar_imager::range_azimuth::Peak| {
                    (p.range - r).abs() + (p.azimuth - az).abs()
                };
                e(a).total_cmp(&e(b))
            })
            .unwrap();
        assert!((p.range - r).abs() < bin / 2.0, "range {r}: {p:?}");
        assert!(
            (p.azimuth.sin() - az.sin()).abs() < sine_bin / 2.0,
            "azimuth {az}: {p:?}"
        );
    }
    // Noise false alarms: at most the CFAR rate times the map's cells, plus 3.
    let cells = 1e-4 * (chirp.samples * 64) as f64;
    assert!(
        peaks.len() as f64 <= MAP_TARGETS.len() as f64 + cells + 3.0,
        "{} peaks",
        peaks.len()
    );
}

/// A single scan position (the rail at rest) is enough for seed 000's detection: the map's
/// CFAR finds every target.
#[test]
fn a_one_position_scan_gives_its_targets() {
    use fusemap_radar_imager::range_azimuth_peaks::MapDetector;
    let chirp = seed001_chirp();
    let array = iwr6843isk_azimuth();
    let one = Aperture {
        positions: vec![Point3::origin()],
    };
    let scene: Vec<(Point3<f64>, f64)> = MAP_TARGETS
        .iter()
        .map(|&(r, az)| (Point3::new(r * az.cos(), r * az.sin(), -0.0012), 1000.0))
        .collect();
    let cap = capture(&chirp, &array, &one, &scene, &no_errors(&array), 1.0, 5);
    let map = range_azimuth_map(&cap, 0, 64, Window::Hann).unwrap();
    let peaks = MapDetector::default().detect(&map).unwrap();
    check_map_peaks(&peaks, &chirp);
}

/// A frame capture of the full IWR6843ISK (TX2's raised pairs are left out of the azimuth row):
/// each loop's map averaged over the frame, then the same detection.
#[test]
fn a_frame_capture_gives_its_targets_on_the_azimuth_row() {
    use fusemap_radar_imager::range_azimuth::frame_range_azimuth_map;
    use fusemap_radar_imager::range_azimuth_peaks::MapDetector;
    let chirp = seed001_chirp();
    let array = fusemap_sim::radar::arrays::iwr6843isk();
    let scene: Vec<_> = MAP_TARGETS
        .iter()
        .map(|&(r, az)| {
            (
                Point3::new(r * az.cos(), r * az.sin(), 0.0),
                nalgebra::Vector3::zeros(),
                1000.0,
            )
        })
        .collect();
    let cap = frame_capture(&chirp, &array, 8, &scene, 3.0, 6);
    let map = frame_range_azimuth_map(&cap, 0, 64, Window::Hann).unwrap();
    let peaks = MapDetector::default().detect(&map).unwrap();
    check_map_peaks(&peaks, &chirp);
    assert!(frame_range_azimuth_map(&cap, 1, 64, Window::Hann).is_err());
}
