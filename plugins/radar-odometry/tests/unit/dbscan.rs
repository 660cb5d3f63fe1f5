//! Tests of `fusemap_radar_odometry::dbscan` (src/dbscan.rs).

use fusemap_radar_odometry::dbscan::*;

fn settings(eps: f64, min_points: usize) -> DbscanSettings {
    DbscanSettings { eps, min_points }
}

/// The check against linfa-clustering, built with the `linfa-reference` feature.
#[cfg(feature = "linfa-reference")]
mod against_linfa {
    use super::*;
    use linfa::traits::Transformer;
    use rand::{Rng, SeedableRng};
    use std::collections::HashMap;

    /// Blobs, a bridge of points and scattered noise, against linfa-clustering's DBSCAN:
    /// the same noise, and the same partition of the core points (a point that is not core
    /// but within eps of two clusters may go to either, so those are not compared).
    fn agrees_with_linfa<const D: usize>(seed: u64) {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let mut pts: Vec<[f64; D]> = Vec::new();
        for b in 0..6 {
            let centre = [0.0; D].map(|_| rng.gen_range(-3.0..3.0));
            for _ in 0..40 + 20 * b {
                pts.push(centre.map(|c| c + rng.gen_range(-0.3..0.3)));
            }
        }
        for _ in 0..150 {
            pts.push([0.0; D].map(|_| rng.gen_range(-4.0..4.0)));
        }
        let s = settings(0.2, 4);
        let ours = dbscan(&pts, &s).unwrap();
        let flat: Vec<f64> = pts.iter().flatten().copied().collect();
        let array = ndarray::Array2::from_shape_vec((pts.len(), D), flat).unwrap();
        let theirs = linfa_clustering::Dbscan::params(s.min_points)
            .tolerance(s.eps)
            .transform(&array)
            .unwrap();
        let eps2 = s.eps * s.eps;
        let is_core =
            |i: usize| pts.iter().filter(|q| dist2(&pts[i], q) <= eps2).count() >= s.min_points;
        let mut map: HashMap<usize, usize> = HashMap::new();
        let mut back: HashMap<usize, usize> = HashMap::new();
        let mut clusters = 0;
        for i in 0..pts.len() {
            assert_eq!(ours[i].is_none(), theirs[i].is_none(), "point {i}");
            if let (true, Some(a), Some(b)) = (is_core(i), ours[i], theirs[i]) {
                assert_eq!(*map.entry(a).or_insert(b), b, "point {i}");
                assert_eq!(*back.entry(b).or_insert(a), a, "point {i}");
                clusters = clusters.max(a + 1);
            }
        }
        assert!(
            clusters >= 3,
            "{clusters} clusters: the data should have several"
        );
    }

    #[test]
    fn the_same_clusters_as_linfa_in_2d_and_3d() {
        for seed in 0..4 {
            agrees_with_linfa::<2>(seed);
            agrees_with_linfa::<3>(seed);
        }
    }
}

#[test]
fn a_dense_cell_and_a_chain() {
    // Ten points in one cell, a chain leaving it 0.09 apart, a lone point.
    let mut pts: Vec<[f64; 2]> = (0..10).map(|i| [0.001 * i as f64, 0.0]).collect();
    pts.extend((1..6).map(|i| [0.09 * i as f64, 0.0]));
    pts.push([5.0, 5.0]);
    let l = dbscan(&pts, &settings(0.1, 3)).unwrap();
    assert!(l[..15].iter().all(|c| *c == Some(0)), "{l:?}");
    assert_eq!(l[15], None);
    // With min_points 4 the chain's far end (two neighbours and itself) is a border
    // point only if it touches a core point: the point before it has three.
    let l = dbscan(&pts, &settings(0.1, 4)).unwrap();
    assert_eq!(l[14], None, "{l:?}");
}

#[test]
fn bad_settings_and_points_are_errors() {
    let pts = [[0.0, 0.0], [f64::NAN, 1.0]];
    assert!(dbscan(&pts, &settings(0.1, 2)).is_err());
    assert!(dbscan(&pts[..1], &settings(0.0, 2)).is_err());
    assert!(dbscan(&pts[..1], &settings(0.1, 0)).is_err());
    assert!(dbscan::<2>(&[], &settings(0.1, 2)).unwrap().is_empty());
    // A detection at 1e308 m (found by the CSV-frames fuzz target) once overflowed the
    // cell keys; it is refused, naming the point.
    let e = dbscan(&[[0.0, 0.0], [1e308, 0.0]], &settings(0.1, 2)).unwrap_err();
    assert!(e.to_string().contains("point 1"), "{e}");
}
