//! The frame captures a radar command's input stands for: a TI capture read with its `.cfg`
//! ([`crate::ti_frames`]), or the JSON-described captures of a dataset directory or one
//! description ([`crate::radar_job::frame_capture_paths`]), loaded one at a time.

use crate::radar_job::{frame_capture_paths, load_frames};
use crate::ti_frames::{TiFrames, TiOptions, load_ti_frames};
use crate::{PipelineError, Result};
use fusemap_core::radar::FrameCapture;
use std::path::{Path, PathBuf};

/// `e`, raised while processing the capture at `path`, naming that file (once).
pub fn in_capture(path: &Path, e: PipelineError) -> PipelineError {
    let name = path.display().to_string();
    if e.to_string().contains(&name) {
        e
    } else {
        PipelineError::Invalid(format!("{name}: {e}"))
    }
}

/// Where a command's frames come from.
pub struct FrameInput {
    /// The TI capture, read at once (its `.cfg`, board and warnings with it).
    pub raw: Option<TiFrames>,
    /// The captures, in order (the TI capture's file alone when `raw` is set).
    pub paths: Vec<PathBuf>,
}

impl FrameInput {
    /// Reads a TI capture with `ti`, or lists the described captures of `input`.
    pub fn open(input: &Path, ti: Option<&TiOptions>) -> Result<Self> {
        let raw = ti.map(|t| load_ti_frames(input, t)).transpose()?;
        let paths = match raw {
            Some(_) => vec![input.to_path_buf()],
            None => frame_capture_paths(input)?,
        };
        Ok(FrameInput { raw, paths })
    }

    /// Calls `f` on every capture in order, loading described ones one at a time. An error of
    /// `f` names the capture's file (the detector's own errors, a power map overflowing on
    /// enormous samples or an array with no uniform row, know nothing of files).
    pub fn for_each(&self, mut f: impl FnMut(&FrameCapture) -> Result<()>) -> Result<()> {
        match &self.raw {
            Some(t) => f(&t.capture).map_err(|e| in_capture(&self.paths[0], e)),
            None => self
                .paths
                .iter()
                .try_for_each(|json| f(&load_frames(json)?).map_err(|e| in_capture(json, e))),
        }
    }

    /// The capture names, for metrics.
    pub fn names(&self) -> Vec<String> {
        self.paths.iter().map(|p| p.display().to_string()).collect()
    }
}
