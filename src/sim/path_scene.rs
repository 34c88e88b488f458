//! A scene laid along a path: the ground plane z = 0 painted by the path (road, markings, verge)
//! and yawed objects in a 2D grid walked cell by cell along each ray, so a cast costs the same
//! anywhere on a kilometres-long path (loops and crossings included).

use glam::{DVec2, DVec3};
use serde::Serialize;

use super::interfaces::RayCast;
use super::materials::{self as mat, Material};
use super::path_index::PathIndex;
use super::primitives::{Ray, Shape};
use super::scene::{ObjectKind, SceneHit};

/// Grid cell of the object index, metres.
const CELL_M: f64 = 8.0;

/// An object: a primitive in its local frame placed by a yaw about z and a translation
/// (`world = origin + Rz(yaw) * local`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlacedObject {
    /// Unique id (> 0; 0 is the ground).
    pub id: u32,
    pub kind: ObjectKind,
    pub shape: Shape,
    pub yaw_rad: f64,
    pub origin_m: DVec3,
    pub material: Material,
    /// (cos, sin) of the yaw, kept so a cast needs no trigonometry.
    #[serde(skip)]
    cos_sin_yaw: [f64; 2],
}

impl PlacedObject {
    /// An object `shape` (local frame) placed by `yaw_rad` about z and `origin_m`.
    pub fn new(id: u32, kind: ObjectKind, shape: Shape, yaw_rad: f64, origin_m: DVec3, material: Material) -> Self {
        Self { id, kind, shape, yaw_rad, origin_m, material, cos_sin_yaw: [yaw_rad.cos(), yaw_rad.sin()] }
    }

    /// Rotate by -yaw about z (world to local axes).
    fn local_axes(&self, v: DVec3) -> DVec3 {
        let [c, s] = self.cos_sin_yaw;
        DVec3::new(c * v.x + s * v.y, -s * v.x + c * v.y, v.z)
    }

    /// Rotate by +yaw about z (local to world axes).
    fn world_axes(&self, v: DVec3) -> DVec3 {
        let [c, s] = self.cos_sin_yaw;
        DVec3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z)
    }

    /// World-frame axis-aligned bounds.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        let (lo, hi) = self.shape.bounds();
        let (mut a, mut b) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for k in 0..8 {
            let c = DVec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            );
            let w = self.origin_m + self.world_axes(c);
            a = a.min(w);
            b = b.max(w);
        }
        (a, b)
    }

    /// Nearest hit (t, world normal) within (t_min, t_max).
    pub fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<(f64, DVec3)> {
        let local =
            Ray { origin: self.local_axes(ray.origin - self.origin_m), direction: self.local_axes(ray.direction) };
        self.shape.intersect(&local, t_min, t_max).map(|h| (h.t_m, self.world_axes(h.normal)))
    }

    /// Distance of a world point to the object's surface (0 on it).
    pub fn surface_distance_m(&self, p: DVec3) -> f64 {
        self.shape.surface_distance_m(self.local_axes(p - self.origin_m))
    }
}

/// How the ground is painted along the path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoadPaint {
    /// Half width of the asphalt, metres.
    pub half_width_m: f64,
    /// Edge lines this far inside the asphalt edge, metres.
    pub edge_line_inset_m: f64,
    pub line_width_m: f64,
    /// Centre line dashes: period and painted length, metres.
    pub dash_period_m: f64,
    pub dash_length_m: f64,
    /// Station intervals without paint (degraded stretches), metres.
    pub unpainted_m: Vec<[f64; 2]>,
}

/// Objects and a path-painted ground plane.
#[derive(Debug, Clone)]
pub struct PathScene {
    pub road: PathIndex,
    pub paint: RoadPaint,
    pub objects: Vec<PlacedObject>,
    grid_min_m: DVec2,
    grid_size: [i64; 2],
    cells: Vec<Vec<u32>>,
    max_object_z_m: f64,
}

impl PathScene {
    /// Index `objects` (their ids need not match their positions).
    pub fn new(road: PathIndex, paint: RoadPaint, objects: Vec<PlacedObject>) -> Self {
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        let mut max_z = 0.0f64;
        let bounds: Vec<(DVec3, DVec3)> = objects.iter().map(PlacedObject::bounds).collect();
        for (a, b) in &bounds {
            lo = lo.min(a.truncate());
            hi = hi.max(b.truncate());
            max_z = max_z.max(b.z);
        }
        if objects.is_empty() {
            (lo, hi) = (DVec2::ZERO, DVec2::ZERO);
        }
        let grid_size = [((hi.x - lo.x) / CELL_M).floor() as i64 + 1, ((hi.y - lo.y) / CELL_M).floor() as i64 + 1];
        let mut cells = vec![Vec::new(); (grid_size[0] * grid_size[1]) as usize];
        for (i, (a, b)) in bounds.iter().enumerate() {
            let c0 = ((a.truncate() - lo) / CELL_M).floor();
            let c1 = ((b.truncate() - lo) / CELL_M).floor();
            for cx in c0.x as i64..=c1.x as i64 {
                for cy in c0.y as i64..=c1.y as i64 {
                    cells[(cy * grid_size[0] + cx) as usize].push(i as u32);
                }
            }
        }
        Self { road, paint, objects, grid_min_m: lo, grid_size, cells, max_object_z_m: max_z }
    }

