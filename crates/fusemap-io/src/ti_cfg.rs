//! TI mmWave SDK configuration files (`.cfg`, the CLI commands the SDK demos and mmWave
//! Studio's DCA1000 workflow send to the radar), read as the description of the capture they
//! produced.
//!
//! One command a line, `%` starts a comment. The commands that shape the raw data:
//!
//! | command | fields used |
//! |---|---|
//! | `channelCfg rxEn txEn cascading` | RX and TX enable bit masks |
//! | `adcCfg bits fmt` | `fmt` 0 real, 1 complex, 2 complex 2x |
//! | `adcbufCfg [subFrame] fmt swap interleave threshold` | `fmt` 0 complex, 1 real |
//! | `profileCfg id f0 idle adcStart rampEnd power phase slope txStart N fs hpf1 hpf2 gain` | GHz, us, MHz/us, ksps |
//! | `chirpCfg first last profile df dslope didle dadc txMask` | one TX bit per chirp (TDM-MIMO) |
//! | `frameCfg first last loops frames period trigger delay` | period in ms |
//!
//! Other commands (CFAR, GUI, calibration) do not change the samples and are skipped. A frame
//! is `loops` repetitions of chirps `first..=last` of `frameCfg`; each chirp fires the TX its
//! `chirpCfg` mask names, so the chirp order is the cube's TX order. Chirps that vary the
//! profile (non-zero `df`, `dslope`, `didle`, `dadc`), several profiles in one frame, advanced
//! (sub-)frames and chirps that fire several TX at once (BPM) are refused: the cube model of
//! fusemap is uniform TDM-MIMO loops. `adcbufCfg`'s sample swap is not applied: the DCA1000
//! LVDS stream is read as TI's `readDCA1000` reads it (I before Q) for the SDK's only
//! supported setting.

use crate::text_lines::numbered_lines;
use crate::{IoError, Result};
use fusemap_core::radar::ChirpConfig;
use std::collections::BTreeMap;
use std::path::Path;

/// What a `.cfg` says about the capture it produced.
#[derive(Debug, Clone, PartialEq)]
pub struct TiConfig {
    pub chirp: ChirpConfig,
    /// Enabled RX, by index from 0 (`channelCfg` bits), in order.
    pub rx: Vec<usize>,
    /// The TX each chirp of a loop fires (index from 0), in firing order.
    pub tx_order: Vec<usize>,
    /// Chirp loops per frame.
    pub loops: usize,
    /// Frames asked for (0: until stopped).
    pub frames: usize,
    /// Frame periodicity, s.
    pub frame_period_s: f64,
    /// Complex (IQ) samples; false for real sampling.
    pub complex: bool,
}

/// A chirp definition range of `chirpCfg`.
struct ChirpDef {
    first: usize,
    last: usize,
    profile: i64,
    tx_mask: u32,
}

/// Reads a TI `.cfg`; errors name the file and line.
pub fn read_ti_cfg(path: &Path) -> Result<TiConfig> {
    let text = crate::input_file::read_text(path)?;
    parse_ti_cfg(path, &text)
}

