//! Tests of `fusemap_pipeline::assembly::outlier_filter` (src/assembly/outlier_filter.rs).

use fusemap_pipeline::assembly::neighbours::Neighbours;
use fusemap_pipeline::assembly::outlier_filter::*;
use rand::{Rng, SeedableRng};

/// A 1 cm grid on a 1 m square plus 20 points scattered 0.2-0.5 m above it: every
/// scattered point goes, every grid point stays.
#[test]
fn isolated_points_go() {
    let mut pts: Vec<[f32; 3]> = (0..100)
        .flat_map(|i| (0..100).map(move |j| [i as f32 * 0.01, j as f32 * 0.01, 0.0]))
        .collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    for _ in 0..20 {
        pts.push([rng.r#gen(), rng.r#gen(), rng.gen_range(0.2..0.5)]);
    }
    let cloud = Neighbours::new(&pts, "test").unwrap();
    let kept = remove_outliers(&cloud, &OutlierSettings::default(), "test").unwrap();
    assert_eq!(kept.indices, (0..10_000).collect::<Vec<_>>());
    assert!(
        kept.threshold_m > 0.01 && kept.threshold_m < 0.2,
        "{}",
        kept.threshold_m
    );
}

#[test]
fn settings_and_small_clouds() {
    let pts = [[0.0f32; 3]; 3];
    let cloud = Neighbours::new(&pts, "t").unwrap();
    let all = remove_outliers(&cloud, &OutlierSettings::default(), "t").unwrap();
    assert_eq!(all.indices.len(), 3);
    let bad = OutlierSettings {
        mean_k: 0,
        std_multiplier: 1.0,
    };
    assert!(remove_outliers(&cloud, &bad, "t").is_err());
}
