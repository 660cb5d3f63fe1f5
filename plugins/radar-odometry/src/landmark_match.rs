//! Landmark association between two scans (seed 003): the Pearson correlation of the
//! GlobalSections (eq 6) and the 1-Wasserstein distance of the LocalSections (eq 7) make two
//! candidate sets for each landmark; of the landmarks in both, the one whose key is closest to
//! the landmark's, carried by the motion prior (the Doppler ego-velocity), is its match, when
//! within the gate. Each landmark of the earlier scan is matched at most once, the closer
//! pair winning.

use crate::landmarks::{Landmark, distance};

/// How landmarks are matched.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchSettings {
    /// Lowest GlobalSection correlation of a candidate (eq 6).
    pub min_correlation: f64,
    /// Largest LocalSection distance of a candidate (eq 7), intensity units.
    pub max_wasserstein: f64,
    /// Largest distance between a matched pair's keys once the prior has moved them, metres.
    pub gate_m: f64,
}

impl Default for MatchSettings {
    fn default() -> Self {
        MatchSettings {
            min_correlation: -1.0,
            max_wasserstein: 8.0,
            gate_m: 0.5,
        }
    }
}

/// Pearson correlation of two equally long samples (eq 6); 0 when either is constant.
pub fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return 0.0;
    }
    let (ma, mb) = (
        a[..n].iter().sum::<f64>() / n as f64,
        b[..n].iter().sum::<f64>() / n as f64,
    );
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a[..n].iter().zip(&b[..n]) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    if saa <= 0.0 || sbb <= 0.0 {
        0.0
    } else {
        sab / (saa * sbb).sqrt()
    }
}

/// The 1-Wasserstein distance between the empirical distributions of two sorted samples
/// (eq 7): the area between their quantile functions, `sum |a(u) - b(u)| du` over the pieces
/// where both are constant. Infinite when either is empty.
pub fn wasserstein_1(a: &[f64], b: &[f64]) -> f64 {
    let (n, m) = (a.len(), b.len());
    if n == 0 || m == 0 {
        return f64::INFINITY;
    }
    let (mut i, mut j, mut u, mut w) = (0, 0, 0.0, 0.0);
    while i < n && j < m {
        // The next quantile break is (i + 1) / n or (j + 1) / m, compared exactly.
        let (ea, eb) = ((i + 1) * m, (j + 1) * n);
        let next = ea.min(eb) as f64 / (n * m) as f64;
        w += (next - u) * (a[i] - b[j]).abs();
        u = next;
        if ea <= eb {
            i += 1;
        }
        if eb <= ea {
            j += 1;
        }
    }
    w
}

/// Matches of `current` landmarks to `previous` ones as `(current, previous)` index pairs;
/// `carry` takes a key of the current scan into the previous scan's frame (the prior).
pub fn match_landmarks<const D: usize>(
    current: &[Landmark<D>],
    previous: &[Landmark<D>],
    carry: impl Fn(&[f64; D]) -> [f64; D],
    s: &MatchSettings,
) -> Vec<(usize, usize)> {
    let mut best: Vec<Option<(usize, f64)>> = vec![None; previous.len()];
    for (i, c) in current.iter().enumerate() {
        let moved = carry(&c.key);
        let pick = previous
            .iter()
            .enumerate()
            .filter(|(_, p)| pearson(&c.global, &p.global) >= s.min_correlation)
            .filter(|(_, p)| wasserstein_1(&c.local, &p.local) <= s.max_wasserstein)
            .map(|(j, p)| (j, distance(&moved, &p.key)))
            .filter(|(_, d)| *d <= s.gate_m)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((j, d)) = pick
            && best[j].is_none_or(|(_, e)| d < e)
        {
            best[j] = Some((i, d));
        }
    }
    best.iter()
        .enumerate()
        .filter_map(|(j, b)| b.map(|(i, _)| (i, j)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wasserstein_of_shifted_and_uneven_samples() {
        // A shift by 5 costs 5.
        assert!((wasserstein_1(&[0.0, 1.0, 3.0], &[5.0, 6.0, 8.0]) - 5.0).abs() < 1e-12);
        // Quantiles 0 | 1 at 1/2 against 0 | 1 at 2/3: they differ by 1 over 1/6.
        assert!((wasserstein_1(&[0.0, 1.0], &[0.0, 0.0, 1.0]) - 1.0 / 6.0).abs() < 1e-12);
        assert_eq!(wasserstein_1(&[], &[1.0]), f64::INFINITY);
    }

    #[test]
    fn pearson_of_related_and_constant_samples() {
        assert!((pearson(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0]) - 1.0).abs() < 1e-12);
        assert!((pearson(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]) + 1.0).abs() < 1e-12);
        assert_eq!(pearson(&[1.0, 1.0], &[0.0, 2.0]), 0.0);
    }

    fn landmark(key: [f64; 2], local: Vec<f64>) -> Landmark<2> {
        Landmark {
            members: vec![0],
            key,
            intensity: [0.0; 3],
            local,
            global: vec![1.0, 0.0, 2.0],
        }
    }

    #[test]
    fn the_prior_and_the_descriptors_pick_the_match() {
        // The radar moved 0.4 m forward: previous keys are current keys + 0.4 in x.
        let previous = vec![
            landmark([2.42, 1.0], vec![-1.0, 1.0]),
            // Where the prior puts the first landmark, but of another intensity shape.
            landmark([2.4, 1.0], vec![-20.0, 20.0]),
            landmark([6.4, -1.0], vec![-2.0, 2.0]),
        ];
        let current = vec![
            landmark([2.0, 1.0], vec![-1.2, 1.2]),
            landmark([6.0, -1.0], vec![-2.0, 2.0]),
            landmark([9.0, 0.0], vec![0.0]), // new: nothing within the gate
        ];
        let carry = |k: &[f64; 2]| [k[0] + 0.4, k[1]];
        let m = match_landmarks(&current, &previous, carry, &MatchSettings::default());
        assert_eq!(m, vec![(0, 0), (1, 2)]);
        // Without the prior the 0.4 m motion is still inside the 0.5 m gate; not 0.1 m.
        let m = match_landmarks(&current, &previous, |k| *k, &MatchSettings::default());
        assert_eq!(m, vec![(0, 0), (1, 2)]);
        let tight = MatchSettings {
            gate_m: 0.1,
            ..MatchSettings::default()
        };
        assert!(match_landmarks(&current, &previous, |k| *k, &tight).is_empty());
    }
}
