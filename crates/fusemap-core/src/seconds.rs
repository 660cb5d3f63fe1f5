//! Decimal seconds as text to integer nanoseconds, digit by digit so that nothing is lost to
//! floating point (an f64 holds about seven decimals of a Unix time in seconds): the whole
//! seconds, and the fraction rounded half up at the nanosecond, whatever its length
//! (`0.14948899999999998` -> 149,489,000 ns).

/// `text` (`123.456...`, no sign, no exponent) in nanoseconds; `None` when it is not such a
/// number or does not fit.
pub fn seconds_to_ns(text: &str) -> Option<u64> {
    let (whole, frac) = text.split_once('.').unwrap_or((text, ""));
    if whole.is_empty() && frac.is_empty() {
        return None;
    }
    if !whole.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let whole: u64 = if whole.is_empty() {
        0
    } else {
        whole.parse().ok()?
    };
    whole
        .checked_mul(1_000_000_000)?
        .checked_add(fraction_ns(frac)?)
}

/// The digits after a decimal point as nanoseconds, rounded half up at the ninth digit
/// (so up to 1,000,000,000 when the fraction rounds to a whole second).
pub fn fraction_ns(frac: &str) -> Option<u64> {
    if !frac.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let digits = frac.as_bytes();
    let mut ns: u64 = 0;
    for i in 0..9 {
        ns = ns * 10 + digits.get(i).map_or(0, |d| u64::from(d - b'0'));
    }
    if digits.get(9).is_some_and(|d| *d >= b'5') {
        ns += 1;
    }
    Some(ns)
}
