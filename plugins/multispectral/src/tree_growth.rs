//! Growing one classification tree by exact CART (Breiman et al. 1984), as scikit-learn's
//! `DecisionTreeClassifier` inside its random forest does: at every node the split with the
//! lowest weighted Gini impurity `n_L G_L + n_R G_R` (`G = 1 - sum_c p_c^2`) over every
//! threshold between two adjacent distinct values of `mtry` features drawn at random, the
//! threshold placed in the gap as [`Thresholds`] says. A node becomes a leaf when it is pure, at the
//! depth limit, holds fewer than `min_samples_split` samples or cannot leave
//! `min_samples_leaf` on each side; otherwise it splits even when no split lowers the impurity
//! (scikit-learn's `min_impurity_decrease = 0`), which lets a tree find interactions such as
//! XOR that no single split reveals.
//!
//! Thresholds are found without sorting at each node (the presorting of Breiman's original
//! code and of scikit-learn before 0.24's `presort`): each feature's samples are sorted once,
//! and every split partitions each feature's sorted list stably, so a node's samples stay one
//! contiguous, sorted range in every list. A level of the tree costs `O(n F)` to partition and
//! `O(n mtry C)` to search, with no `log n`.

use crate::forest::{LEAF, Node, Samples, Thresholds, argmax};
use rand::Rng;

/// A sample in a feature's sorted list: its value of that feature and its index.
#[derive(Debug, Clone, Copy)]
struct Entry {
    value: f32,
    sample: u32,
}

/// Each feature's samples sorted by value, `[feature][rank]`.
pub struct SortedColumns {
    columns: Vec<Vec<Entry>>,
}

impl SortedColumns {
    pub fn new(s: &Samples) -> Self {
        use rayon::prelude::*;
        let (n, f) = (s.labels.len(), s.features);
        let columns = (0..f)
            .into_par_iter()
            .map(|j| {
                let mut col: Vec<Entry> = (0..n)
                    .map(|i| Entry {
                        value: s.values[i * f + j],
                        sample: i as u32,
                    })
                    .collect();
                col.sort_by(|a, b| a.value.total_cmp(&b.value));
                col
            })
            .collect();
        SortedColumns { columns }
    }
}

/// What bounds a tree's growth.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Deepest node (root = 0); `None`: no limit.
    pub max_depth: Option<usize>,
    /// Nodes with fewer (distinct, in-bag) samples become leaves.
    pub min_samples_split: usize,
    /// Each side of a split keeps at least this many samples.
    pub min_samples_leaf: usize,
    /// Features tried per split (already resolved: at least 1).
    pub mtry: usize,
    /// Where the split thresholds come from.
    pub thresholds: Thresholds,
}

/// A grown tree: its nodes (a split's children at `left` and `left + 1`; a leaf's `left` is its
/// row in `proba`) and each leaf's class distribution, `classes` values a leaf.
pub struct GrownTree {
    /// The nodes, the root first.
    pub nodes: Vec<Node>,
    /// The leaves' class distributions, one row a leaf.
    pub proba: Vec<f32>,
}

/// The best split of a node found so far.
#[derive(Debug, Clone, Copy)]
struct Split {
    impurity: f64,
    feature: usize,
    threshold: f32,
}

/// Grows one tree on the samples with a positive `weight` (bootstrap count times class
/// weight); `labels[i]` is sample `i`'s class.
pub fn grow(
    sorted: &SortedColumns,
    labels: &[u16],
    weight: &[f32],
    classes: usize,
    limits: &Limits,
    rng: &mut impl Rng,
) -> GrownTree {
    let f = sorted.columns.len();
    // The tree's own lists: the samples it drew, in each feature's order.
    let mut lists: Vec<Vec<Entry>> = sorted
        .columns
        .iter()
        .map(|c| {
            c.iter()
                .filter(|e| weight[e.sample as usize] > 0.0)
                .copied()
                .collect()
        })
        .collect();
    let n = lists.first().map_or(0, Vec::len);
    let mut tree = GrownTree {
        nodes: vec![leaf(0, 0)],
        proba: Vec::new(),
    };
    let mut goes_left = vec![false; labels.len()];
    let mut scratch: Vec<Entry> = Vec::with_capacity(n);
    let mut counts = vec![0f64; classes];
    let mut left = vec![0f64; classes];
    let mut features: Vec<usize> = (0..f).collect();
    // (node, start, end, depth) of the nodes still to grow, depth first.
    let mut stack = vec![(0usize, 0usize, n, 0usize)];
    while let Some((node, lo, hi, depth)) = stack.pop() {
        counts.fill(0.0);
        for e in &lists[0][lo..hi] {
            counts[labels[e.sample as usize] as usize] += f64::from(weight[e.sample as usize]);
        }
        let size = hi - lo;
        let pure = counts.iter().filter(|&&c| c > 0.0).count() <= 1;
        let may_split = !pure
            && limits.max_depth.is_none_or(|d| depth < d)
            && size >= limits.min_samples_split
            && size >= 2 * limits.min_samples_leaf;
        let split = if may_split {
            best_split(
                &lists,
                lo,
                hi,
                labels,
                weight,
                &counts,
                &mut left,
                limits,
                &mut features,
                rng,
            )
        } else {
            None
        };
        let Some(split) = split else {
            tree.nodes[node] = leaf(argmax(&counts) as u16, tree.proba.len() / classes.max(1));
            let total: f64 = counts.iter().sum();
            tree.proba.extend(
                counts
                    .iter()
                    .map(|&c| (c / total.max(f64::MIN_POSITIVE)) as f32),
            );
            continue;
        };
        let mut mid = lo;
        for e in &lists[split.feature][lo..hi] {
            let left = e.value <= split.threshold;
            goes_left[e.sample as usize] = left;
            mid += usize::from(left);
        }
        for list in &mut lists {
            partition(&mut list[lo..hi], &goes_left, &mut scratch);
        }
        let l = tree.nodes.len();
        tree.nodes.push(leaf(0, 0));
        tree.nodes.push(leaf(0, 0));
        tree.nodes[node] = Node {
            feature: split.feature as u16,
            class: argmax(&counts) as u16,
            threshold: split.threshold,
            left: l as u32,
            right: l as u32 + 1,
        };
        stack.push((l + 1, mid, hi, depth + 1));
        stack.push((l, lo, mid, depth + 1));
    }
    tree
}

