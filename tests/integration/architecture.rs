//! The house's floors: every file under src/ imports only modules of its own layer or below (the
//! order of lib.rs' docs and DESIGN.md's "Layers"), no two folders and no two files import each
//! other. Reads the `crate::` and `super::` paths of every file (test modules at a file's end
//! excluded, as they may reach anywhere); no exceptions list.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Top-level modules of src/ by layer, bottom first; folders later issues create are placed already.
const LAYERS: &[&[&str]] = &[
    &["error", "backend"],
    &["geometry", "camera", "io", "gpu"],
    &["trajectory", "project"],
    &["kernels"],
    &["cpu", "reference"],
    &["registration", "eval", "fusion", "inspect"],
    &["odometry", "ekf", "vo", "apps", "objects"],
    &["sim"],
    &["report", "render_jobs"],
    &["shard"],
];

fn layer_of(top: &str) -> Option<usize> {
    LAYERS.iter().position(|layer| layer.contains(&top))
}

/// Module path of a file under `src` (`a/mod.rs` -> [a], `a/b.rs` -> [a, b], `lib.rs` -> []).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).expect("under src").with_extension("");
    let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    if parts.last().is_some_and(|p| p == "mod" || p == "lib" || p == "main") {
        parts.pop();
    }
    parts
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable src dir") {
        let path = entry.expect("readable entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Tokens of the file's code: identifiers, `::`, braces and commas (comments and the test module at
/// the end dropped).
fn tokens(text: &str) -> Vec<String> {
    let code = text.split("#[cfg(test)]\nmod tests").next().unwrap_or(text);
    let code: String = code.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n");
    let mut out = Vec::new();
    let mut chars = code.chars().peekable();
    while let Some(c) = chars.next() {
        if c.is_alphanumeric() || c == '_' {
            let mut word = c.to_string();
            while let Some(&n) = chars.peek().filter(|n| n.is_alphanumeric() || **n == '_') {
                word.push(n);
                chars.next();
            }
            out.push(word);
        } else if c == ':' && chars.peek() == Some(&':') {
            chars.next();
            out.push("::".into());
        } else if "{},;".contains(c) {
            out.push(c.to_string());
        } else if !c.is_whitespace() {
            out.push(" ".into());
        }
    }
    out
}

/// Expand the use tree (or path) starting at `tokens[i]` under `prefix` into full paths.
fn expand(tokens: &[String], mut i: usize, mut prefix: Vec<String>, out: &mut Vec<Vec<String>>) -> usize {
    loop {
        match tokens.get(i).map(String::as_str) {
            Some("{") => {
                i += 1;
                while tokens.get(i).is_some_and(|t| t != "}") {
                    i = expand(tokens, i, prefix.clone(), out);
                    if tokens.get(i).is_some_and(|t| t == ",") {
                        i += 1;
                    }
                }
                return i + 1;
            }
            Some(word) if word.chars().all(|c| c.is_alphanumeric() || c == '_') => {
                prefix.push(word.to_string());
                i += 1;
                if tokens.get(i).is_some_and(|t| t == "::") {
                    i += 1;
                    continue;
                }
                out.push(prefix);
                return i;
            }
            _ => {
                out.push(prefix);
                return i;
            }
        }
    }
}

/// Every module path the file at `here` names through `crate::` or `super::`.
fn imported_paths(text: &str, here: &[String]) -> Vec<Vec<String>> {
    let t = tokens(text);
    let mut out = Vec::new();
    for i in 0..t.len().saturating_sub(1) {
        let start = match t[i].as_str() {
            "crate" => Vec::new(),
            "super" if i == 0 || t[i - 1] != "::" => here[..here.len().saturating_sub(1)].to_vec(),
            _ => continue,
        };
        if t[i + 1] == "::" {
            expand(&t, i + 2, start, &mut out);
        }
    }
    out
}

#[test]
fn imports_point_down_and_no_two_files_or_folders_import_each_other() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut problems = Vec::new();
    for (src, is_lib_crate) in [(root.join("src"), true), (root.join("render/src"), false)] {
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        // The binary is the top floor: it may import any module of the library.
        files.retain(|f| !f.starts_with(src.join("bin")));
        let modules: BTreeMap<Vec<String>, PathBuf> = files.iter().map(|f| (module_of(&src, f), f.clone())).collect();
        let mut file_edges: BTreeSet<(Vec<String>, Vec<String>)> = BTreeSet::new();
        let mut folder_edges: BTreeMap<(String, String), String> = BTreeMap::new();
        for (here, path) in &modules {
            let text = std::fs::read_to_string(path).expect("readable source");
            let top = here.first().cloned().unwrap_or_default();
            if is_lib_crate && !here.is_empty() && layer_of(&top).is_none() {
                problems.push(format!("{}: folder `{top}` has no layer in LAYERS", path.display()));
            }
            for imported in imported_paths(&text, here) {
                let Some(target) =
                    (1..=imported.len()).rev().map(|k| &imported[..k]).find(|k| modules.contains_key(*k))
                else {
                    continue;
                };
                if target != here.as_slice() && !here.starts_with(target) {
                    file_edges.insert((here.clone(), target.to_vec()));
                }
                let target_top = &target[0];
                if here.is_empty() || target_top == &top {
                    continue;
                }
                folder_edges.entry((top.clone(), target_top.clone())).or_insert_with(|| path.display().to_string());
                if let (true, Some(a), Some(b)) = (is_lib_crate, layer_of(&top), layer_of(target_top)) {
                    if b > a {
                        problems.push(format!(
                            "{}: `{top}` (layer {a}) imports `{target_top}` (layer {b})",
                            path.display()
                        ));
                    }
                }
            }
        }
        for ((a, b), example) in &folder_edges {
            if a < b {
                if let Some(back) = folder_edges.get(&(b.clone(), a.clone())) {
                    problems.push(format!("folders {a} <-> {b} import each other ({example} / {back})"));
                }
            }
        }
        for (a, b) in &file_edges {
            if a < b && file_edges.contains(&(b.clone(), a.clone())) {
                problems.push(format!("files {} <-> {} import each other", a.join("/"), b.join("/")));
            }
        }
    }
    assert!(problems.is_empty(), "{} layering problems:\n{}", problems.len(), problems.join("\n"));
}

#[test]
fn the_import_reader_sees_use_trees_super_and_inline_paths() {
    let here: Vec<String> = vec!["fusion".into(), "colorize".into()];
    let text = "use crate::{geometry::Pose, io::{las::Reader, write_atomically}};\nuse super::depth_map::X;\n\
                // crate::report::ignored\nfn f() { crate::kernels::project_points::run(); }\n";
    let paths: BTreeSet<String> = imported_paths(text, &here).into_iter().map(|p| p.join("::")).collect();
    let expected = [
        "fusion::depth_map::X",
        "geometry::Pose",
        "io::las::Reader",
        "io::write_atomically",
        "kernels::project_points::run",
    ];
    assert_eq!(paths, expected.iter().map(|s| s.to_string()).collect());
}
