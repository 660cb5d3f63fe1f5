//! Frame captures as TI users record them: a DCA1000 `.bin` or a `.npy` cube with the radar's
//! `.cfg`, the board's antenna layout named or taken from the band (60-64 GHz: IWR6843ISK;
//! 76-81 GHz: IWR1443BOOST when the frame fires TX3, else IWR1642BOOST), and the enabled TX
//! and RX picked from it in the `.cfg`'s firing order.

use crate::{PipelineError, Result};
use fusemap_core::radar::{ArrayGeometry, FrameCapture};
use fusemap_core::radar_arrays;
use fusemap_io::axis_order::AxisOrder;
use fusemap_io::ti_cfg::TiConfig;
use std::path::{Path, PathBuf};

/// How to read a capture with a `.cfg`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TiOptions {
    pub cfg: PathBuf,
    /// A board of [`radar_arrays::NAMES`]; `None`: from the band.
    pub device: Option<String>,
    /// A `.npy` cube's axis order (see [`AxisOrder`]); `None`: inferred.
    pub layout: Option<String>,
}

/// A capture read with a `.cfg`: the frames, the board whose layout was used, the `.npy`
/// axis order and the warnings reading gave.
#[derive(Debug, Clone, PartialEq)]
pub struct TiFrames {
    pub capture: FrameCapture,
    pub device: String,
    pub order: Option<String>,
    pub warnings: Vec<String>,
}

/// The board a `.cfg` stands for when none is named.
fn board_for(cfg: &TiConfig) -> &'static str {
    if cfg.chirp.start_frequency_hz < 70e9 {
        "iwr6843isk"
    } else if cfg.tx_order.contains(&2) {
        "iwr1443boost"
    } else {
        "iwr1642boost"
    }
}

/// Reads `data` with `options`, checks it, and stamps frames at the `.cfg`'s periodicity
/// from 0.
pub fn load_ti_frames(data: &Path, options: &TiOptions) -> Result<TiFrames> {
    let cfg = fusemap_io::ti_cfg::read_ti_cfg(&options.cfg)?;
    let device = options
        .device
        .clone()
        .unwrap_or_else(|| board_for(&cfg).to_owned());
    let board = radar_arrays::named(&device).ok_or_else(|| {
        PipelineError::Invalid(format!(
            "--device {device}: not one of {}",
            radar_arrays::NAMES.join(", ")
        ))
    })?;
    let pick = |which: &str, wanted: &[usize], have: &[nalgebra::Point3<f64>]| {
        wanted
            .iter()
            .map(|&k| {
                have.get(k).copied().ok_or_else(|| {
                    PipelineError::Invalid(format!(
                        "{}: {which}{} is enabled, but the {device} has {} {which}",
                        options.cfg.display(),
                        k + 1,
                        have.len()
                    ))
                })
            })
            .collect::<Result<Vec<_>>>()
    };
    let array = ArrayGeometry {
        tx: pick("TX", &cfg.tx_order, &board.tx)?,
        rx: pick("RX", &cfg.rx, &board.rx)?,
    };
    let order = options
        .layout
        .as_deref()
        .map(|s| {
            s.parse::<AxisOrder>()
                .map_err(|e| PipelineError::Invalid(format!("--layout: {e}")))
        })
        .transpose()?;
    let read = fusemap_io::ti_capture::read_ti_capture(data, &cfg, order.as_ref())?;
    let capture = FrameCapture {
        chirp: cfg.chirp,
        array,
        cube: read.cube,
        stamp_ns: 0,
        frame_period_s: Some(cfg.frame_period_s),
    };
    capture
        .validate()
        .map_err(|e| PipelineError::Invalid(format!("{}: {e}", data.display())))?;
    for w in &read.warnings {
        tracing::warn!("{}: {w}", data.display());
    }
    Ok(TiFrames {
        capture,
        device,
        order: read.order.map(|o| o.to_string()),
        warnings: read.warnings,
    })
}
