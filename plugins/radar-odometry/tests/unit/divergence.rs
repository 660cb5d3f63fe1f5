//! Tests of `fusemap_radar_odometry::divergence` (src/divergence.rs).

use fusemap_core::Pose;
use fusemap_radar_odometry::divergence::*;
use nalgebra::Vector3;

fn drive(speed: f64, turn: f64, n: usize) -> Vec<Pose> {
    (0..n)
        .map(|k| {
            let t = k as f64 * 0.1;
            Pose::new(
                Vector3::new(speed * t, 0.0, 0.0),
                Vector3::new(0.0, 0.0, turn * t),
            )
        })
        .collect()
}

/// A copy that follows the Doppler within its noise is not flagged; one that stalls (a
/// quarter of the speed) or spins (0.5 rad/s more) is, once the stretch is long enough.
#[test]
fn stalls_and_spins_are_flagged_and_followers_are_not() {
    let s = DivergenceSettings::default();
    let doppler = drive(10.0, 0.0, 200);
    let follower = drive(10.2, 0.001, 200);
    assert!(
        divergence(&follower, &doppler, &s)
            .flagged_frames
            .is_empty()
    );
    let stall = divergence(&drive(2.5, 0.0, 200), &doppler, &s);
    // At frame 2, 2 m of Doppler path against 0.5 m: 1.5 > 0.2 + 1 (not yet at frame 1).
    assert_eq!(stall.flagged_frames.first(), Some(&2));
    let spin = divergence(&drive(10.0, 0.5, 200), &doppler, &s);
    // 0.1 rad by frame 2, over the 3 degrees (0.052 rad) of a straight Doppler path.
    assert_eq!(spin.flagged_frames.first(), Some(&2), "{spin:?}");
    assert!(spin.worst_heading_deg > 5.0);
    // A turn 10 % sharper than the Doppler's is within the bound, 30 % is not.
    let doppler = drive(10.0, 0.3, 200);
    let sharper = divergence(&drive(10.0, 0.33, 200), &doppler, &s);
    assert!(sharper.flagged_frames.is_empty(), "{sharper:?}");
    let spun = divergence(&drive(10.0, 0.39, 200), &doppler, &s);
    assert!(!spun.flagged_frames.is_empty());
}
