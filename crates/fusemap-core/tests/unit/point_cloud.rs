//! Tests of `fusemap_core::point_cloud` (src/point_cloud.rs).

use fusemap_core::point_cloud::*;

#[test]
fn columns_must_match_the_point_count_and_have_unique_names() {
    let cloud = PointCloud::new(vec![[0.0; 3]; 3], "lidar", 0);
    let cloud = cloud
        .with_column("intensity", AttributeColumn::F32(vec![1.0, 2.0, 3.0]))
        .unwrap();
    assert_eq!(cloud.column("intensity").unwrap().get_f64(2), Some(3.0));
    let mut c = cloud.clone();
    assert!(c.add_column("ring", AttributeColumn::U16(vec![1])).is_err());
    assert!(
        c.add_column("intensity", AttributeColumn::F32(vec![0.0; 3]))
            .is_err()
    );
    assert!(
        c.add_column("x", AttributeColumn::F32(vec![0.0; 3]))
            .is_err()
    );
    assert_eq!(c.take_column("intensity").map(|c| c.len()), Some(3));
    assert!(c.columns().is_empty());
}
