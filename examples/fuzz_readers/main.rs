//! Mutation fuzzer for georay's file readers (run by `scripts/fuzz.sh`; CI only replays the corpora).
//!
//! For each target (one per format, `tests/integration/fuzz_targets.rs`) it takes the corpus files
//! of `tests/data/fuzz/<format>/` as a pool, and draws with proptest a pool entry plus a short list of
//! byte, word, token and splice edits; the result is written to a work file and read through the
//! target's reader and `inspect`. Proptest's shrinking then minimises what is kept:
//! - a bug (a panic, an error that does not name the file or does not say where): saved as
//!   `<class>-<hash>.<ext>` and reported; the run exits 1 at the end;
//! - an outcome not seen before (the error message with its numbers blanked, or the description of
//!   what was read): saved as `new-<hash>.<ext>` while the folder stays under its size budget, and
//!   added to the pool (a poor man's coverage signal: new messages are new paths in the reader).
//!
//! A reader that aborts the process (an allocation too large to catch) or hangs leaves its input in
//! the work file; the script saves it. Usage:
//!   fuzz_readers --write-seeds [--corpus DIR]
//!   fuzz_readers --target NAME|all --seconds S [--corpus DIR] [--work DIR] [--rng-seed N]
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "a developer tool; it fails loudly")]

mod edits;
#[path = "../../tests/integration/fuzz_targets.rs"]
mod fuzz_targets;
mod seeds;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

use fuzz_targets::{judge, write_companions, Target, Verdict, TARGETS};

/// Inputs larger than this are not kept (the corpora stay small).
const MAX_KEPT_BYTES: usize = 4096;
/// Shrinking steps tried per kept input.
const MAX_SHRINK_STEPS: usize = 200;
/// A read slower than this is reported (inputs are a few KiB: anything this slow is a hang risk).
const SLOW_READ: Duration = Duration::from_secs(2);
/// A read slower than this is a hang: its input is saved and the process ends.
const HANG: Duration = Duration::from_secs(15);

struct Args {
    targets: Vec<&'static Target>,
    seconds: f64,
    corpus: PathBuf,
    work: PathBuf,
    rng_seed: u64,
    budget_bytes: u64,
    write_seeds: bool,
}

fn parse_args() -> Args {
    let mut args = Args {
        targets: Vec::new(),
        seconds: 60.0,
        corpus: PathBuf::from("tests/data/fuzz"),
        work: std::env::temp_dir().join("georay-fuzz"),
        rng_seed: 1,
        budget_bytes: 48 << 10,
        write_seeds: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().unwrap_or_else(|| panic!("{flag} needs a value"));
        match flag.as_str() {
            "--target" => {
                let name = value();
                match name.as_str() {
                    "all" => args.targets.extend(TARGETS.iter()),
                    n => args.targets.push(fuzz_targets::target(n).unwrap_or_else(|| panic!("no target {n}"))),
                }
            }
            "--seconds" => args.seconds = value().parse().expect("--seconds: a number"),
            "--corpus" => args.corpus = PathBuf::from(value()),
            "--work" => args.work = PathBuf::from(value()),
            "--rng-seed" => args.rng_seed = value().parse().expect("--rng-seed: an integer"),
            "--budget-kib" => args.budget_bytes = value().parse::<u64>().expect("--budget-kib: an integer") << 10,
            "--write-seeds" => args.write_seeds = true,
            other => panic!("unknown argument {other} (see the header of examples/fuzz_readers.rs)"),
        }
    }
    args
}

fn main() {
    let args = parse_args();
    if args.write_seeds {
        seeds::write_all(&args.corpus).expect("seeds written");
        return;
    }
    // Panics are expected findings: keep their messages, not their backtraces on stderr.
    std::panic::set_hook(Box::new(|_| {}));
    watch_for_hangs();
    let mut bugs = 0;
    for target in &args.targets {
        bugs += fuzz_target(target, &args);
    }
    if bugs > 0 {
        eprintln!("fuzz: {bugs} bugs found (saved under {})", args.corpus.display());
        std::process::exit(1);
    }
}

