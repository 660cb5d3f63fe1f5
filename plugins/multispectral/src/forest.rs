//! A random forest of classification trees (Breiman 2001), as scikit-learn's
//! `RandomForestClassifier` builds it: each tree grows on a bootstrap sample by exact CART
//! ([`crate::tree_growth`]), choosing at every node the split that most lowers the Gini
//! impurity among `mtry` features drawn at random (default `sqrt(F)`), down to pure leaves
//! unless a depth limit or `min_samples_leaf` / `min_samples_split` stop it. The forest predicts
//! the class of highest mean leaf probability over its trees (scikit-learn's `predict`, the
//! mean of `predict_proba`), and reports that mean as the confidence. Samples a tree did not
//! draw (out of bag, about 37 %) estimate the accuracy without a held-out set. Class weights
//! (`balanced`, `balanced_subsample`) weigh each sample by `n / (C n_c)`, over the whole set
//! or each tree's bootstrap sample.
//!
//! Training runs trees in parallel (rayon), prediction runs blocks of pixels in parallel;
//! everything random is drawn from per-tree generators seeded from the forest's seed, so a
//! model is reproducible.
//!
//! Where it differs from scikit-learn: its own random streams (so the trees differ, not their
//! distribution); thresholds at the larger value sent left by default ([`Thresholds`];
//! `Midway` is scikit-learn's, in f32 rather than f64); and no `max_samples`,
//! `min_weight_fraction_leaf`, `max_leaf_nodes` or `min_impurity_decrease`.

use crate::forest_walk::{Packed, pack, proba_sums};
use crate::tree_growth::{GrownTree, Limits, SortedColumns, grow};
use fusemap_core::{CoreError, Result};
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// How samples are weighted by class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClassWeight {
    /// Every sample weighs one.
    #[default]
    None,
    /// Class `c` weighs `n / (C n_c)` over the training set (rare classes count more).
    Balanced,
    /// As `Balanced`, over each tree's bootstrap sample.
    BalancedSubsample,
}

impl ClassWeight {
    /// The scikit-learn name: `none`, `balanced` or `balanced_subsample`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "none" => Some(ClassWeight::None),
            "balanced" => Some(ClassWeight::Balanced),
            "balanced_subsample" => Some(ClassWeight::BalancedSubsample),
            _ => None,
        }
    }
}

/// Where a split's threshold sits in the gap between the largest value sent left, `a`, and
/// the smallest sent right, `b` (the training samples split the same either way; values
/// between them, unseen in training, differ).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Thresholds {
    /// At `a`, so the gap goes right, to the side of the larger values: what histogram-based
    /// trees (LightGBM, XGBoost's `hist`) do with a bin's upper edge. For reflectance, whose
    /// errors under a new illuminant or shading are mostly losses of brightness, a darkened
    /// sample of the brighter class stays in it: under the simulator's 5500 K illuminant the
    /// cement of room-small is darker than under the 3000 K it trains on, and midway
    /// thresholds label 68-100 % of it cement over seeds 1-6, `a` 100 % on every one.
    #[default]
    LeftValue,
    /// Midway, `(a + b) / 2`, as scikit-learn's trees: the most margin on either side.
    Midway,
}

impl Thresholds {
    /// `left_value` or `midway`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "left_value" => Some(Thresholds::LeftValue),
            "midway" => Some(Thresholds::Midway),
            _ => None,
        }
    }
}

/// Training settings; the defaults are scikit-learn's but for `max_depth`, 12 here (the model
/// behind the material classifier's figures), and `thresholds` (see [`Thresholds`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ForestSettings {
    pub trees: usize,
    /// Deepest node (root = 0); `None`: no limit.
    pub max_depth: Option<usize>,
    /// Nodes with fewer (distinct, in-bag) samples become leaves.
    pub min_samples_split: usize,
    /// Each side of a split keeps at least this many samples.
    #[serde(default = "one")]
    pub min_samples_leaf: usize,
    /// Features tried per split; 0 = `round(sqrt(F))`.
    pub mtry: usize,
    /// Each tree on a bootstrap sample (`false`: on every sample, no out-of-bag estimate).
    #[serde(default = "yes")]
    pub bootstrap: bool,
    #[serde(default)]
    pub class_weight: ClassWeight,
    #[serde(default)]
    pub thresholds: Thresholds,
    pub seed: u64,
}

fn one() -> usize {
    1
}

fn yes() -> bool {
    true
}

