//! TI DCA1000 raw captures: the `.bin` file of ADC samples and fusemap's JSON description of
//! the chirp, the array and the scan positions beside it.
//!
//! Layout of the `.bin` (complex 16-bit ADC, as the IWR6843's 2-lane LVDS output is captured and
//! as TI's `readDCA1000` reads it): chirp after chirp; within a chirp, receiver after receiver;
//! within a receiver, samples in pairs laid out `I(n) I(n+1) Q(n) Q(n+1)`, each a little-endian
//! `i16`. Chirps follow the cube's order: scan position (or frame and chirp loop), then TX.
//! The file size is `chirps x RX x samples x 2 (I, Q) x 2 bytes` (seed 001 eq 5.1), checked on
//! reading before anything is allocated. A description may instead name a NumPy `.npy` complex
//! array (`<c8` or `<c16`) shaped as the layout, for cubes handed over from Python.

use crate::atomic::{os_err, write_atomic};
use crate::{IoError, Result};
use fusemap_core::radar::{Aperture, ArrayGeometry, ChirpConfig, CubeLayout, RadarCube};
use num_complex::Complex32;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// The JSON file that describes a `.bin` capture.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaptureDescription {
    /// Radar model, e.g. `iwr6843isk` or `mmwcas`.
    pub device: String,
    pub chirp: ChirpConfig,
    pub array: ArrayGeometry,
    /// Where the radar was for each scan position (SAR), radar-scan frame; empty for frames.
    pub aperture: Aperture,
    pub layout: CubeLayout,
    /// The `.bin` file, relative to this JSON file.
    pub data: String,
    /// Time of the first chirp, ns; later chirps follow every `idle + ramp end` time.
    pub stamp_ns: u64,
    /// Frame periodicity, s, for frame captures whose frames do not follow each other
    /// without gaps.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame_period_s: Option<f64>,
}

/// Chirps (everything outside RX and samples), RX and samples of a layout.
fn chirps_rx_samples(layout: &CubeLayout) -> (usize, usize, usize) {
    let s = layout.shape();
    let n = s.len();
    (s[..n - 2].iter().product(), s[n - 2], s[n - 1])
}

/// Writes `cube` as a DCA1000 `.bin` (values rounded and clipped to `i16`) and its description
/// as JSON at `json` (both atomically; the `.bin` goes next to the JSON under `desc.data`).
pub fn write_dca1000(json: &Path, desc: &CaptureDescription, cube: &RadarCube) -> Result<()> {
    if desc.layout != cube.layout() {
        return Err(IoError::format(
            json,
            "the description's layout differs from the cube's",
        ));
    }
    let (_, _, samples) = chirps_rx_samples(&desc.layout);
    if samples % 2 != 0 {
        return Err(IoError::format(
            json,
            format!("{samples} samples per chirp: the LVDS format needs an even count"),
        ));
    }
    let bin = json.parent().unwrap_or(Path::new(".")).join(&desc.data);
    let q = |v: f32| v.round().clamp(-32_768.0, 32_767.0) as i16;
    write_atomic(&bin, |w| {
        let mut buf = Vec::with_capacity(samples * 4);
        for block in cube.data().chunks_exact(samples) {
            buf.clear();
            for pair in block.chunks_exact(2) {
                for v in [q(pair[0].re), q(pair[1].re), q(pair[0].im), q(pair[1].im)] {
                    buf.extend_from_slice(&v.to_le_bytes());
                }
            }
            w.write_all(&buf).map_err(os_err(&bin))?;
        }
        Ok(())
    })?;
    let text =
        serde_json::to_string_pretty(desc).map_err(|e| IoError::format(json, e.to_string()))?;
    write_atomic(json, |w| w.write_all(text.as_bytes()).map_err(os_err(json)))
}

