//! Timestamped poses with SLERP interpolation.

use crate::{CoreError, Pose, Result};
use serde::{Deserialize, Serialize};

/// One pose of a trajectory: `T_parent_child` at `stamp_ns`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectorySample {
    pub stamp_ns: u64,
    pub pose: Pose,
}

/// A time-ordered sequence of poses of one frame (the child) in another (the parent).
///
/// Stamps are strictly increasing; [`Trajectory::push`] and [`Trajectory::from_samples`] refuse
/// anything else, so interpolation never has to sort or guess.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(
    try_from = "Vec<(u64, crate::PoseRecord)>",
    into = "Vec<(u64, crate::PoseRecord)>"
)]
pub struct Trajectory {
    samples: Vec<TrajectorySample>,
}

impl Trajectory {
    /// An empty trajectory.
    pub fn new() -> Self {
        Self::default()
    }

    /// A trajectory from samples that must have strictly increasing stamps.
    pub fn from_samples(samples: Vec<TrajectorySample>) -> Result<Self> {
        if let Some(i) = samples
            .windows(2)
            .position(|w| w[1].stamp_ns <= w[0].stamp_ns)
        {
            return Err(CoreError::invalid(
                "trajectory",
                format!(
                    "stamps must increase strictly: sample {} ({} ns) follows {} ns",
                    i + 1,
                    samples[i + 1].stamp_ns,
                    samples[i].stamp_ns
                ),
            ));
        }
        Ok(Self { samples })
    }

    /// Appends a pose later than every pose already held.
    pub fn push(&mut self, stamp_ns: u64, pose: Pose) -> Result<()> {
        if let Some(last) = self.samples.last()
            && stamp_ns <= last.stamp_ns
        {
            return Err(CoreError::invalid(
                "trajectory",
                format!(
                    "stamp {stamp_ns} ns is not after the last one ({} ns)",
                    last.stamp_ns
                ),
            ));
        }
        self.samples.push(TrajectorySample { stamp_ns, pose });
        Ok(())
    }

    /// The samples, oldest first.
    pub fn samples(&self) -> &[TrajectorySample] {
        &self.samples
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The pose at `stamp_ns`: linear interpolation of the translation and spherical linear
    /// interpolation (SLERP) of the rotation between the two samples around it,
    /// `q(s) = q0 (q0^-1 q1)^s` with `s = (t - t0) / (t1 - t0)`.
    /// Times outside the first and last stamps are refused rather than extrapolated.
    pub fn interpolate(&self, stamp_ns: u64) -> Result<Pose> {
        let (first, last) = match (self.samples.first(), self.samples.last()) {
            (Some(f), Some(l)) => (f, l),
            _ => {
                return Err(CoreError::invalid(
                    "trajectory",
                    "no samples to interpolate",
                ));
            }
        };
        if stamp_ns < first.stamp_ns || stamp_ns > last.stamp_ns {
            return Err(CoreError::invalid(
                "trajectory",
                format!(
                    "time {stamp_ns} ns lies outside [{}, {}] ns",
                    first.stamp_ns, last.stamp_ns
                ),
            ));
        }
        let upper = self.samples.partition_point(|s| s.stamp_ns < stamp_ns);
        let b = &self.samples[upper];
        if b.stamp_ns == stamp_ns {
            return Ok(b.pose);
        }
        let a = &self.samples[upper - 1];
        let s = (stamp_ns - a.stamp_ns) as f64 / (b.stamp_ns - a.stamp_ns) as f64;
        Ok(a.pose.lerp_slerp(&b.pose, s))
    }
}

impl TryFrom<Vec<(u64, crate::PoseRecord)>> for Trajectory {
    type Error = CoreError;
    fn try_from(v: Vec<(u64, crate::PoseRecord)>) -> Result<Self> {
        let samples = v
            .into_iter()
            .map(|(stamp_ns, rec)| {
                rec.to_pose()
                    .map(|pose| TrajectorySample { stamp_ns, pose })
                    .ok_or_else(|| {
                        CoreError::invalid("trajectory", format!("bad pose at {stamp_ns} ns"))
                    })
            })
            .collect::<Result<Vec<_>>>()?;
        Self::from_samples(samples)
    }
}

impl From<Trajectory> for Vec<(u64, crate::PoseRecord)> {
    fn from(t: Trajectory) -> Self {
        t.samples
            .iter()
            .map(|s| (s.stamp_ns, crate::PoseRecord::from(&s.pose)))
            .collect()
    }
}
