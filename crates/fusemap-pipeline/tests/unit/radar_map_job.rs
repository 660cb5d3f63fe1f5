//! Tests of `fusemap_pipeline::radar_map_job` (src/radar_map_job.rs).

use fusemap_pipeline::radar_map_job::*;
use std::path::Path;

fn workbench(file: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../datasets/workbench/workbench")
        .join(file)
}

/// The workbench set (106 targets; radar estimates with an affine distortion, a smooth
/// warp and 4 mm Gaussian noise per axis, camera markers with 1 mm): over 1000 divisions
/// the test RMSE orders similarity > affine > spline as seed 000's Table II, and the
/// spline's is within 1.3 times the radar noise (4 mm per axis is 5.66 mm in 2-D).
#[test]
fn the_workbench_orders_the_models_as_seed_000() {
    let dir = tempfile::tempdir().unwrap();
    let m = radar_map(
        &workbench("radar_estimates.csv"),
        &workbench("camera_markers.csv"),
        Some(&workbench("surface_markers.csv")),
        &RadarMapJob::default(),
        dir.path(),
    )
    .unwrap();
    assert_eq!((m.pairs, m.dims, m.plane_projected), (106, 2, true));
    let test: Vec<f64> = m.models.iter().map(|s| s.test_rmse.median).collect();
    println!("test RMSE medians {test:?}, p {:?}", m.p);
    assert!(test[0] > test[1] && test[1] > test[2], "{test:?}");
    assert!(test[2] < 1.3 * 0.004 * 2f64.sqrt(), "{}", test[2]);
    let p = m.p.unwrap();
    assert!(p.used > 0.0 && p.used < 1.0 && p.cv_minimum.is_some());
    // Fitted on all pairs, the two low-order models fit about as well as on 70 % of them
    // (their training error: a few parameters against 106 pairs).
    assert_eq!(m.fitted.len(), 3);
    for (f, s) in m.fitted.iter().zip(&m.models).take(2) {
        let ratio = f.rms_on_fitted_pairs_m / s.train_rmse.median;
        assert!((0.9..1.1).contains(&ratio), "{} {ratio}", f.model);
    }
    for f in [
        "metrics.json",
        "p_choice.png",
        "histogram_similarity.png",
        "histogram_affine.png",
        "histogram_tps.png",
        "residuals.png",
        "transforms.json",
        "transform_similarity.txt",
        "transform_affine.txt",
        "transform_tps.txt",
    ] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
}

#[test]
fn mismatched_dimensions_and_too_few_pairs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let job = RadarMapJob {
        p: Some(0.9),
        ..RadarMapJob::default()
    };
    // 3-D estimates onto 2-D truth.
    let three = dir.path().join("three.csv");
    std::fs::write(&three, "id,x_m,y_m,z_m\n0,1,2,3\n").unwrap();
    let e = radar_map(
        &three,
        &workbench("radar_estimates.csv"),
        None,
        &job,
        dir.path(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("cannot map"), "{e}");
    // Two pairs are not enough to divide.
    let few = dir.path().join("few.csv");
    std::fs::write(&few, "id,x_m,y_m\n0,0.25,0.12\n1,0.3,0.1\n").unwrap();
    let e = radar_map(&few, &few, None, &job, dir.path()).unwrap_err();
    assert!(e.to_string().contains("at least"), "{e}");
}
