//! Tests of `fusemap_pipeline::assembly::neighbours` (src/assembly/neighbours.rs).

use fusemap_pipeline::assembly::neighbours::*;

#[test]
fn nearest_and_within() {
    let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 3.0, 0.0]];
    let n = Neighbours::new(&pts, "test").unwrap();
    let near = n.nearest(&[0.9, 0.0, 0.0], 2);
    assert_eq!(near.iter().map(|p| p.0).collect::<Vec<_>>(), vec![1, 0]);
    assert!((near[0].1 - 0.01).abs() < 1e-6);
    let mut inside: Vec<usize> = n.within(&[0.0; 3], 1.5).iter().map(|p| p.0).collect();
    inside.sort_unstable();
    assert_eq!(inside, vec![0, 1]);
    assert_eq!(n.nearest(&[0.0; 3], 10).len(), 3);
    assert!(
        Neighbours::new(&[], "none")
            .unwrap()
            .within(&[0.0; 3], 1.0)
            .is_empty()
    );
}
