//! One line of a CSV file split into its fields as RFC 4180 reads them: a field in double
//! quotes may hold commas, and `""` inside it is one quote (what pandas, spreadsheets and most
//! loggers write for headers such as `"x","y","z"`). Fields are trimmed. A line without quotes
//! is split where it has commas, borrowing from it; a line with quotes goes through the
//! `csv-core` state machine.

use std::borrow::Cow;

/// The fields of `line` (one record, without its line break).
pub fn csv_fields(line: &str) -> Vec<Cow<'_, str>> {
    if !line.contains('"') {
        return line.split(',').map(|f| Cow::Borrowed(f.trim())).collect();
    }
    let mut reader = csv_core::Reader::new();
    // Unquoting never lengthens a field, so one buffer of the line's length holds any of them.
    let mut field = vec![0u8; line.len() + 1];
    let mut input = line.as_bytes();
    let mut fields = Vec::new();
    // The bytes of the current field written so far (a call may end inside a field).
    let mut len = 0;
    loop {
        let (result, read, written) = reader.read_field(input, &mut field[len..]);
        input = &input[read..];
        len += written;
        match result {
            csv_core::ReadFieldResult::Field { record_end } => {
                // The bytes come from a `str` with only ASCII quotes removed: still UTF-8.
                let text = String::from_utf8_lossy(&field[..len]);
                fields.push(Cow::Owned(text.trim().to_owned()));
                len = 0;
                if record_end {
                    break;
                }
            }
            // The line is used up: an empty input ends the last field.
            csv_core::ReadFieldResult::InputEmpty => input = &[],
            csv_core::ReadFieldResult::OutputFull | csv_core::ReadFieldResult::End => break,
        }
    }
    fields
}