fn parse_ti_cfg(path: &Path, text: &str) -> Result<TiConfig> {
    let mut profiles: BTreeMap<i64, (ChirpConfig, usize)> = BTreeMap::new();
    let mut chirps = Vec::new();
    let mut frame = None;
    let mut channels = None;
    let mut adc_complex = None;
    let mut adcbuf_complex = None;
    for (n, offset, line) in numbered_lines(text) {
        let line = line.split('%').next().unwrap_or("").trim();
        let mut words = line.split_whitespace();
        let Some(command) = words.next() else {
            continue;
        };
        let fields: Vec<&str> = words.collect();
        let bad = |m: String| IoError::at(path, offset, format!("line {}: {command}: {m}", n + 1));
        let numbers = |want: usize| -> Result<Vec<f64>> {
            if fields.len() < want {
                return Err(bad(format!("{} fields, {want} expected", fields.len())));
            }
            fields[..want]
                .iter()
                .map(|f| {
                    f.parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .or_else(|| parse_hex(f))
                        .ok_or_else(|| bad(format!("{f:?} is not a number")))
                })
                .collect()
        };
        let count = |v: f64, what: &str| -> Result<usize> {
            if v >= 0.0 && v.fract() == 0.0 && v < 1e9 {
                Ok(v as usize)
            } else {
                Err(bad(format!("{what} {v} is not a count")))
            }
        };
        match command {
            "profileCfg" => {
                let v = numbers(11)?;
                let chirp = ChirpConfig {
                    start_frequency_hz: v[1] * 1e9,
                    idle_time_s: v[2] * 1e-6,
                    adc_start_time_s: v[3] * 1e-6,
                    ramp_end_time_s: v[4] * 1e-6,
                    slope_hz_per_s: v[7] * 1e12,
                    samples: count(v[9], "numAdcSamples")?,
                    sample_rate_hz: v[10] * 1e3,
                };
                chirp.validate().map_err(|e| bad(e.to_string()))?;
                profiles.insert(v[0] as i64, (chirp, n + 1));
            }
            "chirpCfg" => {
                let v = numbers(8)?;
                if v[3..7].iter().any(|&d| d != 0.0) {
                    return Err(bad(
                        "the chirp varies its profile (start, slope, idle or ADC start); \
                         only uniform chirps are read"
                            .into(),
                    ));
                }
                chirps.push(ChirpDef {
                    first: count(v[0], "startIdx")?,
                    last: count(v[1], "endIdx")?,
                    profile: v[2] as i64,
                    tx_mask: count(v[7], "txEnable")? as u32,
                });
            }
            "frameCfg" => {
                let v = numbers(5)?;
                frame = Some((
                    count(v[0], "chirpStartIdx")?,
                    count(v[1], "chirpEndIdx")?,
                    count(v[2], "numLoops")?,
                    count(v[3], "numFrames")?,
                    v[4] * 1e-3,
                    n + 1,
                ));
            }
            "channelCfg" => {
                let v = numbers(2)?;
                channels = Some((count(v[0], "rxChannelEn")?, count(v[1], "txChannelEn")?));
            }
            "adcCfg" => {
                let v = numbers(2)?;
                adc_complex = Some(v[1] != 0.0);
            }
            "adcbufCfg" => {
                // SDK 1.x has no sub-frame field: four fields, the format first.
                let v = numbers(4)?;
                let fmt = if fields.len() >= 5 { v[1] } else { v[0] };
                adcbuf_complex = Some(fmt == 0.0);
            }
            "advFrameCfg" | "subFrameCfg" => {
                return Err(bad(
                    "advanced frames (sub-frames) are not read; use frameCfg".into(),
                ));
            }
            _ => {}
        }
    }
    let missing = |what: &str| IoError::format(path, format!("no {what} command"));
    let (first, last, loops, frames, period, frame_line) =
        frame.ok_or_else(|| missing("frameCfg"))?;
    let (rx_mask, tx_mask) = channels.ok_or_else(|| missing("channelCfg"))?;
    let at_frame = |m: String| IoError::format(path, format!("line {frame_line}: frameCfg: {m}"));
    if first > last || loops == 0 {
        return Err(at_frame(format!(
            "chirps {first}..={last} in {loops} loops hold no chirp"
        )));
    }
    let mut tx_order = Vec::new();
    let mut profile = None;
    for idx in first..=last {
        let def = chirps
            .iter()
            .rev()
            .find(|c| (c.first..=c.last).contains(&idx))
            .ok_or_else(|| at_frame(format!("chirp {idx} has no chirpCfg")))?;
        if def.tx_mask.count_ones() != 1 {
            return Err(at_frame(format!(
                "chirp {idx} fires TX mask {:#b}: one TX a chirp (TDM-MIMO) is read",
                def.tx_mask
            )));
        }
        let tx = def.tx_mask.trailing_zeros() as usize;
        if tx_mask & (1 << tx) == 0 {
            return Err(at_frame(format!(
                "chirp {idx} fires TX{} that channelCfg ({tx_mask:#b}) does not enable",
                tx + 1
            )));
        }
        if tx_order.contains(&tx) {
            return Err(at_frame(format!(
                "chirp {idx} fires TX{} a second time in the loop",
                tx + 1
            )));
        }
        tx_order.push(tx);
        if profile.is_some_and(|p| p != def.profile) {
            return Err(at_frame(
                "the frame's chirps use several profiles; one is read".into(),
            ));
        }
        profile = Some(def.profile);
    }
    let id = profile.unwrap_or(0);
    let (chirp, _) = *profiles
        .get(&id)
        .ok_or_else(|| missing(&format!("profileCfg for profile {id}")))?;
    let rx: Vec<usize> = (0..32).filter(|b| rx_mask & (1 << b) != 0).collect();
    if rx.is_empty() {
        return Err(IoError::format(path, "channelCfg enables no RX"));
    }
    let complex = match (adc_complex, adcbuf_complex) {
        (Some(a), Some(b)) if a != b => {
            return Err(IoError::format(
                path,
                format!(
                    "adcCfg samples {} but adcbufCfg stores {}",
                    if a { "complex" } else { "real" },
                    if b { "complex" } else { "real" }
                ),
            ));
        }
        (Some(a), _) => a,
        (None, Some(b)) => b,
        (None, None) => true,
    };
    let busy = loops as f64 * tx_order.len() as f64 * (chirp.idle_time_s + chirp.ramp_end_time_s);
    if period.is_nan() || period < busy {
        return Err(at_frame(format!(
            "period {} ms is shorter than its {loops} loops of {} chirps ({:.3} ms)",
            period * 1e3,
            tx_order.len(),
            busy * 1e3
        )));
    }
    Ok(TiConfig {
        chirp,
        rx,
        tx_order,
        loops,
        frames,
        frame_period_s: period,
        complex,
    })
}

