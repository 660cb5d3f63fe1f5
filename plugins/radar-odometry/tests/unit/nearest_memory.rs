//! Tests of `fusemap_radar_odometry::nearest_memory` (src/nearest_memory.rs).

use fusemap_radar_odometry::nearest_memory::*;
use kiddo::ImmutableKdTree;
use nalgebra::Point2;

/// A point walked in small and large steps through a scattered target gets, at every
/// step, the answer of a brute-force search, and skips the tree on most small steps.
#[test]
fn remembered_answers_are_a_full_searchs() {
    let target: Vec<Point2<f64>> = (0..400)
        .map(|i| {
            let a = i as f64 * 0.37;
            Point2::new(
                a.cos() * (1.0 + 0.01 * i as f64),
                a.sin() * (0.5 + 0.02 * i as f64),
            )
        })
        .collect();
    let xy: Vec<[f64; 2]> = target.iter().map(|p| [p.x, p.y]).collect();
    let tree = ImmutableKdTree::<f64, 2>::new_from_slice(&xy).unwrap();
    let mut memory = None;
    let mut queries = 0;
    for step in 0..300 {
        let s = step as f64;
        // Mostly millimetre moves, with a jump every 50 steps.
        let q = Point2::new(0.001 * s + (step / 50) as f64, 0.3 - 0.0007 * s);
        let before = memory.map(|m: Memory<2>| m.at);
        for max_d in [0.05, 10.0] {
            let got = nearest_within(&tree, target.len(), |i| target[i], &q, max_d, &mut memory);
            let (best, squared) = target
                .iter()
                .enumerate()
                .map(|(i, p)| (i, (q - p).norm_squared()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            let want = (squared <= max_d * max_d).then_some((best, squared));
            assert_eq!(got, want, "step {step}, max_d {max_d}");
        }
        if memory.map(|m| m.at) != before {
            queries += 1;
        }
    }
    // The jumps and the candidates running out force queries; most steps need none.
    assert!(queries < 150, "{queries} tree queries in 300 steps");
}
