//! One timed export for `bench/write_vs_open3d.py`: generates the sample room with N points,
//! writes it once in FORMAT, and prints a JSON line with the time, the map's in-memory size and
//! the peak resident memory during the write.
//!
//! ```sh
//! cargo run --release -p fusemap-examples --example write_benchmark -- 1000000 glb out/map.glb
//! ```
//! Peak memory is Linux's VmHWM, reset (via /proc/self/clear_refs) after the map is built, so it
//! measures the map plus what the writer adds.

use anyhow::{Context, Result, bail};
use std::time::Instant;

fn status_kib(field: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(field))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [n, format, out] = &args[..] else {
        bail!("usage: write_benchmark POINTS FORMAT OUT");
    };
    let n: usize = n.parse().context("POINTS must be a number")?;
    let map = fusemap_pipeline::sample_room::generate(n, 1)?;
    let p = &map.points;
    // Bytes of the point columns: position 12, rgb 3, material 2, confidence, intensity,
    // incidence 4 each, sensor 1, normal 12.
    let map_bytes =
        p.len() * (12 + 3 + 2 + 4 + 4 + 4 + 1) + p.normals().map_or(0, |v| v.len() * 12);
    std::fs::write("/proc/self/clear_refs", "5").context("resetting the peak-RSS counter")?;
    let before = status_kib("VmRSS:").unwrap_or(0) * 1024;
    let t = Instant::now();
    fusemap_io::write_map(std::path::Path::new(out), &map, None)?;
    let seconds = t.elapsed().as_secs_f64();
    let peak = status_kib("VmHWM:").unwrap_or(0) * 1024;
    let file_bytes = std::fs::metadata(out)?.len();
    println!(
        "{{\"points\": {n}, \"format\": \"{format}\", \"seconds\": {seconds:.4}, \"map_bytes\": {map_bytes}, \"rss_before_write\": {before}, \"peak_rss_during_write\": {peak}, \"file_bytes\": {file_bytes}}}"
    );
    Ok(())
}
