//! TUM RGB-D trajectory files: one pose per line, `timestamp tx ty tz qx qy qz qw`, timestamp in
//! seconds, `#` comments.

use crate::atomic::{os_err, write_atomic};
use crate::{IoError, Result};
use fusemap_core::{PoseRecord, Trajectory, TrajectorySample};
use std::io::Write;
use std::path::Path;

/// Reads a TUM trajectory. Timestamps become integer nanoseconds, parsed as decimal text so that
/// Unix times keep all nine decimals (an f64 keeps only about seven at 1.7e9 s).
pub fn read_tum(path: &Path) -> Result<Trajectory> {
    Trajectory::from_samples(read_tum_samples(path)?).map_err(|e| IoError::content(path, e))
}

/// Reads a TUM file's poses as they are, repeated stamps included (as evo reads a reference
/// trajectory); stamps must not decrease.
pub fn read_tum_samples(path: &Path) -> Result<Vec<TrajectorySample>> {
    let text = crate::input_file::read_text(path)?;
    let mut samples = Vec::new();
    for (n, at, line) in crate::text_lines::numbered_lines(&text) {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |what: String| IoError::at(path, at, format!("line {}: {what}", n + 1));
        let words: Vec<&str> = line.split_whitespace().collect();
        let v = words
            .iter()
            .map(|w| {
                w.parse::<f64>()
                    .map_err(|_| bad(format!("'{w}' is not a number")))
            })
            .collect::<Result<Vec<f64>>>()?;
        let [_, tx, ty, tz, qx, qy, qz, qw] = v[..] else {
            return Err(bad(format!("{} values, expected 8", v.len())));
        };
        let stamp_ns = parse_stamp_ns(words[0]).ok_or_else(|| {
            bad(format!(
                "timestamp '{}' is not a time we can hold",
                words[0]
            ))
        })?;
        let pose = PoseRecord {
            translation: [tx, ty, tz],
            rotation_xyzw: [qx, qy, qz, qw],
        }
        .to_pose()
        .ok_or_else(|| bad("pose is not finite or its quaternion is zero".into()))?;
        if let Some(last) = samples.last().map(|s: &TrajectorySample| s.stamp_ns)
            && stamp_ns < last
        {
            return Err(bad(format!(
                "timestamp {} s comes before the previous line's",
                words[0]
            )));
        }
        samples.push(TrajectorySample { stamp_ns, pose });
    }
    Ok(samples)
}

/// Seconds as decimal text (`1700000000.123456789`) to nanoseconds; exponent forms go through
/// f64. Negative, non-finite and out-of-range times give `None`.
fn parse_stamp_ns(word: &str) -> Option<u64> {
    if word.contains(['e', 'E']) {
        let t: f64 = word.parse().ok()?;
        return (t.is_finite() && (0.0..1.8e10).contains(&t)).then(|| (t * 1e9).round() as u64);
    }
    let (secs, frac) = word.split_once('.').unwrap_or((word, ""));
    if !secs.bytes().all(|b| b.is_ascii_digit()) || !frac.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let secs: u64 = if secs.is_empty() {
        0
    } else {
        secs.parse().ok()?
    };
    secs.checked_mul(1_000_000_000)?
        .checked_add(fusemap_core::seconds::fraction_ns(frac)?)
}

/// Writes a TUM trajectory (atomically), timestamps with nine decimals.
pub fn write_tum(path: &Path, trajectory: &Trajectory) -> Result<()> {
    write_atomic(path, |w| {
        writeln!(w, "# timestamp tx ty tz qx qy qz qw").map_err(os_err(path))?;
        for s in trajectory.samples() {
            let r = PoseRecord::from(&s.pose);
            let [tx, ty, tz] = r.translation;
            let [qx, qy, qz, qw] = r.rotation_xyzw;
            writeln!(
                w,
                "{}.{:09} {tx} {ty} {tz} {qx} {qy} {qz} {qw}",
                s.stamp_ns / 1_000_000_000,
                s.stamp_ns % 1_000_000_000
            )
            .map_err(os_err(path))?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fusemap_core::Pose;
    use nalgebra::Vector3;

    #[test]
    fn round_trip_keeps_stamps_and_poses() {
        let mut t = Trajectory::new();
        t.push(
            1_700_000_000_123_456_789,
            Pose::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(0.1, -0.2, 0.3)),
        )
        .unwrap();
        t.push(1_700_000_000_223_456_789, Pose::identity()).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("t.txt");
        write_tum(&f, &t).unwrap();
        let back = read_tum(&f).unwrap();
        assert_eq!(back.samples()[0].stamp_ns, 1_700_000_000_123_456_789);
        let (a, b) = (&t.samples()[0].pose, &back.samples()[0].pose);
        assert!((a.translation.vector - b.translation.vector).norm() < 1e-12);
        assert!(a.rotation.angle_to(&b.rotation) < 1e-12);
    }

    #[test]
    fn bad_lines_name_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("t.txt");
        for (body, want) in [
            ("# c\n1.0 0 0 0 0 0 0\n", "line 2: 7 values"),
            ("1.0 0 0 0 0 0 0 x\n", "'x' is not a number"),
            ("1.0 0 0 0 0 0 0 0\n", "quaternion is zero"),
            (
                "2.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n",
                "line 2: timestamp 1.0 s comes before",
            ),
            ("1.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n", "increase"),
        ] {
            std::fs::write(&f, body).unwrap();
            let e = read_tum(&f).unwrap_err().to_string();
            assert!(e.contains(want), "{e}");
        }
        // A reference with repeated stamps reads as evo reads it.
        std::fs::write(
            &f,
            "1.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n2.5 1 0 0 0 0 0 1\n",
        )
        .unwrap();
        let samples = read_tum_samples(&f).unwrap();
        assert_eq!(samples.len(), 3);
        assert_eq!(samples[1].stamp_ns, samples[0].stamp_ns);
    }
}
