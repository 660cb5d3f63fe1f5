//! Tests of `fusemap_multispectral::training` (src/training.rs).

use fusemap_core::image::SpectralImage;
use fusemap_multispectral::training::*;

fn cube(w: usize, h: usize) -> SpectralImage {
    let data = (0..w * h * 2).map(|i| (i / 2) as f32).collect();
    SpectralImage::new(w, h, vec![600.0, 700.0], data).unwrap()
}

#[test]
fn polygons_take_the_pixels_whose_centres_they_hold() {
    let c = cube(10, 8);
    let square = vec![[2.0, 1.0], [5.0, 1.0], [5.0, 3.0], [2.0, 3.0]];
    let tri = vec![[0.0, 8.0], [4.0, 8.0], [0.0, 4.0]];
    let s = from_polygons(&c, &[("a".into(), square), ("b".into(), tri)]).unwrap();
    // The square covers pixels x 2..5, y 1..3: 6; the triangle's hypotenuse passes through
    // pixel corners, leaving 0+1+2+3 = 6 pixel centres strictly inside.
    assert_eq!(s.labels.iter().filter(|l| *l == "a").count(), 6);
    assert_eq!(s.labels.iter().filter(|l| *l == "b").count(), 6);
    assert_eq!(s.spectrum(0), &[12.0, 12.0]);
    let out = vec![[2.0, 1.0], [15.0, 1.0], [5.0, 3.0]];
    let e = from_polygons(&c, &[("a".into(), out)])
        .unwrap_err()
        .to_string();
    assert!(e.contains("outside the 10 x 8 image"), "{e}");
}

#[test]
fn a_mask_gives_at_most_so_many_pixels_per_class() {
    let c = cube(10, 8);
    let mask: Vec<u16> = (0..80)
        .map(|i| {
            if i < 60 {
                1
            } else if i < 70 {
                2
            } else {
                0
            }
        })
        .collect();
    let names = |id: u16| match id {
        1 => Some("cement".to_owned()),
        2 => Some("wood".to_owned()),
        _ => None,
    };
    let s = from_mask(&c, &mask, &names, 20).unwrap();
    assert_eq!(s.labels.iter().filter(|l| *l == "cement").count(), 20);
    assert_eq!(s.labels.iter().filter(|l| *l == "wood").count(), 10);
    assert!(from_mask(&c, &mask[..10], &names, 20).is_err());
}

#[test]
fn balancing_splitting_and_csv() {
    let text = "class,b1,b2\nwood,0.1,0.2\nwood,0.1,0.3\nwood,0.2,0.2\nmetal,0.5,0.5\n";
    let s = from_csv(text, "spectra.csv").unwrap();
    assert_eq!((s.len(), s.bands), (4, 2));
    let b = s.balanced(1);
    assert_eq!(b.labels.iter().filter(|l| *l == "wood").count(), 1);
    let (tr, te) = s.split(0.34, 1);
    assert_eq!((tr.len(), te.len()), (3, 1));
    let e = from_csv("class,b1\nwood,x\n", "s.csv")
        .unwrap_err()
        .to_string();
    assert!(e.contains("s.csv") && e.contains("row 1"), "{e}");
    assert!(from_csv("class,b1\nwood,0.1,0.2\n", "s.csv").is_err());
}
