//! 4-DoF alignment: exact recovery of a known yaw + offset (gravity z and y), invariance to
//! pitch/roll attitude noise, and a gravity tilt that SE(3) absorbs but 4-DoF exposes.

use georay::eval::{align, evaluate, AlignMode, EvalOptions, GravityAxis, PoseMatrix, PoseSeries};
use georay::trajectory::TrajectoryFormat;
use glam::{DMat3, DVec3};

use crate::common::{shared_data, Rng};

/// Recovery of a noise-free yaw, radians, and offset, metres.
const RECOVERY_RAD: f64 = 1e-12;
const RECOVERY_M: f64 = 1e-9;

/// A 2 km drive with turns and hills at 10 Hz in a z-up frame: heading follows the path.
pub fn drive(n: usize) -> (Vec<f64>, Vec<PoseMatrix>) {
    let mut times = Vec::new();
    let mut poses = Vec::new();
    for i in 0..n {
        let s = i as f64;
        let p = DVec3::new(2.0 * s, 150.0 * (s / 300.0).sin(), 8.0 * (s / 200.0).sin());
        let heading = (150.0 / 300.0 * (s / 300.0).cos()).atan2(2.0);
        let r = DMat3::from_rotation_z(heading)
            * DMat3::from_rotation_y(-0.02 * (s / 200.0).cos())
            * DMat3::from_rotation_x(0.01 * (s / 50.0).sin());
        times.push(1000.0 + 0.1 * s);
        poses.push(PoseMatrix::new(r, p));
    }
    (times, poses)
}

pub fn series(name: &str, times: Option<Vec<f64>>, poses: Vec<PoseMatrix>) -> PoseSeries {
    PoseSeries { path: name.into(), format: TrajectoryFormat::Tum, times_s: times, poses }
}

fn moved(poses: &[PoseMatrix], rotation: DMat3, offset: DVec3) -> Vec<PoseMatrix> {
    poses.iter().map(|p| PoseMatrix::new(rotation * p.rotation, rotation * p.translation + offset)).collect()
}

#[test]
fn four_dof_recovers_a_known_yaw_and_offset_exactly() {
    let (_, gt) = drive(1000);
    for (gravity, yaw_rad, offset) in [
        (GravityAxis::Z, 0.7, DVec3::new(120.0, -45.0, 3.0)),
        (GravityAxis::Z, -2.9, DVec3::new(-3.0, 7.0, -11.0)),
        (GravityAxis::Y, 1.3, DVec3::new(5.0, 2.0, -8.0)),
    ] {
        // est = T * gt, so the alignment (ref_from_est) must be T^-1.
        let r = DMat3::from_axis_angle(gravity.unit(), yaw_rad);
        let est = moved(&gt, r, offset);
        let a = align(AlignMode::FourDof, &gt, &est, None, gravity).unwrap();
        let yaw_error = (a.yaw_rad(gravity) + yaw_rad).abs();
        let want_t = -(r.transpose() * offset);
        let t_error = (DVec3::from_array(a.translation_m) - want_t).length();
        assert!(yaw_error < RECOVERY_RAD, "{gravity:?}: yaw off by {yaw_error:e} rad (bound {RECOVERY_RAD})");
        assert!(t_error < RECOVERY_M, "{gravity:?}: offset off by {t_error:e} m (bound {RECOVERY_M})");
        assert_eq!(a.scale, 1.0);
        eprintln!("4dof {gravity:?}: yaw error {yaw_error:.2e} rad, offset error {t_error:.2e} m");
    }
}

