//! A value's bin code: the number of its feature's quantile cuts below it, which is what the
//! forest's 4-byte nodes compare. A binary search over 255 cuts is eight dependent loads per
//! value; instead each feature's cut range is split into equal buckets, a table holds the
//! number of cuts below each bucket, and a value scans only the few cuts inside its own
//! bucket. The map from a value to its bucket is monotone, so every cut in an earlier bucket
//! lies below the value and every cut in a later one above it: the code is exact.

/// Buckets per feature.
const BUCKETS: usize = 1024;
/// Cuts of a bucket compared without branches.
const UNROLLED: usize = 4;

/// The bin coder of one feature's sorted cuts.
#[derive(Debug, Clone)]
pub(crate) struct BinCoder {
    /// The cuts, then `UNROLLED` infinities.
    cuts: Vec<f32>,
    low: f32,
    scale: f32,
    /// `start[b]`: the cuts in buckets before `b`; `BUCKETS + 1` entries.
    start: Vec<u8>,
}

impl BinCoder {
    /// The coder of `cuts` (sorted ascending, at most 255).
    pub(crate) fn new(cuts: &[f32]) -> Self {
        let (low, high) = match (cuts.first(), cuts.last()) {
            (Some(&l), Some(&h)) => (l, h),
            _ => (0.0, 0.0),
        };
        let scale = BUCKETS as f32 / (high - low);
        let mut coder = BinCoder {
            cuts: cuts
                .iter()
                .copied()
                .chain([f32::INFINITY; UNROLLED])
                .collect(),
            low,
            scale: if scale.is_finite() { scale } else { 0.0 },
            start: vec![0; BUCKETS + 1],
        };
        let mut count = vec![0usize; BUCKETS];
        for &c in cuts {
            count[coder.bucket(c)] += 1;
        }
        let mut below = 0usize;
        for (b, n) in count.into_iter().enumerate() {
            coder.start[b] = below.min(255) as u8;
            below += n;
        }
        coder.start[BUCKETS] = below.min(255) as u8;
        coder
    }

    /// The bucket of `v`: monotone in `v`, NaN in the first.
    #[inline]
    fn bucket(&self, v: f32) -> usize {
        // `as` saturates and sends NaN to 0.
        (((v - self.low) * self.scale) as usize).min(BUCKETS - 1)
    }

    /// The number of cuts below `v`. Cuts past `v`'s bucket all lie above `v`, so its first
    /// `UNROLLED` cuts are counted without branches (a bucket rarely holds more, and then a
    /// loop counts the rest).
    #[inline]
    pub(crate) fn code(&self, v: f32) -> u8 {
        let b = self.bucket(v);
        let (first, end) = (self.start[b] as usize, self.start[b + 1] as usize);
        let mut i = first
            + self.cuts[first..first + UNROLLED]
                .iter()
                .map(|&c| usize::from(c < v))
                .sum::<usize>();
        while i < end && self.cuts[i] < v {
            i += 1;
        }
        i as u8
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_count_the_cuts_below_as_a_binary_search_does() {
        // Uneven cuts: dense near 0.3, sparse above, one repeated value's neighbours.
        let mut cuts: Vec<f32> = (0..200).map(|i| 0.3 + 1e-4 * i as f32).collect();
        cuts.extend((1..55).map(|i| 0.32 + 0.05 * (i as f32).powi(2)));
        let coder = BinCoder::new(&cuts);
        let mut probes: Vec<f32> = cuts.clone();
        probes.extend(cuts.iter().map(|c| c + 1e-6));
        probes.extend(cuts.iter().map(|c| c - 1e-6));
        probes.extend((0..10_000).map(|i| -1.0 + 2e-3 * i as f32));
        probes.extend([f32::INFINITY, f32::NEG_INFINITY, f32::MAX, f32::MIN]);
        for v in probes {
            assert_eq!(
                coder.code(v) as usize,
                cuts.partition_point(|&t| t < v),
                "value {v}"
            );
        }
        assert_eq!(coder.code(f32::NAN), 0);
    }

    #[test]
    fn no_cuts_or_one_cut_code_everything_sensibly() {
        assert_eq!(BinCoder::new(&[]).code(3.0), 0);
        let one = BinCoder::new(&[0.5]);
        assert_eq!([one.code(0.4), one.code(0.5), one.code(0.6)], [0, 0, 1]);
    }
}
