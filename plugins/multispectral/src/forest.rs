//! A random forest of classification trees (Breiman 2001): each tree grows on a bootstrap
//! sample, choosing at every node the split that most lowers the Gini impurity
//! `G = 1 - sum_c p_c^2` among `mtry` features drawn at random (default `sqrt(F)`); the forest
//! predicts by majority vote and reports the fraction of trees that voted for the winner as the
//! confidence. Samples a tree did not draw (out of bag, about 37 %) estimate the accuracy
//! without a held-out set.
//!
//! Splits are searched on histograms (as LightGBM and scikit-learn's histogram trees do):
//! every feature is cut once at up to 255 quantiles of the training data, a node counts its
//! samples per (bin, class) in one pass, and the best threshold is found by a prefix sum over
//! the bins. That makes a node `O(n mtry)` instead of the `O(n mtry log n)` of sorting, with
//! thresholds at the quantiles. Training runs trees in parallel (rayon), prediction runs blocks
//! of pixels in parallel; everything random is drawn from per-tree generators seeded from the
//! forest's seed, so a model is reproducible.

use crate::bin_codes::BinCoder;
use fusemap_core::{CoreError, Result};
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Training settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ForestSettings {
    pub trees: usize,
    /// Deepest node (root = 0).
    pub max_depth: usize,
    /// Nodes with fewer (bootstrap-weighted) samples become leaves.
    pub min_samples_split: usize,
    /// Features tried per split; 0 = `round(sqrt(F))`.
    pub mtry: usize,
    pub seed: u64,
}

impl Default for ForestSettings {
    fn default() -> Self {
        ForestSettings {
            trees: 100,
            max_depth: 12,
            min_samples_split: 2,
            mtry: 0,
            seed: 1,
        }
    }
}

/// A node of a tree, in a flat array: a split (`feature < u16::MAX`) sends `x[feature] <=
/// threshold` to `left`, else to `right`, which is always `left + 1`; a leaf holds its
/// majority class.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Node {
    pub feature: u16,
    pub class: u16,
    pub threshold: f32,
    pub left: u32,
    pub right: u32,
}

const LEAF: u16 = u16::MAX;

/// A trained forest over `features`-long samples and `classes` classes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Forest {
    pub features: usize,
    pub classes: usize,
    pub settings: ForestSettings,
    pub trees: Vec<Vec<Node>>,
    /// Out-of-bag accuracy (NaN when every sample was in every bag).
    pub oob_accuracy: f64,
    /// The quantile cuts of each feature the thresholds were chosen from.
    pub cuts: Vec<Vec<f32>>,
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

/// Per-feature quantile cuts: bin `b` holds values in `(cuts[b - 1], cuts[b]]`.
struct Bins {
    cuts: Vec<Vec<f32>>,
    /// `[sample][feature]` bin indices.
    codes: Vec<u8>,
}

impl Bins {
    fn new(s: &Samples) -> Self {
        let (n, f) = (s.len(), s.features);
        let cuts: Vec<Vec<f32>> = (0..f)
            .into_par_iter()
            .map(|j| {
                let mut col: Vec<f32> = (0..n).map(|i| s.values[i * f + j]).collect();
                col.sort_by(f32::total_cmp);
                col.dedup();
                if col.len() <= 256 {
                    // Every distinct value its own bin: thresholds midway between values.
                    col.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect()
                } else {
                    let mut c: Vec<f32> =
                        (1..256).map(|q| col[q * (col.len() - 1) / 256]).collect();
                    c.dedup();
                    c
                }
            })
            .collect();
        let coders: Vec<BinCoder> = cuts.iter().map(|c| BinCoder::new(c)).collect();
        let mut codes = vec![0u8; n * f];
        codes.par_chunks_mut(f).enumerate().for_each(|(i, row)| {
            for (j, c) in row.iter_mut().enumerate() {
                *c = coders[j].code(s.values[i * f + j]);
            }
        });
        Bins { cuts, codes }
    }
}

