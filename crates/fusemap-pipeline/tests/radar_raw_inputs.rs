//! `radar detect` and `radar image --imager range-azimuth` on captures as TI users record
//! them: a `.cfg` beside an OpenRadar-layout `.npy` cube (loops x virtual channels x samples,
//! int16 stored as uint16) and a DCA1000 `.bin`, with targets in the far half of the complex
//! range axis; and a SAR capture of one scan position.

use fusemap_core::radar::{ChirpConfig, Detection};
use fusemap_core::radar_arrays::iwr1642boost;
use fusemap_pipeline::radar_job::detect_frames;
use fusemap_pipeline::ti_frames::TiOptions;
use fusemap_sim::radar::signal::{Echo, add_pair};
use nalgebra::{Point3, Vector3};
use num_complex::Complex32;
use std::path::Path;

/// An IWR1642BOOST profile: 77 GHz, 60 MHz/us, 128 complex samples at 5 Msps (12.5 m of
/// complex range axis, 6.25 m of it a real capture would keep), TX1 then TX2, 4 RX, 128 loops,
/// 100 ms frames.
const CFG: &str = "\
% IWR1642BOOST, TDM-MIMO TX1/TX2
sensorStop
flushCfg
dfeDataOutputMode 1
channelCfg 15 3 0
adcCfg 2 1
adcbufCfg -1 0 1 1 1
profileCfg 0 77 7 3 30 0 0 60 1 128 5000 0 0 30
chirpCfg 0 0 0 0 0 0 0 1
chirpCfg 1 1 0 0 0 0 0 2
frameCfg 0 1 128 0 100 1 0
sensorStart
";

const LOOPS: usize = 128;

fn chirp() -> ChirpConfig {
    ChirpConfig {
        start_frequency_hz: 77e9,
        slope_hz_per_s: 60e12,
        sample_rate_hz: 5e6,
        samples: 128,
        idle_time_s: 7e-6,
        ramp_end_time_s: 30e-6,
        adc_start_time_s: 3e-6,
    }
}

/// Targets (range m, azimuth deg, radial velocity m/s), two beyond 6.25 m.
const TARGETS: [(f64, f64, f64); 3] = [(3.1, -20.0, 1.2), (8.3, 10.0, -2.5), (10.7, 25.0, 3.7)];

/// One frame of [`TARGETS`], `[loop][tx][rx][sample]`: see [`frame_of`].
fn frame() -> Vec<Complex32> {
    frame_of(&TARGETS)
}

/// One frame of targets `(range, azimuth deg, radial velocity)`, `[loop][tx][rx][sample]`,
/// quantised to int16 as the ADC gives it: chirp `(l, t)` sees each target where it is
/// `(2 l + t)(idle + ramp end)` after the first chirp.
fn frame_of(targets: &[(f64, f64, f64)]) -> Vec<Complex32> {
    let array = iwr1642boost();
    let c = chirp();
    let period = c.idle_time_s + c.ramp_end_time_s;
    let mut out = Vec::new();
    for l in 0..LOOPS {
        for (t, tx) in array.tx.iter().enumerate() {
            let time = (2 * l + t) as f64 * period;
            let echoes: Vec<Echo> = targets
                .iter()
                .map(|&(r, az, v)| {
                    let u = Vector3::new(az.to_radians().cos(), az.to_radians().sin(), 0.0);
                    Echo {
                        position: Point3::from(u * (r + v * time)),
                        // 200 ADC counts at every range (the echo falls as 1 / r^2).
                        strength: 200.0 * r * r,
                        phase: 0.0,
                    }
                })
                .collect();
            for rx in &array.rx {
                let mut s = vec![Complex32::new(0.0, 0.0); c.samples];
                add_pair(&c, tx, rx, &echoes, 1.0, 0.0, 0.0, 0.0, &mut s);
                out.extend(s.iter().map(|v| Complex32::new(v.re.round(), v.im.round())));
            }
        }
    }
    out
}

