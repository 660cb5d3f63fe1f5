//! Times a 2-D thin-plate spline fit and its evaluation, for `bench/tps_vs_scipy.py`:
//! `tps_timing TRAIN.csv TEST.csv P REPS` reads `x,y,u,v` rows (source, target) for training
//! and `x,y` rows for testing, prints the mean microseconds per fit-and-evaluate over REPS
//! runs, then the test predictions as `u,v` rows.

use fusemap_radar_lidar::mapping::SpatialMapping;
use fusemap_radar_lidar::tps::ThinPlateSpline;
use nalgebra::Vector2;

fn rows(path: &str) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .lines()
        .map(|l| l.split(',').map(|v| v.trim().parse().unwrap()).collect())
        .collect()
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    assert!(a.len() == 5, "usage: tps_timing TRAIN.csv TEST.csv P REPS");
    let train = rows(&a[1]);
    let test: Vec<Vector2<f64>> = rows(&a[2])
        .iter()
        .map(|r| Vector2::new(r[0], r[1]))
        .collect();
    let (p, reps): (f64, usize) = (a[3].parse().unwrap(), a[4].parse().unwrap());
    let x: Vec<Vector2<f64>> = train.iter().map(|r| Vector2::new(r[0], r[1])).collect();
    let y: Vec<Vector2<f64>> = train.iter().map(|r| Vector2::new(r[2], r[3])).collect();
    let run = || {
        let s = ThinPlateSpline::fit(&x, &y, p).unwrap();
        test.iter().map(|q| s.map(q)).collect::<Vec<_>>()
    };
    let start = std::time::Instant::now();
    let mut out = Vec::new();
    for _ in 0..reps {
        out = std::hint::black_box(run());
    }
    println!("{:.3}", start.elapsed().as_secs_f64() / reps as f64 * 1e6);
    for q in out {
        println!("{},{}", q.x, q.y);
    }
}
