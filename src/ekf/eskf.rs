//! The 15-state error-state Kalman filter of Sola, "Quaternion kinematics for the error-state Kalman
//! filter" (arXiv:1711.02508, 2017), section 5 and 6, with a pose measurement.
//!
//! Nominal state: position `p`, velocity `v` (world), attitude `q = world_from_body`, accelerometer
//! bias `a_b`, gyro bias `w_b` (body). Error state `dx = (dp, dv, dtheta, da_b, dw_b)`, 15 values,
//! attitude error local: `q_true = q * Exp(dtheta)`. Gravity `g` is a fixed world vector.

use glam::{DMat3, DQuat, DVec3};
use serde::Serialize;

use super::matrix::{
    add, block3, identity, mul, mul_vec, quadratic_form, set_block3, skew, spd_inverse, symmetrize, transpose, zeros,
    Mat,
};
use crate::geometry::linalg::rotation_from_rotvec;
use crate::geometry::Pose;
use crate::{Error, Result};

/// Size of the error state.
pub const ERROR_STATE_DIM: usize = 15;
/// Offsets of the error-state blocks: position, velocity, attitude, accelerometer bias, gyro bias.
pub const DP: usize = 0;
pub const DV: usize = 3;
pub const DTHETA: usize = 6;
pub const DAB: usize = 9;
pub const DWB: usize = 12;

/// A 15 x 15 error-state covariance.
pub type Covariance = Mat<ERROR_STATE_DIM, ERROR_STATE_DIM>;

/// IMU noise as continuous densities (the datasheet's numbers).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ImuNoiseDensities {
    /// Accelerometer white noise, m/s^2/sqrt(Hz) (a sample's std is this times sqrt(rate)).
    pub accel_noise_mps2_per_sqrt_hz: f64,
    /// Gyro white noise, rad/s/sqrt(Hz).
    pub gyro_noise_radps_per_sqrt_hz: f64,
    /// Accelerometer bias random walk, m/s^2/sqrt(s).
    pub accel_bias_walk_mps2_per_sqrt_s: f64,
    /// Gyro bias random walk, rad/s/sqrt(s).
    pub gyro_bias_walk_radps_per_sqrt_s: f64,
}

impl Default for ImuNoiseDensities {
    /// A tactical-grade MEMS IMU (the simulator's `ImuNoise::mems`).
    fn default() -> Self {
        Self {
            accel_noise_mps2_per_sqrt_hz: 2.0e-3,
            gyro_noise_radps_per_sqrt_hz: 1.7e-4,
            accel_bias_walk_mps2_per_sqrt_s: 3.0e-4,
            gyro_bias_walk_radps_per_sqrt_s: 2.0e-5,
        }
    }
}

/// The nominal state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NominalState {
    /// Body origin in the world, metres.
    pub position_m: DVec3,
    /// Body velocity in the world, m/s.
    pub velocity_mps: DVec3,
    /// Attitude `world_from_body`.
    pub world_from_body: DQuat,
    /// Accelerometer bias, body axes, m/s^2.
    pub accel_bias_mps2: DVec3,
    /// Gyro bias, body axes, rad/s.
    pub gyro_bias_radps: DVec3,
}

impl NominalState {
    /// At rest at `world_from_body` with zero biases.
    pub fn at_pose(world_from_body: Pose) -> Self {
        Self {
            position_m: world_from_body.translation,
            velocity_mps: DVec3::ZERO,
            world_from_body: world_from_body.rotation,
            accel_bias_mps2: DVec3::ZERO,
            gyro_bias_radps: DVec3::ZERO,
        }
    }

    /// The pose `world_from_body`.
    pub fn pose(&self) -> Pose {
        Pose::new(self.world_from_body, self.position_m)
    }

    /// One step of the nominal kinematics (Sola eq. 260) with the measurements held over `dt_s`:
    /// `p += v dt + (R (a_m - a_b) + g) dt^2 / 2`, `v += (R (a_m - a_b) + g) dt`,
    /// `q = q * Exp((w_m - w_b) dt)`; biases constant. Exact for a constant world acceleration and a
    /// constant body rate.
    pub fn propagate(&self, accel_mps2: DVec3, gyro_radps: DVec3, dt_s: f64, gravity_mps2: DVec3) -> Self {
        let r = self.world_from_body;
        let accel_world = r * (accel_mps2 - self.accel_bias_mps2) + gravity_mps2;
        Self {
            position_m: self.position_m + self.velocity_mps * dt_s + 0.5 * accel_world * dt_s * dt_s,
            velocity_mps: self.velocity_mps + accel_world * dt_s,
            world_from_body: (r * rotation_from_rotvec((gyro_radps - self.gyro_bias_radps) * dt_s)).normalize(),
            ..*self
        }
    }

