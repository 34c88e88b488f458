//! The error-state EKF against exact truth: propagation on a noiseless IMU, bias recovery with pose
//! updates, and consistency (NEES within its chi-square bounds over Monte-Carlo runs).

use georay::ekf::{
    pose_measurement_covariance, rotvec_from_quat, Covariance, Eskf, ImuNoiseDensities, NominalState, DAB, DWB,
    ERROR_STATE_DIM,
};
use georay::geometry::linalg::rotation_from_rotvec;
use georay::geometry::Pose;
use georay::sim::imu::{simulate_imu, ImuNoise, ImuSample, GRAVITY_MPS2};
use georay::sim::noise::gaussian;
use georay::sim::platform::Motion;
use glam::{DQuat, DVec3};

const GRAVITY: DVec3 = DVec3::new(0.0, 0.0, -GRAVITY_MPS2);

fn noise3(seed: u64, stream: u64, k: usize) -> DVec3 {
    let i = 3 * k as u64;
    DVec3::new(gaussian(seed, stream, i), gaussian(seed, stream, i + 1), gaussian(seed, stream, i + 2))
}

/// The truth state of `motion` at `t` with the given biases.
fn truth_at(motion: &Motion, t: f64, accel_bias: DVec3, gyro_bias: DVec3) -> NominalState {
    let pose = motion.world_from_body(t);
    NominalState {
        position_m: pose.translation,
        velocity_mps: motion.velocity_mps(t),
        world_from_body: pose.rotation,
        accel_bias_mps2: accel_bias,
        gyro_bias_radps: gyro_bias,
    }
}

/// Noiseless samples plus white noise and biases that start at the given values and random-walk
/// with `noise`'s densities: the samples and the true biases at each sample (held to the next).
fn corrupt(
    clean: &[ImuSample],
    noise: &ImuNoiseDensities,
    accel_bias0: DVec3,
    gyro_bias0: DVec3,
    seed: u64,
) -> (Vec<ImuSample>, Vec<(DVec3, DVec3)>) {
    let dt = clean[1].time_s - clean[0].time_s;
    let (mut ab, mut wb) = (accel_bias0, gyro_bias0);
    let mut biases = Vec::with_capacity(clean.len());
    let samples = clean
        .iter()
        .enumerate()
        .map(|(k, s)| {
            biases.push((ab, wb));
            let out = ImuSample {
                time_s: s.time_s,
                accel_mps2: s.accel_mps2 + ab + noise3(seed, 1, k) * noise.accel_noise_mps2_per_sqrt_hz / dt.sqrt(),
                gyro_radps: s.gyro_radps + wb + noise3(seed, 2, k) * noise.gyro_noise_radps_per_sqrt_hz / dt.sqrt(),
            };
            ab += noise3(seed, 3, k) * noise.accel_bias_walk_mps2_per_sqrt_s * dt.sqrt();
            wb += noise3(seed, 4, k) * noise.gyro_bias_walk_radps_per_sqrt_s * dt.sqrt();
            out
        })
        .collect();
    (samples, biases)
}

/// A measured pose: truth with position noise `sigma_p_m` and local attitude noise `sigma_rad`.
fn noisy_pose(truth: &NominalState, sigma_p_m: f64, sigma_rad: f64, seed: u64, k: usize) -> Pose {
    let p = truth.position_m + noise3(seed, 5, k) * sigma_p_m;
    let q = truth.world_from_body * rotation_from_rotvec(noise3(seed, 6, k) * sigma_rad);
    Pose::new(q, p)
}

/// A draw from N(state, diag covariance) in the error-state sense.
fn perturbed(truth: &NominalState, p0: &Covariance, seed: u64) -> NominalState {
    let d: [f64; ERROR_STATE_DIM] = std::array::from_fn(|i| p0[i][i].sqrt() * gaussian(seed, 7, i as u64));
    let b = |o: usize| DVec3::new(d[o], d[o + 1], d[o + 2]);
    NominalState {
        position_m: truth.position_m - b(0),
        velocity_mps: truth.velocity_mps - b(3),
        world_from_body: truth.world_from_body * rotation_from_rotvec(-b(6)),
        accel_bias_mps2: truth.accel_bias_mps2 - b(9),
        gyro_bias_radps: truth.gyro_bias_radps - b(12),
    }
}

