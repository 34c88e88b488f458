//! A scene: a ground plane with painted markings plus objects in an x-binned index; exact ray casts.

use glam::DVec3;
use serde::Serialize;

use super::lanes_road::RoadPaint;
use super::materials::{Material, SKY_RGB};
use super::primitives::{Ray, Shape};

/// What an object is, for ground truth (object maps, QC check points).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectKind {
    Facade,
    Sidewalk,
    Pole,
    TreeTrunk,
    TreeCrown,
    TrafficLight,
    Hydrant,
    Plant,
    Vehicle,
    /// A traffic cone (lanes scenario).
    Cone,
    /// A traffic barrel (lanes scenario).
    Barrel,
    /// A tunnel wall or ceiling (simulated sequences' degraded stretch).
    Tunnel,
}

/// One object of the scene.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SceneObject {
    /// Unique id (> 0; 0 is the ground).
    pub id: u32,
    pub kind: ObjectKind,
    pub shape: Shape,
    pub material: Material,
}

/// A painted line on the ground: a strip along x at lateral position y.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GroundStrip {
    pub x_start_m: f64,
    pub x_end_m: f64,
    pub y_center_m: f64,
    pub width_m: f64,
    /// Dash period and painted length (0 = solid).
    pub dash_period_m: f64,
    pub dash_length_m: f64,
    pub material: Material,
    /// Human-readable role, e.g. "lane_dashed", "edge_solid", "work_zone_temporary".
    pub role: &'static str,
}

impl GroundStrip {
    /// True where the strip is painted.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        if x < self.x_start_m || x > self.x_end_m || (y - self.y_center_m).abs() > self.width_m * 0.5 {
            return false;
        }
        self.dash_period_m <= 0.0 || (x - self.x_start_m).rem_euclid(self.dash_period_m) < self.dash_length_m
    }
}

/// A rectangular ground region with its own material (road surface, plot, alley).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GroundPatch {
    pub min_xy: [f64; 2],
    pub max_xy: [f64; 2],
    pub material: Material,
}

/// The ground plane z = 0: default material, patches (later ones win), then painted strips on top,
/// and above all the curved road when there is one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ground {
    pub base: Material,
    pub patches: Vec<GroundPatch>,
    pub strips: Vec<GroundStrip>,
    /// A curved road laid in its own station/offset frame, consulted before the strips (lanes
    /// scenario; None elsewhere).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub road: Option<RoadPaint>,
}

impl Ground {
    /// Material of the ground at (x, y).
    pub fn material_at(&self, x: f64, y: f64) -> Material {
        if let Some(m) = self.road.as_ref().and_then(|r| r.material_at(x, y)) {
            return m;
        }
        if let Some(s) = self.strips.iter().rev().find(|s| s.contains(x, y)) {
            return s.material;
        }
        self.patches
            .iter()
            .rev()
            .find(|p| x >= p.min_xy[0] && x <= p.max_xy[0] && y >= p.min_xy[1] && y <= p.max_xy[1])
            .map_or(self.base, |p| p.material)
    }
}

/// The result of a ray cast.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneHit {
    pub t_m: f64,
    pub point: DVec3,
    pub normal: DVec3,
    /// 0 = ground, else the object's id.
    pub object_id: u32,
    pub material: Material,
}

impl SceneHit {
    /// The surface colour at the hit (view-independent: the true colour).
    pub fn color(&self) -> [u8; 3] {
        self.material.color_at(self.point)
    }
}

/// Width of the x bins of the object index, metres.
const CELL_M: f64 = 5.0;

/// Objects + ground, with an x-binned index (corridors are long in x).
#[derive(Debug, Clone)]
pub struct Scene {
    pub ground: Ground,
    pub objects: Vec<SceneObject>,
    x_min_m: f64,
    cells: Vec<Vec<u32>>,
}

