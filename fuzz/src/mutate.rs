//! Mutations of a seed file, as a careless user, a broken disk or an attacker make them: bit
//! flips, inserted and deleted runs, truncation, a number or word replaced by a troublesome
//! token (`nan`, `1e400`, `-0`, `4294967295`...), a 32-bit field overwritten with a troublesome
//! count, a run duplicated, or the whole file replaced by noise. Positions are taken modulo the
//! file's length, so any `usize` names a place.

/// One mutation.
#[derive(Debug, Clone)]
pub enum Op {
    Flip { at: usize, bit: u8 },
    Insert { at: usize, bytes: Vec<u8> },
    Delete { at: usize, len: usize },
    Truncate { keep: usize },
    Token { at: usize, token: usize },
    Word32 { at: usize, value: usize },
    Duplicate { at: usize, len: usize },
    Noise { bytes: Vec<u8> },
}

/// Tokens that break parsers: non-finite and out-of-range numbers, signed zero, denormals,
/// counts at integer limits, empty and non-ASCII text.
pub const TOKENS: &[&str] = &[
    "nan",
    "-nan",
    "inf",
    "-inf",
    "1e308",
    "1e400",
    "-0",
    "0",
    "1e-320",
    "-1",
    "4294967295",
    "18446744073709551616",
    "999999999999",
    "",
    "\u{0}",
    "\u{e9}",
    "0x10",
    "1,5",
];

/// 32-bit values that break length and count fields.
pub const WORDS: &[u32] = &[0, 1, 3, 16, 0xFFFF, 0x7FFF_FFFF, 0x8000_0000, 0xFFFF_FFFF];

impl Op {
    /// Whether the mutation only moves bytes (inserts, deletes, truncates, duplicates) rather
    /// than editing values in place: a file changed by such mutations alone, to another length,
    /// is corrupt for a format that records its sizes.
    pub fn moves_bytes(&self) -> bool {
        matches!(
            self,
            Op::Insert { .. } | Op::Delete { .. } | Op::Truncate { .. } | Op::Duplicate { .. }
        )
    }

    /// Applies the mutation to `data`.
    pub fn apply(&self, data: &mut Vec<u8>) {
        let len = data.len();
        let at = |a: usize| a % (len + 1);
        match self {
            Op::Flip { at: a, bit } if len > 0 => data[a % len] ^= 1 << (bit % 8),
            Op::Flip { .. } => {}
            Op::Insert { at: a, bytes } => {
                let p = at(*a);
                data.splice(p..p, bytes.iter().copied());
            }
            Op::Delete { at: a, len: n } => {
                let p = at(*a);
                data.drain(p..(p + n).min(len));
            }
            Op::Truncate { keep } => data.truncate(at(*keep)),
            Op::Token { at: a, token } => {
                let (start, end) = word_around(data, at(*a));
                let t = TOKENS[token % TOKENS.len()].as_bytes();
                data.splice(start..end, t.iter().copied());
            }
            Op::Word32 { at: a, value } => {
                let v = WORDS[value % WORDS.len()].to_le_bytes();
                let p = at(*a).min(len.saturating_sub(4));
                for (i, b) in v.iter().enumerate().take(len - p) {
                    data[p + i] = *b;
                }
            }
            Op::Duplicate { at: a, len: n } if len > 0 => {
                let p = a % len;
                let run: Vec<u8> = data[p..(p + n).min(len)].to_vec();
                data.splice(p..p, run);
            }
            Op::Duplicate { .. } => {}
            Op::Noise { bytes } => *data = bytes.clone(),
        }
    }
}

/// The run of number or word characters around `at` (empty at a separator).
fn word_around(data: &[u8], at: usize) -> (usize, usize) {
    let part = |b: &u8| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'+' | b'-' | b'_');
    let mut start = at.min(data.len());
    while start > 0 && part(&data[start - 1]) {
        start -= 1;
    }
    let mut end = at.min(data.len());
    while end < data.len() && part(&data[end]) {
        end += 1;
    }
    (start, end)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_token_replaces_the_whole_number_under_it() {
        let mut d = b"x 12.5e3 y".to_vec();
        Op::Token { at: 4, token: 0 }.apply(&mut d);
        assert_eq!(d, b"x nan y");
        let mut d = b"abcdef".to_vec();
        Op::Word32 { at: 100, value: 7 }.apply(&mut d);
        assert_eq!(d, b"ab\xff\xff\xff\xff");
    }
}
