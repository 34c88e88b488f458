//! What the sensor simulators need from a world: a ray-castable scene and a smooth body motion.

use glam::DVec3;

use super::platform::Motion;
use super::primitives::Ray;
use super::scene::{Scene, SceneHit};
use crate::geometry::Pose;

/// A scene the LiDAR and cameras can ray cast (exact, f64).
pub trait RayCast: Sync {
    /// Nearest surface along the ray within (t_min, t_max), or None (sky).
    fn cast(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<SceneHit>;
}

/// A platform's true motion: `world_from_body(t)` (ENU world, Applanix body: x forward, y right,
/// z down) and its velocity. Both must be smooth (C1 attitude, C2 position) for the IMU model.
pub trait BodyMotion: Sync {
    /// `world_from_body` at `time_s` (GPS seconds).
    fn world_from_body(&self, time_s: f64) -> Pose;
    /// Velocity of the body origin in the world, m/s.
    fn velocity_mps(&self, time_s: f64) -> DVec3;
}

impl RayCast for Scene {
    fn cast(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<SceneHit> {
        Scene::cast(self, ray, t_min, t_max)
    }
}

impl BodyMotion for Motion {
    fn world_from_body(&self, time_s: f64) -> Pose {
        Motion::world_from_body(self, time_s)
    }

    fn velocity_mps(&self, time_s: f64) -> DVec3 {
        Motion::velocity_mps(self, time_s)
    }
}
