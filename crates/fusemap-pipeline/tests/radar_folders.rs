//! `fusemap odometry` on recordings laid out as RadarScenes ships them: radar folders of
//! index-named scans with a `timestamp_and_odom.csv` each and a mounts CSV. First a
//! simulated drive written in that layout (the physics known exactly), then the first 300
//! scans of the real development drive in `../shared/real/radarscenes-108` (skipped, saying
//! so, when that folder is absent; `.ci/run` has it).

use fusemap_pipeline::odometry_input::ReadOptions;
use fusemap_pipeline::odometry_job::{OdometryJob, run_odometry};
use fusemap_radar_odometry::odometry::{Method, Mode};
use fusemap_radar_odometry::twist::se2_exp;
use nalgebra::{Isometry2, Point2, Vector2};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The four radars' mounts (x, y, yaw) of the development drive's car.
const MOUNTS: [(f64, f64, f64); 4] = [
    (3.663, -0.873, -1.48418552),
    (3.86, -0.7, -0.436185662),
    (3.86, 0.7, 0.436),
    (3.663, 0.873, 1.484),
];

fn mounts_csv(dir: &Path) -> PathBuf {
    let mut text = "radar,x,y,yaw\n".to_string();
    for (i, (x, y, yaw)) in MOUNTS.iter().enumerate() {
        writeln!(text, "radar{},{x},{y},{yaw}", i + 1).unwrap();
    }
    let path = dir.join("mounts.csv");
    std::fs::write(&path, text).unwrap();
    path
}

/// A car driving at 10 m/s through an S-bend (yaw rate 0.15 sin(0.3 t) rad/s) past posts,
/// seen by the four radars firing every 75 ms, 19 ms apart, with 0.05 m/s of range-rate
/// noise, 0.3 deg of azimuth noise and one moving vehicle; written as RadarScenes does
/// (range, azimuth, vr, rcs in dBsm, and the truth-derived vr_comp and label_id columns,
/// which fusemap must not read), with the car's pose at each scan in the stamps files.
fn simulated_drive(dir: &Path, seconds: f64) {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let (vr_noise, az_noise) = (
        Normal::new(0.0, 0.05).unwrap(),
        Normal::new(0.0, 0.3f64.to_radians()).unwrap(),
    );
    // The car's path by small steps of the twist (v, w(t)).
    let w = |t: f64| 0.15 * (0.3 * t).sin();
    let step = 1e-3;
    let mut path = vec![Isometry2::identity()];
    for k in 0..(seconds / step) as usize + 200 {
        let last = path[k];
        path.push(last * se2_exp(Vector2::new(10.0, 0.0), w((k as f64 + 0.5) * step), step));
    }
    let car = |t: f64| path[(t / step).round() as usize];
    // Posts every 4 m on both sides of a band around the path, and some at random.
    let mut posts: Vec<Point2<f64>> = Vec::new();
    for k in (0..path.len()).step_by(400) {
        let p = path[k];
        for side in [-9.0, 9.0, -20.0, 23.0] {
            posts.push(p * Point2::new(0.0, side));
        }
    }
    for (i, (mx, my, myaw)) in MOUNTS.iter().enumerate() {
        let folder = dir.join(format!("radar{}", i + 1));
        std::fs::create_dir_all(&folder).unwrap();
        let mut stamps =
            "timestamp_rad,timestamp_odom,x_loc,y_loc,yaw_loc,vx_ego,yaw_rate_ego\n".to_string();
        let mount = Isometry2::new(Vector2::new(*mx, *my), *myaw);
        let mut k = 0;
        loop {
            let t = 0.01 + k as f64 * 0.075 + i as f64 * 0.019;
            if t > seconds {
                break;
            }
            k += 1;
            let pose = car(t);
            let radar = pose * mount;
            // The radar's velocity in the world: the car's at the mount's lever arm.
            let vc = Vector2::new(10.0 - w(t) * my, w(t) * mx);
            let v_world = pose.rotation * vc;
            let mut text =
                "range,azimuth,vr,rcs,vr_comp,x_cc,y_cc,x_seq,y_seq,label_id\n".to_string();
            // A vehicle ahead of the car, driving at 15 m/s along the car's heading.
            let other = pose * Point2::new(25.0, -2.0);
            let other_v = pose.rotation * Vector2::new(15.0, 0.0);
            for (p, own, label) in posts
                .iter()
                .map(|p| (*p, Vector2::zeros(), 11.0))
                .chain(std::iter::once((other, other_v, 0.0)))
            {
                let local = radar.inverse() * p;
                let range = local.coords.norm();
                let az = local.y.atan2(local.x);
                if !(1.0..80.0).contains(&range) || az.abs() > 1.2 {
                    continue;
                }
                let u = radar.rotation * Vector2::new(az.cos(), az.sin());
                let vr = (own - v_world).dot(&u) + vr_noise.sample(&mut rng);
                writeln!(
                    text,
                    "{range},{},{vr},{},9.9,0,0,0,0,{label}",
                    az + az_noise.sample(&mut rng),
                    -5.0 + 10.0 * (p.x * 0.3).sin()
                )
                .unwrap();
            }
            std::fs::write(folder.join(format!("{k}.csv")), text).unwrap();
            let heading = pose.rotation.angle();
            writeln!(
                stamps,
                "{t:.9},{t:.9},{},{},{heading},10.0,{}",
                pose.translation.x,
                pose.translation.y,
                w(t)
            )
            .unwrap();
        }
        std::fs::write(folder.join("timestamp_and_odom.csv"), stamps).unwrap();
    }
}

