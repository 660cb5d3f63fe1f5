//! Times DBSCAN for `bench/dbscan_vs_sklearn.py`:
//! `dbscan_timing POINTS.bin D EPS MIN_POINTS LABELS_OUT [linfa]` reads little-endian f64
//! points (D = 2 or 3 values each), clusters them with fusemap's grid DBSCAN and, when asked,
//! with linfa-clustering's, and prints `fusemap SECONDS CLUSTERS` (and `linfa SECONDS
//! CLUSTERS`), medians of 101 runs under 10,000 points and five above (three for linfa,
//! whose runs take seconds on dense clusters). The labels of fusemap's run (-1 for noise) go to LABELS_OUT as i64.

use fusemap_radar_odometry::dbscan::{DbscanSettings, dbscan};
use linfa::ParamGuard;
use linfa::traits::Transformer;
use std::time::Instant;

fn median_secs<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..runs {
        let t0 = Instant::now();
        last = Some(f());
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    (times[runs / 2], last.expect("at least one run"))
}

fn run<const D: usize>(values: &[f64], s: &DbscanSettings, labels_out: &str, linfa: bool) {
    let pts: Vec<[f64; D]> = values
        .chunks_exact(D)
        .map(|c| std::array::from_fn(|i| c[i]))
        .collect();
    let (t, labels) = median_secs(
        std::env::var("REPS").map_or(5, |v| v.parse().unwrap()),
        || dbscan(&pts, s).unwrap_or_else(|e| panic!("{e}")),
    );
    let clusters = labels.iter().flatten().max().map_or(0, |m| m + 1);
    println!("fusemap {t:.6} {clusters}");
    let bytes: Vec<u8> = labels
        .iter()
        .flat_map(|l| l.map_or(-1, |c| c as i64).to_le_bytes())
        .collect();
    std::fs::write(labels_out, bytes).unwrap_or_else(|e| panic!("{labels_out}: {e}"));
    if linfa {
        let array = ndarray::Array2::from_shape_vec((pts.len(), D), values.to_vec())
            .unwrap_or_else(|e| panic!("{e}"));
        let params = linfa_clustering::Dbscan::params(s.min_points)
            .tolerance(s.eps)
            .check()
            .unwrap_or_else(|e| panic!("{e}"));
        let (t, labels) = median_secs(3, || params.transform(&array));
        let clusters = labels.iter().flatten().max().map_or(0, |m| m + 1);
        println!("linfa {t:.6} {clusters}");
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    assert!(
        a.len() == 6 || a.len() == 7,
        "usage: dbscan_timing POINTS.bin D EPS MIN_POINTS LABELS_OUT [linfa]"
    );
    let bytes = std::fs::read(&a[1]).unwrap_or_else(|e| panic!("{}: {e}", a[1]));
    let values: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().expect("eight bytes")))
        .collect();
    let s = DbscanSettings {
        eps: a[3].parse().expect("EPS"),
        min_points: a[4].parse().expect("MIN_POINTS"),
    };
    let linfa = a.get(6).is_some_and(|w| w == "linfa");
    match a[2].as_str() {
        "2" => run::<2>(&values, &s, &a[5], linfa),
        "3" => run::<3>(&values, &s, &a[5], linfa),
        d => panic!("D is {d}: 2 or 3"),
    }
}
