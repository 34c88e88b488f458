//! Registration that says when it failed: corridor degeneracy from the translation block for both
//! metrics, invalid options as errors, and a run that did not converge exiting non-zero.

use georay::geometry::Pose;
use georay::gpu::ResolvedBackend;
use georay::registration::{register, IcpConfig, IcpMethod, MultiScaleConfig};
use georay::Error;
use glam::{DQuat, DVec3};

use super::{synthetic_pair, Lcg};

/// A 40 m corridor (floor and two walls 6 m apart, 3 m high), points drawn at random: nothing fixes
/// translation along x.
fn corridor(seed: u64) -> Vec<DVec3> {
    let mut rng = Lcg(seed);
    (0..24_000)
        .map(|i| {
            let (x, u) = (rng.next() * 40.0, rng.next());
            match i % 3 {
                0 => DVec3::new(x, u * 6.0 - 3.0, 0.0),
                1 => DVec3::new(x, -3.0, u * 3.0),
                _ => DVec3::new(x, 3.0, u * 3.0),
            }
        })
        .collect()
}

/// A corridor translation (m) whose along-axis part the geometry cannot see.
const SHIFT_M: DVec3 = DVec3::new(0.3, 0.05, 0.02);

#[test]
fn corridor_is_degenerate_along_its_axis_for_both_metrics_and_a_room_is_not() {
    let target = corridor(1);
    let source: Vec<DVec3> = corridor(2).iter().map(|p| *p - SHIFT_M).collect();
    for method in [IcpMethod::PointToPlane, IcpMethod::PointToPoint] {
        let config =
            MultiScaleConfig { icp: IcpConfig { method, ..IcpConfig::default() }, ..MultiScaleConfig::default() };
        let r = register(&source, &target, Pose::IDENTITY, &config, ResolvedBackend::cpu()).expect("corridor").result;
        assert!(r.degenerate, "{method:?}: a corridor leaves its axis free: {r:?}");
        assert!(r.translation_condition < 1e-2, "{method:?}: condition {}", r.translation_condition);
        assert!(r.weakest_translation_axis.x.abs() > 0.99, "{method:?}: weakest axis {:?}", r.weakest_translation_axis);
        // The constrained directions are still solved.
        let t = r.target_from_source.translation;
        assert!((t.y - SHIFT_M.y).abs() < 0.02 && (t.z - SHIFT_M.z).abs() < 0.02, "{method:?}: {t:?}");
    }
    let (source, target, _) = synthetic_pair();
    for method in [IcpMethod::PointToPlane, IcpMethod::PointToPoint] {
        let config = MultiScaleConfig {
            voxel_m: 0.2,
            icp: IcpConfig { method, ..IcpConfig::default() },
            ..MultiScaleConfig::default()
        };
        let r = register(&source, &target, Pose::IDENTITY, &config, ResolvedBackend::cpu()).expect("room").result;
        assert!(!r.degenerate && r.translation_condition > 0.05, "{method:?}: a closed room is not degenerate: {r:?}");
    }
}

#[test]
fn invalid_options_are_errors_before_any_work() {
    let (source, target, _) = synthetic_pair();
    let base = MultiScaleConfig::default();
    let bad = [
        MultiScaleConfig { voxel_m: 0.0, ..base.clone() },
        MultiScaleConfig { voxel_m: -0.25, ..base.clone() },
        MultiScaleConfig { voxel_m: f64::NAN, ..base.clone() },
        MultiScaleConfig { correspondence_per_voxel: 0.0, ..base.clone() },
        MultiScaleConfig { scales: vec![], ..base.clone() },
        MultiScaleConfig { icp: IcpConfig { huber_delta_m: Some(0.0), ..base.icp }, ..base.clone() },
        MultiScaleConfig { icp: IcpConfig { huber_delta_m: Some(-1.0), ..base.icp }, ..base.clone() },
        MultiScaleConfig { icp: IcpConfig { max_iterations: 0, ..base.icp }, ..base.clone() },
    ];
    for config in bad {
        let e = register(&source, &target, Pose::IDENTITY, &config, ResolvedBackend::cpu());
        assert!(matches!(e, Err(Error::InvalidInput(_))), "{config:?}: {e:?}");
    }
}

#[test]
fn register_cli_exits_non_zero_when_not_converged_or_options_are_invalid_and_flags_a_corridor() {
    use georay::io::{write_ply, PlyEncoding, PointChunk};
    let dir = tempfile::tempdir().expect("tempdir");
    let write = |name: &str, points: &[DVec3]| {
        let path = dir.path().join(name);
        let chunk = PointChunk { positions_m: points.to_vec(), ..PointChunk::default() };
        write_ply(&path, &chunk, PlyEncoding::BinaryLittleEndian).expect(name);
        path
    };
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_georay"))
            .arg("register")
            .args(args)
            .args(["--backend", "cpu", "--json"])
            .output()
            .expect("runs")
    };
    let target = corridor(1);
    let source: Vec<DVec3> = corridor(2).iter().map(|p| *p - SHIFT_M).collect();
    let (src, tgt) = (write("source.ply", &source), write("target.ply", &target));
    let (src, tgt) = (src.to_str().expect("utf-8"), tgt.to_str().expect("utf-8"));
    let out = run(&[src, tgt]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(json["status"], "degenerate");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("unconstrained") && stderr.contains("corridor"), "{stderr}");
    let out = run(&[src, tgt, "--fail-on-degenerate"]);
    assert_eq!(out.status.code(), Some(4), "--fail-on-degenerate makes it fatal");
    for (flag, value) in [("--huber-m", "0"), ("--voxel-m=-1", ""), ("--correspondence-per-voxel", "0")] {
        let args: Vec<&str> = [src, tgt, flag, value].into_iter().filter(|a| !a.is_empty()).collect();
        let out = run(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.code() == Some(3) && stderr.contains("must be positive"), "{flag} {value}: {stderr}");
    }
    // One iteration per stage from a 10 deg start cannot converge: non-zero unless allowed.
    let (room_source, room_target, _) = synthetic_pair();
    let turn = DQuat::from_rotation_z(10f64.to_radians());
    let turned: Vec<DVec3> = room_source.iter().map(|p| turn * *p).collect();
    let (s2, t2) = (write("turned.ply", &turned), write("room.ply", &room_target));
    let (s2, t2) = (s2.to_str().expect("utf-8"), t2.to_str().expect("utf-8"));
    let out = run(&[s2, t2, "--voxel-m", "0.2", "--max-iterations", "1"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.code() == Some(4) && stderr.contains("did not converge"), "exit 4 = nothing usable: {stderr}");
    let out = run(&[s2, t2, "--voxel-m", "0.2", "--max-iterations", "1", "--allow-unconverged"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(json["status"], "not_converged");
    assert!(run(&[s2, t2, "--voxel-m", "0.2"]).status.success(), "50 iterations converge from 10 deg");
}
