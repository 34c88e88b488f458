//! The HTML writer of the report page, reading report.json's own value: every number it writes is
//! a `<span class="num" data-json="POINTER">` whose text is the value at that JSON pointer, so the
//! page cannot show a number report.json does not hold. Static HTML and inline CSS, no script.

use serde_json::Value;

/// The page's inline style sheet.
pub const STYLE: &str = "body{font-family:sans-serif;margin:2em auto;max-width:1250px;color:#222}\
h1{border-bottom:3px solid #0072b2}h2{margin-top:2em;border-bottom:1px solid #ccc}\
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}\
th{background:#f0f0f0}.pass{color:#007a33;font-weight:bold}.fail{color:#c00;font-weight:bold}\
figure{margin:1em 0}figcaption{font-size:90%;color:#444;max-width:1100px}img{max-width:100%;height:auto;border:1px solid #ddd}\
.gallery{display:flex;flex-wrap:wrap;gap:10px}.gallery figure{width:250px;margin:0}.note{color:#666;font-style:italic}";

/// Rows of a key-value table: label, JSON pointer, decimals (None: text).
pub type Rows<'a> = &'a [(&'a str, String, Option<usize>)];

/// A page being written over a report value.
pub struct Page<'a> {
    json: &'a Value,
    html: String,
}

/// `&`, `<`, `>` and `"` escaped.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

impl<'a> Page<'a> {
    /// An empty page over `json`.
    pub fn new(json: &'a Value) -> Self {
        Self { json, html: String::new() }
    }

    /// The HTML written so far.
    pub fn finish(self) -> String {
        self.html
    }

    /// The value at `pointer`.
    pub fn at(&self, pointer: &str) -> Option<&Value> {
        self.json.pointer(pointer)
    }

    /// The number at `pointer`, tagged; an absent value is a dash (not tagged).
    pub fn num(&self, pointer: &str, decimals: usize) -> String {
        match self.at(pointer) {
            Some(Value::Number(n)) => {
                let text = match (n.as_u64(), n.as_i64(), n.as_f64()) {
                    (Some(u), _, _) => u.to_string(),
                    (None, Some(i), _) => i.to_string(),
                    (_, _, Some(f)) => format!("{f:.decimals$}"),
                    _ => n.to_string(),
                };
                format!("<span class=\"num\" data-json=\"{}\">{text}</span>", escape(pointer))
            }
            _ => "&ndash;".into(),
        }
    }

    /// The text at `pointer`, escaped.
    pub fn text(&self, pointer: &str) -> String {
        match self.at(pointer) {
            Some(Value::String(s)) => escape(s),
            Some(Value::Bool(b)) => b.to_string(),
            Some(Value::Null) | None => "&ndash;".into(),
            Some(other) => escape(&other.to_string()),
        }
    }

    /// A number (`Some(decimals)`) or text cell.
    pub fn cell(&self, pointer: &str, decimals: Option<usize>) -> String {
        decimals.map_or_else(|| self.text(pointer), |d| self.num(pointer, d))
    }

    /// Append a line of HTML.
    pub fn push(&mut self, text: &str) {
        self.html.push_str(text);
        self.html.push('\n');
    }

    /// A two-column table of labelled values.
    pub fn kv_table(&mut self, rows: Rows) {
        let mut t = String::from("<table>");
        for (label, pointer, decimals) in rows {
            t.push_str(&format!("<tr><th>{}</th><td>{}</td></tr>", escape(label), self.cell(pointer, *decimals)));
        }
        t.push_str("</table>");
        self.push(&t);
    }

    /// A table over the array at `pointer`: columns (heading, field, decimals).
    pub fn list_table(&mut self, pointer: &str, columns: &[(&str, &str, Option<usize>)], limit: usize) {
        let n = self.at(pointer).and_then(Value::as_array).map_or(0, Vec::len);
        if n == 0 {
            return;
        }
        let mut t = String::from("<table><tr>");
        for (heading, _, _) in columns {
            t.push_str(&format!("<th>{}</th>", escape(heading)));
        }
        t.push_str("</tr>");
        for i in 0..n.min(limit) {
            t.push_str("<tr>");
            for (_, field, decimals) in columns {
                t.push_str(&format!("<td>{}</td>", self.cell(&format!("{pointer}/{i}/{field}"), *decimals)));
            }
            t.push_str("</tr>");
        }
        t.push_str("</table>");
        if n > limit {
            t.push_str(&format!("<p class=\"note\">first {limit} of {n} rows; all in report.json</p>"));
        }
        self.push(&t);
    }

    /// The figure at `pointer` (file, caption, size).
    pub fn figure(&mut self, pointer: &str) {
        let file = self.text(&format!("{pointer}/file"));
        let caption = self.text(&format!("{pointer}/caption"));
        let size = |field: &str| self.at(&format!("{pointer}/{field}")).and_then(Value::as_u64).unwrap_or(0);
        let (w, h) = (size("width_px"), size("height_px"));
        self.push(&format!(
            "<figure><img src=\"{file}\" alt=\"{caption}\" width=\"{w}\" height=\"{h}\"><figcaption>{caption}</figcaption></figure>"
        ));
    }

    /// Every figure of the array at `pointer`.
    pub fn figures(&mut self, pointer: &str) {
        let n = self.at(pointer).and_then(Value::as_array).map_or(0, Vec::len);
        for i in 0..n {
            self.figure(&format!("{pointer}/{i}"));
        }
    }

    /// Elements of the array at `pointer` (0 when absent).
    pub fn len(&self, pointer: &str) -> usize {
        self.at(pointer).and_then(Value::as_array).map_or(0, Vec::len)
    }

    /// The value at `pointer` exists and is not null.
    pub fn exists(&self, pointer: &str) -> bool {
        self.at(pointer).is_some_and(|v| !v.is_null())
    }
}
