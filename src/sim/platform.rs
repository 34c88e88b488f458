//! Platforms and their smooth true motion: a wheel-based MMS car, a UAV, a slow tractor.

use glam::{DQuat, DVec3};
use serde::Serialize;

use super::lanes_road::RoadAlignment;
use crate::geometry::{enu_from_ned, quat_from_roll_pitch_heading_rad, Pose};

/// Analytic motion along +x (ENU world: x east along the corridor, z up) with a lateral weave,
/// speed variation and small roll/pitch. Body frame as Applanix: x forward, y right, z down.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Motion {
    /// Start of motion (GPS seconds of week).
    pub start_time_s: f64,
    /// Position at start, ENU metres.
    pub start_m: DVec3,
    /// Mean forward speed, m/s.
    pub speed_mps: f64,
    /// Speed variation amplitude, m/s (period `weave_period_s * 1.7`).
    pub speed_variation_mps: f64,
    /// Lateral weave amplitude (gentle turns), metres.
    pub weave_amplitude_m: f64,
    /// Weave period, seconds.
    pub weave_period_s: f64,
    /// Roll and pitch oscillation amplitude, radians.
    pub attitude_amplitude_rad: f64,
    /// A curved road to follow: the straight-line motion's (x, y) are read as the road's (station,
    /// offset) and bent along it (lanes scenario; None = straight along x).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub road: Option<RoadAlignment>,
}

impl Motion {
    /// A survey car: 10 m/s, body origin (IMU) 1.9 m above the road, in the inner right lane.
    pub fn mms_car(start_time_s: f64, lane_center_y_m: f64) -> Self {
        Self {
            start_time_s,
            start_m: DVec3::new(0.0, lane_center_y_m, 1.9),
            speed_mps: 10.0,
            speed_variation_mps: 1.0,
            weave_amplitude_m: 0.4,
            weave_period_s: 12.0,
            attitude_amplitude_rad: 0.6f64.to_radians(),
            road: None,
        }
    }

    /// A UAV at `height_m` flying over the plots at 4 m/s.
    pub fn uav(start_time_s: f64, y_m: f64, height_m: f64) -> Self {
        Self {
            start_time_s,
            start_m: DVec3::new(-5.0, y_m, height_m),
            speed_mps: 4.0,
            speed_variation_mps: 0.2,
            weave_amplitude_m: 0.5,
            weave_period_s: 20.0,
            attitude_amplitude_rad: 1.5f64.to_radians(),
            road: None,
        }
    }

    /// A high-clearance tractor at 1.5 m/s, sensors 3 m above the soil.
    pub fn tractor(start_time_s: f64, y_m: f64) -> Self {
        Self {
            start_time_s,
            start_m: DVec3::new(-5.0, y_m, 3.0),
            speed_mps: 1.5,
            speed_variation_mps: 0.1,
            weave_amplitude_m: 0.05,
            weave_period_s: 30.0,
            attitude_amplitude_rad: 1.0f64.to_radians(),
            road: None,
        }
    }

    /// Position at `time_s`, ENU metres (closed form, so derivatives are exact).
    pub fn position_m(&self, time_s: f64) -> DVec3 {
        let t = time_s - self.start_time_s;
        let w_weave = 2.0 * std::f64::consts::PI / self.weave_period_s;
        let x = self.position_along_m(t);
        let y = self.weave_amplitude_m * (w_weave * t).sin();
        let straight = self.start_m + DVec3::new(x, y, 0.0);
        match &self.road {
            Some(road) => road.world_from_road(straight.x, straight.y) + DVec3::new(0.0, 0.0, straight.z),
            None => straight,
        }
    }

