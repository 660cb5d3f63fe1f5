//! Tests of `fusemap_radar_odometry::frames_csv` (src/frames_csv.rs).

use fusemap_radar_odometry::frames_csv::*;
use nalgebra::Point3;
use std::path::Path;

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn polar_and_cartesian_frames_read_alike() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let c = Columns::default();
    let a = write(
        dir,
        "a.csv",
        "# stamp_ns 10\nrange_m,azimuth_rad,elevation_rad,radial_velocity_mps,intensity\n2,0.5,0.1,-1,30\n",
    );
    let b = write(
        dir,
        "b.csv",
        "# stamp_ns 20\nx_m,y_m,z_m,radial_velocity_mps\n1,2,0,0.5\n",
    );
    let f = read_frames(&[&a, &b], &c).unwrap();
    let p = f[0].detections[0].position;
    assert!((p.coords.norm() - 2.0).abs() < 1e-12 && (p.y.atan2(p.x) - 0.5).abs() < 1e-12);
    assert_eq!(f[1].detections[0].position, Point3::new(1.0, 2.0, 0.0));
    // Out of order, unknown columns, a short row, no stamp.
    let e = read_frames(&[&b, &a], &c).unwrap_err().to_string();
    assert!(e.contains("does not follow"), "{e}");
    let d = write(dir, "c.csv", "# stamp_ns 5\nfoo,radial_velocity_mps\n1,2\n");
    let e = read_frame(&d, &c).unwrap_err().to_string();
    assert!(
        e.contains("neither range_m and azimuth_rad nor x_m and y_m"),
        "{e}"
    );
    let d = write(
        dir,
        "d.csv",
        "# stamp_ns 5\nx_m,y_m,radial_velocity_mps\n1,2\n",
    );
    let e = read_frame(&d, &c).unwrap_err().to_string();
    assert!(e.contains("line 3") && e.contains("2 fields"), "{e}");
    let d = write(dir, "e.csv", "x_m,y_m,radial_velocity_mps\n");
    assert!(
        read_frame(&d, &c)
            .unwrap_err()
            .to_string()
            .contains("stamp_ns")
    );
    let d = write(
        dir,
        "f.csv",
        "# stamp_ns 5\nx_m,y_m,radial_velocity_mps\n1,NaN,0\n",
    );
    let e = read_frame(&d, &c).unwrap_err().to_string();
    assert!(e.contains("line 3") && e.contains("finite"), "{e}");
}

/// A recording in a driver's own names: degrees, seconds, SNR for intensity, a frame
/// column, and a column fusemap does not use.
/// A quoted header, as pandas and spreadsheets write it, reads as a plain one.
#[test]
fn a_quoted_header_is_read() {
    let tmp = tempfile::tempdir().unwrap();
    let p = write(
        tmp.path(),
        "q.csv",
        "# stamp_ns 10\n\"x_m\",\"y_m\",\"z_m\",\"radial_velocity_mps\"\n1,2,0,0.5\n",
    );
    let f = read_frame(&p, &Columns::default()).unwrap();
    assert_eq!(f.detections[0].position, Point3::new(1.0, 2.0, 0.0));
    assert_eq!(f.detections[0].radial_velocity, 0.5);
}

#[test]
fn a_recording_with_mapped_columns() {
    let tmp = tempfile::tempdir().unwrap();
    let c = Columns::parse("range=r,azimuth=az_deg,velocity=doppler,intensity=snr,frame=seq,stamp=t,angles=deg,stamps=s").unwrap();
    let text = "seq,t,r,az_deg,doppler,snr,track\n\
                0,1700000000.1,2.0,30,-0.5,12,7\n\
                0,1700000000.1,3.0,-30,-0.4,10,8\n\
                1,1700000000.200000001,2.5,0,-0.6,11,7\n";
    let p = write(tmp.path(), "rec.csv", text);
    let f = read_recording(&p, &c).unwrap();
    assert_eq!(f.len(), 2);
    assert_eq!(f[0].stamp_ns, 1_700_000_000_100_000_000);
    assert_eq!(f[1].stamp_ns, 1_700_000_000_200_000_001);
    assert_eq!(f[0].detections.len(), 2);
    let d = f[0].detections[0];
    assert!((d.position.y - 2.0 * 0.5).abs() < 1e-12 && d.intensity == 12.0);
    // Without the frame column, rows group by stamp alike.
    let no_seq = Columns {
        frame: "none".into(),
        ..c.clone()
    };
    assert_eq!(read_recording(&p, &no_seq).unwrap(), f);
    // A mapped column that is not there, a bad key, frames out of order.
    let e = read_recording(&p, &Columns::parse("velocity=vr").unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("neither range_m"), "{e}");
    let e = Columns::parse("speed=v").unwrap_err().to_string();
    assert!(e.contains("unknown key 'speed'"), "{e}");
    let back = text.replace("1,1700000000.200000001", "1,1700000000.000000001");
    let p = write(tmp.path(), "back.csv", &back);
    let e = read_recording(&p, &c).unwrap_err().to_string();
    assert!(
        e.contains("frame 1") && e.contains("does not follow"),
        "{e}"
    );
    // A one-frame reader refuses a recording.
    let e = read_frame(&write(tmp.path(), "r.csv", text), &c)
        .unwrap_err()
        .to_string();
    assert!(e.contains("several"), "{e}");
}
