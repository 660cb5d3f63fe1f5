//! Builds the bundled sample map and writes it where the demo finds it.
//!
//! ```sh
//! cargo run --release -p fusemap-examples --example sample_room -- [POINTS] [SEED] [OUT.glb]
//! ```
//! Defaults: 30,000 points, seed 2026, `datasets/sample-room/sample-room.glb`.

use anyhow::{Context, Result};
use std::path::PathBuf;

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let points: usize = args
        .next()
        .map_or(Ok(30_000), |a| a.parse())
        .context("POINTS must be a number")?;
    let seed: u64 = args
        .next()
        .map_or(Ok(2026), |a| a.parse())
        .context("SEED must be a number")?;
    let out = args
        .next()
        .map_or_else(fusemap_pipeline::demo::default_sample, PathBuf::from);
    let map = fusemap_pipeline::sample_room::generate(points, seed)?;
    fusemap_io::write_map(&out, &map, None)?;
    println!(
        "{} points, {} materials -> {}",
        map.points.len(),
        map.meta.materials.len() - 1,
        out.display()
    );
    Ok(())
}