    /// Velocity at `time_s`, m/s.
    pub fn velocity_mps(&self, time_s: f64) -> DVec3 {
        let t = time_s - self.start_time_s;
        let w_speed = 2.0 * std::f64::consts::PI / (self.weave_period_s * 1.7);
        let w_weave = 2.0 * std::f64::consts::PI / self.weave_period_s;
        let straight = DVec3::new(
            self.speed_mps + self.speed_variation_mps * (w_speed * t).sin(),
            self.weave_amplitude_m * w_weave * (w_weave * t).cos(),
            0.0,
        );
        let Some(road) = &self.road else { return straight };
        // d/dt of c(s) + d n(s) with dc/ds = T, dn/ds = -k T: (1 - k d) s' T + d' n.
        let s_m = self.start_m.x + self.position_along_m(t);
        let d_m = self.start_m.y + self.weave_amplitude_m * (w_weave * t).sin();
        let (_, heading, curvature) = road.at(s_m);
        let tangent = DVec3::new(heading.cos(), heading.sin(), 0.0);
        let normal = DVec3::new(-heading.sin(), heading.cos(), 0.0);
        (1.0 - curvature * d_m) * straight.x * tangent + straight.y * normal
    }

    /// Distance driven along x (or the road) `t` seconds after the start, metres.
    fn position_along_m(&self, t: f64) -> f64 {
        let w_speed = 2.0 * std::f64::consts::PI / (self.weave_period_s * 1.7);
        self.speed_mps * t + self.speed_variation_mps / w_speed * (1.0 - (w_speed * t).cos())
    }

    /// Applanix roll, pitch, heading (radians) at `time_s`: heading follows the velocity.
    pub fn roll_pitch_heading_rad(&self, time_s: f64) -> (f64, f64, f64) {
        let t = time_s - self.start_time_s;
        let v = self.velocity_mps(time_s);
        // ENU yaw (from east, counter-clockwise) to NED heading (from north, clockwise).
        let heading = std::f64::consts::FRAC_PI_2 - v.y.atan2(v.x);
        let roll = self.attitude_amplitude_rad * (t * 0.9).sin();
        let pitch = 0.5 * self.attitude_amplitude_rad * (t * 0.6 + 1.0).sin();
        (roll, pitch, heading)
    }

    /// `world_from_body(t)`: ENU world, Applanix body.
    pub fn world_from_body(&self, time_s: f64) -> Pose {
        let (roll, pitch, heading) = self.roll_pitch_heading_rad(time_s);
        let ned_from_body = quat_from_roll_pitch_heading_rad(roll, pitch, heading);
        let enu_from_ned = DQuat::from_mat3(&enu_from_ned());
        Pose::new(enu_from_ned * ned_from_body, self.position_m(time_s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn body_forward_follows_velocity() {
        let m = Motion::mms_car(1000.0, -1.75);
        for t in [1000.0, 1003.3, 1010.0] {
            let fwd = m.world_from_body(t).transform_vector(DVec3::X);
            let v = m.velocity_mps(t).normalize();
            assert!(fwd.truncate().normalize().dot(v.truncate().normalize()) > 1.0 - 1e-9);
            let down = m.world_from_body(t).transform_vector(DVec3::Z);
            assert!(down.z < -0.99, "body z points down");
        }
    }

    #[test]
    fn velocity_is_derivative_of_position() {
        let m = Motion::mms_car(0.0, 0.0);
        let (t, h) = (4.2, 1e-5);
        let numeric = (m.position_m(t + h) - m.position_m(t - h)) / (2.0 * h);
        assert!((numeric - m.velocity_mps(t)).length() < 1e-6);
        let curve = super::super::lanes_road::Curve { s_start_m: 10.0, s_end_m: 80.0, curvature_per_m: 0.01 };
        let on_road = Motion { road: Some(RoadAlignment::new(&[curve])), ..m };
        for t in [0.5, 4.2, 7.0] {
            let numeric = (on_road.position_m(t + h) - on_road.position_m(t - h)) / (2.0 * h);
            assert!((numeric - on_road.velocity_mps(t)).length() < 1e-6, "{t}");
        }
    }
}
