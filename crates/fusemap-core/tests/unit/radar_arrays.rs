//! Tests of `fusemap_core::radar_arrays` (src/radar_arrays.rs).

use fusemap_core::radar::{ArrayGeometry, SPEED_OF_LIGHT};
use fusemap_core::radar_arrays::*;

/// Virtual positions TX + RX in half wavelengths (the TI convention), as integer pairs.
fn virtual_half_wavelengths(g: &ArrayGeometry, design_hz: f64) -> Vec<(i64, i64)> {
    let d = SPEED_OF_LIGHT / (2.0 * design_hz);
    g.tx.iter()
        .flat_map(|t| {
            g.rx.iter().map(move |r| {
                (
                    ((-(t.y + r.y)) / d).round() as i64,
                    ((t.z + r.z) / d).round() as i64,
                )
            })
        })
        .collect()
}

#[test]
fn the_cascade_has_86_azimuth_positions_and_134_unique_channels() {
    let v = virtual_half_wavelengths(&mmwcas(), MMWCAS_DESIGN_HZ);
    assert_eq!(v.len(), 192);
    let row0: std::collections::BTreeSet<i64> =
        v.iter().filter(|p| p.1 == 0).map(|p| p.0).collect();
    assert_eq!(row0, (0..=85).collect());
    let unique: std::collections::BTreeSet<(i64, i64)> = v.into_iter().collect();
    assert_eq!(unique.len(), 134);
}

#[test]
fn the_iwr6843_virtual_array_matches_ti_geometry() {
    let v = virtual_half_wavelengths(&iwr6843isk(), IWR6843_DESIGN_HZ);
    let az: Vec<i64> = v.iter().map(|p| p.0).collect();
    let el: Vec<i64> = v.iter().map(|p| p.1).collect();
    assert_eq!(az, [0, -1, -2, -3, -2, -3, -4, -5, -4, -5, -6, -7]);
    assert_eq!(el, [-1, -1, -1, -1, 0, 0, 0, 0, -1, -1, -1, -1]);
    assert_eq!(iwr6843isk_azimuth().tx.len(), 2);
    // The IWR1443BOOST has the same virtual array in half wavelengths at 77 GHz.
    assert_eq!(
        virtual_half_wavelengths(&iwr1443boost(), EVM_77_DESIGN_HZ),
        v
    );
    let v = virtual_half_wavelengths(&iwr1642boost(), EVM_77_DESIGN_HZ);
    assert_eq!(
        v.iter().map(|p| p.0).collect::<Vec<_>>(),
        [0, -1, -2, -3, -4, -5, -6, -7]
    );
    assert!(NAMES.iter().all(|n| named(n).is_some()));
}
