//! Lines of a text file with their numbers and byte offsets, for readers whose errors name
//! where a bad line is.

/// `(index, byte offset, line)` for each line of `text` (the index counts from 0; `\n` line
/// ends, a trailing `\r` stays in the line).
pub fn numbered_lines(text: &str) -> impl Iterator<Item = (usize, u64, &str)> {
    text.split('\n')
        .scan(0u64, |offset, line| {
            let at = *offset;
            *offset += line.len() as u64 + 1;
            Some((at, line))
        })
        .enumerate()
        .map(|(n, (at, line))| (n, at, line))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_carry_their_offsets() {
        let v: Vec<_> = numbered_lines("ab\n\ncde\n").collect();
        assert_eq!(v, [(0, 0, "ab"), (1, 3, ""), (2, 4, "cde"), (3, 8, "")]);
    }
}
