//! Tests of `fusemap_pipeline::odometry_input` (src/odometry_input.rs).

use fusemap_core::PoseDef;
use fusemap_pipeline::odometry_input::*;
use std::path::Path;

/// The corridor's frames, split between two radars of a rig: one the corridor's radar
/// (mounted at the platform origin), one a copy mounted 0.3 m to the left and turned
/// 90 deg, its detections moved into its own frame; the rig's scans hold both radars'
/// detections back where the corridor's are.
#[test]
fn a_rig_of_two_radars_reads_as_platform_scans() {
    let ws = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let corridor = ws.join("datasets/corridor-odometry");
    let (frames, _) = load_frames(&corridor, &ReadOptions::default()).unwrap();
    let frames = &frames[..5];
    let tmp = tempfile::tempdir().unwrap();
    let mount = PoseDef {
        translation: [0.0, 0.3, 0.0],
        rpy_deg: [0.0, 0.0, 90.0],
    };
    let inverse = mount.pose().inverse();
    std::fs::create_dir(tmp.path().join("left")).unwrap();
    for (k, f) in frames.iter().enumerate() {
        let mut text = format!(
            "# stamp_ns {}\nx_m,y_m,z_m,doppler,intensity\n",
            f.stamp_ns + 5_000_000
        );
        for d in &f.detections {
            let p = inverse * d.position;
            text += &format!(
                "{},{},{},{},{}\n",
                p.x, p.y, p.z, d.radial_velocity, d.intensity
            );
        }
        std::fs::write(tmp.path().join(format!("left/{k:03}.csv")), text).unwrap();
    }
    let rig = tmp.path().join("rig.toml");
    std::fs::write(
        &rig,
        format!(
            "[[radars]]\nname = \"main\"\nframes = \"{}\"\nmount = {{ translation = [0.0, 0.0, 0.0] }}\n\
             [[radars]]\nname = \"left\"\nframes = \"left\"\ncolumns = \"velocity=doppler\"\n\
             mount = {{ translation = [0.0, 0.3, 0.0], rpy_deg = [0.0, 0.0, 90.0] }}\n",
            corridor.display()
        ),
    )
    .unwrap();
    let (scans, truth) = load_frames(&rig, &ReadOptions::default()).unwrap();
    assert!(truth.is_none());
    // The corridor's 197 frames, five of them joined by the left radar's.
    assert_eq!(scans.len(), 197);
    for (s, f) in scans.iter().zip(frames) {
        assert_eq!(s.stamp_ns, f.stamp_ns + 5_000_000);
        assert_eq!(s.detections.len(), 2 * f.detections.len());
        let (a, b) = s.detections.split_at(f.detections.len());
        for ((x, y), d) in a.iter().zip(b).zip(&f.detections) {
            assert!((x.position - d.position).norm() < 1e-9);
            assert!((y.position - d.position).norm() < 1e-5);
            assert!((y.sensor.coords - nalgebra::Vector3::new(0.0, 0.3, 0.0)).norm() < 1e-12);
        }
    }
    // A radar whose frames cannot be read is named.
    std::fs::write(
        &rig,
        "[[radars]]\nname = \"rear\"\nframes = \"nowhere\"\nmount = { translation = [0.0, 0.0, 0.0] }\n",
    )
    .unwrap();
    let e = load_frames(&rig, &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("radar rear"), "{e}");
}