impl Scene {
    /// Build the index over `objects` (their position in the vector is their index).
    pub fn new(ground: Ground, objects: Vec<SceneObject>) -> Self {
        let x_min_m = objects.iter().map(|o| o.shape.bounds().0.x).fold(f64::INFINITY, f64::min);
        let x_max_m = objects.iter().map(|o| o.shape.bounds().1.x).fold(f64::NEG_INFINITY, f64::max);
        let x_min_m = if x_min_m.is_finite() { x_min_m } else { 0.0 };
        let n_cells = if x_max_m.is_finite() { ((x_max_m - x_min_m) / CELL_M).floor() as usize + 1 } else { 0 };
        let mut cells = vec![Vec::new(); n_cells];
        for (i, o) in objects.iter().enumerate() {
            let (lo, hi) = o.shape.bounds();
            let (c0, c1) = (((lo.x - x_min_m) / CELL_M) as usize, ((hi.x - x_min_m) / CELL_M) as usize);
            for cell in cells.iter_mut().take(c1.min(n_cells - 1) + 1).skip(c0) {
                cell.push(i as u32);
            }
        }
        Self { ground, objects, x_min_m, cells }
    }

    /// Nearest surface along the ray within (t_min, t_max), or None (sky).
    pub fn cast(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<SceneHit> {
        let mut best: Option<SceneHit> = None;
        // Ground plane z = 0 (seen from above only).
        if ray.direction.z < -1e-12 && ray.origin.z > 0.0 {
            let t = -ray.origin.z / ray.direction.z;
            if t > t_min && t < t_max {
                let p = ray.origin + t * ray.direction;
                let point = DVec3::new(p.x, p.y, 0.0);
                let material = self.ground.material_at(point.x, point.y);
                best = Some(SceneHit { t_m: t, point, normal: DVec3::Z, object_id: 0, material });
            }
        }
        if self.cells.is_empty() {
            return best;
        }
        let t_far = best.map_or(t_max, |b| b.t_m);
        let x_a = ray.origin.x;
        let x_b = ray.origin.x + ray.direction.x * t_far.min(1e6);
        let cell_of = |x: f64| ((x - self.x_min_m) / CELL_M).floor().clamp(-1.0, self.cells.len() as f64) as i64;
        let (c_a, c_b) = (cell_of(x_a), cell_of(x_b));
        let step = if c_b >= c_a { 1 } else { -1 };
        let mut c = c_a;
        loop {
            if (0..self.cells.len() as i64).contains(&c) {
                for &i in &self.cells[c as usize] {
                    let o = &self.objects[i as usize];
                    let limit = best.map_or(t_max, |b| b.t_m);
                    if let Some(h) = o.shape.intersect(ray, t_min, limit) {
                        let point = ray.origin + h.t_m * ray.direction;
                        best = Some(SceneHit {
                            t_m: h.t_m,
                            point,
                            normal: h.normal,
                            object_id: o.id,
                            material: o.material,
                        });
                    }
                }
                // A hit inside the cells scanned so far cannot be beaten by a later cell.
                if let Some(b) = best {
                    if cell_of(b.point.x) * step <= c * step && b.object_id != 0 {
                        break;
                    }
                }
            }
            if c == c_b {
                break;
            }
            c += step;
        }
        best
    }

    /// The colour a camera ray sees (sky when it hits nothing within `max_range_m`).
    pub fn color_along(&self, ray: &Ray, max_range_m: f64) -> [u8; 3] {
        self.cast(ray, 1e-6, max_range_m).map_or(SKY_RGB, |h| h.color())
    }

    /// Distance from `p` to the nearest surface (ground or object): tests check hits lie on surfaces.
    pub fn surface_distance_m(&self, p: DVec3) -> f64 {
        self.objects.iter().map(|o| o.shape.surface_distance_m(p).abs()).fold(p.z.abs(), f64::min)
    }

    /// The object with this id.
    pub fn object(&self, id: u32) -> Option<&SceneObject> {
        self.objects.iter().find(|o| o.id == id)
    }
}
