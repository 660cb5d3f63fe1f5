//! A 3 x 5 pixel font for the digits and signs of picture axes.

/// Rows (top first) of a glyph, three bits each, most significant bit leftmost.
fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '-' => [0, 0, 7, 0, 0],
        '.' => [0, 0, 0, 0, 2],
        'm' => [0, 0, 7, 7, 5],
        'd' => [1, 1, 7, 5, 7],
        'B' => [6, 5, 6, 5, 6],
        'x' => [0, 5, 2, 5, 0],
        'y' => [5, 5, 7, 1, 7],
        'z' => [0, 7, 2, 4, 7],
        _ => [0; 5],
    }
}

/// Draws `text` into an RGB8 buffer of width `w` with its top-left at `(x, y)`, each font pixel
/// `scale` pixels wide.
pub fn draw(
    rgb: &mut [u8],
    w: usize,
    x: usize,
    y: usize,
    text: &str,
    scale: usize,
    colour: [u8; 3],
) {
    let h = rgb.len() / (3 * w);
    for (n, c) in text.chars().enumerate() {
        for (row, bits) in glyph(c).iter().enumerate() {
            for col in 0..3 {
                if bits >> (2 - col) & 1 == 0 {
                    continue;
                }
                for dy in 0..scale {
                    for dx in 0..scale {
                        let (px, py) = (x + (n * 4 + col) * scale + dx, y + row * scale + dy);
                        if px < w && py < h {
                            rgb[(py * w + px) * 3..(py * w + px) * 3 + 3].copy_from_slice(&colour);
                        }
                    }
                }
            }
        }
    }
}

/// Pixel width of `text` at `scale`.
pub fn width(text: &str, scale: usize) -> usize {
    text.chars().count() * 4 * scale
}
