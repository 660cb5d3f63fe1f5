//! Tests of `fusemap_radar_imager::params` (src/params.rs).

use fusemap_radar_imager::params::*;
use fusemap_radar_imager::window::Window;

#[test]
fn values_are_read_and_wrong_types_named() {
    let t: toml::Table = "on = true\nx = 3\ny = 2.5\nbad = \"yes\"".parse().unwrap();
    assert_eq!(flag(&t, "on").unwrap(), Some(true));
    assert_eq!(flag(&t, "missing").unwrap(), None);
    assert!(flag(&t, "bad").unwrap_err().to_string().contains("bad"));
    assert_eq!(number(&t, "x").unwrap().unwrap(), 3.0);
    assert_eq!(number(&t, "y").unwrap().unwrap(), 2.5);
    assert!(number(&t, "missing").is_none());
    assert!(number(&t, "bad").unwrap().is_err());
    let t: toml::Table = "w = \"taylor\"\nbad = \"kaiser\"".parse().unwrap();
    assert_eq!(window(&t, "w").unwrap(), Some(Window::Taylor));
    assert_eq!(window(&t, "missing").unwrap(), None);
    assert!(window(&t, "bad").unwrap_err().to_string().contains("bad"));
}