impl Default for ForestSettings {
    fn default() -> Self {
        ForestSettings {
            trees: 100,
            max_depth: Some(12),
            min_samples_split: 2,
            min_samples_leaf: 1,
            mtry: 0,
            bootstrap: true,
            class_weight: ClassWeight::None,
            thresholds: Thresholds::LeftValue,
            seed: 1,
        }
    }
}

/// A node of a tree, in a flat array: a split (`feature < u16::MAX`) sends `x[feature] <=
/// threshold` to `left`, else to `right`, which is always `left + 1`; a leaf holds its
/// majority class, and its `left` is its row in the tree's leaf probabilities.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Node {
    pub feature: u16,
    pub class: u16,
    pub threshold: f32,
    pub left: u32,
    pub right: u32,
}

pub(crate) const LEAF: u16 = u16::MAX;

/// A trained forest over `features`-long samples and `classes` classes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Forest {
    pub features: usize,
    pub classes: usize,
    pub settings: ForestSettings,
    pub trees: Vec<Vec<Node>>,
    /// Each tree's leaf class distributions, `classes` values per leaf (by the leaf's row).
    /// Empty for a model written before they were kept: each leaf then votes for its class.
    #[serde(default)]
    pub leaf_proba: Vec<Vec<f32>>,
    /// Out-of-bag accuracy (NaN when every sample was in every bag).
    pub oob_accuracy: f64,
}

/// Samples as rows of `features` values and their class indices.
#[derive(Debug, Clone, Copy)]
pub struct Samples<'a> {
    pub features: usize,
    pub values: &'a [f32],
    pub labels: &'a [u16],
}

impl Samples<'_> {
    fn len(&self) -> usize {
        self.labels.len()
    }

    fn check(&self) -> Result<usize> {
        if self.features == 0 || self.values.len() != self.labels.len() * self.features {
            return Err(CoreError::length(
                "training samples",
                self.values.len(),
                self.labels.len() * self.features,
            ));
        }
        if self.labels.is_empty() {
            return Err(CoreError::invalid("training samples", "no samples"));
        }
        if self.labels.len() >= u32::MAX as usize {
            return Err(CoreError::invalid(
                "training samples",
                format!("{} samples: at most 2^32 - 2", self.labels.len()),
            ));
        }
        if let Some(i) = self.values.iter().position(|v| !v.is_finite()) {
            return Err(CoreError::invalid(
                "training samples",
                format!(
                    "sample {} feature {} is not finite",
                    i / self.features,
                    i % self.features
                ),
            ));
        }
        Ok(self
            .labels
            .iter()
            .map(|&l| l as usize + 1)
            .max()
            .unwrap_or(0))
    }
}

/// `n / (C n_c)` for each class of `labels` weighted by `counts` (a class absent weighs 0).
fn balanced_weights(labels: &[u16], counts: impl Iterator<Item = u32>, classes: usize) -> Vec<f64> {
    let mut per_class = vec![0f64; classes];
    for (&l, n) in labels.iter().zip(counts) {
        per_class[l as usize] += f64::from(n);
    }
    let total: f64 = per_class.iter().sum();
    let present = per_class.iter().filter(|&&n| n > 0.0).count().max(1) as f64;
    per_class
        .iter()
        .map(|&n| if n > 0.0 { total / (present * n) } else { 0.0 })
        .collect()
}