fn job(method: Method) -> OdometryJob {
    OdometryJob {
        method,
        mode: Mode::Planar,
        read: ReadOptions::default(),
        truth: None,
        nonholonomic: true,
        side_slip_mps: 0.1,
    }
}

/// The simulated drive read from its folders: one platform scan a 75 ms cycle, the truth
/// from the stamps files, no frame skipped, and each method within what its inputs allow.
/// Doppler dead reckoning: 0.05 m/s of range-rate noise over about a hundred static
/// detections a scan leaves about 0.005 m/s and, through the 3.7 m lever arms, 0.0015 rad/s
/// per scan; as a random walk over 266 scans that is 2 mrad of heading, a lateral error of
/// 0.1-0.2 m at the end of 200 m, so an ATE under 0.2 m (measured 0.075 m; landmark-ICP,
/// which starts from that prior, 0.068 m). The window's scan-to-map matching averages 0.3
/// deg of azimuth noise (8 cm across at 15 m) over hundreds of points: under 0.05 m
/// (measured 0.010 m).
#[test]
fn a_simulated_drive_in_radar_folders() {
    let tmp = tempfile::tempdir().unwrap();
    simulated_drive(tmp.path(), 20.0);
    mounts_csv(tmp.path());
    for method in [Method::Doppler, Method::DopplerWindow, Method::LandmarkIcp] {
        let out = tmp.path().join(format!("out-{method:?}"));
        let m = run_odometry(tmp.path(), &job(method), &out).unwrap();
        assert!((262..=268).contains(&m.frames), "{}", m.frames);
        // Posts every 4 m give landmark-ICP few landmarks a scan: a few frames keep their
        // Doppler prior, and are counted.
        let allowed = if method == Method::LandmarkIcp {
            m.frames / 20
        } else {
            0
        };
        assert!(
            m.skipped <= allowed,
            "{method:?}: {:?}",
            m.skipped_by_reason
        );
        let ate = m.ate_m.unwrap().rmse;
        let bound = if method == Method::DopplerWindow {
            0.05
        } else {
            0.2
        };
        assert!(ate < bound, "{method:?}: ATE {ate}");
        assert!(m.doppler_yaw_rate_frames >= m.frames - 1);
        assert!(out.join("truth.tum").is_file() && out.join("report.md").is_file());
        let d = m.divergence.map_or(0, |d| d.flagged_frames.len());
        assert_eq!(d, 0, "{method:?} flagged as diverging");
    }
    // The map's intensity is the RCS made linear (negative dBsm included).
    let map = fusemap_io::format::read_map(&tmp.path().join("out-Doppler/map.ply")).unwrap();
    assert!(
        map.points
            .intensity()
            .iter()
            .all(|i| i.is_finite() && *i > 0.0)
    );
}

