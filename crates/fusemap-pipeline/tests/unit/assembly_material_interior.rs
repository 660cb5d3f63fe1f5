//! Tests of `fusemap_pipeline::assembly::material_interior` (src/assembly/material_interior.rs).

use fusemap_pipeline::assembly::material_interior::*;

/// A 2 cm row: metal up to x = 0.4, cement after, one unlabelled point in the cement. With
/// a 10 cm guard the five points either side of the boundary are out, the unlabelled one
/// is out, and its neighbours stay in.
#[test]
fn points_near_another_material_are_left_out() {
    let pts: Vec<[f32; 3]> = (0..40).map(|i| [i as f32 * 0.02, 0.0, 0.0]).collect();
    let mut material: Vec<u16> = (0..40).map(|i| if i <= 20 { 4 } else { 1 }).collect();
    material[32] = 0;
    let inside = material_interior(&pts, &material, 0.101).unwrap();
    let out: Vec<usize> = (0..40).filter(|&i| !inside[i]).collect();
    assert_eq!(out, [16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 32]);
}

/// 4,000 scattered points in a 2 m cube: three slabs of material, every 50th point
/// unlabelled and every 97th a speck of material 2 inside the others. The cells' shortcut
/// and the trees give exactly what comparing every pair of points gives.
#[test]
fn the_shortcut_agrees_with_every_pair() {
    let mut state = 12345u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let pts: Vec<[f32; 3]> = (0..4000)
        .map(|_| [2.0 * next(), 2.0 * next(), 2.0 * next()])
        .collect();
    let material: Vec<u16> = pts
        .iter()
        .enumerate()
        .map(|(i, p)| match () {
            _ if i % 50 == 0 => 0,
            _ if i % 97 == 0 => 2,
            _ if p[0] < 0.8 => 1,
            _ if p[0] < 1.4 => 2,
            _ => 3,
        })
        .collect();
    let guard = 0.15f32;
    let want: Vec<bool> = (0..pts.len())
        .map(|i| {
            material[i] != 0
                && (0..pts.len()).all(|j| {
                    let d2: f32 = (0..3).map(|k| (pts[i][k] - pts[j][k]).powi(2)).sum();
                    material[j] == material[i] || material[j] == 0 || d2 > guard * guard
                })
        })
        .collect();
    let got = material_interior(&pts, &material, guard).unwrap();
    let inside = got.iter().filter(|&&b| b).count();
    assert!(inside > 500 && inside < 3500, "{inside} interior points");
    assert_eq!(got, want);
}
