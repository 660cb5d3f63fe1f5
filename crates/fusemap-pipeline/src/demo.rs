//! The demo job: read the bundled sample map and write it in every export format, with the
//! figures of the run in `metrics.json`. Later issues grow it into the full room model.

use crate::{PipelineError, Result};
use fusemap_core::LabelledMap;
use fusemap_io::{read_map, write_map};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The bundled sample map, relative to the workspace root.
pub const SAMPLE_MAP: &str = "datasets/sample-room/sample-room.glb";

/// The sample map's path in this checkout.
pub fn default_sample() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    // crates/fusemap-pipeline -> the workspace root.
    manifest
        .ancestors()
        .nth(2)
        .unwrap_or(manifest)
        .join(SAMPLE_MAP)
}

/// One written file.
#[derive(Debug, Clone, Serialize)]
pub struct Output {
    pub file: String,
    pub bytes: u64,
    pub write_seconds: f64,
}

/// What the demo measured; written as `metrics.json`.
#[derive(Debug, Clone, Serialize)]
pub struct DemoMetrics {
    pub input: String,
    pub point_count: usize,
    pub triangle_count: usize,
    pub points_with_radar_return: usize,
    /// Points per material name.
    pub points_per_material: std::collections::BTreeMap<String, usize>,
    pub bounds_min_m: [f32; 3],
    pub bounds_max_m: [f32; 3],
    pub read_seconds: f64,
    pub outputs: Vec<Output>,
}

/// The run configuration recorded in `map.mcap`.
fn config_text(input: &Path) -> String {
    format!(
        "[demo]\ninput = {:?}\noutputs = [\"map.glb\", \"map.mcap\", \"map.ply\"]\n",
        input.display().to_string()
    )
}

fn metrics_of(map: &LabelledMap, input: &Path, read_seconds: f64) -> DemoMetrics {
    let mut per_material = std::collections::BTreeMap::new();
    for &id in map.points.material() {
        let name = map
            .meta
            .materials
            .get(id)
            .map_or_else(|| id.to_string(), |m| m.name.clone());
        *per_material.entry(name).or_insert(0) += 1;
    }
    let (lo, hi) = map.bounds().unwrap_or(([0.0; 3], [0.0; 3]));
    DemoMetrics {
        input: input.display().to_string(),
        point_count: map.points.len(),
        triangle_count: map.mesh.as_ref().map_or(0, |m| m.triangles.len()),
        points_with_radar_return: map
            .points
            .intensity()
            .iter()
            .filter(|v| !v.is_nan())
            .count(),
        points_per_material: per_material,
        bounds_min_m: lo,
        bounds_max_m: hi,
        read_seconds,
        outputs: Vec::new(),
    }
}

/// Runs the demo on `input`, writing `map.glb`, `map.mcap`, `map.ply` and `metrics.json` into
/// `out` (created if missing). `progress` is called with each file name before it is written.
pub fn run_demo(input: &Path, out: &Path, mut progress: impl FnMut(&str)) -> Result<DemoMetrics> {
    crate::outputs::create_dir(out)?;
    let t = Instant::now();
    let map = read_map(input)?;
    let mut metrics = metrics_of(&map, input, t.elapsed().as_secs_f64());
    tracing::info!(points = map.points.len(), "read {}", input.display());
    let config = config_text(input);
    for name in ["map.glb", "map.mcap", "map.ply"] {
        progress(name);
        let path = out.join(name);
        let t = Instant::now();
        write_map(&path, &map, Some(&config))?;
        let write_seconds = t.elapsed().as_secs_f64();
        let bytes = std::fs::metadata(&path)
            .map_err(|error| PipelineError::Os {
                path: path.clone(),
                error,
            })?
            .len();
        tracing::info!(bytes, write_seconds, "wrote {}", path.display());
        metrics.outputs.push(Output {
            file: name.into(),
            bytes,
            write_seconds,
        });
    }
    let path = out.join("metrics.json");
    let text = serde_json::to_string_pretty(&metrics)
        .map_err(|e| PipelineError::Invalid(e.to_string()))?;
    fusemap_io::atomic::write_atomic(&path, |w| {
        use std::io::Write;
        w.write_all(text.as_bytes())
            .map_err(|e| fusemap_io::IoError::os(&path, e))
    })?;
    Ok(metrics)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn demo_writes_every_output_and_counts_agree() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.glb");
        let map = crate::sample_room::generate(2_000, 1).unwrap();
        write_map(&input, &map, None).unwrap();
        let out = dir.path().join("out");
        let mut seen = Vec::new();
        let m = run_demo(&input, &out, |f| seen.push(f.to_owned())).unwrap();
        assert_eq!(seen, ["map.glb", "map.mcap", "map.ply"]);
        assert_eq!(m.point_count, 2_000);
        assert_eq!(m.points_per_material.values().sum::<usize>(), 2_000);
        for f in ["map.glb", "map.mcap", "map.ply"] {
            assert_eq!(read_map(&out.join(f)).unwrap().points.len(), 2_000, "{f}");
        }
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
        assert_eq!(json["point_count"], 2_000);
    }

    #[test]
    fn the_bundled_sample_is_what_its_generator_makes() {
        // datasets/sample-room/README.md: 30,000 points, seed 2026.
        let bundled = read_map(&default_sample()).unwrap();
        let fresh = crate::sample_room::generate(30_000, 2026).unwrap();
        assert_eq!(bundled.points.positions(), fresh.points.positions());
        assert_eq!(bundled.points.material(), fresh.points.material());
        assert_eq!(bundled.mesh, fresh.mesh);
    }

    #[test]
    fn a_missing_input_is_an_error_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let e = run_demo(Path::new("nowhere/room.glb"), dir.path(), |_| {})
            .unwrap_err()
            .to_string();
        assert!(e.contains("nowhere/room.glb"), "{e}");
    }
}