impl Forest {
    /// Trains on `samples` (class indices `0..C`).
    pub fn train(samples: &Samples, settings: ForestSettings) -> Result<Self> {
        let classes = samples.check()?;
        if settings.trees == 0 {
            return Err(CoreError::invalid("random forest", "0 trees asked for"));
        }
        if settings.max_depth > 15 {
            return Err(CoreError::invalid(
                "random forest",
                format!(
                    "max_depth {}: at most 15 (2^16 nodes a tree)",
                    settings.max_depth
                ),
            ));
        }
        if samples.features > 255 {
            return Err(CoreError::invalid(
                "random forest",
                format!(
                    "{} features: at most 255 (reduce a hyperspectral cube's bands first)",
                    samples.features
                ),
            ));
        }
        let f = samples.features;
        let mtry = if settings.mtry == 0 {
            ((f as f64).sqrt().round() as usize).clamp(1, f)
        } else {
            settings.mtry.min(f)
        };
        let bins = Bins::new(samples);
        let n = samples.len();
        let grown: Vec<(Vec<Node>, Vec<u32>)> = (0..settings.trees)
            .into_par_iter()
            .map(|t| {
                let mut rng = rand::rngs::StdRng::seed_from_u64(
                    settings.seed ^ (t as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
                );
                let mut weight = vec![0u32; n];
                for _ in 0..n {
                    weight[rng.gen_range(0..n)] += 1;
                }
                let tree = grow(samples, &bins, &weight, classes, mtry, &settings, &mut rng);
                (tree, weight)
            })
            .collect();
        let mut forest = Forest {
            features: f,
            classes,
            settings,
            trees: grown.iter().map(|(t, _)| t.clone()).collect(),
            oob_accuracy: f64::NAN,
            cuts: bins.cuts.clone(),
        };
        // Out-of-bag votes: each sample by the trees that did not draw it.
        let (right, counted) = (0..n)
            .into_par_iter()
            .map(|i| {
                let x = &samples.values[i * f..(i + 1) * f];
                let mut votes = vec![0u32; classes];
                for ((tree, weight), _) in grown.iter().zip(&forest.trees) {
                    if weight[i] == 0 {
                        votes[leaf_class(tree, x) as usize] += 1;
                    }
                }
                let total: u32 = votes.iter().sum();
                if total == 0 {
                    return (0usize, 0usize);
                }
                (
                    usize::from(argmax(&votes) == samples.labels[i] as usize),
                    1usize,
                )
            })
            .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
        if counted > 0 {
            forest.oob_accuracy = right as f64 / counted as f64;
        }
        Ok(forest)
    }

    /// Checks a forest read from a file (`source` names it in errors): the cuts of each
    /// feature ascending and at most 255, every tree a binary tree laid out as training lays
    /// it out (a split's children at `left` and `left + 1`, after it, each node the child of
    /// one split), at most 2^16 nodes, features and classes in range, thresholds finite.
    pub fn check(&self, source: &str) -> Result<()> {
        let bad = |what: String| Err(CoreError::invalid(source, what));
        if self.cuts.len() != self.features {
            return bad(format!(
                "{} cut lists for {} features",
                self.cuts.len(),
                self.features
            ));
        }
        for (j, c) in self.cuts.iter().enumerate() {
            if c.len() > 255
                || c.windows(2).any(|w| w[0] >= w[1])
                || c.iter().any(|v| !v.is_finite())
            {
                return bad(format!(
                    "the cuts of feature {j} are not at most 255 ascending finite values"
                ));
            }
        }
        for (t, tree) in self.trees.iter().enumerate() {
            if tree.is_empty() || tree.len() > 1 << 16 {
                return bad(format!(
                    "tree {t} has {} nodes (1 to 65536 allowed)",
                    tree.len()
                ));
            }
            let mut parents = vec![0u32; tree.len()];
            for (i, n) in tree.iter().enumerate() {
                if n.class as usize >= self.classes.max(1) {
                    return bad(format!(
                        "tree {t} node {i}: class {} of {}",
                        n.class, self.classes
                    ));
                }
                if n.feature == LEAF {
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
        }
        Ok(())
    }

    /// The class and vote fraction of one sample.
    pub fn predict(&self, x: &[f32]) -> (u16, f32) {
        let mut votes = vec![0u32; self.classes];
        self.vote(x, &mut votes)
    }

    fn vote(&self, x: &[f32], votes: &mut [u32]) -> (u16, f32) {
        votes.fill(0);
        for tree in &self.trees {
            votes[leaf_class(tree, x) as usize] += 1;
        }
        let best = argmax(votes);
        (
            best as u16,
            votes[best] as f32 / self.trees.len().max(1) as f32,
        )
    }

    /// Classes and confidences of rows of `features` values, in parallel. Rows holding a
    /// non-finite value get class `None`. Rows go in blocks, each block through one tree after
    /// another, so a tree's nodes stay in cache while the block's rows walk it; the walk runs in
    /// the widest vector build this CPU has ([`crate::forest_walk_x86`]).
    pub fn predict_rows(&self, values: &[f32]) -> Vec<Option<(u16, f32)>> {
        const BLOCK: usize = 512;
        let f = self.features.max(1);
        let c = self.classes.max(1);
        let trees = self.trees.len().max(1) as f32;
        let compact: Option<Vec<Compact>> = self
            .trees
            .iter()
            .map(|t| compact(t, &self.cuts, f, c))
            .collect();
        let Some(compact) = compact else {
            // A tree too big for 4-byte nodes (a model from elsewhere): the plain walk.
            return values
                .par_chunks(f)
                .map(|x| x.iter().all(|v| v.is_finite()).then(|| self.predict(x)))
                .collect();
        };
        let coders: Vec<BinCoder> = (0..f)
            .map(|j| BinCoder::new(self.cuts.get(j).map_or(&[][..], Vec::as_slice)))
            .collect();
        let walk = Walk::detect(f);
        let mut out = vec![None; values.len() / f];
        out.par_chunks_mut(BLOCK)
            .zip(values.par_chunks(f * BLOCK))
            .for_each(|(out, block)| {
                // Bin codes: the number of a feature's cuts below the value.
                let votes = walk.votes(&compact, bin_codes(&coders, block), out.len(), f, c);
                for ((o, x), v) in out
                    .iter_mut()
                    .zip(block.chunks_exact(f))
                    .zip(votes.chunks_exact(c))
                {
                    if x.iter().all(|v| v.is_finite()) {
                        let best = argmax(v);
                        *o = Some((best as u16, v[best] as f32 / trees));
                    }
                }
            });
        out
    }
}

/// The rows of `block` as bin codes, one byte per feature (`coders` has one coder a feature),
/// with room for three bytes more.
fn bin_codes(coders: &[BinCoder], block: &[f32]) -> Vec<u8> {
    let mut codes: Vec<u8> = Vec::with_capacity(block.len() + 3);
    for x in block.chunks_exact(coders.len()) {
        codes.extend(x.iter().zip(coders).map(|(v, coder)| coder.code(*v)));
    }
    codes
}

/// The builds of the prediction walk.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Walk {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    #[cfg(target_arch = "x86_64")]
    Vbmi,
}

impl Walk {
    /// The widest build this CPU runs for `f` features.
    fn detect(f: usize) -> Walk {
        #[cfg(target_arch = "x86_64")]
        {
            if f <= 16
                && std::is_x86_feature_detected!("avx512f")
                && std::is_x86_feature_detected!("avx512bw")
                && std::is_x86_feature_detected!("avx512vbmi")
            {
                return Walk::Vbmi;
            }
            if std::is_x86_feature_detected!("avx2") {
                return Walk::Avx2;
            }
        }
        let _ = f;
        Walk::Portable
    }

    /// Every tree's votes for `rows` rows of `f` bin codes each, `[row][class]`.
    fn votes(
        self,
        trees: &[Compact],
        mut codes: Vec<u8>,
        rows: usize,
        f: usize,
        c: usize,
    ) -> Vec<u32> {
        match self {
            Walk::Portable => block_votes(trees, &codes, f, c),
            #[cfg(target_arch = "x86_64")]
            Walk::Avx2 => {
                codes.extend_from_slice(&[0; 3]);
                // SAFETY: `detect` found AVX2; the codes carry the padding the gathers read
                // and `compact` keeps node indices and features inside the tree.
                unsafe { crate::forest_walk_x86::votes_avx2(trees, &codes, rows, f, c) }
            }
            #[cfg(target_arch = "x86_64")]
            Walk::Vbmi => {
                let mut slots = vec![0u8; rows.div_ceil(64) * 64 * 16];
                for (slot, row) in slots.chunks_exact_mut(16).zip(codes.chunks_exact(f)) {
                    slot[..f].copy_from_slice(row);
                }
                // SAFETY: `detect` found AVX-512F, BW and VBMI and `f <= 16`; the slots are
                // padded to whole groups; `compact` keeps node indices and features inside
                // the tree and pads it to 32 nodes.
                unsafe { crate::forest_walk_x86::votes_vbmi(trees, &slots, rows, c) }
            }
        }
    }
}

/// Every tree's votes for the rows of `block` (`f` bin codes each), `[row][class]`.
fn block_votes(trees: &[Compact], block: &[u8], f: usize, c: usize) -> Vec<u32> {
    let rows = block.len() / f;
    let mut votes = vec![0u32; rows * c];
    for tree in trees {
        let mut groups = block.chunks_exact(f * LANES);
        for (g, group) in groups.by_ref().enumerate() {
            for (k, class) in leaf_classes(tree, group, f).into_iter().enumerate() {
                votes[(g * LANES + k) * c + class as usize] += 1;
            }
        }
        let done = rows - groups.remainder().len() / f;
        if !groups.remainder().is_empty() {
            // The last rows, padded to a whole group; the padding's classes are not counted.
            let mut padded = groups.remainder().to_vec();
            padded.resize(f * LANES, 0);
            let classes = leaf_classes(tree, &padded, f);
            for (r, class) in classes.iter().take(rows - done).enumerate() {
                votes[(done + r) * c + *class as usize] += 1;
            }
        }
    }
    votes
}

fn argmax(v: &[u32]) -> usize {
    let mut best = 0;
    for (i, &c) in v.iter().enumerate() {
        if c > v[best] {
            best = i;
        }
    }
    best
}

/// Rows walked through a tree together: their descents are independent, so the processor
/// overlaps the node loads (a tree of depth 12 does not fit in L1, and one row's walk is a
/// chain of dependent loads).
const LANES: usize = 8;

/// A tree packed for prediction into 4-byte nodes, `left << 16 | bin << 8 | feature`, compared
/// on the rows' bin codes (one byte per feature, from the forest's quantile cuts), so a
/// depth-12 tree fits in L1 and a row's values in a few bytes. A leaf points at itself with bin
/// 255 (no code exceeds it), so every row takes exactly `depth` steps with no test for leaves,
/// and the steps of the rows of a group run side by side without branches; the leaf's class is
/// looked up at the end. Nodes are numbered breadth first (a node's children stay adjacent),
/// so the top five levels are the first 32 nodes, and the array has at least 32.
pub(crate) struct Compact {
    pub(crate) nodes: Vec<u32>,
    pub(crate) class: Vec<u16>,
    pub(crate) depth: usize,
}

/// Packs `tree` for `f` features and `c` classes; `None` when it has more nodes than 16-bit
/// indices reach. Whatever the tree holds, every index and feature of the result lies inside
/// it (a split whose children are missing, already used or out of range, or whose feature is,
/// becomes a leaf), which the vector walks rely on.
fn compact(tree: &[Node], cuts: &[Vec<f32>], f: usize, c: usize) -> Option<Compact> {
    if tree.len() > 1 << 16 {
        return None;
    }
    let mut order = vec![0usize];
    let mut id = vec![u32::MAX; tree.len().max(1)];
    id[0] = 0;
    let mut depth = vec![0usize];
    let mut nodes = Vec::with_capacity(tree.len().max(32));
    let mut class = Vec::with_capacity(tree.len().max(32));
    let mut head = 0;
    while head < order.len() {
        let (i, me) = (order[head], head as u32);
        head += 1;
        let Some(n) = tree.get(i) else {
            nodes.push((me << 16) | (255 << 8));
            class.push(0);
            continue;
        };
        let l = n.left as usize;
        let split = n.feature != LEAF
            && (n.feature as usize) < f
            && l + 1 < tree.len()
            && id[l] == u32::MAX
            && id[l + 1] == u32::MAX;
        if split {
            // The threshold is one of the feature's cuts: its bin.
            let bin = cuts
                .get(n.feature as usize)
                .map_or(0, |c| c.partition_point(|&t| t < n.threshold).min(255))
                as u32;
            let left = order.len() as u32;
            for child in [l, l + 1] {
                id[child] = order.len() as u32;
                order.push(child);
                depth.push(depth[head - 1] + 1);
            }
            nodes.push((left << 16) | (bin << 8) | u32::from(n.feature));
        } else {
            nodes.push((me << 16) | (255 << 8));
        }
        class.push(n.class.min(c.saturating_sub(1) as u16));
    }
    let depth = depth.into_iter().max().unwrap_or(0);
    // Padding up to 32 nodes: leaves pointing at themselves, never reached.
    while nodes.len() < 32 {
        nodes.push(((nodes.len() as u32) << 16) | (255 << 8));
        class.push(0);
    }
    Some(Compact {
        nodes,
        class,
        depth,
    })
}

/// The leaf classes of `LANES` rows (`group` holds their bin codes, `f` each).
#[inline(always)]
fn leaf_classes(tree: &Compact, group: &[u8], f: usize) -> [u16; LANES] {
    let mut at = [0usize; LANES];
    for _ in 0..tree.depth {
        for (k, i) in at.iter_mut().enumerate() {
            let packed = tree.nodes[*i];
            let code = group[k * f + (packed & 0xFF) as usize];
            let right = u32::from(code) > (packed >> 8) & 0xFF;
            *i = (packed >> 16) as usize + usize::from(right);
        }
    }
    at.map(|i| tree.class[i])
}

#[inline]
fn leaf_class(tree: &[Node], x: &[f32]) -> u16 {
    let mut i = 0usize;
    loop {
        let n = &tree[i];
        if n.feature == LEAF {
            return n.class;
        }
        // Children are adjacent (right = left + 1): a branch-free step.
        i = n.left as usize + usize::from(x[n.feature as usize] > n.threshold);
    }
}

/// Grows one tree on the bootstrap weights, depth first.
fn grow(
    s: &Samples,
    bins: &Bins,
    weight: &[u32],
    classes: usize,
    mtry: usize,
    settings: &ForestSettings,
    rng: &mut impl Rng,
) -> Vec<Node> {
    let f = s.features;
    let mut idx: Vec<u32> = (0..s.len() as u32)
        .filter(|&i| weight[i as usize] > 0)
        .collect();
    let mut nodes: Vec<Node> = Vec::new();
    // (node index, start, end, depth) of nodes still to split.
    let mut stack = vec![(0usize, 0usize, idx.len(), 0usize)];
    nodes.push(leaf(0));
    let mut hist = vec![0u32; 256 * classes];
    let mut feats: Vec<usize> = (0..f).collect();
    while let Some((node, lo, hi, depth)) = stack.pop() {
        let mut counts = vec![0u32; classes];
        for &i in &idx[lo..hi] {
            counts[s.labels[i as usize] as usize] += weight[i as usize];
        }
        let total: u32 = counts.iter().sum();
        nodes[node] = leaf(argmax(&counts) as u16);
        let pure = counts.iter().filter(|&&c| c > 0).count() <= 1;
        if pure || depth >= settings.max_depth || (total as usize) < settings.min_samples_split {
            continue;
        }
        let parent = gini_sum(&counts, total);
        let mut best: Option<(f64, usize, usize)> = None; // (impurity, feature, bin)
        // Partial Fisher-Yates: the first mtry of a fresh shuffle.
        for k in 0..mtry {
            let j = rng.gen_range(k..f);
            feats.swap(k, j);
        }
        for &j in &feats[..mtry] {
            let nb = bins.cuts[j].len() + 1;
            hist[..nb * classes].fill(0);
            for &i in &idx[lo..hi] {
                let b = bins.codes[i as usize * f + j] as usize;
                hist[b * classes + s.labels[i as usize] as usize] += weight[i as usize];
            }
            let mut left = vec![0u32; classes];
            let mut n_left = 0u32;
            for b in 0..nb - 1 {
                for c in 0..classes {
                    left[c] += hist[b * classes + c];
                    n_left += hist[b * classes + c];
                }
                if n_left == 0 || n_left == total {
                    continue;
                }
                let right: Vec<u32> = counts.iter().zip(&left).map(|(t, l)| t - l).collect();
                let imp = gini_sum(&left, n_left) + gini_sum(&right, total - n_left);
                if best.is_none_or(|(bi, _, _)| imp < bi - 1e-12) {
                    best = Some((imp, j, b));
                }
            }
        }
        let Some((imp, j, b)) = best else { continue };
        if imp >= parent - 1e-12 {
            continue;
        }
        // Partition idx[lo..hi] by bin <= b.
        let mut mid = lo;
        for k in lo..hi {
            if (bins.codes[idx[k] as usize * f + j] as usize) <= b {
                idx.swap(k, mid);
                mid += 1;
            }
        }
        let (l, r) = (nodes.len(), nodes.len() + 1);
        nodes.push(leaf(0));
        nodes.push(leaf(0));
        nodes[node] = Node {
            feature: j as u16,
            class: nodes[node].class,
            threshold: bins.cuts[j][b],
            left: l as u32,
            right: r as u32,
        };
        stack.push((r, mid, hi, depth + 1));
        stack.push((l, lo, mid, depth + 1));
    }
    nodes
}

fn leaf(class: u16) -> Node {
    Node {
        feature: LEAF,
        class,
        threshold: 0.0,
        left: 0,
        right: 0,
    }
}

/// `n G = n - sum_c n_c^2 / n`: the weighted Gini impurity of a node with these counts.
fn gini_sum(counts: &[u32], n: u32) -> f64 {
    if n == 0 {
        return 0.0;
    }
    let n = f64::from(n);
    n - counts.iter().map(|&c| f64::from(c).powi(2)).sum::<f64>() / n
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three Gaussian classes (sd 0.08) in 4 features, one of them uniform noise: centres are
    /// at least 0.46 apart, 2.9 sd to the midway plane, so the Bayes error is about 0.5 % and a
    /// forest should exceed 97 % and match its OOB estimate.
    fn blobs(n: usize, seed: u64) -> (Vec<f32>, Vec<u16>) {
        use rand_distr::{Distribution, Normal};
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let noise = Normal::new(0.0, 0.08).unwrap();
        let centres = [[0.2, 0.5, 0.3], [0.6, 0.4, 0.5], [0.4, 0.8, 0.2]];
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for i in 0..n {
            let c = i % 3;
            for v in centres[c] {
                x.push(v + noise.sample(&mut rng) as f32);
            }
            x.push(rng.r#gen::<f32>());
            y.push(c as u16);
        }
        (x, y)
    }

    #[test]
    fn a_forest_separates_blobs_reproducibly_and_its_oob_estimate_holds() {
        let (x, y) = blobs(3000, 1);
        let s = Samples {
            features: 4,
            values: &x,
            labels: &y,
        };
        let settings = ForestSettings {
            trees: 30,
            ..Default::default()
        };
        let f = Forest::train(&s, settings).unwrap();
        let (tx, ty) = blobs(3000, 2);
        let pred = f.predict_rows(&tx);
        let right = pred
            .iter()
            .zip(&ty)
            .filter(|(p, t)| p.map(|p| p.0) == Some(**t))
            .count();
        let acc = right as f64 / ty.len() as f64;
        println!("test accuracy {acc:.3}, OOB {:.3}", f.oob_accuracy);
        assert!(acc > 0.97, "{acc}");
        // The OOB estimate is within 3 points of held-out accuracy (3000 samples: sd ~0.5 %).
        assert!((acc - f.oob_accuracy).abs() < 0.03);
        assert_eq!(f, Forest::train(&s, settings).unwrap());
        let (c, conf) = f.predict(&[0.2, 0.5, 0.3, 0.5]);
        assert_eq!(c, 0);
        assert!(conf > 0.8 && conf <= 1.0);
        assert!(pred.iter().all(|p| p.is_some()));
        // The packed, blocked prediction agrees with the plain walk, remainder rows included
        // (3000 rows are 5 blocks of 512 and 440, and 440 is not a multiple of 16).
        for (x, p) in tx.chunks_exact(4).zip(&pred) {
            assert_eq!(Some(f.predict(x)), *p);
        }
        assert!(f.predict_rows(&[f32::NAN, 0.0, 0.0, 0.0])[0].is_none());
    }

    /// Every build of the vector walk this CPU runs (and the portable one) gives the votes of
    /// the plain walk on the f32 values, for 4 features and for 20 (past the 16 of the VBMI
    /// build), on 700 rows (not a whole number of any build's groups).
    #[test]
    fn every_build_of_the_walk_votes_as_the_plain_walk() {
        let (x4, y) = blobs(1500, 3);
        for f in [4usize, 20] {
            // Features past the fourth: copies of the noise feature, shifted.
            let x: Vec<f32> = x4
                .chunks_exact(4)
                .flat_map(|r| (0..f).map(move |j| if j < 4 { r[j] } else { r[3] + j as f32 }))
                .collect();
            let s = Samples {
                features: f,
                values: &x,
                labels: &y,
            };
            let forest = Forest::train(
                &s,
                ForestSettings {
                    trees: 8,
                    ..Default::default()
                },
            )
            .unwrap();
            let rows = &x[..700 * f];
            let mut plain = vec![0u32; 700 * 3];
            for (r, row) in rows.chunks_exact(f).enumerate() {
                for tree in &forest.trees {
                    plain[r * 3 + leaf_class(tree, row) as usize] += 1;
                }
            }
            let compact: Vec<Compact> = forest
                .trees
                .iter()
                .map(|t| compact(t, &forest.cuts, f, 3).unwrap())
                .collect();
            let coders: Vec<BinCoder> = forest.cuts.iter().map(|c| BinCoder::new(c)).collect();
            let mut builds = vec![Walk::Portable, Walk::detect(f)];
            #[cfg(target_arch = "x86_64")]
            if std::is_x86_feature_detected!("avx2") {
                builds.push(Walk::Avx2);
            }
            for walk in builds {
                let votes = walk.votes(&compact, bin_codes(&coders, rows), 700, f, 3);
                assert!(votes == plain, "{walk:?} with {f} features");
                println!("{walk:?} with {f} features agrees");
            }
        }
    }

    /// A forest from a file with a cycle, a child out of range or a shared child is refused by
    /// `check`, and predicting with it anyway neither panics nor reads outside its trees.
    #[test]
    fn a_malformed_forest_is_refused_and_still_safe_to_walk() {
        let (x, y) = blobs(300, 4);
        let s = Samples {
            features: 4,
            values: &x,
            labels: &y,
        };
        let good = Forest::train(
            &s,
            ForestSettings {
                trees: 3,
                ..Default::default()
            },
        )
        .unwrap();
        good.check("model.json").unwrap();
        let breaks: [fn(&mut Vec<Node>); 4] = [
            |t| t[0].left = 0,
            |t| t[0].left = 60_000,
            |t| {
                let l = t[0].left;
                let last = t.len() - 1;
                t[last] = Node {
                    feature: 1,
                    class: 0,
                    threshold: 0.5,
                    left: l,
                    right: l + 1,
                };
            },
            |t| t[0].feature = 9,
        ];
        for (k, brk) in breaks.iter().enumerate() {
            let mut bad = good.clone();
            brk(&mut bad.trees[1]);
            let e = bad.check("model.json").unwrap_err().to_string();
            assert!(
                e.contains("model.json") && e.contains("tree 1"),
                "break {k}: {e}"
            );
            let p = bad.predict_rows(&x[..40 * 4]);
            assert!(p.iter().all(|p| p.is_some_and(|(c, _)| c < 3)), "break {k}");
        }
    }

    #[test]
    fn bad_samples_are_refused() {
        let s = Samples {
            features: 2,
            values: &[0.0, 1.0, 2.0],
            labels: &[0, 1],
        };
        assert!(Forest::train(&s, ForestSettings::default()).is_err());
        let s = Samples {
            features: 1,
            values: &[0.0, f32::NAN],
            labels: &[0, 1],
        };
        let e = Forest::train(&s, ForestSettings::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("sample 1"), "{e}");
        let deep = ForestSettings {
            max_depth: 16,
            ..ForestSettings::default()
        };
        let ok = Samples {
            features: 1,
            values: &[0.0, 1.0],
            labels: &[0, 1],
        };
        assert!(
            Forest::train(&ok, deep)
                .unwrap_err()
                .to_string()
                .contains("at most 15")
        );
    }
}
