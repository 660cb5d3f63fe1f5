//! Tests of `fusemap_core::regular_file` (src/regular_file.rs).

use fusemap_core::regular_file::*;

#[test]
fn offsets_become_lines_and_columns() {
    assert_eq!(line_column(b"ab\ncd\nef", 0), (1, 1));
    assert_eq!(line_column(b"ab\ncd\nef", 4), (2, 2));
    assert_eq!(line_column(b"ab\ncd\nef", 6), (3, 1));
    assert_eq!(utf8(b"ok".to_vec()).unwrap(), "ok");
    let e = utf8(b"a,b\n1,\xff".to_vec()).unwrap_err();
    assert_eq!(e, "at byte 6: line 2, column 3: not UTF-8 text");
}
