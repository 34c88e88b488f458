//! Scene primitives (boxes, vertical cylinders, spheres) and exact ray intersection in f64.

use glam::DVec3;

/// A ray `origin + t * direction`, direction unit length, t in metres.
#[derive(Debug, Clone, Copy)]
pub struct Ray {
    pub origin: DVec3,
    pub direction: DVec3,
}

/// Geometric shape of a scene object.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// Axis-aligned box between two corners.
    Box { min: DVec3, max: DVec3 },
    /// Vertical (z-axis) capped cylinder.
    Cylinder { base_center: DVec3, radius_m: f64, height_m: f64 },
    /// Sphere.
    Sphere { center: DVec3, radius_m: f64 },
}

/// Nearest hit of a ray on a shape: distance and outward normal.
#[derive(Debug, Clone, Copy)]
pub struct ShapeHit {
    pub t_m: f64,
    pub normal: DVec3,
}

impl Shape {
    /// Axis-aligned bounds (min, max).
    pub fn bounds(&self) -> (DVec3, DVec3) {
        match *self {
            Shape::Box { min, max } => (min, max),
            Shape::Cylinder { base_center, radius_m, height_m } => (
                base_center - DVec3::new(radius_m, radius_m, 0.0),
                base_center + DVec3::new(radius_m, radius_m, height_m),
            ),
            Shape::Sphere { center, radius_m } => (center - DVec3::splat(radius_m), center + DVec3::splat(radius_m)),
        }
    }

    /// Signed-ish distance of a point to the surface (0 on it); used by tests to check hits.
    pub fn surface_distance_m(&self, p: DVec3) -> f64 {
        match *self {
            Shape::Box { min, max } => {
                let c = (min + max) * 0.5;
                let h = (max - min) * 0.5;
                let q = (p - c).abs() - h;
                q.max(DVec3::ZERO).length() + q.max_element().min(0.0)
            }
            Shape::Cylinder { base_center, radius_m, height_m } => {
                let radial = (p - base_center).truncate().length() - radius_m;
                let axial = (p.z - base_center.z - height_m * 0.5).abs() - height_m * 0.5;
                let outside = glam::DVec2::new(radial.max(0.0), axial.max(0.0)).length();
                outside + radial.max(axial).min(0.0)
            }
            Shape::Sphere { center, radius_m } => (p - center).length() - radius_m,
        }
    }

    /// Nearest intersection with t in (t_min, t_max).
    pub fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<ShapeHit> {
        match *self {
            Shape::Box { min, max } => intersect_box(ray, min, max, t_min, t_max),
            Shape::Cylinder { base_center, radius_m, height_m } => {
                intersect_cylinder(ray, base_center, radius_m, height_m, t_min, t_max)
            }
            Shape::Sphere { center, radius_m } => intersect_sphere(ray, center, radius_m, t_min, t_max),
        }
    }
}

/// Slab test; the normal is the axis of the slab entered last.
pub fn intersect_box(ray: &Ray, min: DVec3, max: DVec3, t_min: f64, t_max: f64) -> Option<ShapeHit> {
    let mut t_enter = t_min;
    let mut t_exit = t_max;
    let mut normal = DVec3::ZERO;
    for axis in 0..3 {
        let (o, d) = (ray.origin[axis], ray.direction[axis]);
        if d.abs() < 1e-15 {
            if o < min[axis] || o > max[axis] {
                return None;
            }
            continue;
        }
        let (mut t0, mut t1) = ((min[axis] - o) / d, (max[axis] - o) / d);
        let mut n = DVec3::ZERO;
        n[axis] = -d.signum();
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        if t0 > t_enter {
            t_enter = t0;
            normal = n;
        }
        t_exit = t_exit.min(t1);
        if t_enter > t_exit {
            return None;
        }
    }
    // A ray starting inside the box (normal unset) does not hit its outer surface from outside.
    (normal != DVec3::ZERO).then_some(ShapeHit { t_m: t_enter, normal })
}

fn intersect_cylinder(ray: &Ray, base: DVec3, r: f64, h: f64, t_min: f64, t_max: f64) -> Option<ShapeHit> {
    let mut best: Option<ShapeHit> = None;
    let mut consider = |t: f64, n: DVec3| {
        if t > t_min && t < t_max && best.is_none_or(|b| t < b.t_m) {
            best = Some(ShapeHit { t_m: t, normal: n });
        }
    };
    let o = ray.origin - base;
    let d = ray.direction;
    let a = d.x * d.x + d.y * d.y;
    if a > 1e-18 {
        let b = o.x * d.x + o.y * d.y;
        let c = o.x * o.x + o.y * o.y - r * r;
        let disc = b * b - a * c;
        if disc >= 0.0 {
            let s = disc.sqrt();
            for t in [(-b - s) / a, (-b + s) / a] {
                let z = o.z + t * d.z;
                if (0.0..=h).contains(&z) {
                    let p = o + t * d;
                    consider(t, DVec3::new(p.x, p.y, 0.0).normalize());
                }
            }
        }
    }
    if d.z.abs() > 1e-15 {
        for (cap_z, n) in [(0.0, -DVec3::Z), (h, DVec3::Z)] {
            let t = (cap_z - o.z) / d.z;
            let p = o + t * d;
            if p.x * p.x + p.y * p.y <= r * r {
                consider(t, n);
            }
        }
    }
    best
}

fn intersect_sphere(ray: &Ray, center: DVec3, r: f64, t_min: f64, t_max: f64) -> Option<ShapeHit> {
    let o = ray.origin - center;
    let b = o.dot(ray.direction);
    let c = o.length_squared() - r * r;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    [-b - s, -b + s]
        .into_iter()
        .find(|t| *t > t_min && *t < t_max)
        .map(|t| ShapeHit { t_m: t, normal: (o + t * ray.direction) / r })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hits_lie_on_surfaces() {
        let shapes = [
            Shape::Box { min: DVec3::new(5.0, -1.0, 0.0), max: DVec3::new(6.0, 1.0, 3.0) },
            Shape::Cylinder { base_center: DVec3::new(5.0, 0.0, 0.0), radius_m: 0.2, height_m: 6.0 },
            Shape::Sphere { center: DVec3::new(5.0, 0.0, 1.0), radius_m: 1.5 },
        ];
        for shape in shapes {
            for k in 0..50 {
                let dir = DVec3::new(1.0, (k as f64 - 25.0) * 0.01, (k as f64 % 7.0) * 0.05).normalize();
                let ray = Ray { origin: DVec3::new(0.0, 0.0, 1.0), direction: dir };
                if let Some(hit) = shape.intersect(&ray, 0.0, 100.0) {
                    let p = ray.origin + hit.t_m * ray.direction;
                    assert!(shape.surface_distance_m(p).abs() < 1e-9, "{shape:?} {p}");
                    assert!(hit.normal.dot(ray.direction) < 0.0, "normal faces the ray");
                }
            }
        }
    }
}
