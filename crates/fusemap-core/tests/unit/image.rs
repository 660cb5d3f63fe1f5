//! Tests of `fusemap_core::image` (src/image.rs).

use fusemap_core::image::*;

#[test]
fn grey_is_the_channel_mean_in_8_bits() {
    let rgb = Image::new(2, 1, 3, PixelData::U8(vec![30, 60, 90, 255, 255, 0])).unwrap();
    assert_eq!(rgb.grey8(), vec![60, 170]);
    let deep = Image::new(1, 1, 1, PixelData::U16(vec![0x8000])).unwrap();
    assert_eq!(deep.grey8(), vec![0x80]);
    let float = Image::new(2, 1, 1, PixelData::F32(vec![0.5, 2.0])).unwrap();
    assert_eq!(float.grey8(), vec![127, 255]);
}

#[test]
fn shapes_are_checked() {
    assert!(Image::new(2, 2, 3, PixelData::U8(vec![0; 11])).is_err());
    let img = Image::new(2, 1, 1, PixelData::U16(vec![5, 7])).unwrap();
    assert_eq!(img.get(1, 0, 0), Some(7.0));
    assert_eq!(img.get(2, 0, 0), None);
    let s = SpectralImage::new(1, 2, vec![633.0, 653.0], vec![0.1, 0.2, 0.3, 0.4]).unwrap();
    assert_eq!(s.spectrum(0, 1), Some(&[0.3f32, 0.4][..]));
    assert!(SpectralImage::new(1, 1, vec![], vec![]).is_err());
}
