//! A raw capture as a TI user records it, described by the radar's `.cfg` instead of a
//! fusemap JSON description: a DCA1000 `.bin` (frame after frame of the `.cfg`'s chirp loops)
//! or a complex `.npy` cube in any axis order [`AxisOrder`] knows.
//!
//! A `.bin`'s frame count comes from its size: a capture stopped mid-frame keeps its whole
//! frames and says how many bytes it dropped. A `.npy` cube's axis order is the one named, or
//! the one its sizes fit; when several memory orders fit (loops and samples of one count), the
//! TI order (loops outside channels outside samples) is taken and the others are named.
//! Signed samples stored as unsigned ([`crate::int16_wrap`]) are restored. Every such
//! judgement comes back as a warning with the cube.

use crate::axis_order::{AxisOrder, FrameDims};
use crate::dca1000::{chirp_bytes, decode_lvds};
use crate::ti_cfg::TiConfig;
use crate::{IoError, Result};
use fusemap_core::radar::{CubeLayout, RadarCube};
use std::path::Path;

/// A cube read with a `.cfg`, and what reading it had to judge.
#[derive(Debug, Clone, PartialEq)]
pub struct TiCapture {
    pub cube: RadarCube,
    /// The axis order a `.npy` was read in (`None` for a `.bin`).
    pub order: Option<AxisOrder>,
    pub warnings: Vec<String>,
}

/// The frame dimensions a `.cfg` gives.
pub fn frame_dims(cfg: &TiConfig) -> FrameDims {
    FrameDims {
        loops: cfg.loops,
        tx: cfg.tx_order.len(),
        rx: cfg.rx.len(),
        samples: cfg.chirp.samples,
    }
}

/// Reads `data` (`.bin` or `.npy`) as frames of `cfg`; `order` names a `.npy`'s axis order.
pub fn read_ti_capture(
    data: &Path,
    cfg: &TiConfig,
    order: Option<&AxisOrder>,
) -> Result<TiCapture> {
    let dims = frame_dims(cfg);
    let is_npy = data
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("npy"));
    let Read {
        frames,
        values,
        order,
        mut warnings,
    } = if is_npy {
        read_npy(data, &dims, order)?
    } else {
        if order.is_some() {
            return Err(IoError::format(
                data,
                "an axis order is given for .npy cubes; a DCA1000 .bin has TI's order",
            ));
        }
        read_bin(data, cfg, &dims)?
    };
    if cfg.frames > 0 && frames > cfg.frames {
        return Err(IoError::format(
            data,
            format!(
                "{frames} frames, but the .cfg's frameCfg asks for {}: is it this capture's .cfg?",
                cfg.frames
            ),
        ));
    }
    if cfg.frames > 0 && frames < cfg.frames {
        warnings.push(format!(
            "{frames} of the {} frames the .cfg asks for (the capture stopped early)",
            cfg.frames
        ));
    }
    let layout = CubeLayout::Frames {
        frames,
        chirps: dims.loops,
        tx: dims.tx,
        rx: dims.rx,
        samples: dims.samples,
    };
    let cube = RadarCube::new(layout, values).map_err(|e| IoError::content(data, e))?;
    Ok(TiCapture {
        cube,
        order,
        warnings,
    })
}

/// Frames read, their samples in the frames layout, the order a `.npy` was read in, and the
/// warnings.
struct Read {
    frames: usize,
    values: Vec<num_complex::Complex32>,
    order: Option<AxisOrder>,
    warnings: Vec<String>,
}

fn read_bin(path: &Path, cfg: &TiConfig, dims: &FrameDims) -> Result<Read> {
    if cfg.complex && !dims.samples.is_multiple_of(2) {
        return Err(IoError::format(
            path,
            format!(
                "{} samples per chirp: the complex LVDS format needs an even count",
                dims.samples
            ),
        ));
    }
    let raw = crate::input_file::read_bytes(path)?;
    let frame_bytes = dims.loops * dims.tx * chirp_bytes(dims.rx, dims.samples, cfg.complex);
    let frames = raw.len() / frame_bytes;
    if frames == 0 {
        return Err(IoError::format(
            path,
            format!(
                "{} bytes, less than one frame: {} loops x {} TX x {} RX x {} samples x {} bytes = {frame_bytes} (seed 001 eq 5.1)",
                raw.len(),
                dims.loops,
                dims.tx,
                dims.rx,
                dims.samples,
                if cfg.complex { 4 } else { 2 }
            ),
        ));
    }
    let mut warnings = Vec::new();
    let rest = raw.len() - frames * frame_bytes;
    if rest > 0 {
        warnings.push(format!(
            "{rest} bytes after the last of {frames} whole frames of {frame_bytes} bytes dropped \
             (a capture stopped mid-frame, or a .cfg that is not this capture's)"
        ));
    }
    Ok(Read {
        frames,
        values: decode_lvds(&raw[..frames * frame_bytes], cfg.complex),
        order: None,
        warnings,
    })
}