    fn is_finite(&self) -> bool {
        self.position_m.is_finite()
            && self.velocity_mps.is_finite()
            && self.world_from_body.is_finite()
            && self.accel_bias_mps2.is_finite()
            && self.gyro_bias_radps.is_finite()
    }
}

/// The rotation vector of `q` (the log map), shortest arc: `Log(q) = 2 atan2(|v|, w) v / |v|`.
pub fn rotvec_from_quat(q: DQuat) -> DVec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let v = DVec3::new(q.x, q.y, q.z);
    let s = v.length();
    if s < 1e-12 {
        2.0 * v
    } else {
        v * (2.0 * s.atan2(q.w) / s)
    }
}

/// The error state that takes `estimate` to `truth`: `truth = estimate (+) dx` (attitude local).
pub fn error_state(estimate: &NominalState, truth: &NominalState) -> [f64; ERROR_STATE_DIM] {
    let dtheta = rotvec_from_quat(estimate.world_from_body.inverse() * truth.world_from_body);
    let blocks = [
        truth.position_m - estimate.position_m,
        truth.velocity_mps - estimate.velocity_mps,
        dtheta,
        truth.accel_bias_mps2 - estimate.accel_bias_mps2,
        truth.gyro_bias_radps - estimate.gyro_bias_radps,
    ];
    std::array::from_fn(|i| blocks[i / 3][i % 3])
}

/// What a pose update did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseUpdate {
    /// Position residual `p_measured - p`, metres.
    pub position_residual_m: DVec3,
    /// Attitude residual `Log(q^-1 q_measured)`, radians (local).
    pub attitude_residual_rad: DVec3,
    /// Normalised innovation squared `r^T S^-1 r` (chi-square with 6 degrees of freedom when the
    /// filter is consistent).
    pub nis: f64,
}

/// The error-state Kalman filter.
#[derive(Debug, Clone, PartialEq)]
pub struct Eskf {
    /// IMU noise.
    pub noise: ImuNoiseDensities,
    /// Gravity in the world frame, m/s^2 (ENU: (0, 0, -9.80665)).
    pub gravity_mps2: DVec3,
    state: NominalState,
    covariance: Covariance,
}

impl Eskf {
    /// A filter at `state` with error covariance `covariance` (symmetric, non-negative diagonal).
    pub fn new(
        noise: ImuNoiseDensities,
        gravity_mps2: DVec3,
        state: NominalState,
        covariance: Covariance,
    ) -> Result<Self> {
        let densities = [
            noise.accel_noise_mps2_per_sqrt_hz,
            noise.gyro_noise_radps_per_sqrt_hz,
            noise.accel_bias_walk_mps2_per_sqrt_s,
            noise.gyro_bias_walk_radps_per_sqrt_s,
        ];
        if densities.iter().any(|d| !(d.is_finite() && *d >= 0.0)) {
            return Err(Error::InvalidInput(format!("IMU noise densities must be finite and >= 0, got {densities:?}")));
        }
        if !state.is_finite() || !gravity_mps2.is_finite() {
            return Err(Error::InvalidInput("the initial filter state or gravity is not finite".into()));
        }
        let diagonal_ok = (0..ERROR_STATE_DIM).all(|i| covariance[i][i].is_finite() && covariance[i][i] >= 0.0);
        if !diagonal_ok || covariance.iter().flatten().any(|x| !x.is_finite()) {
            return Err(Error::InvalidInput(
                "the initial covariance must be finite with a non-negative diagonal".into(),
            ));
        }
        Ok(Self { noise, gravity_mps2, state, covariance: symmetrize(&covariance) })
    }

