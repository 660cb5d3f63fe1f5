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