    /// Ground material at (x, y): asphalt within the road, white edge lines, a dashed yellow
    /// centre line (none on unpainted stretches), grass beyond.
    pub fn ground_material(&self, x: f64, y: f64) -> Material {
        let Some(place) = self.road.place(DVec2::new(x, y)) else { return mat::GRASS };
        let p = &self.paint;
        let d = place.offset_m.abs();
        if d > p.half_width_m {
            return mat::GRASS;
        }
        if p.unpainted_m.iter().any(|[a, b]| (*a..=*b).contains(&place.station_m)) {
            return mat::ASPHALT;
        }
        let half_line = 0.5 * p.line_width_m;
        if (d - (p.half_width_m - p.edge_line_inset_m)).abs() < half_line {
            return mat::WHITE_PAINT;
        }
        if d < half_line && place.station_m.rem_euclid(p.dash_period_m) < p.dash_length_m {
            return mat::YELLOW_PAINT;
        }
        mat::ASPHALT
    }

    fn cell_index(&self, cx: i64, cy: i64) -> Option<usize> {
        ((0..self.grid_size[0]).contains(&cx) && (0..self.grid_size[1]).contains(&cy))
            .then_some((cy * self.grid_size[0] + cx) as usize)
    }

    /// Distance from `p` to the nearest surface (ground or an object in p's grid cell): tests check
    /// that LiDAR returns lie on surfaces.
    pub fn surface_distance_m(&self, p: DVec3) -> f64 {
        let c = ((p.truncate() - self.grid_min_m) / CELL_M).floor();
        let Some(cell) = self.cell_index(c.x as i64, c.y as i64) else { return p.z.abs() };
        self.cells[cell].iter().map(|&i| self.objects[i as usize].surface_distance_m(p).abs()).fold(p.z.abs(), f64::min)
    }

    /// The object with this id.
    pub fn object(&self, id: u32) -> Option<&PlacedObject> {
        self.objects.iter().find(|o| o.id == id)
    }
}

impl RayCast for PathScene {
    fn cast(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<SceneHit> {
        let mut best: Option<SceneHit> = None;
        let (o, d) = (ray.origin, ray.direction);
        if d.z < -1e-12 && o.z > 0.0 {
            let t = -o.z / d.z;
            if t > t_min && t < t_max {
                let p = o + t * d;
                let material = self.ground_material(p.x, p.y);
                best = Some(SceneHit {
                    t_m: t,
                    point: DVec3::new(p.x, p.y, 0.0),
                    normal: DVec3::Z,
                    object_id: 0,
                    material,
                });
            }
        }
        // Objects end at max_object_z_m: a ray climbing above it meets none beyond.
        let mut t_far = best.map_or(t_max, |b| b.t_m);
        if d.z > 1e-12 {
            t_far = t_far.min(((self.max_object_z_m - o.z) / d.z).max(0.0));
        } else if o.z > self.max_object_z_m {
            return best;
        }
        // 2D DDA over the grid cells the ray's ground track crosses up to t_far.
        let rel = (o.truncate() - self.grid_min_m) / CELL_M;
        let (mut cx, mut cy) = (rel.x.floor() as i64, rel.y.floor() as i64);
        let step = |v: f64| if v > 0.0 { 1 } else { -1 };
        let (sx, sy) = (step(d.x), step(d.y));
        let next = |r: f64, c: i64, s: i64, dv: f64| {
            if dv.abs() < 1e-15 {
                f64::INFINITY
            } else {
                ((c + i64::from(s > 0)) as f64 - r) * CELL_M / dv
            }
        };
        let (mut tx, mut ty) = (next(rel.x, cx, sx, d.x), next(rel.y, cy, sy, d.y));
        let (dtx, dty) = (CELL_M / d.x.abs(), CELL_M / d.y.abs());
        loop {
            let t_exit = tx.min(ty);
            if let Some(cell) = self.cell_index(cx, cy) {
                for &i in &self.cells[cell] {
                    let obj = &self.objects[i as usize];
                    let limit = best.map_or(t_max, |b| b.t_m);
                    if let Some((t, normal)) = obj.intersect(ray, t_min, limit) {
                        let point = o + t * d;
                        best = Some(SceneHit { t_m: t, point, normal, object_id: obj.id, material: obj.material });
                    }
                }
            }
            // A hit within the cells walked so far cannot be beaten by a later cell.
            if best.is_some_and(|b| b.t_m <= t_exit) || t_exit >= t_far {
                break;
            }
            if tx < ty {
                cx += sx;
                tx += dtx;
            } else {
                cy += sy;
                ty += dty;
            }
        }
        best
    }
}
