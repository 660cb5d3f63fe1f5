//! Tests of `fusemap_core::labelled_map::radar_returns` (src/labelled_map/radar_returns.rs).

use fusemap_core::labelled_map::*;

#[test]
fn bad_names_lengths_and_values_are_refused() {
    let ok = RadarReturns {
        name: "scan_000".into(),
        stamp_ns: 1,
        positions: vec![[1.0, 2.0, 3.0]],
        power_db: vec![-3.0],
    };
    assert!(ok.validate("t").is_ok());
    let named = |name: &str| RadarReturns {
        name: name.into(),
        ..ok.clone()
    };
    assert!(named("").validate("t").is_err());
    assert!(named("a/b").validate("t").is_err());
    let short = RadarReturns {
        power_db: vec![],
        ..ok.clone()
    };
    assert!(
        short
            .validate("t")
            .unwrap_err()
            .to_string()
            .contains("1 positions but 0")
    );
    let nan = RadarReturns {
        power_db: vec![f32::NAN],
        ..ok.clone()
    };
    assert!(nan.validate("t").is_err());
    let inf = RadarReturns {
        positions: vec![[f32::INFINITY, 0.0, 0.0]],
        ..ok
    };
    assert!(inf.validate("t").is_err());
}
