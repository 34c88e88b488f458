//! The convergence basin on the real koide pair: large yaw starts converge to the reference, and a
//! start that settles in a wrong local minimum is reported (`low_fitness`, exit 4), never as `ok`.

use georay::geometry::{matrix_text, pose_from_matrix_text, Pose};
use georay::registration::{CoarseNormals, MultiScaleConfig};
use glam::{DQuat, DVec3};

use super::{pose_error, register};
use crate::common::shared_data;

/// The basin script's success bounds (benches/registration_basin.py).
const BASIN_TOL_M: f64 = 0.1;
const BASIN_TOL_DEG: f64 = 1.0;

/// `T_ref * delta`: a yaw about the source origin and a horizontal offset, as the basin script.
fn perturbed(reference: &Pose, yaw_deg: f64, dx_m: f64, dy_m: f64) -> Pose {
    *reference * Pose::new(DQuat::from_rotation_z(yaw_deg.to_radians()), DVec3::new(dx_m, dy_m, 0.0))
}

#[test]
fn koide_basin_per_stage_normals_converge_from_20_deg_of_yaw() {
    let Some(dir) = shared_data("koide_gicp_pair") else { return };
    let read = |name: &str| georay::io::read_point_cloud(&dir.join(name)).expect(name).positions_m;
    let (source, target) = (read("source.ply"), read("target.ply"));
    let text = std::fs::read_to_string(dir.join("T_target_source.txt")).expect("T_target_source");
    let reference = pose_from_matrix_text(&text).expect("reference");
    // Starts the basin script counts as successes for the default (per-stage normals, reach 3)
    // and that coarse normals averaged from the finest stage, at the same reach, do not all reach.
    let starts = [(-20.0, 0.0, 0.0), (20.0, 2.0, 0.0), (30.0, 0.0, -2.0), (-10.0, -2.0, 0.0), (30.0, 0.0, 0.0)];
    let averaged = MultiScaleConfig { coarse_normals: CoarseNormals::Averaged, ..MultiScaleConfig::default() };
    let (mut estimated_ok, mut averaged_ok) = (0, 0);
    for &(yaw_deg, dx_m, dy_m) in &starts {
        let init = perturbed(&reference, yaw_deg, dx_m, dy_m);
        let within = |config: &MultiScaleConfig| {
            let r = register(&source, &target, init, config).expect("register");
            let (t_m, r_deg) = pose_error(&r.target_from_source, &reference);
            eprintln!("yaw {yaw_deg} ({dx_m}, {dy_m}): {t_m:.3} m {r_deg:.2} deg, fitness {:.3}", r.fitness);
            r.converged && t_m < BASIN_TOL_M && r_deg < BASIN_TOL_DEG
        };
        estimated_ok += within(&MultiScaleConfig::default()) as usize;
        averaged_ok += within(&averaged) as usize;
    }
    assert_eq!(
        estimated_ok,
        starts.len(),
        "per-stage normals: every start within {BASIN_TOL_M} m / {BASIN_TOL_DEG} deg"
    );
    assert!(averaged_ok < starts.len(), "the starts must tell the two settings apart ({averaged_ok} averaged)");
}

#[test]
fn register_cli_reports_a_wrong_local_minimum_as_low_fitness() {
    let Some(dir) = shared_data("koide_gicp_pair") else { return };
    let text = std::fs::read_to_string(dir.join("T_target_source.txt")).expect("T_target_source");
    let reference = pose_from_matrix_text(&text).expect("reference");
    let work = tempfile::tempdir().expect("tempdir");
    let init = work.path().join("init.txt");
    // From -25 deg and -1 m, ICP converges 14 deg off the reference with fitness 0.54 (0.91 at it).
    std::fs::write(&init, matrix_text(&perturbed(&reference, -25.0, -1.0, 0.0))).expect("init");
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_georay"))
            .arg("register")
            .args([dir.join("source.ply"), dir.join("target.ply")])
            .arg("--init")
            .arg(&init)
            .args(["--backend", "cpu", "--json"])
            .args(extra)
            .output()
            .expect("runs")
    };
    let out = run(&[]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(4), "a wrong minimum exits 4: {stderr}");
    assert!(stderr.contains("local minimum") && stderr.contains("--min-fitness"), "{stderr}");
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("the JSON is printed either way");
    assert_eq!(json["status"], "low_fitness", "{json}");
    let fitness = json["result"]["fitness"].as_f64().expect("fitness");
    assert!(fitness > 0.3 && fitness < 0.6, "fitness {fitness}");
    let accepted = run(&["--allow-unconverged"]);
    assert!(accepted.status.success(), "{}", String::from_utf8_lossy(&accepted.stderr));
    for bad in ["-0.1", "1.5", "nan"] {
        let out = run(&[&format!("--min-fitness={bad}")]);
        assert_eq!(out.status.code(), Some(3), "--min-fitness {bad}: {}", String::from_utf8_lossy(&out.stderr));
    }
}
