//! Tests of `fusemap_multispectral::report` (src/report.rs).

use fusemap_multispectral::report::*;

#[test]
fn precision_and_recall_follow_the_matrix() {
    let mut c = Confusion::new(vec!["a".into(), "b".into()]);
    for _ in 0..8 {
        c.add(0, 0);
    }
    c.add(0, 1);
    c.add(0, 1);
    for _ in 0..5 {
        c.add(1, 1);
    }
    let s = c.scores();
    assert!((s[0].recall - 0.8).abs() < 1e-12 && (s[0].precision - 1.0).abs() < 1e-12);
    assert!((s[1].precision - 5.0 / 7.0).abs() < 1e-12 && (s[1].recall - 1.0).abs() < 1e-12);
    assert!((c.accuracy() - 13.0 / 15.0).abs() < 1e-12);
    assert_eq!(c.picture().unwrap().width(), 48);
}
