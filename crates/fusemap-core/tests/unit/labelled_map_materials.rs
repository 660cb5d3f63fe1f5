//! Tests of `fusemap_core::labelled_map::materials` (src/labelled_map/materials.rs).

use fusemap_core::labelled_map::*;

#[test]
fn ids_and_names_are_unique_and_unknown_is_built_in() {
    let mut t = MaterialTable::default();
    t.add(3, "wood", [120, 80, 40]).unwrap();
    t.add(1, "metal", [200, 200, 210]).unwrap();
    assert!(t.add(3, "glass", [0; 3]).is_err());
    assert!(t.add(4, "wood", [0; 3]).is_err());
    assert!(t.add(0, "void", [0; 3]).is_err());
    let ids: Vec<u16> = t.iter().map(|m| m.id).collect();
    assert_eq!(ids, [0, 1, 3]);
    assert_eq!(t.by_name("wood").unwrap().id, 3);
    assert_eq!(t.colour(1), [200, 200, 210]);
}
