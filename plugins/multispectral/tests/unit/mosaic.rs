//! Tests of `fusemap_multispectral::mosaic` (src/mosaic.rs).

use fusemap_multispectral::mosaic::*;

#[test]
fn the_nine_band_cell_matches_the_simulator() {
    let m = Mosaic::new(&(0..9).collect::<Vec<u32>>()).unwrap();
    assert_eq!(m, Mosaic::nine_band());
    for y in 0..9 {
        for x in 0..9 {
            assert_eq!(m.band_at(x, y), fusemap_sim::multispectral::band_at(y, x));
        }
    }
    assert!(Mosaic::new(&[0, 1, 2]).is_err());
    assert!(Mosaic::new(&[0, 0, 0, 2]).is_err());
}