/// Reads a capture from its JSON description (and the `.bin` it names).
pub fn read_dca1000(json: &Path) -> Result<(CaptureDescription, RadarCube)> {
    let text = crate::input_file::read_text(json)?;
    let desc: CaptureDescription =
        serde_json::from_str(&text).map_err(|e| IoError::format(json, e.to_string()))?;
    desc.chirp
        .validate()
        .map_err(|e| IoError::content(json, e))?;
    let (chirps, rx, samples) = chirps_rx_samples(&desc.layout);
    if desc.array.rx.len() != rx || samples != desc.chirp.samples {
        return Err(IoError::format(
            json,
            format!(
                "layout ({rx} RX, {samples} samples) disagrees with the array ({} RX) or chirp ({} samples)",
                desc.array.rx.len(),
                desc.chirp.samples
            ),
        ));
    }
    let bin = json.parent().unwrap_or(Path::new(".")).join(&desc.data);
    if let Err(e) = std::fs::metadata(&bin) {
        return Err(IoError::format(
            json,
            format!("its data file {} cannot be read: {e}", bin.display()),
        ));
    }
    if desc.data.ends_with(".npy") {
        let cube = read_npy_cube(&bin, &desc.layout)?;
        return Ok((desc, cube));
    }
    if samples % 2 != 0 {
        return Err(IoError::format(
            json,
            format!("{samples} samples per chirp: the LVDS .bin format needs an even count"),
        ));
    }
    let len = std::fs::metadata(&bin)
        .map_err(|e| IoError::os(&bin, e))?
        .len();
    let expected = (chirps as u64).checked_mul(rx as u64 * samples as u64 * 4);
    if expected != Some(len) {
        return Err(IoError::format(
            &bin,
            format!(
                "{len} bytes, but {chirps} chirps x {rx} RX x {samples} samples x 2 x 2 bytes = {} (seed 001 eq 5.1)",
                expected.map_or("overflow".into(), |e| e.to_string())
            ),
        ));
    }
    let raw = crate::input_file::read_bytes(&bin)?;
    let cube = RadarCube::new(desc.layout, decode_lvds(&raw, true))
        .map_err(|e| IoError::content(&bin, e))?;
    Ok((desc, cube))
}

/// Bytes per chirp of `rx` receivers and `samples` samples: 2 bytes a real sample, 4 a complex
/// one (seed 001 eq 5.1).
pub fn chirp_bytes(rx: usize, samples: usize, complex: bool) -> usize {
    rx * samples * if complex { 4 } else { 2 }
}

/// Decodes DCA1000 LVDS bytes: complex as groups `I(n) I(n+1) Q(n) Q(n+1)` of little-endian
/// `i16`, real as one `i16` a sample (imaginary part 0). Trailing bytes short of a group are
/// dropped; callers check the length first.
pub fn decode_lvds(raw: &[u8], complex: bool) -> Vec<Complex32> {
    let words: Vec<f32> = raw
        .chunks_exact(2)
        .map(|b| f32::from(i16::from_le_bytes([b[0], b[1]])))
        .collect();
    if !complex {
        return words.iter().map(|&v| Complex32::new(v, 0.0)).collect();
    }
    words
        .chunks_exact(4)
        .flat_map(|g| [Complex32::new(g[0], g[2]), Complex32::new(g[1], g[3])])
        .collect()
}

