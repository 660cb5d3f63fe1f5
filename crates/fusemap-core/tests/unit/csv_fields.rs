//! Tests of `fusemap_core::csv_fields` (src/csv_fields.rs).

use fusemap_core::csv_fields::csv_fields;

#[test]
fn plain_lines_split_on_commas_and_are_trimmed() {
    assert_eq!(csv_fields("x, y ,z"), ["x", "y", "z"]);
    assert_eq!(csv_fields("1,,3"), ["1", "", "3"]);
    assert_eq!(csv_fields(""), [""]);
}

#[test]
fn quoted_fields_keep_their_commas_and_unescape_quotes() {
    assert_eq!(csv_fields(r#""x","y","z""#), ["x", "y", "z"]);
    assert_eq!(
        csv_fields(r#"7,"oak, oiled","a ""b"" c",9"#),
        ["7", "oak, oiled", r#"a "b" c"#, "9"]
    );
    assert_eq!(csv_fields(r#""","""#), ["", ""]);
    assert_eq!(csv_fields(r#""é, ü",2"#), ["é, ü", "2"]);
}
