//! PLY header checks beyond what ply-rs-bw parses: readable parse errors with the line, format
//! version 1.0, and no property named twice in one element (the parsed map keeps only the last).

use std::path::Path;

use ply_rs_bw::ply::Header;

use crate::{Error, Result};

/// ply-rs-bw's header error ("Line N: Couldn't parse line.\n\tString: '...'\n\tError: ParseError
/// {...}") as "line N: cannot parse '...'"; other errors unchanged.
pub(super) fn header_error(path: &Path, error: &dyn std::fmt::Display) -> Error {
    let text = error.to_string();
    let mut lines = text.lines();
    let first = lines.next().unwrap_or("");
    let message = match first.strip_prefix("Line ").and_then(|rest| rest.split_once(':')) {
        Some((number, _)) => {
            let quoted = lines
                .find_map(|l| l.trim().strip_prefix("String: '"))
                .map(|s| s.trim_end_matches('\'').trim_end().to_string())
                .unwrap_or_default();
            format!("PLY header line {number}: cannot parse '{quoted}'")
        }
        None => format!("PLY header: {first}"),
    };
    Error::format(path, None, message)
}

/// Checks the version and that no element repeats a property name; `header_text` is the header's
/// bytes (up to `end_header`), for the line numbers.
pub(super) fn check_header(path: &Path, header: &Header, header_text: &[u8]) -> Result<()> {
    if (header.version.major, header.version.minor) != (1, 0) {
        return Err(Error::format(
            path,
            None,
            format!("PLY header: format version {}.{} (expected 1.0)", header.version.major, header.version.minor),
        ));
    }
    let text = String::from_utf8_lossy(header_text);
    let mut element = String::new();
    let mut names: Vec<String> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["element", name, ..] => {
                element = name.to_string();
                names.clear();
            }
            ["property", .., name] => {
                if names.iter().any(|n| n == name) {
                    return Err(Error::format(
                        path,
                        None,
                        format!("PLY header line {}: property {name:?} repeated in element {element:?}", i + 1),
                    ));
                }
                names.push(name.to_string());
            }
            _ => {}
        }
    }
    Ok(())
}