    /// A diagonal covariance from per-block standard deviations.
    pub fn diagonal_covariance(
        position_m: f64,
        velocity_mps: f64,
        attitude_rad: f64,
        accel_bias_mps2: f64,
        gyro_bias_radps: f64,
    ) -> Covariance {
        let sigmas = [position_m, velocity_mps, attitude_rad, accel_bias_mps2, gyro_bias_radps];
        let mut p = zeros::<ERROR_STATE_DIM, ERROR_STATE_DIM>();
        for (i, row) in p.iter_mut().enumerate() {
            row[i] = sigmas[i / 3] * sigmas[i / 3];
        }
        p
    }

    /// The nominal state.
    pub fn state(&self) -> &NominalState {
        &self.state
    }

    /// The error-state covariance.
    pub fn covariance(&self) -> &Covariance {
        &self.covariance
    }

    /// Normalised estimation error squared of the filter against `truth`: `dx^T P^-1 dx`
    /// (chi-square with 15 degrees of freedom when the filter is consistent).
    pub fn nees(&self, truth: &NominalState) -> Result<f64> {
        let inverse = spd_inverse(&self.covariance)
            .ok_or_else(|| Error::Degenerate("the filter covariance is not positive definite".into()))?;
        Ok(quadratic_form(&inverse, &error_state(&self.state, truth)))
    }

    /// Prediction with one IMU sample held over `dt_s` (Sola section 5.4): the nominal state by
    /// [`NominalState::propagate`], the covariance by `P = F P F^T + Q` with, for `R = R{q}`,
    /// `a = a_m - a_b`, `w = w_m - w_b` taken before the step (eq. 270):
    ///
    /// ```text
    ///     | I  I dt  0               0      0     |        Q = diag(0, Vi, Thi, Ai, Wi)   (eq. 271-272)
    ///     | 0  I    -R [a]x dt      -R dt   0     |        Vi  = n_a^2 dt I   (sigma_a^2 dt^2, sigma_a = n_a / sqrt(dt))
    /// F = | 0  0     R{w dt}^T       0     -I dt  |        Thi = n_w^2 dt I
    ///     | 0  0     0               I      0     |        Ai  = s_a^2 dt I   (bias random walks)
    ///     | 0  0     0               0      I     |        Wi  = s_w^2 dt I
    /// ```
    pub fn predict(&mut self, accel_mps2: DVec3, gyro_radps: DVec3, dt_s: f64) -> Result<()> {
        if !(dt_s.is_finite() && dt_s >= 0.0) {
            return Err(Error::InvalidInput(format!("IMU step must be finite and >= 0, got {dt_s} s")));
        }
        if !accel_mps2.is_finite() || !gyro_radps.is_finite() {
            return Err(Error::InvalidInput("IMU sample is not finite".into()));
        }
        if dt_s == 0.0 {
            return Ok(());
        }
        let r = DMat3::from_quat(self.state.world_from_body);
        let a = accel_mps2 - self.state.accel_bias_mps2;
        let w = gyro_radps - self.state.gyro_bias_radps;
        let mut f = identity::<ERROR_STATE_DIM>();
        set_block3(&mut f, DP, DV, &(DMat3::IDENTITY * dt_s));
        set_block3(&mut f, DV, DTHETA, &(-(r * skew(a)) * dt_s));
        set_block3(&mut f, DV, DAB, &(-r * dt_s));
        set_block3(&mut f, DTHETA, DTHETA, &DMat3::from_quat(rotation_from_rotvec(w * dt_s)).transpose());
        set_block3(&mut f, DTHETA, DWB, &(DMat3::IDENTITY * -dt_s));
        let n = &self.noise;
        let q_blocks = [
            (DV, n.accel_noise_mps2_per_sqrt_hz),
            (DTHETA, n.gyro_noise_radps_per_sqrt_hz),
            (DAB, n.accel_bias_walk_mps2_per_sqrt_s),
            (DWB, n.gyro_bias_walk_radps_per_sqrt_s),
        ];
        let mut p = mul(&mul(&f, &self.covariance), &transpose(&f));
        for (offset, density) in q_blocks {
            for i in 0..3 {
                p[offset + i][offset + i] += density * density * dt_s;
            }
        }
        self.covariance = symmetrize(&p);
        self.state = self.state.propagate(accel_mps2, gyro_radps, dt_s, self.gravity_mps2);
        Ok(())
    }