/// A complex `.npy` cube whose shape must be the layout's dimensions.
fn read_npy_cube(path: &Path, layout: &CubeLayout) -> Result<RadarCube> {
    let mut array = crate::npy::read_npy_complex(path)?;
    if let Some(w) = crate::int16_wrap::unwrap_if_wrapped(&mut array.data) {
        tracing::warn!("{}: {w}", path.display());
    }
    let want = layout.shape();
    if array.shape != want {
        return Err(IoError::format(
            path,
            format!(
                "array shape {:?} does not match the description's layout {want:?}",
                array.shape
            ),
        ));
    }
    RadarCube::new(*layout, array.data).map_err(|e| IoError::content(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    fn desc(layout: CubeLayout) -> CaptureDescription {
        CaptureDescription {
            device: "test".into(),
            chirp: ChirpConfig {
                start_frequency_hz: 60e9,
                slope_hz_per_s: 69.813e12,
                sample_rate_hz: 4.48e6,
                samples: 4,
                idle_time_s: 7e-6,
                ramp_end_time_s: 57.26e-6,
                adc_start_time_s: 1e-7,
            },
            array: ArrayGeometry {
                tx: vec![Point3::origin(); 2],
                rx: vec![Point3::origin(); 2],
            },
            aperture: Aperture {
                positions: vec![Point3::origin()],
            },
            layout,
            data: "capture.bin".into(),
            stamp_ns: 0,
            frame_period_s: None,
        }
    }

    #[test]
    fn a_hand_built_file_decodes_to_its_samples() {
        let dir = tempfile::tempdir().unwrap();
        let layout = CubeLayout::Scan {
            positions: 1,
            tx: 2,
            rx: 2,
            samples: 4,
        };
        // One chirp per TX; per RX: I0 I1 Q0 Q1 I2 I3 Q2 Q3 with value = 10 chirp + rx + sample
        // in I and its negative in Q.
        let mut bin = Vec::new();
        for chirp in 0..2i16 {
            for rx in 0..2i16 {
                for pair in 0..2i16 {
                    let (a, b) = (
                        10 * chirp + 4 * rx + 2 * pair,
                        10 * chirp + 4 * rx + 2 * pair + 1,
                    );
                    for v in [a, b, -a, -b] {
                        bin.extend_from_slice(&v.to_le_bytes());
                    }
                }
            }
        }
        std::fs::write(dir.path().join("capture.bin"), &bin).unwrap();
        let json = dir.path().join("capture.json");
        std::fs::write(&json, serde_json::to_string(&desc(layout)).unwrap()).unwrap();
        let (_, cube) = read_dca1000(&json).unwrap();
        let s = cube.scan_samples(0, 1, 1).unwrap();
        assert_eq!(s[3], Complex32::new(17.0, -17.0));
        // Writing it back gives the same bytes.
        let json2 = dir.path().join("again.json");
        let mut d = desc(layout);
        d.data = "again.bin".into();
        write_dca1000(&json2, &d, &cube).unwrap();
        assert_eq!(std::fs::read(dir.path().join("again.bin")).unwrap(), bin);
        // A short file is refused by its size, naming the equation.
        std::fs::write(dir.path().join("capture.bin"), &bin[..bin.len() - 8]).unwrap();
        let e = read_dca1000(&json).unwrap_err().to_string();
        assert!(e.contains("capture.bin") && e.contains("eq 5.1"), "{e}");
        // A description naming a missing data file is refused naming the description (found
        // by the DCA1000 JSON fuzz target).
        let mut lost = desc(layout);
        lost.data = "elsewhere.bin".into();
        let lost_json = dir.path().join("lost.json");
        std::fs::write(&lost_json, serde_json::to_string(&lost).unwrap()).unwrap();
        let e = read_dca1000(&lost_json).unwrap_err().to_string();
        assert!(
            e.contains("lost.json") && e.contains("elsewhere.bin"),
            "{e}"
        );
        // The same cube as a NumPy array reads back equal; a mis-shaped one is refused.
        let mut d = desc(layout);
        d.data = "cube.npy".into();
        let npy_json = dir.path().join("npy.json");
        std::fs::write(&npy_json, serde_json::to_string(&d).unwrap()).unwrap();
        let npy = dir.path().join("cube.npy");
        crate::npy::write_npy_complex(&npy, &layout.shape(), cube.data()).unwrap();
        assert_eq!(read_dca1000(&npy_json).unwrap().1, cube);
        crate::npy::write_npy_complex(&npy, &[2, 2, 4], cube.data()).unwrap();
        let e = read_dca1000(&npy_json).unwrap_err().to_string();
        assert!(e.contains("[2, 2, 4]") && e.contains("[1, 2, 2, 4]"), "{e}");
    }
}
