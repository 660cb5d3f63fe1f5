//! The forest's prediction walk in x86 vector instructions. Rows descend a [`Compact`] tree
//! side by side, one row a 32-bit lane, each step fetching the lanes' current nodes, then the
//! bin code each node compares, then stepping to the left or right child. Two builds:
//!
//! - AVX-512 with VBMI, for up to 16 features: sixteen rows a register. A row's codes sit in a
//!   16-byte slot, so eight rows fill two registers and a byte permute (`vpermi2b`) fetches
//!   each lane's code without touching memory; the tree's first 32 nodes (its top five levels
//!   in breadth-first order) sit in two registers and a dword permute fetches them, so only
//!   the deeper steps gather nodes from memory.
//! - AVX2: eight rows a register, nodes and codes both gathered.
//!
//! Several registers of rows walk together, which hides the gathers' latency.

use crate::forest::Compact;
use std::arch::x86_64::*;

/// The votes of `rows` rows for every class, `[row][class]`, added over `trees`. `slots`
/// holds each row's bin codes in a 16-byte slot (features past the row's own are zeros), and
/// at least `rows` rounded up to 64 slots.
///
/// # Safety
/// The CPU must have AVX-512F, AVX-512BW and AVX-512VBMI; every tree's node indices and
/// features must lie inside it (as [`Compact`] guarantees) with at least 32 nodes.
#[target_feature(enable = "avx512f,avx512bw,avx512vbmi")]
pub(crate) unsafe fn votes_vbmi(
    trees: &[Compact],
    slots: &[u8],
    rows: usize,
    c: usize,
) -> Vec<u32> {
    const LANES: usize = 16;
    const CHAINS: usize = 4;
    /// Steps served from the two registers holding the top 32 nodes.
    const TOP: usize = 5;
    debug_assert!(slots.len() >= rows.div_ceil(LANES * CHAINS) * LANES * CHAINS * 16);
    let mut votes = vec![0u32; rows * c];
    let byte = _mm512_set1_epi32(0xFF);
    let one = _mm512_set1_epi32(1);
    // Lane l reads slot l mod 8 of its pair of registers.
    let slot = _mm512_setr_epi32(
        0, 16, 32, 48, 64, 80, 96, 112, 0, 16, 32, 48, 64, 80, 96, 112,
    );
    let mut leaf = [0u32; LANES * CHAINS];
    for tree in trees {
        let nodes = tree.nodes.as_ptr() as *const i32;
        // SAFETY: a compact tree has at least 32 nodes.
        let top = unsafe {
            [
                _mm512_loadu_si512(nodes.cast()),
                _mm512_loadu_si512(nodes.add(16).cast()),
            ]
        };
        for start in (0..rows).step_by(LANES * CHAINS) {
            let mut at = [_mm512_setzero_si512(); CHAINS];
            let mut codes = [[_mm512_setzero_si512(); 4]; CHAINS];
            for (k, regs) in codes.iter_mut().enumerate() {
                for (q, r) in regs.iter_mut().enumerate() {
                    let from = &slots[(start + k * LANES) * 16 + q * 64..][..64];
                    // SAFETY: `from` holds 64 bytes.
                    *r = unsafe { _mm512_loadu_si512(from.as_ptr().cast()) };
                }
            }
            for step in 0..tree.depth {
                for (at, codes) in at.iter_mut().zip(&codes) {
                    let packed = if step < TOP {
                        // Breadth-first, a node `step` levels down is among the first 32.
                        _mm512_permutex2var_epi32(top[0], *at, top[1])
                    } else {
                        // SAFETY: node indices lie inside the tree.
                        unsafe { _mm512_i32gather_epi32::<4>(*at, nodes) }
                    };
                    let index = _mm512_add_epi32(slot, _mm512_and_si512(packed, byte));
                    let low = _mm512_permutex2var_epi8(codes[0], index, codes[1]);
                    let high = _mm512_permutex2var_epi8(codes[2], index, codes[3]);
                    let code = _mm512_and_si512(_mm512_mask_blend_epi32(0xFF00, low, high), byte);
                    let bin = _mm512_and_si512(_mm512_srli_epi32::<8>(packed), byte);
                    let right = _mm512_cmpgt_epi32_mask(code, bin);
                    let left = _mm512_srli_epi32::<16>(packed);
                    *at = _mm512_mask_add_epi32(left, right, left, one);
                }
            }
            for (k, a) in at.iter().enumerate() {
                // SAFETY: `leaf` holds CHAINS registers.
                unsafe { _mm512_storeu_si512(leaf[k * LANES..].as_mut_ptr().cast(), *a) };
            }
            count(&mut votes[start * c..], &leaf, tree, rows - start, c);
        }
    }
    votes
}