fn read_npy(path: &Path, dims: &FrameDims, named: Option<&AxisOrder>) -> Result<Read> {
    let mut array = crate::npy::read_npy_complex(path)?;
    let mut warnings: Vec<String> = crate::int16_wrap::unwrap_if_wrapped(&mut array.data)
        .into_iter()
        .collect();
    let wanted = format!(
        "frames of {} loops x {} TX x {} RX x {} samples",
        dims.loops, dims.tx, dims.rx, dims.samples
    );
    let order = match named {
        Some(o) => o.clone(),
        None => {
            let c = AxisOrder::candidates(&array.shape, dims);
            let Some(first) = c.first() else {
                return Err(IoError::format(
                    path,
                    format!(
                        "shape {:?} fits no axis order of {wanted}; name it (e.g. --layout frame,sample,channel,loop)",
                        array.shape
                    ),
                ));
            };
            if c.len() > 1 {
                let others: Vec<String> = c[1..].iter().map(ToString::to_string).collect();
                warnings.push(format!(
                    "shape {:?} also fits {}; read as {first} (name the order to choose)",
                    array.shape,
                    others.join(" and ")
                ));
            }
            first.clone()
        }
    };
    let (frames, values) = order
        .to_frames(&array.shape, dims, &array.data)
        .ok_or_else(|| {
            IoError::format(
                path,
                format!("shape {:?} is not {order} of {wanted}", array.shape),
            )
        })?;
    Ok(Read {
        frames,
        values,
        order: Some(order),
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fusemap_core::radar::ChirpConfig;
    use num_complex::Complex32;

    fn cfg(complex: bool) -> TiConfig {
        TiConfig {
            chirp: ChirpConfig {
                start_frequency_hz: 60e9,
                slope_hz_per_s: 70e12,
                sample_rate_hz: 5e6,
                samples: 4,
                idle_time_s: 7e-6,
                ramp_end_time_s: 57e-6,
                adc_start_time_s: 3e-6,
            },
            rx: vec![0, 1],
            tx_order: vec![0, 2],
            loops: 3,
            frames: 0,
            frame_period_s: 0.1,
            complex,
        }
    }

    #[test]
    fn bin_frames_come_from_the_size_and_a_cut_frame_is_dropped_with_a_warning() {
        let dir = tempfile::tempdir().unwrap();
        let bin = dir.path().join("adc_data.bin");
        // Two whole real frames (3 loops x 2 TX x 2 RX x 4 samples x 2 bytes = 96 each) and
        // half a third.
        let words: Vec<i16> = (0..(48 * 2 + 24)).map(|k| k as i16 - 50).collect();
        let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        std::fs::write(&bin, &bytes).unwrap();
        let c = read_ti_capture(&bin, &cfg(false), None).unwrap();
        assert_eq!(c.cube.layout().shape(), [2, 3, 2, 2, 4]);
        assert_eq!(c.cube.data()[5], Complex32::new(-45.0, 0.0));
        assert!(c.warnings[0].contains("48 bytes after"), "{:?}", c.warnings);
        // Complex frames are 192 bytes: 100 bytes hold none.
        std::fs::write(&bin, &bytes[..100]).unwrap();
        let e = read_ti_capture(&bin, &cfg(true), None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("less than one frame") && e.contains("= 192"),
            "{e}"
        );
        // A .cfg asking for fewer frames than the file holds is not this capture's.
        std::fs::write(&bin, &bytes).unwrap();
        let one = TiConfig {
            frames: 1,
            ..cfg(false)
        };
        assert!(read_ti_capture(&bin, &one, None).is_err());
    }

    #[test]
    fn a_wrapped_openradar_cube_is_unwrapped_and_its_order_inferred() {
        let dir = tempfile::tempdir().unwrap();
        let npy = dir.path().join("cube.npy");
        // OpenRadar order chirp,rx,sample (6 x 2 x 4), values stored as uint16.
        let signed: Vec<Complex32> = (0..48)
            .map(|k| Complex32::new(k as f32 - 24.0, 7.0 - k as f32))
            .collect();
        let wrap = |v: f32| if v < 0.0 { v + 65_536.0 } else { v };
        let stored: Vec<Complex32> = signed
            .iter()
            .map(|c| Complex32::new(wrap(c.re), wrap(c.im)))
            .collect();
        crate::npy::write_npy_complex(&npy, &[6, 2, 4], &stored).unwrap();
        let c = read_ti_capture(&npy, &cfg(true), None).unwrap();
        assert_eq!(c.cube.data(), &signed[..]);
        assert_eq!(c.order.unwrap().to_string(), "chirp,rx,sample");
        assert!(c.warnings.iter().any(|w| w.contains("unsigned")));
        // A shape no order fits is refused with a hint.
        crate::npy::write_npy_complex(&npy, &[4, 12], &stored).unwrap();
        let e = read_ti_capture(&npy, &cfg(true), None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("[4, 12]") && e.contains("--layout"), "{e}");
    }
}
