//! fusemap-pipeline: runs fusemap jobs and assembles their results into the labelled map.
//!
//! For now it holds the demo job ([`demo`]) and the generator of the bundled sample map
//! ([`sample_room`]); the plug-in runner grows here as the plug-ins land.

pub mod demo;
pub mod error;
pub mod sample_room;

pub use error::{PipelineError, Result};
