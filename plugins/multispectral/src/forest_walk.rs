//! The forest's prediction walk over blocks of rows. A tree is packed into 8-byte nodes
//! (`threshold`, then `left << 11 | feature * 8`) compared on the rows' own f32 values, so the
//! thresholds of exact CART need no binning. A leaf points at itself with a NaN threshold
//! (no value exceeds it) whose low bits name its row of class probabilities, so the rows of a
//! group step side by side without a test for leaves and stop together once no row moves.
//! Eight rows step side by side, so the processor overlaps their loads; their values are
//! interleaved feature by feature, so one address serves the eight and the node's word holds
//! the feature's offset from it. Rows go through one tree after another in blocks, so a
//! tree's nodes stay in cache while the block walks it. (Measured on a 2-vCPU Xeon with
//! AVX-512, docs/benchmarks.md: an AVX2 build gathering the nodes and values ran 1.5-2 times
//! slower than this loop, where gathers are slow; comparing a group with all splits of a
//! tree's first four levels at once, vectorised, ran 10 % slower, the loop being bound by
//! instructions rather than by the loads' latency.)

use crate::forest::{LEAF, Node};

/// Rows walked through a tree together: their descents are independent, so the processor
/// overlaps the node loads where one row's walk is a chain of dependent loads.
const LANES: usize = 8;

/// A tree packed for the walk. Its fields are private: the unchecked walk relies on what
/// [`pack`] puts in them.
pub struct Packed {
    /// `[threshold bits, left << OFFSET_BITS | feature * LANES]` per split; a leaf is
    /// `[LEAF_NAN | its row of `proba`, its own index << OFFSET_BITS]`: no value exceeds a
    /// NaN, so a row at a leaf stays there.
    nodes: Vec<[u32; 2]>,
    /// The features its offsets were made for.
    features: usize,
    /// Class probabilities of the leaves, `classes` values a row.
    proba: Vec<f32>,
}

/// Low bits of a node's second word: the feature's offset in a group of interleaved rows,
/// `feature * LANES` (up to 256 features).
const OFFSET_BITS: u32 = 11;
const OFFSET_MASK: u32 = (1 << OFFSET_BITS) - 1;

/// A quiet NaN's bits; a leaf's threshold carries its row of probabilities in the low 22.
const LEAF_NAN: u32 = 0x7FC0_0000;

/// Nodes a packed tree may hold: `left` has the word's other 21 bits.
const MAX_PACKED_NODES: usize = 1 << (32 - OFFSET_BITS);

/// Packs `tree` for `f` features and `c` classes with its leaves' distributions `proba` (empty:
/// each leaf votes for its class alone); `None` when it is empty or has more nodes than
/// [`MAX_PACKED_NODES`], or for no features or more than 256. A leaf's row fits the NaN's 22
/// low bits, there being fewer leaves than nodes. Whatever the tree holds, every index and
/// feature of the result lies inside it (a split whose children are out of range or behind
/// it, or whose feature is, becomes a leaf), which the unchecked walk relies on.
pub fn pack(tree: &[Node], proba: &[f32], f: usize, c: usize) -> Option<Packed> {
    if tree.len() > MAX_PACKED_NODES || tree.is_empty() || f == 0 || f > 256 {
        return None;
    }
    let leaves = proba.len() / c.max(1);
    let mut packed = Packed {
        nodes: Vec::with_capacity(tree.len()),
        features: f,
        proba: Vec::new(),
    };
    for (i, n) in tree.iter().enumerate() {
        let l = n.left as usize;
        let split = n.feature != LEAF && (n.feature as usize) < f && l > i && l + 1 < tree.len();
        if split {
            packed.nodes.push([
                n.threshold.to_bits(),
                ((l as u32) << OFFSET_BITS) | (u32::from(n.feature) * LANES as u32),
            ]);
            continue;
        }
        let row = (packed.proba.len() / c.max(1)) as u32;
        packed
            .nodes
            .push([LEAF_NAN | row, (i as u32) << OFFSET_BITS]);
        if n.feature == LEAF && l < leaves {
            packed.proba.extend_from_slice(&proba[l * c..(l + 1) * c]);
        } else {
            let class = (n.class as usize).min(c.saturating_sub(1));
            packed
                .proba
                .extend((0..c).map(|k| if k == class { 1.0 } else { 0.0 }));
        }
    }
    Some(packed)
}