#[test]
fn eskf_propagation_is_exact_for_constant_acceleration_and_rate() {
    // p(t) = p0 + v0 t + a t^2 / 2, q(t) = q0 Exp(w t): the held-sample integration is exact here.
    let (p0, v0, a_world) = (DVec3::new(5.0, -2.0, 1.0), DVec3::new(8.0, 1.0, 0.0), DVec3::new(0.4, -0.3, 0.05));
    let (q0, w) = (DQuat::from_euler(glam::EulerRot::ZYX, 0.7, 0.05, -0.02), DVec3::new(0.02, -0.01, 0.25));
    let q_at = |t: f64| q0 * rotation_from_rotvec(w * t);
    let state0 = NominalState { velocity_mps: v0, ..NominalState::at_pose(Pose::new(q0, p0)) };
    let p_init = Eskf::diagonal_covariance(0.01, 0.01, 0.001, 0.01, 0.001);
    let mut f = Eskf::new(ImuNoiseDensities::default(), GRAVITY, state0, p_init).unwrap();
    let dt = 0.005;
    for k in 0..2000 {
        let t = k as f64 * dt;
        let accel_body = q_at(t).inverse() * (a_world - GRAVITY);
        f.predict(accel_body, w, dt).unwrap();
    }
    let t = 10.0;
    let s = f.state();
    let p_err = (s.position_m - (p0 + v0 * t + 0.5 * a_world * t * t)).length();
    let v_err = (s.velocity_mps - (v0 + a_world * t)).length();
    let q_err = rotvec_from_quat(s.world_from_body.inverse() * q_at(t)).length();
    assert!(p_err < 1e-7 && v_err < 1e-9 && q_err < 1e-9, "errors {p_err} m, {v_err} m/s, {q_err} rad after 10 s");
    // The covariance grew and stayed a covariance (positive definite: NEES of the truth is finite).
    assert!(f.covariance()[0][0] > 1e-4, "position variance grew: {}", f.covariance()[0][0]);
    let truth = NominalState { world_from_body: q_at(t), ..*s };
    assert!(f.nees(&truth).unwrap().is_finite());
}

#[test]
fn eskf_propagation_follows_the_simulated_drive_on_a_noiseless_imu() {
    let motion = Motion::mms_car(100.0, 0.0);
    let samples = simulate_imu(&motion, 100.0, 105.0, 200.0, &ImuNoise::off());
    let truth0 = truth_at(&motion, 100.0, DVec3::ZERO, DVec3::ZERO);
    let p_init = Eskf::diagonal_covariance(0.01, 0.01, 0.001, 0.01, 0.001);
    let mut f = Eskf::new(ImuNoiseDensities::default(), GRAVITY, truth0, p_init).unwrap();
    for pair in samples.windows(2) {
        f.predict(pair[0].accel_mps2, pair[0].gyro_radps, pair[1].time_s - pair[0].time_s).unwrap();
    }
    let end = samples.last().unwrap().time_s;
    let truth = truth_at(&motion, end, DVec3::ZERO, DVec3::ZERO);
    let p_err = (f.state().position_m - truth.position_m).length();
    let q_err = f.state().world_from_body.angle_between(truth.world_from_body);
    // Held samples over 5 ms of a smooth drive (0.11 m/s^2 weave): millimetres after 5 s, 50 m.
    assert!(p_err < 0.01 && q_err < 1e-4, "after 5 s of dead reckoning: {p_err} m, {q_err} rad");
}

#[test]
fn eskf_recovers_imu_biases_with_pose_updates() {
    let motion = Motion::mms_car(0.0, 0.0);
    let noise = ImuNoiseDensities::default();
    let clean = simulate_imu(&motion, 0.0, 60.0, 200.0, &ImuNoise::off());
    let (accel_bias, gyro_bias) = (DVec3::new(0.08, -0.05, 0.10), DVec3::new(0.003, -0.002, 0.004));
    let (samples, biases) = corrupt(&clean, &noise, accel_bias, gyro_bias, 11);
    let truth0 = truth_at(&motion, 0.0, DVec3::ZERO, DVec3::ZERO);
    let p_init = Eskf::diagonal_covariance(0.05, 0.5, 0.01, 0.2, 0.01);
    let mut f = Eskf::new(noise, GRAVITY, truth0, p_init).unwrap();
    let (sigma_p, sigma_rad) = (0.02, 0.1f64.to_radians());
    let v = pose_measurement_covariance(DVec3::splat(sigma_p), DVec3::splat(sigma_rad));
    for (k, pair) in samples.windows(2).enumerate() {
        f.predict(pair[0].accel_mps2, pair[0].gyro_radps, pair[1].time_s - pair[0].time_s).unwrap();
        if (k + 1) % 20 == 0 {
            let (ab, wb) = biases[k + 1];
            let truth = truth_at(&motion, pair[1].time_s, ab, wb);
            f.update_pose(&noisy_pose(&truth, sigma_p, sigma_rad, 11, k), &v).unwrap();
        }
    }
    let (ab, wb) = *biases.last().unwrap();
    let s = f.state();
    for axis in 0..3 {
        let (ea, sa) = (s.accel_bias_mps2[axis] - ab[axis], f.covariance()[DAB + axis][DAB + axis].sqrt());
        let (eg, sg) = (s.gyro_bias_radps[axis] - wb[axis], f.covariance()[DWB + axis][DWB + axis].sqrt());
        assert!(
            ea.abs() < 4.0 * sa && ea.abs() < 0.15 * accel_bias.abs().max_element(),
            "accel bias axis {axis}: error {ea} m/s^2, sigma {sa}"
        );
        assert!(
            eg.abs() < 4.0 * sg && eg.abs() < 0.1 * gyro_bias.abs().max_element(),
            "gyro bias axis {axis}: error {eg} rad/s, sigma {sg}"
        );
    }
}

