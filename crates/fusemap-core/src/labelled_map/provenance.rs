//! Which plug-in runs produced a map.

use serde::{Deserialize, Serialize};

/// One plug-in run that wrote into the map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// Plug-in or stage name, e.g. `radar.imager/rma`.
    pub name: String,
    /// Version of the crate that ran.
    pub version: String,
    /// The parameters it ran with, as TOML text.
    pub parameters: String,
    /// Start of the run, nanoseconds since the Unix epoch.
    pub started_unix_ns: u64,
    /// How long it ran, seconds.
    pub duration_s: f64,
}
