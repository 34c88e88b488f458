//! The summary `georay inspect` prints: a file's format and its named facts.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::Serialize;
use serde_json::Value;

/// Summary of one file: its format and an ordered list of named facts (counts, bounds, fields,
/// time span, CRS/VLRs where present).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    /// The file summarised.
    pub path: PathBuf,
    /// Format name, e.g. "LAS 1.4 (point format 6)".
    pub format: String,
    /// Facts by name; values are JSON so counts stay numbers and bounds stay arrays.
    pub facts: BTreeMap<String, serde_json::Value>,
}

impl Summary {
    /// A readable listing: path, format, then one aligned `name  value` line per fact.
    pub fn to_text(&self) -> String {
        let width = self.facts.keys().map(String::len).max().unwrap_or(0).max(6);
        let mut out = format!("{:width$}  {}\n{:width$}  {}\n", "file", self.path.display(), "format", self.format);
        for (k, v) in &self.facts {
            let text = match v {
                Value::String(s) => s.clone(),
                other => other.to_string(),
            };
            out.push_str(&format!("{k:width$}  {text}\n"));
        }
        out
    }
}