/// Missing mounts, a radar without a mount, a truth-derived column and a scan without a
/// stamp row are errors that name what is wrong.
#[test]
fn radar_folders_refuse_what_they_cannot_read() {
    let tmp = tempfile::tempdir().unwrap();
    simulated_drive(tmp.path(), 1.0);
    let e = run_odometry(tmp.path(), &job(Method::Doppler), &tmp.path().join("o")).unwrap_err();
    assert!(e.to_string().contains("--mounts"), "{e}");
    std::fs::write(
        tmp.path().join("mounts.csv"),
        "radar,x,y,yaw\nradar1,3.6,-0.8,-1.4\n",
    )
    .unwrap();
    let e = run_odometry(tmp.path(), &job(Method::Doppler), &tmp.path().join("o")).unwrap_err();
    assert!(e.to_string().contains("no mount for radar radar2"), "{e}");
    let e = fusemap_radar_odometry::frames_csv::Columns::parse("velocity=vr_comp").unwrap_err();
    assert!(e.to_string().contains("truth"), "{e}");
    mounts_csv(tmp.path());
    let extra = tmp.path().join("radar1/99.csv");
    std::fs::copy(tmp.path().join("radar1/1.csv"), &extra).unwrap();
    let e = run_odometry(tmp.path(), &job(Method::Doppler), &tmp.path().join("o")).unwrap_err();
    assert!(e.to_string().contains("scan 99 has no row"), "{e}");
}

/// The first `n` scans of each radar of a RadarScenes-style drive, copied into `dir`.
fn first_scans(drive: &Path, dir: &Path, n: usize) {
    for r in 1..=4 {
        let (from, to) = (
            drive.join(format!("radar{r}")),
            dir.join(format!("radar{r}")),
        );
        std::fs::create_dir_all(&to).unwrap();
        for k in 1..=n {
            std::fs::copy(from.join(format!("{k}.csv")), to.join(format!("{k}.csv"))).unwrap();
        }
        let stamps = std::fs::read_to_string(from.join("timestamp_and_odom.csv")).unwrap();
        let head: Vec<&str> = stamps.lines().take(n + 1).collect();
        std::fs::write(to.join("timestamp_and_odom.csv"), head.join("\n") + "\n").unwrap();
    }
}

/// The first 300 scans of the real development drive (about 22 s and 250 m at 11.6 m/s,
/// gentle curves). The bounds are about twice what each method measured there on
/// 2026-12-20 (doppler-window 0.36 m, landmark-icp 1.23 m, doppler 1.57 m, doppler-icp
/// 0.28 m, icp 1.34 m ATE, ndt 1.19 m onto its local map since the second stop; the
/// no-side-slip constraint weighed at 0.1 m/s): the truth is
/// the car's own odometry, so no noise model of ours sets them. They sit inside what the Doppler's known limit allows: a tenth of a degree of
/// mount yaw seen through a 3.7 m lever arm at 11.6 m/s is a yaw-rate bias of 0.005 rad/s,
/// 0.1 rad over the stretch, which bends 250 m of path by a few metres.
#[test]
fn the_first_300_scans_of_the_real_drive() {
    let drive = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/real/radarscenes-108");
    if !drive.join("radar1/timestamp_and_odom.csv").is_file() {
        eprintln!(
            "skipped: {} is absent (the real development drive lives in shared/, beside the \
             checkout; .ci/run has it)",
            drive.display()
        );
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    first_scans(&drive, tmp.path(), 300);
    mounts_csv(tmp.path());
    for (method, bound) in [
        (Method::DopplerWindow, 0.8),
        (Method::LandmarkIcp, 2.5),
        (Method::Doppler, 3.0),
        (Method::DopplerIcp, 0.6),
        (Method::Icp, 2.7),
        (Method::Ndt, 2.5),
    ] {
        let out = tmp.path().join(format!("out-{method:?}"));
        let m = run_odometry(tmp.path(), &job(method), &out).unwrap();
        assert!((295..=305).contains(&m.frames), "{}", m.frames);
        let ate = m.ate_m.unwrap().rmse;
        eprintln!(
            "{method:?}: ATE {ate:.3} m, {} skipped, {:.2} ms a scan",
            m.skipped, m.ms_per_frame
        );
        assert!(ate < bound, "{method:?}: ATE {ate} m, over {bound} m");
        if !matches!(method, Method::Icp | Method::Ndt) {
            // RadarScenes' range rates: about 0.06 m/s of noise on static returns.
            assert!(m.doppler_sigma_mps.is_some_and(|s| s > 0.01 && s < 0.2));
        }
    }
}
