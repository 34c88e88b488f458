//! The bad-input corpus (tests/data/bad_input/<format>/, made by its make_cases.py): >= 20
//! hand-made broken files per format. Each is rejected, by the reader and by `georay inspect FILE`
//! (exit 3, bad input), with an error naming the file and the place its cases.txt says (line,
//! record, byte, header field or TOML key); nothing panics.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::fuzz_targets::{judge, write_companions, Target, Verdict, TARGETS};

/// Exit code of bad input (src/bin/georay/exit_code.rs).
const BAD_INPUT_EXIT: i32 = 3;
/// Cases each format must have.
const MIN_CASES: usize = 20;

struct Case {
    path: PathBuf,
    expected: String,
    what: String,
}

fn cases(target: &Target, dir: &Path) -> Vec<Case> {
    let list = std::fs::read_to_string(dir.join("cases.txt")).unwrap();
    list.lines()
        .map(|line| {
            let mut f = line.split('\t');
            let (file, expected, what) = (f.next().unwrap(), f.next().unwrap(), f.next().unwrap());
            Case { path: dir.join(file), expected: expected.into(), what: format!("{}: {what}", target.name) }
        })
        .collect()
}

/// The file to read: the case itself, or a copy beside the target's companions (project files
/// name a trajectory, scans and images relative to their own folder).
fn staged(target: &Target, case: &Case, tmp: &Path) -> PathBuf {
    if target.companions.is_empty() {
        return case.path.clone();
    }
    let path = tmp.join(case.path.file_name().unwrap());
    std::fs::copy(&case.path, &path).unwrap();
    path
}

#[test]
fn bad_input_corpus_every_case_is_a_located_error_with_exit_3_and_no_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad_input");
    let tmp = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for target in TARGETS {
        let dir = root.join(target.name);
        let cases = cases(target, &dir);
        assert!(cases.len() >= MIN_CASES, "{}: {} cases, at least {MIN_CASES} expected", target.name, cases.len());
        let stage = tmp.path().join(target.name);
        std::fs::create_dir_all(&stage).unwrap();
        write_companions(target, &stage).unwrap();
        for case in &cases {
            let path = staged(target, case, &stage);
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            // The place must be in what the message says, not in the path it quotes.
            let says = |text: &str| text.replace(&path.display().to_string(), "").contains(&case.expected);
            match judge(target, &path) {
                Verdict::Rejected(message) if says(&message) => {}
                other => failures.push(format!(
                    "{} ({}): library gave {other:?}, expected an error naming '{}'",
                    name, case.what, case.expected
                )),
            }
            let out = Command::new(env!("CARGO_BIN_EXE_georay")).arg("inspect").arg(&path).output().unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            let named = stderr.contains(&name) && says(&stderr);
            if out.status.code() != Some(BAD_INPUT_EXIT) || !named || stderr.contains("panicked") {
                failures.push(format!(
                    "{name} ({}): `georay inspect` exit {:?}, stderr {stderr:?}; expected exit {BAD_INPUT_EXIT} naming '{}'",
                    case.what,
                    out.status.code(),
                    case.expected
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{} bad-input cases failed:\n{}", failures.len(), failures.join("\n"));
}
