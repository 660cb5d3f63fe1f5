//! Tests of `fusemap_sim::spectra` (src/spectra.rs).

use fusemap_sim::spectra::*;

#[test]
fn the_bundled_library_has_every_class() {
    let lib = SpectralLibrary::bundled();
    let classes: Vec<&str> = lib.classes().collect();
    assert_eq!(
        classes,
        [
            "ceramic_tile",
            "concrete",
            "glass",
            "metal",
            "paint",
            "wood"
        ]
    );
    assert_eq!(lib.samples("concrete").unwrap().len(), 91);
    // First wood row: r600 = 0.16653, r610 = 0.17254 -> 0.169535 at 605 nm.
    assert!((lib.samples("wood").unwrap()[0].at(605.0) - 0.169_535).abs() < 1e-12);
}

#[test]
fn fresnel_glass_and_band_integrals() {
    let g = glass(&Spectrum::flat(0.0));
    assert!((g.at(700.0) - 0.042_6).abs() < 1e-4);
    // A flat spectrum's band reflectance is that value, whatever the illuminant.
    let r = band_reflectance(
        &Spectrum::flat(0.3),
        |nm| blackbody(nm, 3000.0),
        690.0,
        15.0,
    );
    assert!((r - 0.3).abs() < 1e-12);
    // Half maximum at +-FWHM/2.
    assert!((band_response(707.5, 700.0, 15.0) - 0.5).abs() < 1e-12);
    // Wien: a 3000 K body is brighter at 820 nm than at 600 nm (peak near 966 nm).
    assert!(blackbody(820.0, 3000.0) > blackbody(600.0, 3000.0));
}