/// One target for `args.seconds`; returns the number of bugs found.
fn fuzz_target(target: &Target, args: &Args) -> usize {
    let dir = args.corpus.join(target.name);
    let work = args.work.join(target.name);
    std::fs::create_dir_all(&work).expect("work folder");
    write_companions(target, &work).expect("companions written");
    let input_path = work.join(target.file_name);
    let ext = Path::new(target.file_name).extension().map(|e| e.to_string_lossy().to_string()).unwrap_or_default();
    *HANG_DEST.lock().unwrap_or_else(|e| e.into_inner()) = Some((dir.clone(), ext.clone()));
    let mut pool: Vec<Vec<u8>> = fuzz_targets::corpus_files(&dir)
        .expect("corpus folder (run --write-seeds first)")
        .iter()
        .map(|p| std::fs::read(p).expect("corpus file"))
        .collect();
    assert!(!pool.is_empty(), "{}: empty corpus; run --write-seeds first", dir.display());
    let mut seen: BTreeSet<String> = pool.iter().map(|b| signature(&run(target, &input_path, b).0)).collect();
    let mut used_bytes: u64 = pool.iter().map(|b| b.len() as u64).sum();
    let seed = args.rng_seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ fnv1a(target.name.as_bytes());
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes(seed));
    let mut runner = TestRunner::new_with_rng(Config::default(), rng);
    let strategy = edits::program(target.text);
    let (start, mut execs, mut bugs, mut kept) = (Instant::now(), 0u64, 0usize, 0usize);
    while start.elapsed().as_secs_f64() < args.seconds {
        let mut tree = strategy.new_tree(&mut runner).expect("strategy draws");
        let input = edits::apply(&tree.current(), &pool);
        let (verdict, took) = run(target, &input_path, &input);
        execs += 1;
        let slow = took > SLOW_READ;
        let sig = signature(&verdict);
        let new = !seen.contains(&sig);
        // One input per outcome: a bug seen before (same message, numbers blanked) is not new.
        if !(slow || new) {
            continue;
        }
        // Shrink while the outcome keeps its signature (bugs: its class).
        let keep = |v: &Verdict| if verdict.is_bug() { v.class() == verdict.class() } else { signature(v) == sig };
        let minimal = shrink(&mut tree, &pool, |bytes| keep(&run(target, &input_path, bytes).0));
        seen.insert(sig);
        let class = if slow {
            "slow"
        } else if verdict.is_bug() {
            verdict.class()
        } else {
            "new"
        };
        if verdict.is_bug() || slow {
            bugs += 1;
            eprintln!("fuzz {}: {class}: {}", target.name, verdict.message());
        } else if minimal.len() > MAX_KEPT_BYTES || used_bytes + minimal.len() as u64 > args.budget_bytes {
            pool.push(minimal);
            continue;
        }
        let name = format!("{class}-{:016x}.{ext}", fnv1a(&minimal));
        std::fs::write(dir.join(name), &minimal).expect("corpus file written");
        used_bytes += minimal.len() as u64;
        kept += 1;
        pool.push(minimal);
    }
    println!(
        "fuzz {}: {execs} inputs in {:.0} s, {kept} kept, {bugs} bugs, {} distinct outcomes, corpus {} KiB",
        target.name,
        start.elapsed().as_secs_f64(),
        seen.len(),
        used_bytes >> 10
    );
    bugs
}

/// The read in progress: its start and input, for the hang watchdog.
static IN_FLIGHT: Mutex<Option<(Instant, Vec<u8>)>> = Mutex::new(None);
/// Where a hanging input is saved: (corpus folder, extension) of the target being fuzzed.
static HANG_DEST: Mutex<Option<(PathBuf, String)>> = Mutex::new(None);

/// Writes `bytes` to the work file (which a crash leaves behind for the script) and judges it.
fn run(target: &Target, path: &Path, bytes: &[u8]) -> (Verdict, Duration) {
    std::fs::write(path, bytes).expect("work file written");
    let start = Instant::now();
    *IN_FLIGHT.lock().unwrap_or_else(|e| e.into_inner()) = Some((start, bytes.to_vec()));
    let verdict = judge(target, path);
    *IN_FLIGHT.lock().unwrap_or_else(|e| e.into_inner()) = None;
    (verdict, start.elapsed())
}

/// Saves the input of a read that runs past [`HANG`] as `hang-<hash>` in the target's corpus folder
/// and ends the process (a hang cannot be interrupted from inside).
fn watch_for_hangs() {
    std::thread::spawn(move || loop {
        std::thread::sleep(Duration::from_millis(500));
        let guard = IN_FLIGHT.lock().unwrap_or_else(|e| e.into_inner());
        let dest = HANG_DEST.lock().unwrap_or_else(|e| e.into_inner()).clone();
        if let (Some((start, bytes)), Some((dir, ext))) = (guard.as_ref().filter(|(s, _)| s.elapsed() > HANG), dest) {
            let path = dir.join(format!("hang-{:016x}.{ext}", fnv1a(bytes)));
            std::fs::write(&path, bytes).expect("hang input saved");
            eprintln!("fuzz: a read ran {:.0} s: saved {}", start.elapsed().as_secs_f64(), path.display());
            std::process::exit(2);
        }
    });
}

/// Proptest's shrink loop: simplify while `still` holds, step back when it stops holding.
fn shrink<T: ValueTree<Value = edits::Program>>(
    tree: &mut T,
    pool: &[Vec<u8>],
    mut still: impl FnMut(&[u8]) -> bool,
) -> Vec<u8> {
    let mut best = edits::apply(&tree.current(), pool);
    let mut steps = 0;
    if !tree.simplify() {
        return best;
    }
    while steps < MAX_SHRINK_STEPS {
        steps += 1;
        let candidate = edits::apply(&tree.current(), pool);
        let more = if still(&candidate) {
            if candidate.len() <= best.len() {
                best = candidate;
            }
            tree.simplify()
        } else {
            tree.complicate()
        };
        if !more {
            break;
        }
    }
    best
}

/// The outcome with numbers blanked, so "record 17" and "record 18" count as one path.
fn signature(verdict: &Verdict) -> String {
    let message = verdict.message();
    let without_path = message.rsplit_once(": ").map_or(message, |(_, m)| m);
    let mut sig = String::from(verdict.class());
    sig.push(':');
    let mut in_number = false;
    for c in without_path.chars().take(120) {
        let numeric = c.is_ascii_digit() || (in_number && matches!(c, '.' | 'e' | '-' | '+'));
        if numeric && !in_number {
            sig.push('#');
        } else if !numeric {
            sig.push(c);
        }
        in_number = numeric;
    }
    sig
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

fn seed_bytes(seed: u64) -> [u8; 32] {
    let mut out = [0u8; 32];
    for (i, chunk) in out.chunks_mut(8).enumerate() {
        chunk.copy_from_slice(&(seed.wrapping_add(i as u64)).wrapping_mul(0x2545_F491_4F6C_DD1D).to_le_bytes());
    }
    out
}
