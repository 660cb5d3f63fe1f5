//! Tests of `fusemap_pipeline::eval_job` (src/eval_job.rs).

use fusemap_pipeline::eval_job::*;
use fusemap_radar_odometry::trajectory_error::Alignment;

/// A pose at 1e308 m gives an error that overflows: without alignment the evaluation is
/// refused, naming both files, before its output directory is made (it used to print an
/// RMSE of inf and succeed).
#[test]
fn overflowing_errors_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, big: bool| {
        let text: String = (0..20)
            .map(|i| {
                let x = if big && i == 7 { 1e308 } else { i as f64 * 0.5 };
                format!("{i} {x} {} 0 0 0 0 1\n", i as f64 * 0.1)
            })
            .collect();
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let (a, b) = (write("ref.txt", false), write("est.txt", true));
    let job = EvalJob {
        metric: Metric::Ate,
        alignment: Alignment::None,
        max_diff_ns: 10_000_000,
    };
    let out = dir.path().join("out");
    let e = evaluate(&b, &a, &job, Some(&out)).unwrap_err().to_string();
    assert!(e.contains("est.txt") && e.contains("not finite"), "{e}");
    assert!(!out.exists());
    let fine = evaluate(&a, &a, &job, None).unwrap();
    assert_eq!(fine.translation_m.rmse, 0.0);
    // RPE over more poses than the files pair: the error names both files.
    let rpe = EvalJob {
        metric: Metric::Rpe { delta: 50 },
        ..job
    };
    let e = evaluate(&a, &a, &rpe, None).unwrap_err().to_string();
    assert!(e.contains("ref.txt against") && e.contains("RPE"), "{e}");
}
