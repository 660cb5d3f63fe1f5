//! ADC words that went through an unsigned 16-bit type: the DCA1000 writes signed 16-bit
//! samples, but a capture read with `np.fromfile(..., dtype=np.uint16)` (as OpenRadar's
//! examples do) turns every negative sample `v` into `v + 65536`. Such a cube holds only whole
//! numbers in `0..=65535`, none negative and some above `32767`, which a zero-mean ADC signal
//! in two's complement never gives; undoing the wrap maps `u >= 32768` back to `u - 65536`.

use num_complex::Complex32;

/// True when every component is a whole number in `0..=65535` and some exceed `32767`.
pub fn looks_wrapped(data: &[Complex32]) -> bool {
    let whole = |v: f32| (0.0..=65_535.0).contains(&v) && v.fract() == 0.0;
    data.iter().all(|c| whole(c.re) && whole(c.im))
        && data.iter().any(|c| c.re > 32_767.0 || c.im > 32_767.0)
}

/// Undoes the wrap in place when [`looks_wrapped`]; returns the warning to give, if it did.
pub fn unwrap_if_wrapped(data: &mut [Complex32]) -> Option<String> {
    if !looks_wrapped(data) {
        return None;
    }
    let fix = |v: &mut f32| {
        if *v >= 32_768.0 {
            *v -= 65_536.0;
        }
    };
    for c in data.iter_mut() {
        fix(&mut c.re);
        fix(&mut c.im);
    }
    Some(
        "every sample is a whole number in 0..=65535 and none is negative: signed 16-bit ADC \
         words stored as unsigned; unwrapped (u >= 32768 -> u - 65536)"
            .into(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapped_words_are_restored_and_signed_ones_left() {
        let signed = [-3.0f32, 5.0, -32_768.0, 32_767.0, 0.0, -1.0];
        let mut data: Vec<Complex32> = signed
            .chunks(2)
            .map(|p| Complex32::new(p[0], p[1]))
            .collect();
        let original = data.clone();
        assert!(unwrap_if_wrapped(&mut data).is_none());
        let mut wrapped: Vec<Complex32> = data
            .iter()
            .map(|c| {
                let w = |v: f32| if v < 0.0 { v + 65_536.0 } else { v };
                Complex32::new(w(c.re), w(c.im))
            })
            .collect();
        assert!(
            unwrap_if_wrapped(&mut wrapped)
                .unwrap()
                .contains("unsigned")
        );
        assert_eq!(wrapped, original);
        // Scaled or fractional data is not touched, nor small non-negative counts.
        let mut scaled = vec![Complex32::new(40_000.5, 1.0)];
        assert!(unwrap_if_wrapped(&mut scaled).is_none());
        let mut small = vec![Complex32::new(3.0, 4.0)];
        assert!(unwrap_if_wrapped(&mut small).is_none());
    }
}