/// Pitch and roll errors of the estimate's attitude (not its positions) change neither the
/// 4-DoF alignment nor the position ATE; they show in the pitch/roll errors, not in yaw.
#[test]
fn four_dof_is_invariant_to_pitch_and_roll_attitude_noise() {
    let (times, gt) = drive(1500);
    let r = DMat3::from_rotation_z(0.4);
    let clean = moved(&gt, r, DVec3::new(10.0, 20.0, 1.0));
    let mut rng = Rng(7);
    let noise_rad = 0.01;
    let noisy: Vec<PoseMatrix> = clean
        .iter()
        .map(|p| {
            let tilt = DMat3::from_rotation_y(rng.range(-noise_rad, noise_rad))
                * DMat3::from_rotation_x(rng.range(-noise_rad, noise_rad));
            PoseMatrix::new(p.rotation * tilt, p.translation)
        })
        .collect();
    let options = EvalOptions { align: AlignMode::FourDof, ..Default::default() };
    let reference = series("gt", Some(times.clone()), gt);
    let a = evaluate(&reference, &series("clean", Some(times.clone()), clean), &options).unwrap();
    let b = evaluate(&reference, &series("noisy", Some(times), noisy), &options).unwrap();
    assert_eq!(a.summary.alignment, b.summary.alignment, "attitude noise moved the 4-DoF alignment");
    assert_eq!(a.summary.ape.stats, b.summary.ape.stats, "attitude noise moved the position ATE");
    assert!(b.summary.ape.stats.rmse < RECOVERY_M, "ATE {} m", b.summary.ape.stats.rmse);
    let att = b.summary.ape.attitude;
    // Uniform noise in [-n, n] has RMS n / sqrt(3).
    let expected_deg = noise_rad.to_degrees() / 3f64.sqrt();
    for (name, got) in [("pitch", att.pitch_deg.rmse), ("roll", att.roll_deg.rmse)] {
        assert!((got / expected_deg - 1.0).abs() < 0.1, "{name} RMSE {got} deg, expected about {expected_deg}");
    }
    assert!(att.yaw_deg.rmse < 0.05 * expected_deg, "yaw RMSE {} deg picks up pitch/roll", att.yaw_deg.rmse);
}

/// A tilt of the whole estimate about a horizontal axis (a gravity error) is absorbed by SE(3)
/// alignment but not by 4-DoF, which keeps the vertical; SE(3) can never do worse than 4-DoF.
#[test]
fn se3_absorbs_a_gravity_tilt_that_four_dof_exposes() {
    let (times, gt) = drive(1000);
    let tilt = DMat3::from_rotation_x(0.01) * DMat3::from_rotation_z(-1.1);
    let est = moved(&gt, tilt, DVec3::new(4.0, 5.0, 6.0));
    let reference = series("gt", Some(times.clone()), gt);
    let estimate = series("est", Some(times), est);
    let run = |align| evaluate(&reference, &estimate, &EvalOptions { align, ..Default::default() }).unwrap();
    let (four, se3) = (run(AlignMode::FourDof), run(AlignMode::Se3));
    assert!(se3.summary.ape.stats.rmse < RECOVERY_M, "SE(3) ATE {} m", se3.summary.ape.stats.rmse);
    // 0.01 rad of tilt over +-150 m of lateral extent: metres of vertical error.
    assert!(four.summary.ape.stats.rmse > 0.3, "4-DoF ATE {} m hides the tilt", four.summary.ape.stats.rmse);
    let [x, y, z] = four.summary.ape.per_axis_m;
    assert!(z.rmse > 3.0 * x.rmse.max(y.rmse), "the tilt shows vertically: x {x:?} y {y:?} z {z:?}");
}

#[test]
fn on_kitti_00_se3_is_never_worse_than_four_dof_and_sim3_never_worse_than_se3() {
    let Some(dir) = shared_data("evo_test_trajectories") else { return };
    let gt = georay::eval::read_pose_series(&dir.join("KITTI_00_gt.txt"), None).unwrap();
    let est = georay::eval::read_pose_series(&dir.join("KITTI_00_ORB.txt"), None).unwrap();
    let rmse = |align| {
        let options = EvalOptions { align, gravity: GravityAxis::Y, ..Default::default() };
        evaluate(&gt, &est, &options).unwrap().summary.ape.stats.rmse
    };
    let (four, se3, sim3) = (rmse(AlignMode::FourDof), rmse(AlignMode::Se3), rmse(AlignMode::Sim3));
    assert!(se3 <= four + 1e-9 && sim3 <= se3 + 1e-9, "4dof {four}, se3 {se3}, sim3 {sim3}");
    eprintln!("KITTI 00 ORB ATE rmse: 4dof {four:.6} m, se3 {se3:.6} m, sim3 {sim3:.6} m");
}