/// [`votes_vbmi`] for AVX2 and any number of features: `codes` holds `rows` rows of `f` bin
/// codes and then three bytes of padding (a 4-byte gather at the last code stays inside).
///
/// # Safety
/// The CPU must have AVX2; node indices and features must lie inside the tree.
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn votes_avx2(
    trees: &[Compact],
    codes: &[u8],
    rows: usize,
    f: usize,
    c: usize,
) -> Vec<u32> {
    const LANES: usize = 8;
    const CHAINS: usize = 16;
    debug_assert!(codes.len() >= rows * f + 3);
    let mut votes = vec![0u32; rows * c];
    let base = codes.as_ptr() as *const i32;
    let byte = _mm256_set1_epi32(0xFF);
    let stride = _mm256_mullo_epi32(
        _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
        _mm256_set1_epi32(f as i32),
    );
    let last = _mm256_set1_epi32(((rows - 1) * f) as i32);
    let mut leaf = [0u32; LANES * CHAINS];
    for tree in trees {
        let nodes = tree.nodes.as_ptr() as *const i32;
        for start in (0..rows).step_by(LANES * CHAINS) {
            let mut at = [_mm256_setzero_si256(); CHAINS];
            let mut row = [_mm256_setzero_si256(); CHAINS];
            for (k, r) in row.iter_mut().enumerate() {
                // Lanes past the last row repeat it; their votes are not counted.
                let first = _mm256_set1_epi32(((start + k * LANES).min(rows - 1) * f) as i32);
                *r = _mm256_min_epi32(_mm256_add_epi32(first, stride), last);
            }
            for _ in 0..tree.depth {
                for (at, row) in at.iter_mut().zip(&row) {
                    // SAFETY: node indices lie inside the tree; a code's 4-byte read ends
                    // inside the padding.
                    let (packed, word) = unsafe {
                        let packed = _mm256_i32gather_epi32::<4>(nodes, *at);
                        let feature = _mm256_and_si256(packed, byte);
                        (
                            packed,
                            _mm256_i32gather_epi32::<1>(base, _mm256_add_epi32(*row, feature)),
                        )
                    };
                    let code = _mm256_and_si256(word, byte);
                    let bin = _mm256_and_si256(_mm256_srli_epi32::<8>(packed), byte);
                    // All ones (-1) where the row goes right.
                    let right = _mm256_cmpgt_epi32(code, bin);
                    *at = _mm256_sub_epi32(_mm256_srli_epi32::<16>(packed), right);
                }
            }
            for (k, a) in at.iter().enumerate() {
                // SAFETY: `leaf` holds CHAINS registers.
                unsafe { _mm256_storeu_si256(leaf[k * LANES..].as_mut_ptr().cast(), *a) };
            }
            count(&mut votes[start * c..], &leaf, tree, rows - start, c);
        }
    }
    votes
}

/// Adds the classes of the leaves the first `rows` of `leaf` reached to their votes.
fn count(votes: &mut [u32], leaf: &[u32], tree: &Compact, rows: usize, c: usize) {
    for (v, &i) in votes.chunks_exact_mut(c).zip(leaf.iter().take(rows)) {
        v[tree.class[i as usize] as usize] += 1;
    }
}
