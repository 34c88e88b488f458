//! Parity with evo 1.38.1 on every pair of evo's test trajectories: APE and RPE statistics for the
//! none / origin / SE(3) / Sim(3) alignments and four pose relations, and evo's alignment matrix
//! (fixture written by evo itself: tests/data/eval/make_evo_fixtures.py).

use std::collections::HashMap;
use std::path::Path;

use georay::eval::{
    evaluate, read_pose_series, AlignMode, DeltaUnit, EvalOptions, Evaluation, PoseRelation, PoseSeries, RpeOptions,
    Stats,
};
use serde_json::Value;

use crate::common::{fixture, shared_data};

/// Statistics must equal evo's to this relative error...
const PARITY_REL: f64 = 1e-6;
/// ...or this absolute one (values that are ~0, e.g. the first pose after origin alignment).
const PARITY_ABS: f64 = 1e-12;

fn options(case: &Value) -> EvalOptions {
    let align = match case["align"].as_str().unwrap() {
        "none" => AlignMode::None,
        "origin" => AlignMode::Origin,
        "se3" => AlignMode::Se3,
        "sim3" => AlignMode::Sim3,
        other => panic!("unknown alignment {other}"),
    };
    let relation = match case["pose_relation"].as_str().unwrap() {
        "trans" => PoseRelation::Trans,
        "rot" => PoseRelation::Rot,
        "full" => PoseRelation::Full,
        "angle_deg" => PoseRelation::AngleDeg,
        other => panic!("unknown relation {other}"),
    };
    let rpe = match case["delta_unit"].as_str() {
        Some("m") => RpeOptions { delta: case["delta"].as_f64().unwrap(), unit: DeltaUnit::Metres },
        Some(_) => RpeOptions { delta: case["delta"].as_f64().unwrap(), unit: DeltaUnit::Frames },
        None => RpeOptions::default(),
    };
    EvalOptions { align, n_align: case["n_align"].as_u64().map(|n| n as usize), relation, rpe, ..Default::default() }
}

/// Largest relative error of georay's statistics against evo's, asserting each one.
fn compare_stats(label: &str, ours: &Stats, evo: &Value) -> f64 {
    let fields = [
        ("rmse", ours.rmse),
        ("mean", ours.mean),
        ("median", ours.median),
        ("std", ours.std),
        ("min", ours.min),
        ("max", ours.max),
        ("sse", ours.sse),
    ];
    let mut worst: f64 = 0.0;
    for (name, value) in fields {
        let want = evo[name].as_f64().unwrap_or_else(|| panic!("{label}: evo has no {name}"));
        let diff = (value - want).abs();
        assert!(
            diff <= PARITY_REL * want.abs() + PARITY_ABS,
            "{label}: {name} = {value} but evo says {want} (relative {:.3e} > {PARITY_REL})",
            diff / want.abs()
        );
        if want.abs() > 1e-9 {
            worst = worst.max(diff / want.abs());
        }
    }
    worst
}

fn compare_alignment(label: &str, evaluation: &Evaluation, evo: &Value) {
    let Some(rows) = evo.as_array() else { return };
    let a = &evaluation.summary.alignment;
    for (r, row) in rows.iter().take(3).enumerate() {
        for (c, value) in row.as_array().unwrap().iter().enumerate() {
            let want = value.as_f64().unwrap();
            let ours = if c < 3 { a.scale * a.rotation[r][c] } else { a.translation_m[r] };
            let diff = (ours - want).abs();
            assert!(diff <= PARITY_REL * want.abs().max(1.0), "{label}: sim3[{r}][{c}] = {ours}, evo {want}");
        }
    }
}

#[test]
fn eval_matches_evo_on_every_test_trajectory_pair() {
    let Some(dir) = shared_data("evo_test_trajectories") else { return };
    let text = std::fs::read_to_string(fixture("eval/evo_parity.json")).unwrap();
    let cases: Value = serde_json::from_str(&text).unwrap();
    let cases = cases["cases"].as_array().unwrap();
    assert!(cases.len() >= 7 * 4 * 4 * 3, "fixture has only {} cases", cases.len());
    let mut series: HashMap<String, PoseSeries> = HashMap::new();
    let mut read = |name: &str| -> PoseSeries {
        series.entry(name.to_string()).or_insert_with(|| read_pose_series(&dir.join(name), None).unwrap()).clone()
    };
    let (mut worst, mut compared) = (0.0f64, 0usize);
    let mut pairs_seen = std::collections::BTreeSet::new();
    for case in cases {
        let (ref_name, est_name) = (case["reference"].as_str().unwrap(), case["estimate"].as_str().unwrap());
        let (reference, estimate) = (read(ref_name), read(est_name));
        let label = format!(
            "{est_name} vs {ref_name} {} {} {} n_align {} delta {} {}",
            case["metric"], case["align"], case["pose_relation"], case["n_align"], case["delta"], case["delta_unit"]
        );
        let result = evaluate(&reference, &estimate, &options(case));
        if case.get("error").is_some() {
            assert!(result.is_err(), "{label}: evo refused ({}) but georay did not", case["error"]);
            continue;
        }
        let evaluation = result.unwrap_or_else(|e| panic!("{label}: {e}"));
        assert_eq!(evaluation.summary.pairs as u64, case["pairs"].as_u64().unwrap(), "{label}: associated pairs");
        let stats = if case["metric"] == "ape" {
            compare_alignment(&label, &evaluation, &case["alignment_sim3"]);
            &evaluation.summary.ape.stats
        } else {
            &evaluation.summary.rpe.stats
        };
        worst = worst.max(compare_stats(&label, stats, &case["stats"]));
        compared += 1;
        pairs_seen.insert((ref_name.to_string(), est_name.to_string()));
    }
    let files = std::fs::read_dir(&dir).unwrap().count();
    assert!(pairs_seen.len() == 7 && files >= 12, "expected every pair of {} compared", Path::new(&dir).display());
    eprintln!("evo parity: {compared} cases, largest relative error {worst:.3e} (bound {PARITY_REL})");
}
