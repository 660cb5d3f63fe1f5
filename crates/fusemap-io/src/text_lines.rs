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

/// The byte offset and value of the first control character in `text` other than tab, CR
/// and LF: PLY and PCD headers are printable text, and a NUL or escape inside a property name
/// is damage, not a name.
pub fn control_character(text: &str) -> Option<(usize, char)> {
    text.char_indices()
        .find(|(_, c)| c.is_control() && !matches!(c, '\t' | '\r' | '\n'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_found_where_they_are() {
        assert_eq!(control_character("ply\nformat a\tb\r\n"), None);
        assert_eq!(control_character("x\ny\u{0}z"), Some((3, '\u{0}')));
    }

    #[test]
    fn lines_carry_their_offsets() {
        let v: Vec<_> = numbered_lines("ab\n\ncde\n").collect();
        assert_eq!(v, [(0, 0, "ab"), (1, 3, ""), (2, 4, "cde"), (3, 8, "")]);
    }
}