    /// Update with a measured `world_from_body` whose error (position, then local attitude) has
    /// covariance `measurement_covariance` (6 x 6, positive definite). Residual
    /// `r = (p_m - p, Log(q^-1 q_m))`, `H = [I 0 0 0 0; 0 0 I 0 0]`, `S = H P H^T + V`,
    /// `K = P H^T S^-1`, `dx = K r`; the covariance in Joseph form
    /// `P = (I - K H) P (I - K H)^T + K V K^T` (Sola eq. 279); then the error is injected into the
    /// nominal state (eq. 282) and reset with `G = diag(I, I, I - [dtheta / 2]x, I, I)`,
    /// `P = G P G^T` (eq. 285-287).
    pub fn update_pose(&mut self, measured: &Pose, measurement_covariance: &Mat<6, 6>) -> Result<PoseUpdate> {
        if !measured.is_finite() || measurement_covariance.iter().flatten().any(|x| !x.is_finite()) {
            return Err(Error::InvalidInput("pose measurement or its covariance is not finite".into()));
        }
        let position_residual_m = measured.translation - self.state.position_m;
        let attitude_residual_rad = rotvec_from_quat(self.state.world_from_body.inverse() * measured.rotation);
        let residual = [
            position_residual_m.x,
            position_residual_m.y,
            position_residual_m.z,
            attitude_residual_rad.x,
            attitude_residual_rad.y,
            attitude_residual_rad.z,
        ];
        let mut h = zeros::<6, ERROR_STATE_DIM>();
        set_block3(&mut h, 0, DP, &DMat3::IDENTITY);
        set_block3(&mut h, 3, DTHETA, &DMat3::IDENTITY);
        let p_ht = mul(&self.covariance, &transpose(&h));
        let s = add(&mul(&h, &p_ht), measurement_covariance);
        let s_inv = spd_inverse(&symmetrize(&s)).ok_or_else(|| {
            Error::Degenerate("innovation covariance of the pose update is not positive definite".into())
        })?;
        let k = mul(&p_ht, &s_inv);
        let dx = mul_vec(&k, &residual);
        let mut i_kh = identity::<ERROR_STATE_DIM>();
        let kh = mul(&k, &h);
        for (row, kh_row) in i_kh.iter_mut().zip(&kh) {
            for (x, y) in row.iter_mut().zip(kh_row) {
                *x -= y;
            }
        }
        let joseph = add(
            &mul(&mul(&i_kh, &self.covariance), &transpose(&i_kh)),
            &mul(&mul(&k, measurement_covariance), &transpose(&k)),
        );
        let block = |offset: usize| DVec3::new(dx[offset], dx[offset + 1], dx[offset + 2]);
        let dtheta = block(DTHETA);
        let injected = NominalState {
            position_m: self.state.position_m + block(DP),
            velocity_mps: self.state.velocity_mps + block(DV),
            world_from_body: (self.state.world_from_body * rotation_from_rotvec(dtheta)).normalize(),
            accel_bias_mps2: self.state.accel_bias_mps2 + block(DAB),
            gyro_bias_radps: self.state.gyro_bias_radps + block(DWB),
        };
        let mut g = identity::<ERROR_STATE_DIM>();
        set_block3(&mut g, DTHETA, DTHETA, &(DMat3::IDENTITY - skew(0.5 * dtheta)));
        let reset = symmetrize(&mul(&mul(&g, &joseph), &transpose(&g)));
        if !injected.is_finite() || reset.iter().flatten().any(|x| !x.is_finite()) {
            return Err(Error::Degenerate("the pose update gave a non-finite state".into()));
        }
        self.state = injected;
        self.covariance = reset;
        Ok(PoseUpdate { position_residual_m, attitude_residual_rad, nis: quadratic_form(&s_inv, &residual) })
    }

    /// The 3 x 3 block of the covariance at (`row`, `col`) (e.g. [`DP`], [`DP`] for position).
    pub fn covariance_block(&self, row: usize, col: usize) -> DMat3 {
        block3(&self.covariance, row, col)
    }
}

/// A diagonal 6 x 6 pose-measurement covariance: `position_sigma_m` per axis, then
/// `attitude_sigma_rad` per axis.
pub fn pose_measurement_covariance(position_sigma_m: DVec3, attitude_sigma_rad: DVec3) -> Mat<6, 6> {
    let mut v = zeros::<6, 6>();
    for i in 0..3 {
        v[i][i] = position_sigma_m[i] * position_sigma_m[i];
        v[3 + i][3 + i] = attitude_sigma_rad[i] * attitude_sigma_rad[i];
    }
    v
}
