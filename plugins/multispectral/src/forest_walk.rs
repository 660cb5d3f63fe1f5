//! The forest's prediction walk over blocks of rows. A tree is packed into 8-byte nodes
//! (`threshold`, then `left << 8 | feature`) compared on the rows' own f32 values, so the
//! thresholds of exact CART need no binning. A leaf points at itself with threshold `+inf`
//! (no value exceeds it), so the rows of a group step side by side without a test for leaves
//! and stop together once no row moves. Rows go through one tree after another in blocks, so
//! a tree's nodes stay in cache while the block walks it. Eight rows step side by side, so the
//! processor overlaps their loads. (An AVX2 build gathering the nodes and values ran 1.5-2
//! times slower than this loop on the Xeon it was measured on, where gathers are slow.)

use crate::forest::{LEAF, Node};

/// Rows walked through a tree together: their descents are independent, so the processor
/// overlaps the node loads where one row's walk is a chain of dependent loads.
pub(crate) const LANES: usize = 8;

/// A tree packed for the walk.
pub(crate) struct Packed {
    /// `[threshold bits, left << 8 | feature]` per node.
    pub(crate) nodes: Vec<[u32; 2]>,
    /// Each node's row of class probabilities, `classes` values (leaves only; splits 0).
    pub(crate) leaf_row: Vec<u32>,
    /// Class probabilities of the leaves, `classes` values a row.
    pub(crate) proba: Vec<f32>,
}

/// Nodes a packed tree may hold: `left` has 24 bits.
pub(crate) const MAX_PACKED_NODES: usize = 1 << 24;

/// Packs `tree` for `f` features and `c` classes with its leaves' distributions `proba` (empty:
/// each leaf votes for its class alone); `None` when it has more nodes than 24-bit indices
/// reach. Whatever the tree holds, every index and feature of the result lies inside it (a
/// split whose children are out of range or behind it, or whose feature is, becomes a leaf),
/// which the vector walk relies on.
pub(crate) fn pack(tree: &[Node], proba: &[f32], f: usize, c: usize) -> Option<Packed> {
    if tree.len() > MAX_PACKED_NODES || tree.is_empty() || f > 256 {
        return None;
    }
    let leaves = proba.len() / c.max(1);
    let mut packed = Packed {
        nodes: Vec::with_capacity(tree.len()),
        leaf_row: vec![0; tree.len()],
        proba: Vec::new(),
    };
    for (i, n) in tree.iter().enumerate() {
        let l = n.left as usize;
        let split = n.feature != LEAF && (n.feature as usize) < f && l > i && l + 1 < tree.len();
        if split {
            packed.nodes.push([
                n.threshold.to_bits(),
                ((l as u32) << 8) | u32::from(n.feature),
            ]);
            continue;
        }
        packed
            .nodes
            .push([f32::INFINITY.to_bits(), (i as u32) << 8]);
        packed.leaf_row[i] = (packed.proba.len() / c.max(1)) as u32;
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
pub(crate) fn proba_sums(trees: &[Packed], block: &[f32], f: usize, c: usize) -> Vec<f32> {
    let rows = block.len() / f;
    let mut sums = vec![0f32; rows * c];
    let mut leaves = vec![0u32; rows.next_multiple_of(LANES)];
    for tree in trees {
        leaves_of(tree, block, f, &mut leaves);
        for (sum, &leaf) in sums.chunks_exact_mut(c).zip(&leaves) {
            let row = tree.leaf_row[leaf as usize] as usize * c;
            for (s, p) in sum.iter_mut().zip(&tree.proba[row..row + c]) {
                *s += p;
            }
        }
    }
    sums
}

/// The leaf each row of `block` reaches in `tree`, `LANES` rows at a time; the last group is
/// padded with copies of the block's first row.
fn leaves_of(tree: &Packed, block: &[f32], f: usize, leaves: &mut [u32]) {
    let rows = block.len() / f;
    for (g, out) in leaves.chunks_exact_mut(LANES).enumerate() {
        let row = |k: usize| {
            let r = g * LANES + k;
            if r < rows { r } else { 0 }
        };
        let mut at = [0usize; LANES];
        loop {
            let mut moved = false;
            for (k, i) in at.iter_mut().enumerate() {
                let [threshold, packed] = tree.nodes[*i];
                let x = block[row(k) * f + (packed & 0xFF) as usize];
                let next = (packed >> 8) as usize + usize::from(x > f32::from_bits(threshold));
                moved |= next != *i;
                *i = next;
            }
            if !moved {
                break;
            }
        }
        for (o, i) in out.iter_mut().zip(at) {
            *o = i as u32;
        }
    }
}