/// Moves the entries marked left to the front of `range`, each side keeping its order.
fn partition(range: &mut [Entry], goes_left: &[bool], scratch: &mut Vec<Entry>) {
    scratch.clear();
    let mut k = 0;
    for i in 0..range.len() {
        let e = range[i];
        if goes_left[e.sample as usize] {
            range[k] = e;
            k += 1;
        } else {
            scratch.push(e);
        }
    }
    range[k..].copy_from_slice(scratch);
}

/// The best split of the node holding `lists[_][lo..hi]` among `mtry` features drawn at random
/// without replacement. As in scikit-learn, a feature constant in the node does not count
/// towards `mtry` and the draw goes on, so a node with any non-constant feature finds a split
/// when one leaves `min_samples_leaf` on each side.
#[allow(clippy::too_many_arguments)]
fn best_split(
    lists: &[Vec<Entry>],
    lo: usize,
    hi: usize,
    labels: &[u16],
    weight: &[f32],
    counts: &[f64],
    left: &mut [f64],
    limits: &Limits,
    features: &mut [usize],
    rng: &mut impl Rng,
) -> Option<Split> {
    let f = features.len();
    let total: f64 = counts.iter().sum();
    let min_leaf = limits.min_samples_leaf.max(1);
    let size = hi - lo;
    let mut best: Option<Split> = None;
    let mut visited = 0;
    for k in 0..f {
        if visited == limits.mtry {
            break;
        }
        let pick = rng.gen_range(k..f);
        features.swap(k, pick);
        let j = features[k];
        let column = &lists[j][lo..hi];
        if column[0].value >= column[size - 1].value {
            continue;
        }
        visited += 1;
        left.fill(0.0);
        let mut n_left = 0.0;
        for (i, pair) in column.windows(2).enumerate() {
            let e = pair[0];
            let w = f64::from(weight[e.sample as usize]);
            left[labels[e.sample as usize] as usize] += w;
            n_left += w;
            let count_left = i + 1;
            if pair[1].value <= e.value || count_left < min_leaf || size - count_left < min_leaf {
                continue;
            }
            let impurity = gini_sum(left, n_left) + gini_sum_right(counts, left, total - n_left);
            if best.is_none_or(|b| impurity < b.impurity) {
                best = Some(Split {
                    impurity,
                    feature: j,
                    threshold: match limits.thresholds {
                        Thresholds::Midway => midway(e.value, pair[1].value),
                        Thresholds::LeftValue => e.value,
                    },
                });
            }
        }
    }
    best
}

/// A threshold between `a < b` that sends `a` left and `b` right: their midpoint, or `a`
/// itself where the two are adjacent floats and the midpoint rounds to `b`.
fn midway(a: f32, b: f32) -> f32 {
    let m = (0.5 * (f64::from(a) + f64::from(b))) as f32;
    if m >= b || !m.is_finite() { a } else { m }
}

/// `n G = n - sum_c n_c^2 / n`: the weighted Gini impurity of a node with these class weights.
fn gini_sum(counts: &[f64], n: f64) -> f64 {
    if n <= 0.0 {
        return 0.0;
    }
    n - counts.iter().map(|&c| c * c).sum::<f64>() / n
}

/// `n G` of the right side, whose class weights are `counts - left`.
fn gini_sum_right(counts: &[f64], left: &[f64], n: f64) -> f64 {
    if n <= 0.0 {
        return 0.0;
    }
    let squares: f64 = counts
        .iter()
        .zip(left)
        .map(|(&c, &l)| (c - l) * (c - l))
        .sum();
    n - squares / n
}

/// A leaf of class `class` whose distribution is row `row` of the tree's `proba`.
fn leaf(class: u16, row: usize) -> Node {
    Node {
        feature: LEAF,
        class,
        threshold: 0.0,
        left: row as u32,
        right: 0,
    }
}
