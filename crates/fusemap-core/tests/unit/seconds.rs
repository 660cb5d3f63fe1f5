//! Tests of `fusemap_core::seconds` (src/seconds.rs).

use fusemap_core::seconds::*;

#[test]
fn any_length_rounds_at_the_nanosecond() {
    assert_eq!(seconds_to_ns("0.14948899999999998"), Some(149_489_000));
    assert_eq!(
        seconds_to_ns("1700000000.123456789"),
        Some(1_700_000_000_123_456_789)
    );
    assert_eq!(seconds_to_ns("2.9999999996"), Some(3_000_000_000));
    assert_eq!(seconds_to_ns("12"), Some(12_000_000_000));
    assert_eq!(seconds_to_ns(".5"), Some(500_000_000));
    for bad in ["", ".", "-1.0", "1e3", "1.2.3", "x"] {
        assert_eq!(seconds_to_ns(bad), None, "{bad}");
    }
}
