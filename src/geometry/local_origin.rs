//! A local origin for GPU work: mapping-frame coordinates never reach f32 unshifted.

use glam::{DVec3, Mat4, Vec3};

use super::Pose;

/// A per-job or per-tile origin in the mapping frame. UTM northings are ~4e6 m where f32 steps are
/// 0.25-0.5 m, so the host composes every transform in f64 relative to this origin and uploads only
/// f32 offsets and f32 matrices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalOrigin {
    /// The origin in the mapping frame, metres.
    pub origin_in_world_m: DVec3,
}

impl LocalOrigin {
    /// Origin at a given mapping-frame point.
    pub fn new(origin_in_world_m: DVec3) -> Self {
        Self { origin_in_world_m }
    }

    /// Origin at the centre of the axis-aligned bounds of `points_in_world`, or zero when empty.
    pub fn centered_on(points_in_world: &[DVec3]) -> Self {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in points_in_world.iter().filter(|p| p.is_finite()) {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        if lo.x > hi.x {
            return Self::new(DVec3::ZERO);
        }
        // Round to whole metres so offsets are exact in f64 and reproducible.
        Self::new(((lo + hi) * 0.5).round())
    }

    /// `world_from_local` as a pose (pure translation).
    pub fn world_from_local(&self) -> Pose {
        Pose::new(glam::DQuat::IDENTITY, self.origin_in_world_m)
    }

    /// A mapping-frame point as an f32 offset from the origin (subtraction in f64 first).
    pub fn to_local_f32(&self, point_in_world: DVec3) -> Vec3 {
        (point_in_world - self.origin_in_world_m).as_vec3()
    }

    /// `sensor_from_local` for a `sensor_from_world` pose, composed in f64 and rounded to f32 once.
    pub fn sensor_from_local_f32(&self, sensor_from_world: &Pose) -> Mat4 {
        glam::DMat4::from((*sensor_from_world * self.world_from_local()).to_affine()).as_mat4()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f32_offsets_keep_millimetres_at_utm_scale() {
        let p = DVec3::new(500_123.456_7, 4_649_876.543_2, 123.456_1);
        let origin = LocalOrigin::new(DVec3::new(500_100.0, 4_649_900.0, 100.0));
        let local = origin.to_local_f32(p);
        let back = local.as_dvec3() + origin.origin_in_world_m;
        assert!((back - p).length() < 1e-5, "{}", (back - p).length());
    }
}
