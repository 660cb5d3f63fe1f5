//! fusemap's trajectory errors against evo's on shared TUM files where the truth is denser
//! than the estimate (100 Hz with repeated stamps, against a 13 Hz estimate with drift, a
//! 0.3 % scale error and a rigid offset; no estimate stamp lies halfway between two truth
//! stamps, where evo's float differences would break the tie either way): evo pairs each pose of the shorter trajectory, and
//! so must fusemap. The expected figures were printed by evo 1.38.1
//! (`sync.associate_trajectories(max_diff=0.01)`, `align(correct_scale=False)`, APE
//! translation part; RPE translation part and rotation angle in degrees, delta 1 frame).

use fusemap_radar_odometry::trajectory_error::{Alignment, ErrorStats, ape, associate, rpe};
use std::path::Path;

fn read(name: &str) -> Vec<fusemap_core::TrajectorySample> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    fusemap_io::tum::read_tum_samples(&path).unwrap()
}

#[test]
fn errors_match_evo_when_the_truth_is_denser() {
    let (truth, estimate) = (read("truth_dense.tum"), read("estimate_sparse.tum"));
    assert!(truth.windows(2).any(|w| w[0].stamp_ns == w[1].stamp_ns));
    let a = associate(&truth, &estimate, 10_000_000, 3).unwrap();
    assert_eq!(a.reference.len(), 399);
    let ate = ErrorStats::of(&ape(&a, Alignment::Se3).unwrap()).unwrap();
    let evo = [
        (ate.rmse, 0.4306894493739897),
        (ate.mean, 0.3864947521056328),
        (ate.median, 0.4328180836340292),
        (ate.std, 0.1900400178827498),
        (ate.min, 0.007448589450735916),
        (ate.max, 0.8520554279576894),
    ];
    for (ours, theirs) in evo {
        assert!(
            (ours - theirs).abs() < 1e-6,
            "{ours} against evo's {theirs}"
        );
    }
    let (t, r) = rpe(&a, Alignment::Se3, 1).unwrap();
    let (t, r) = (ErrorStats::of(&t).unwrap(), ErrorStats::of(&r).unwrap());
    assert!((t.rmse - 0.06588693634198842).abs() < 1e-6, "{}", t.rmse);
    assert!((r.rmse - 0.056890799636513945).abs() < 1e-6, "{}", r.rmse);
    // Either order pairs the same poses: the shorter trajectory leads.
    let b = associate(&estimate, &truth, 10_000_000, 3).unwrap();
    assert_eq!(b.reference.len(), 399);
}