/// A `0x`-prefixed hexadecimal field (some tools write bit masks so).
fn parse_hex(f: &str) -> Option<f64> {
    let h = f.strip_prefix("0x").or_else(|| f.strip_prefix("0X"))?;
    u32::from_str_radix(h, 16).ok().map(f64::from)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The IWR6843 people-counting style profile of the SDK demos, TX1 and TX3 in TDM.
    pub const SDK_CFG: &str = "\
% a comment line
sensorStop
flushCfg
dfeDataOutputMode 1
channelCfg 15 5 0
adcCfg 2 1
adcbufCfg -1 0 1 1 1
profileCfg 0 60.25 7 3 57.14 0 0 70 1 256 5209 0 0 30
chirpCfg 0 0 0 0 0 0 0 1
chirpCfg 1 1 0 0 0 0 0 4
frameCfg 0 1 32 0 100 1 0
lowPower 0 0
guiMonitor -1 1 1 0 0 0 1
cfarCfg -1 0 2 8 4 3 0 15 1
sensorStart
";

    #[test]
    fn an_sdk_config_reads_as_its_chirp_and_frame() {
        let c = parse_ti_cfg(Path::new("x.cfg"), SDK_CFG).unwrap();
        assert_eq!(c.rx, [0, 1, 2, 3]);
        assert_eq!(c.tx_order, [0, 2]);
        assert_eq!((c.loops, c.frames), (32, 0));
        assert!((c.frame_period_s - 0.1).abs() < 1e-12);
        assert!(c.complex);
        assert!((c.chirp.start_frequency_hz - 60.25e9).abs() < 1.0);
        assert!((c.chirp.slope_hz_per_s - 70e12).abs() < 1.0);
        assert!((c.chirp.sample_rate_hz - 5.209e6).abs() < 1e-3);
        assert_eq!(c.chirp.samples, 256);
        assert!((c.chirp.ramp_end_time_s - 57.14e-6).abs() < 1e-15);
        // Real sampling is read from adcCfg; disagreeing buffer settings are refused.
        let real = SDK_CFG.replace("adcCfg 2 1", "adcCfg 2 0");
        let e = parse_ti_cfg(Path::new("x.cfg"), &real)
            .unwrap_err()
            .to_string();
        assert!(e.contains("adcbufCfg stores complex"), "{e}");
        let real = real.replace("adcbufCfg -1 0 1 1 1", "adcbufCfg -1 1 1 1 1");
        assert!(!parse_ti_cfg(Path::new("x.cfg"), &real).unwrap().complex);
    }

    #[test]
    fn configs_outside_the_cube_model_are_refused_with_their_line() {
        let cases = [
            (
                "chirpCfg 1 1 0 0 0 0 0 4",
                "chirpCfg 1 1 0 0 0 0 0 5",
                "TX mask 0b101",
            ),
            (
                "chirpCfg 1 1 0 0 0 0 0 4",
                "chirpCfg 1 1 0 0 0 0 0 2",
                "does not enable",
            ),
            (
                "chirpCfg 1 1 0 0 0 0 0 4",
                "chirpCfg 1 1 0 0 0 0 0 1",
                "second time",
            ),
            (
                "chirpCfg 1 1 0 0 0 0 0 4",
                "chirpCfg 1 1 0 0 5 0 0 4",
                "varies its profile",
            ),
            (
                "frameCfg 0 1 32 0 100 1 0",
                "frameCfg 0 2 32 0 100 1 0",
                "chirp 2 has no",
            ),
            (
                "frameCfg 0 1 32 0 100 1 0",
                "frameCfg 0 1 32 0 1 1 0",
                "shorter than",
            ),
            (
                "profileCfg 0 60.25",
                "profileCfg 0 6x.25",
                "line 8: profileCfg",
            ),
            ("channelCfg 15 5 0", "channelCfg 15", "1 fields, 2 expected"),
            (
                "frameCfg 0 1 32 0 100 1 0",
                "advFrameCfg 1 0 0 1 0",
                "sub-frames",
            ),
        ];
        for (from, to, want) in cases {
            let text = SDK_CFG.replace(from, to);
            let e = parse_ti_cfg(Path::new("x.cfg"), &text)
                .unwrap_err()
                .to_string();
            assert!(e.contains(want) && e.contains("x.cfg"), "{to}: {e}");
        }
        let e = parse_ti_cfg(Path::new("x.cfg"), "sensorStop\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no frameCfg"), "{e}");
    }
}