/// Every tree's class probabilities summed for the rows of `block` (`f` values each),
/// `[row][class]`.
pub fn proba_sums(trees: &[Packed], block: &[f32], f: usize, c: usize) -> Vec<f32> {
    let rows = block.len() / f;
    let lanes = interleave(block, f);
    let mut sums = vec![0f32; rows * c];
    let mut leaves = vec![0u32; rows.next_multiple_of(LANES)];
    for tree in trees {
        leaves_of(tree, &lanes, f, &mut leaves);
        for (sum, &leaf) in sums.chunks_exact_mut(c).zip(&leaves) {
            let row = (tree.nodes[leaf as usize][0] & !LEAF_NAN) as usize * c;
            for (s, p) in sum.iter_mut().zip(&tree.proba[row..row + c]) {
                *s += p;
            }
        }
    }
    sums
}

/// `block`'s rows of `f` values regrouped `LANES` rows at a time, feature by feature: value
/// `j` of row `k` of group `g` at `(g f + j) LANES + k`, the last group padded with zeros. A
/// group's value of feature `j` for lane `k` is then at offset `j LANES + k` from the group's
/// start, one address register for all its lanes.
fn interleave(block: &[f32], f: usize) -> Vec<f32> {
    let rows = block.len() / f;
    let mut lanes = vec![0f32; rows.next_multiple_of(LANES) * f];
    for (r, row) in block.chunks_exact(f).enumerate() {
        let (g, k) = (r / LANES, r % LANES);
        for (j, &v) in row.iter().enumerate() {
            lanes[(g * f + j) * LANES + k] = v;
        }
    }
    lanes
}

/// One step of every lane of a group (`x`, see [`interleave`]) through `nodes`; nonzero when
/// some lane moved. Unchecked: bounds checks cost a third of the walk's time.
///
/// # Safety
/// `nodes` is a tree from [`pack`] for `x.len() / LANES` features, and every `at` is one of
/// its nodes.
#[inline(always)]
unsafe fn step(nodes: &[[u32; 2]], x: &[f32], at: &mut [u32; LANES]) -> u32 {
    let mut moved = 0;
    for (k, i) in at.iter_mut().enumerate() {
        // SAFETY: `i` is a node; a packed split's children are nodes, a leaf points at itself,
        // and a feature's offset plus the lane lies inside the group.
        let [threshold, word] = unsafe { *nodes.get_unchecked(*i as usize) };
        let v = unsafe { *x.get_unchecked((word & OFFSET_MASK) as usize + k) };
        let next = (word >> OFFSET_BITS) + u32::from(v > f32::from_bits(threshold));
        moved |= next ^ *i;
        *i = next;
    }
    moved
}

/// The leaf each row of a block reaches in `tree`, from its interleaved values `lanes`: a
/// group steps until none of its lanes moves.
fn leaves_of(tree: &Packed, lanes: &[f32], f: usize, leaves: &mut [u32]) {
    assert_eq!(tree.features, f, "a tree packed for another width");
    for (out, x) in leaves
        .chunks_exact_mut(LANES)
        .zip(lanes.chunks_exact(f * LANES))
    {
        let mut at = [0u32; LANES];
        // SAFETY: the tree was packed for `f` features (asserted above), `x` holds a group's
        // `f` features and node 0 exists (a packed tree is never empty).
        while unsafe { step(&tree.nodes, x, &mut at) } != 0 {}
        out.copy_from_slice(&at);
    }
}
