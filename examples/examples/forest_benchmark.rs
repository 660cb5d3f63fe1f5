//! Random-forest speed for `bench/forest_vs_sklearn.py`: trains on a CSV of labelled samples,
//! scores a test CSV, and classifies a cube of `width x height` pixels tiled from the test
//! samples. Prints one JSON line of timings and accuracy.
//!
//!     forest_benchmark TRAIN.csv TEST.csv TREES MAX_DEPTH WIDTH HEIGHT [SEED]
//!
//! `MAX_DEPTH` 0 grows the trees without a depth limit; `SEED` (default 1) seeds the forest.
//! `REPEAT=N` in the environment classifies the cube N times and reports the fastest (for
//! comparing builds on a noisy machine; the side-by-side script runs each side once).

use anyhow::{Context, Result};
use fusemap_multispectral::forest::{Forest, ForestSettings, Samples};
use fusemap_multispectral::training::from_csv;
use std::time::Instant;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    anyhow::ensure!(
        args.len() == 7 || args.len() == 8,
        "usage: forest_benchmark TRAIN.csv TEST.csv TREES MAX_DEPTH WIDTH HEIGHT [SEED]"
    );
    let read = |p: &str| -> Result<_> {
        Ok(from_csv(
            &std::fs::read_to_string(p).context(p.to_owned())?,
            p,
        )?)
    };
    let (train, test) = (read(&args[1])?, read(&args[2])?);
    let num = |i: usize| -> Result<usize> { args[i].parse().context("a number") };
    let names: Vec<String> = {
        let mut v = train.labels.clone();
        v.sort();
        v.dedup();
        v
    };
    let index = |l: &String| names.iter().position(|n| n == l).unwrap_or(0) as u16;
    let labels: Vec<u16> = train.labels.iter().map(index).collect();
    let settings = ForestSettings {
        trees: num(3)?,
        max_depth: Some(num(4)?).filter(|&d| d > 0),
        seed: if args.len() == 8 { num(7)? as u64 } else { 1 },
        ..ForestSettings::default()
    };
    let start = Instant::now();
    let forest = Forest::train(
        &Samples {
            features: train.bands,
            values: &train.values,
            labels: &labels,
        },
        settings,
    )?;
    let train_seconds = start.elapsed().as_secs_f64();
    let pred = forest.predict_rows(&test.values);
    let right = pred
        .iter()
        .zip(&test.labels)
        .filter(|(p, l)| p.map(|p| p.0) == Some(index(l)))
        .count();
    let (w, h) = (num(5)?, num(6)?);
    let cube: Vec<f32> = test
        .values
        .iter()
        .copied()
        .cycle()
        .take(w * h * test.bands)
        .collect();
    let mut predict_seconds = f64::INFINITY;
    let mut labels = Vec::new();
    for _ in 0..std::env::var("REPEAT")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(1)
    {
        let start = Instant::now();
        labels = forest.predict_rows(&cube);
        predict_seconds = predict_seconds.min(start.elapsed().as_secs_f64());
    }
    println!(
        "{}",
        serde_json::json!({
            "train_seconds": train_seconds,
            "accuracy": right as f64 / test.len() as f64,
            "oob_accuracy": forest.oob_accuracy,
            "predict_seconds": predict_seconds,
            "pixels": labels.len(),
            "nodes": forest.trees.iter().map(Vec::len).sum::<usize>(),
        })
    );
    Ok(())
}
