//! The map filters on a dataset's merged LiDAR stations: writes the merged cloud as binary PCD
//! (for the peer to read the same points), then times fusemap's voxel filter and statistical
//! outlier removal on it and prints one JSON line. `bench/filters_vs_open3d.py` runs it beside
//! Open3D's `voxel_down_sample` and `remove_statistical_outlier`.
//!
//! ```sh
//! cargo run --release -p fusemap-examples --example filter_benchmark -- DATASET MERGED.pcd [VOXEL]
//! ```

use anyhow::{Context, Result};
use fusemap_pipeline::assembly::neighbours::Neighbours;
use fusemap_pipeline::assembly::outlier_filter::{OutlierSettings, remove_outliers};
use fusemap_pipeline::assembly::voxel_filter::voxel_filter;
use fusemap_pipeline::room_job::stations::load_stations;
use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let dataset = PathBuf::from(args.next().context("DATASET")?);
    let merged_pcd = PathBuf::from(args.next().context("MERGED.pcd")?);
    let voxel: f64 = args
        .next()
        .map_or(Ok(0.01), |a| a.parse())
        .context("VOXEL")?;
    let manifest = fusemap_io::manifest::read_manifest(&dataset.join("dataset.toml"))?;
    let stations = load_stations(&dataset, &manifest)?;
    let (points, _) = stations.merged();
    let cloud = fusemap_core::PointCloud::new(points.clone(), "map", 0);
    fusemap_io::pcd::write_pcd(
        &merged_pcd,
        &fusemap_io::CloudView::from(&cloud),
        fusemap_io::pcd::PcdEncoding::Binary,
    )?;
    let t = Instant::now();
    let v = voxel_filter(&points, voxel, "merged")?;
    let voxel_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let tree = Neighbours::new(&v.centroids, "filtered")?;
    let kept = remove_outliers(&tree, &OutlierSettings::default(), "filtered")?;
    let outlier_s = t.elapsed().as_secs_f64();
    println!(
        "{}",
        serde_json::json!({
            "points": points.len(),
            "after_voxel": v.centroids.len(),
            "after_outliers": kept.indices.len(),
            "voxel_s": voxel_s,
            "outlier_s": outlier_s,
        })
    );
    Ok(())
}
