//! Replays the committed fuzz corpora (tests/data/fuzz/<format>/, grown by scripts/fuzz.sh; CI does
//! not fuzz): every file goes through its format's reader and `inspect` without a panic, and every
//! error names the file and where in it the problem is. The valid seeds must read.

use std::path::Path;

use crate::fuzz_targets::{corpus_files, judge, write_companions, Verdict, TARGETS};

#[test]
fn fuzz_corpora_replay_without_panics_and_every_error_names_file_and_place() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz");
    let tmp = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    let mut replayed = 0;
    for target in TARGETS {
        let files = corpus_files(&root.join(target.name)).unwrap();
        let seeds = files.iter().filter(|f| f.file_name().unwrap().to_string_lossy().starts_with("seed")).count();
        assert!(
            seeds >= 1 && files.len() > seeds,
            "{}: {} files, {seeds} seeds: fuzz it first",
            target.name,
            files.len()
        );
        let stage = tmp.path().join(target.name);
        std::fs::create_dir_all(&stage).unwrap();
        write_companions(target, &stage).unwrap();
        for file in &files {
            let name = file.file_name().unwrap().to_string_lossy().to_string();
            // Project files resolve their trajectory, scans and images beside themselves.
            let path = match target.companions.is_empty() {
                true => file.clone(),
                false => {
                    let staged = stage.join(target.file_name);
                    std::fs::copy(file, &staged).unwrap();
                    staged
                }
            };
            let verdict = judge(target, &path);
            replayed += 1;
            let seed_failed = name.starts_with("seed") && !matches!(verdict, Verdict::Read(_));
            if verdict.is_bug() || seed_failed {
                failures.push(format!("{}/{name}: {}: {}", target.name, verdict.class(), verdict.message()));
            }
        }
    }
    assert!(failures.is_empty(), "{} of {replayed} corpus files failed:\n{}", failures.len(), failures.join("\n"));
}