/// 95 % two-sided bounds of the run-averaged NEES for 20 runs of a 15-state filter: the sum over
/// runs is chi-square with 15 * 20 = 300 degrees of freedom, so the mean lies in
/// [chi2.ppf(0.025, 300), chi2.ppf(0.975, 300)] / 20 (scipy 1.17: 12.696, 17.494).
const MONTE_CARLO_RUNS: u64 = 20;
const ANEES_BOUNDS: (f64, f64) = (12.696, 17.494);

#[test]
fn eskf_nees_stays_within_chi_square_bounds_over_monte_carlo_runs() {
    let motion = Motion::mms_car(0.0, 0.0);
    let noise = ImuNoiseDensities::default();
    let clean = simulate_imu(&motion, 0.0, 20.0, 100.0, &ImuNoise::off());
    let p_init = Eskf::diagonal_covariance(0.05, 0.2, 0.005, 0.05, 0.002);
    let (sigma_p, sigma_rad) = (0.03, 0.2f64.to_radians());
    let v = pose_measurement_covariance(DVec3::splat(sigma_p), DVec3::splat(sigma_rad));
    let epochs = (clean.len() - 1) / 10;
    let mut nees_sum = vec![0.0; epochs];
    for run in 0..MONTE_CARLO_RUNS {
        let seed = 100 + run;
        // True initial biases drawn from the prior (the filter starts at zero biases).
        let ab0 = noise3(seed, 8, 0) * p_init[DAB][DAB].sqrt();
        let wb0 = noise3(seed, 8, 1) * p_init[DWB][DWB].sqrt();
        let (samples, biases) = corrupt(&clean, &noise, ab0, wb0, seed);
        let truth0 = truth_at(&motion, 0.0, ab0, wb0);
        let mut f = Eskf::new(noise, GRAVITY, perturbed(&truth0, &p_init, seed), p_init).unwrap();
        let mut epoch = 0;
        for (k, pair) in samples.windows(2).enumerate() {
            f.predict(pair[0].accel_mps2, pair[0].gyro_radps, pair[1].time_s - pair[0].time_s).unwrap();
            if (k + 1) % 10 == 0 {
                let (ab, wb) = biases[k + 1];
                let truth = truth_at(&motion, pair[1].time_s, ab, wb);
                f.update_pose(&noisy_pose(&truth, sigma_p, sigma_rad, seed, k), &v).unwrap();
                nees_sum[epoch] += f.nees(&truth).unwrap();
                epoch += 1;
            }
        }
    }
    let anees: Vec<f64> = nees_sum.iter().map(|s| s / MONTE_CARLO_RUNS as f64).collect();
    let inside = anees.iter().filter(|&&a| a >= ANEES_BOUNDS.0 && a <= ANEES_BOUNDS.1).count();
    let overall = anees.iter().sum::<f64>() / anees.len() as f64;
    // Each epoch's bound holds 95 % of the time for a consistent filter; epochs are correlated, so
    // ask for 85 % of them, and the mean over the run near the state dimension.
    assert!(
        inside as f64 >= 0.85 * anees.len() as f64 && (overall - 15.0).abs() < 1.5,
        "{inside} of {} epochs have their run-averaged NEES in [{}, {}] (mean {overall:.2}, expect 15); first \
         epochs {:?}",
        anees.len(),
        ANEES_BOUNDS.0,
        ANEES_BOUNDS.1,
        &anees[..10]
    );
}