/// The detection nearest each target must be within half a bin of it: half a range bin,
/// half a Doppler bin, and half an angle-FFT bin in sine (64 bins over the 8-element half-
/// wavelength array: 2 / 64 in sine).
fn check(detections: &[Detection]) {
    let c = chirp();
    let range_bin = c.max_range_m() / c.samples as f64;
    let lambda = c.centre_wavelength_m();
    let doppler_bin = lambda / (2.0 * LOOPS as f64 * 2.0 * (c.idle_time_s + c.ramp_end_time_s));
    for &(r, az, v) in &TARGETS {
        let d = detections
            .iter()
            .min_by(|a, b| {
                let cost = |d: &Detection| (d.range - r).abs() + (d.radial_velocity - v).abs();
                cost(a).total_cmp(&cost(b))
            })
            .unwrap();
        assert!((d.range - r).abs() < range_bin / 2.0, "range {r}: {d:?}");
        assert!(
            (d.radial_velocity - v).abs() < doppler_bin / 2.0,
            "velocity {v}: {d:?} (bin {doppler_bin})"
        );
        let rx = iwr1642boost().rx;
        let sine_bin = lambda / ((rx[1] - rx[0]).norm() * 64.0);
        assert!(
            (d.azimuth.sin() - az.to_radians().sin()).abs() < sine_bin / 2.0,
            "azimuth {az}: {:.2} deg",
            d.azimuth.to_degrees()
        );
    }
}

#[test]
fn an_openradar_npy_with_its_cfg_is_detected_in_the_far_half_of_the_range_axis() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("profile.cfg");
    std::fs::write(&cfg, CFG).unwrap();
    // OpenRadar's shape, loops x (TX, RX) x samples, values read as uint16.
    let wrap = |v: f32| if v < 0.0 { v + 65_536.0 } else { v };
    let stored: Vec<Complex32> = frame()
        .iter()
        .map(|v| Complex32::new(wrap(v.re), wrap(v.im)))
        .collect();
    let npy = dir.path().join("adc_data.npy");
    fusemap_io::npy::write_npy_complex(&npy, &[LOOPS, 8, 128], &stored).unwrap();
    let options = TiOptions {
        cfg: cfg.clone(),
        ..TiOptions::default()
    };
    let out = dir.path().join("out");
    let m = detect_frames(&npy, Some(&options), &toml::Table::new(), &out).unwrap();
    assert_eq!(m.frames, 1);
    assert_eq!(m.device.as_deref(), Some("iwr1642boost"));
    // 128 loops and 128 samples leave two orders; the TI one is taken and the other named.
    assert_eq!(m.axis_order.as_deref(), Some("loop,channel,sample"));
    assert!(
        m.warnings.iter().any(|w| w.contains("unsigned")),
        "{:?}",
        m.warnings
    );
    assert!(m.warnings.iter().any(|w| w.contains("sample,channel,loop")));
    let scan = fusemap_io::radar_scans::read_scan_csv(&out.join("frame_0000.csv")).unwrap();
    check(&scan.detections);
    // An unknown board is refused with the names it could be.
    let bad = TiOptions {
        device: Some("iwr9999".into()),
        ..options.clone()
    };
    let e = detect_frames(&npy, Some(&bad), &toml::Table::new(), &out)
        .unwrap_err()
        .to_string();
    assert!(e.contains("iwr9999") && e.contains("iwr6843isk"), "{e}");
}

#[test]
fn a_dca1000_bin_with_its_cfg_gives_frames_at_the_cfg_period() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("profile.cfg");
    std::fs::write(&cfg, CFG).unwrap();
    // Two frames, then a capture cut 1000 bytes into a third.
    let one = frame();
    let mut words = Vec::new();
    for _ in 0..2 {
        for block in one.chunks_exact(2) {
            for v in [block[0].re, block[1].re, block[0].im, block[1].im] {
                words.extend_from_slice(&(v as i16).to_le_bytes());
            }
        }
    }
    words.extend(std::iter::repeat_n(0u8, 1000));
    let bin = dir.path().join("adc_data_Raw_0.bin");
    std::fs::write(&bin, &words).unwrap();
    let options = TiOptions {
        cfg,
        ..TiOptions::default()
    };
    let out = dir.path().join("out");
    let m = detect_frames(&bin, Some(&options), &toml::Table::new(), &out).unwrap();
    assert_eq!(m.frames, 2);
    assert!(
        m.warnings.iter().any(|w| w.contains("1000 bytes")),
        "{:?}",
        m.warnings
    );
    let scans = fusemap_io::radar_scans::read_scans_mcap(&out.join("detections.mcap")).unwrap();
    // frameCfg's 100 ms, not the 9.5 ms the loops take.
    assert_eq!(scans[1].stamp_ns - scans[0].stamp_ns, 100_000_000);
    check(&scans[1].detections);
    // A .cfg that is not the capture's: 256 samples make one frame larger than the file.
    let wrong = dir.path().join("wrong.cfg");
    std::fs::write(
        &wrong,
        CFG.replace("60 1 128 5000", "60 1 256 10000")
            .replace("frameCfg 0 1 128", "frameCfg 0 1 256"),
    )
    .unwrap();
    let e = detect_frames(
        &bin,
        Some(&TiOptions {
            cfg: wrong,
            ..TiOptions::default()
        }),
        &toml::Table::new(),
        &out,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("less than one frame"), "{e}");
    assert!(Path::new(&out.join("metrics.json")).exists());
}

