//! fusemap-pipeline: runs fusemap jobs and assembles their results into the labelled map.
//!
//! It holds the demo job ([`demo`]), the generator of the bundled sample map ([`sample_room`])
//! and the radar imaging and calibration jobs ([`radar_job`]).

pub mod classify_job;
pub mod demo;
pub mod error;
pub mod radar_job;
pub mod sample_room;

pub use error::{PipelineError, Result};