impl Forest {
    /// Trains on `samples` (class indices `0..C`).
    pub fn train(samples: &Samples, settings: ForestSettings) -> Result<Self> {
        let classes = samples.check()?;
        let bad = |what: String| Err(CoreError::invalid("random forest", what));
        if settings.trees == 0 {
            return bad("0 trees asked for".into());
        }
        if settings.max_depth == Some(0) {
            return bad("max_depth 0: at least 1, or no limit".into());
        }
        if settings.min_samples_split < 2 || settings.min_samples_leaf < 1 {
            return bad(format!(
                "min_samples_split {} and min_samples_leaf {}: at least 2 and 1",
                settings.min_samples_split, settings.min_samples_leaf
            ));
        }
        if samples.features > 255 {
            return bad(format!(
                "{} features: at most 255 (reduce a hyperspectral cube's bands first)",
                samples.features
            ));
        }
        let f = samples.features;
        let mtry = if settings.mtry == 0 {
            ((f as f64).sqrt().round() as usize).clamp(1, f)
        } else {
            settings.mtry.min(f)
        };
        let limits = Limits {
            max_depth: settings.max_depth,
            min_samples_split: settings.min_samples_split,
            min_samples_leaf: settings.min_samples_leaf,
            mtry,
            thresholds: settings.thresholds,
        };
        let sorted = SortedColumns::new(samples);
        let n = samples.len();
        let overall = balanced_weights(samples.labels, std::iter::repeat(1), classes);
        let grown: Vec<(GrownTree, Vec<u32>)> = (0..settings.trees)
            .into_par_iter()
            .map(|t| {
                let mut rng = rand::rngs::StdRng::seed_from_u64(
                    settings.seed ^ (t as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
                );
                let mut drawn = vec![u32::from(!settings.bootstrap); n];
                if settings.bootstrap {
                    for _ in 0..n {
                        drawn[rng.gen_range(0..n)] += 1;
                    }
                }
                let class_weight = match settings.class_weight {
                    ClassWeight::None => vec![1.0; classes],
                    ClassWeight::Balanced => overall.clone(),
                    ClassWeight::BalancedSubsample => {
                        balanced_weights(samples.labels, drawn.iter().copied(), classes)
                    }
                };
                let weight: Vec<f32> = drawn
                    .iter()
                    .zip(samples.labels)
                    .map(|(&d, &l)| (f64::from(d) * class_weight[l as usize]) as f32)
                    .collect();
                let tree = grow(&sorted, samples.labels, &weight, classes, &limits, &mut rng);
                (tree, drawn)
            })
            .collect();
        let mut forest = Forest {
            features: f,
            classes,
            settings,
            trees: Vec::with_capacity(grown.len()),
            leaf_proba: Vec::with_capacity(grown.len()),
            oob_accuracy: f64::NAN,
        };
        let drawn: Vec<Vec<u32>> = grown
            .into_iter()
            .map(|(tree, drawn)| {
                forest.trees.push(tree.nodes);
                forest.leaf_proba.push(tree.proba);
                drawn
            })
            .collect();
        // Out-of-bag probabilities: each sample by the trees that did not draw it.
        let (right, counted) = (0..n)
            .into_par_iter()
            .map(|i| {
                let x = &samples.values[i * f..(i + 1) * f];
                let mut sums = vec![0f32; classes];
                let mut trees = 0;
                for (t, drawn) in drawn.iter().enumerate() {
                    if drawn[i] == 0 {
                        forest.add_leaf_proba(t, x, &mut sums);
                        trees += 1;
                    }
                }
                if trees == 0 {
                    return (0usize, 0usize);
                }
                (
                    usize::from(argmax(&sums) == samples.labels[i] as usize),
                    1usize,
                )
            })
            .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
        if counted > 0 {
            forest.oob_accuracy = right as f64 / counted as f64;
        }
        Ok(forest)
    }

    /// Checks a forest read from a file (`source` names it in errors): every tree a binary
    /// tree laid out as training lays it out (a split's children at `left` and `left + 1`,
    /// after it, each node the child of one split), features and classes in range, thresholds
    /// finite; where leaf probabilities are kept, one row of `classes` finite, non-negative
    /// values per leaf, each leaf's row its own (rows below the number of leaves, since the
    /// table's length is checked against it).
    pub fn check(&self, source: &str) -> Result<()> {
        let bad = |what: String| Err(CoreError::invalid(source, what));
        if !self.leaf_proba.is_empty() && self.leaf_proba.len() != self.trees.len() {
            return bad(format!(
                "{} leaf probability tables for {} trees",
                self.leaf_proba.len(),
                self.trees.len()
            ));
        }
        for (t, tree) in self.trees.iter().enumerate() {
            if tree.is_empty() || tree.len() > u32::MAX as usize {
                return bad(format!("tree {t} has {} nodes", tree.len()));
            }
            let mut parents = vec![0u32; tree.len()];
            let mut leaves = 0usize;
            let mut rows = vec![false; tree.len()];
            for (i, n) in tree.iter().enumerate() {
                if n.class as usize >= self.classes.max(1) {
                    return bad(format!(
                        "tree {t} node {i}: class {} of {}",
                        n.class, self.classes
                    ));
                }
                if n.feature == LEAF {
                    let row = rows.get_mut(n.left as usize);
                    if !self.leaf_proba.is_empty() && row.as_deref() != Some(&false) {
                        return bad(format!(
                            "tree {t} node {i}: leaf row {} is another leaf's or out of range",
                            n.left
                        ));
                    }
                    if let Some(row) = row {
                        *row = true;
                    }
                    leaves += 1;
                    continue;
                }
                let l = n.left as usize;
                if n.feature as usize >= self.features
                    || !n.threshold.is_finite()
                    || l <= i
                    || l + 1 >= tree.len()
                    || n.right as usize != l + 1
                {
                    return bad(format!(
                        "tree {t} node {i} is not a split of this forest's layout"
                    ));
                }
                parents[l] += 1;
                parents[l + 1] += 1;
            }
            if let Some(i) = (1..tree.len()).find(|&i| parents[i] != 1) {
                return bad(format!(
                    "tree {t} node {i} is the child of {} splits",
                    parents[i]
                ));
            }
            if let Some(p) = self.leaf_proba.get(t) {
                if rows[..leaves].iter().any(|used| !used) {
                    return bad(format!("tree {t}: its leaf rows are not 0 to {leaves}"));
                }
                if p.len() != leaves * self.classes || p.iter().any(|v| !v.is_finite() || *v < 0.0)
                {
                    return bad(format!(
                        "tree {t}: {} leaf probabilities for {leaves} leaves of {} classes, or not \
                         all finite and non-negative",
                        p.len(),
                        self.classes
                    ));
                }
            }
        }
        Ok(())
    }

    /// The class and mean leaf probability of one sample.
    pub fn predict(&self, x: &[f32]) -> (u16, f32) {
        let mut sums = vec![0f32; self.classes.max(1)];
        for t in 0..self.trees.len() {
            self.add_leaf_proba(t, x, &mut sums);
        }
        let best = argmax(&sums);
        (best as u16, sums[best] / self.trees.len().max(1) as f32)
    }

    /// Adds tree `t`'s leaf distribution for `x` to `sums` (its class alone for a model without
    /// leaf probabilities). A malformed tree (a cycle, a child out of range) ends the walk at
    /// the node where it breaks.
    pub fn add_leaf_proba(&self, t: usize, x: &[f32], sums: &mut [f32]) {
        let tree = &self.trees[t];
        let mut i = 0usize;
        // Each step moves to a higher index, so the walk ends within the tree's length.
        let leaf = loop {
            let Some(n) = tree.get(i) else { break None };
            if n.feature == LEAF {
                break Some(n);
            }
            let next = n.left as usize
                + usize::from(x.get(n.feature as usize).is_some_and(|v| *v > n.threshold));
            if next <= i {
                break Some(n);
            }
            i = next;
        };
        let Some(leaf) = leaf else { return };
        let c = sums.len();
        let row = leaf.left as usize * c;
        match self.leaf_proba.get(t).and_then(|p| p.get(row..row + c)) {
            Some(p) if leaf.feature == LEAF => sums.iter_mut().zip(p).for_each(|(s, p)| *s += p),
            _ => sums[(leaf.class as usize).min(c - 1)] += 1.0,
        }
    }

    /// Classes and confidences of rows of `features` values, in parallel. Rows holding a
    /// non-finite value get class `None`. Rows go in blocks, each block through one tree after
    /// another, so a tree's nodes stay in cache while the block's rows walk it
    /// ([`crate::forest_walk`]).
    pub fn predict_rows(&self, values: &[f32]) -> Vec<Option<(u16, f32)>> {
        const BLOCK: usize = 16384;
        let f = self.features.max(1);
        let c = self.classes.max(1);
        let trees = self.trees.len().max(1) as f32;
        let empty = Vec::new();
        let packed: Option<Vec<Packed>> = self
            .trees
            .iter()
            .enumerate()
            .map(|(t, tree)| pack(tree, self.leaf_proba.get(t).unwrap_or(&empty), f, c))
            .collect();
        let Some(packed) = packed.filter(|_| self.features >= 1) else {
            // A tree too big for 21-bit indices (a model from elsewhere): the plain walk.
            return values
                .par_chunks(f)
                .map(|x| x.iter().all(|v| v.is_finite()).then(|| self.predict(x)))
                .collect();
        };
        let mut out = vec![None; values.len() / f];
        out.par_chunks_mut(BLOCK)
            .zip(values.par_chunks(f * BLOCK))
            .for_each(|(out, block)| {
                let block = &block[..out.len() * f];
                let sums = proba_sums(&packed, block, f, c);
                for ((o, x), v) in out
                    .iter_mut()
                    .zip(block.chunks_exact(f))
                    .zip(sums.chunks_exact(c))
                {
                    if x.iter().all(|v| v.is_finite()) {
                        let best = argmax(v);
                        *o = Some((best as u16, v[best] / trees));
                    }
                }
            });
        out
    }
}

/// The index of the largest value (the first of equals).
pub(crate) fn argmax<T: PartialOrd + Copy>(v: &[T]) -> usize {
    let mut best = 0;
    for (i, &c) in v.iter().enumerate() {
        if c > v[best] {
            best = i;
        }
    }
    best
}