/// Static targets imaged frame by frame (seed 000's map and peaks on every frame): each
/// within half a range bin and half an azimuth bin (2 / 64 in sine) of its place, none of
/// them missing in any frame.
#[test]
fn range_azimuth_images_every_frame_of_a_ti_capture() {
    let still: Vec<(f64, f64, f64)> = TARGETS.iter().map(|&(r, az, _)| (r, az, 0.0)).collect();
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("profile.cfg");
    std::fs::write(&cfg, CFG).unwrap();
    let one = frame_of(&still);
    let two: Vec<Complex32> = one.iter().chain(&one).copied().collect();
    let npy = dir.path().join("frames.npy");
    fusemap_io::npy::write_npy_complex(&npy, &[2, LOOPS, 2, 4, 128], &two).unwrap();
    let options = TiOptions {
        cfg,
        ..TiOptions::default()
    };
    let out = dir.path().join("out");
    let m = fusemap_pipeline::radar_frames_image::image_frames(
        &npy,
        Some(&options),
        &toml::Table::new(),
        &out,
    )
    .unwrap();
    assert_eq!(m.frames, 2);
    let text = std::fs::read_to_string(out.join("peaks.csv")).unwrap();
    let c = chirp();
    let rx = iwr1642boost().rx;
    let sine_bin = c.centre_wavelength_m() / ((rx[1] - rx[0]).norm() * 64.0);
    let range_bin = c.max_range_m() / c.samples as f64;
    for frame in 0..2 {
        let rows: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .filter(|v: &Vec<f64>| v[0] == frame as f64)
            .collect();
        for &(r, az, _) in &still {
            let near = rows
                .iter()
                .min_by(|a, b| (a[2] - r).abs().total_cmp(&(b[2] - r).abs()))
                .unwrap();
            assert!((near[2] - r).abs() < range_bin / 2.0, "{r}: {near:?}");
            let ds = near[3].to_radians().sin() - az.to_radians().sin();
            assert!(ds.abs() < sine_bin / 2.0, "{az}: {near:?}");
        }
        // The second frame is stamped one frame period (100 ms) after the first.
        if frame == 1 {
            assert_eq!(rows[0][1], 1e8);
        }
    }
    let cloud = fusemap_io::ply::read_ply(&out.join("points.ply")).unwrap();
    assert_eq!(cloud.len(), m.peaks);
}

/// A SAR capture of one scan position (a rail at rest) gives its targets as points: seed
/// 000's detection on the map, not CFAR on the volume resampled from it.
#[test]
fn a_one_position_scan_images_to_its_targets() {
    use fusemap_core::radar::{Aperture, CubeLayout, RadarCube};
    let still: Vec<(f64, f64, f64)> = TARGETS.iter().map(|&(r, az, _)| (r, az, 0.0)).collect();
    let data: Vec<Complex32> = frame_of(&still)[..2 * 4 * 128].to_vec();
    let layout = CubeLayout::Scan {
        positions: 1,
        tx: 2,
        rx: 4,
        samples: 128,
    };
    let cube = RadarCube::new(layout, data).unwrap();
    let desc = fusemap_io::dca1000::CaptureDescription {
        device: "iwr1642boost".into(),
        chirp: chirp(),
        array: iwr1642boost(),
        aperture: Aperture {
            positions: vec![Point3::origin()],
        },
        layout,
        data: "scan.bin".into(),
        stamp_ns: 0,
        frame_period_s: None,
    };
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("scan.json");
    fusemap_io::dca1000::write_dca1000(&json, &desc, &cube).unwrap();
    assert!(!fusemap_pipeline::radar_job::holds_frames(&json).unwrap());
    let out = dir.path().join("out");
    let m = fusemap_pipeline::radar_job::image(
        &json,
        "range-azimuth",
        &toml::Table::new(),
        None,
        None,
        &out,
    )
    .unwrap();
    assert!(m.points >= TARGETS.len(), "{} points", m.points);
    let cloud = fusemap_io::ply::read_ply(&out.join("points.ply")).unwrap();
    for &(r, az, _) in &still {
        let (x, y) = (r * az.to_radians().cos(), r * az.to_radians().sin());
        let d = cloud
            .positions()
            .iter()
            .map(|p| (p[0] as f64 - x).hypot(p[1] as f64 - y))
            .fold(f64::MAX, f64::min);
        // Half a range bin (4.9 cm) and half an azimuth bin at 10.7 m (8.4 cm) combined.
        assert!(d < 0.1, "{r} m, {az} deg: nearest point {d} m away");
    }
}
