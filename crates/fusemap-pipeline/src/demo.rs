//! The demo job: the room-model job ([`crate::room_job`]) on the bundled `room-small` dataset
//! with the default configuration. The bundled sample map (`datasets/sample-room`) stays for
//! trying the readers and converters on a ready-made map.

use crate::Result;
use crate::room_job::config::RunConfig;
use crate::room_job::{Event, RoomMetrics, run_room};
use std::path::{Path, PathBuf};

/// The dataset the demo runs on, relative to the workspace root.
pub const DEMO_DATASET: &str = "datasets/room-small";

/// The bundled sample map, relative to the workspace root.
pub const SAMPLE_MAP: &str = "datasets/sample-room/sample-room.glb";

/// `rel` in this checkout.
fn in_workspace(rel: &str) -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    // crates/fusemap-pipeline -> the workspace root.
    manifest.ancestors().nth(2).unwrap_or(manifest).join(rel)
}

/// The demo dataset's path in this checkout.
pub fn default_dataset() -> PathBuf {
    in_workspace(DEMO_DATASET)
}

/// The sample map's path in this checkout.
pub fn default_sample() -> PathBuf {
    in_workspace(SAMPLE_MAP)
}

/// Runs the room-model job on the demo dataset, writing into `out`.
pub fn run_demo(out: &Path, progress: impl FnMut(Event)) -> Result<RoomMetrics> {
    run_room(&default_dataset(), &RunConfig::default(), out, progress)
}
