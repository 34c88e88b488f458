//! A road alignment with circular curves (station s, lateral offset d, left positive) and the
//! paint laid in that frame: the curved-road ground of the lanes scenario.

use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

use super::materials::{hash3, Material};

/// Most curves an alignment holds (a fixed size keeps the alignment `Copy` for the platform motion).
pub const MAX_CURVES: usize = 4;

/// A constant-curvature stretch of the alignment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Curve {
    /// Station where the curve starts, metres.
    pub s_start_m: f64,
    /// Station where it ends, metres.
    pub s_end_m: f64,
    /// Curvature, 1/metres (positive turns left).
    pub curvature_per_m: f64,
}

/// One knot of the alignment: where the curvature changes, with the pose there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
struct Knot {
    s_m: f64,
    position_m: DVec2,
    heading_rad: f64,
    /// Curvature from this knot to the next.
    curvature_per_m: f64,
}

/// The road's centre line: starts at the world origin heading +x, straight except for up to
/// [`MAX_CURVES`] non-overlapping circular curves; straight before station 0 and after the last curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RoadAlignment {
    knots: [Knot; 2 * MAX_CURVES + 1],
    knot_count: usize,
}

impl RoadAlignment {
    /// The alignment of `curves` (sorted by station, non-overlapping, at most [`MAX_CURVES`]).
    pub fn new(curves: &[Curve]) -> Self {
        let mut knots = [Knot::default(); 2 * MAX_CURVES + 1];
        let mut count = 1;
        for c in curves.iter().take(MAX_CURVES) {
            let last = knots[count - 1];
            if c.s_start_m < last.s_m || c.s_end_m <= c.s_start_m {
                continue;
            }
            knots[count] = advance(&last, c.s_start_m);
            knots[count].curvature_per_m = c.curvature_per_m;
            knots[count + 1] = advance(&knots[count], c.s_end_m);
            knots[count + 1].curvature_per_m = 0.0;
            count += 2;
        }
        Self { knots, knot_count: count }
    }

    /// A straight road along +x.
    pub fn straight() -> Self {
        Self::new(&[])
    }

    fn knot_before(&self, s_m: f64) -> &Knot {
        let knots = &self.knots[..self.knot_count];
        let i = knots.partition_point(|k| k.s_m <= s_m);
        &knots[i.saturating_sub(1)]
    }

    /// Centre-line point, heading (from +x, counter-clockwise) and curvature at station `s_m`.
    pub fn at(&self, s_m: f64) -> (DVec2, f64, f64) {
        let k = advance(self.knot_before(s_m), s_m);
        (k.position_m, k.heading_rad, k.curvature_per_m)
    }

    /// World point (z = 0) of road coordinates (station, lateral offset to the left).
    pub fn world_from_road(&self, s_m: f64, d_m: f64) -> DVec3 {
        let (c, heading, _) = self.at(s_m);
        let normal = DVec2::new(-heading.sin(), heading.cos());
        (c + d_m * normal).extend(0.0)
    }

    /// Road coordinates (station, offset) of a world point: the foot of its perpendicular on the
    /// centre line, by fixed-point iteration (exact in one step on straights; the curves here have
    /// radii far above any offset, so it contracts quickly).
    pub fn road_from_world(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        let p = DVec2::new(x_m, y_m);
        let mut s = x_m;
        for _ in 0..40 {
            let (c, heading, _) = self.at(s);
            let step = (p - c).dot(DVec2::from_angle(heading));
            s += step;
            if step.abs() < 1e-10 {
                break;
            }
        }
        let (c, heading, _) = self.at(s);
        (s, (p - c).dot(DVec2::new(-heading.sin(), heading.cos())))
    }
}

/// The pose `distance` along from knot `k` (constant curvature in between): Eq. of a circular arc,
/// x' = x + (sin(h + k L) - sin h) / k, y' = y + (cos h - cos(h + k L)) / k.
fn advance(k: &Knot, s_m: f64) -> Knot {
    let length = s_m - k.s_m;
    let h0 = k.heading_rad;
    let h1 = h0 + k.curvature_per_m * length;
    let delta = if k.curvature_per_m.abs() < 1e-12 {
        DVec2::from_angle(h0) * length
    } else {
        DVec2::new(h1.sin() - h0.sin(), h0.cos() - h1.cos()) / k.curvature_per_m
    };
    Knot { s_m, position_m: k.position_m + delta, heading_rad: h1, curvature_per_m: k.curvature_per_m }
}

/// A stretch of a paint line that is worn: reflectivity scaled down and, when `missing`, no paint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Wear {
    /// Station range, metres.
    pub s_range_m: [f64; 2],
    /// Reflectivity factor of the remaining paint (0..1).
    pub reflectivity_factor: f32,
    /// Fraction of 0.5 m cells with the paint worn through (hash-picked gaps).
    pub gap_fraction: f64,
    /// No paint at all over the stretch.
    pub missing: bool,
}

/// One painted line in road coordinates.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaintLine {
    /// Index of the line in the layout.
    pub id: u32,
    /// What it is ("center_double_yellow", "lane_dashed", "edge_solid", "work_zone_temporary", ...).
    pub role: &'static str,
    /// True when the line bounds a lane; false for old paint left beside the temporary lines.
    pub is_boundary: bool,
    /// Station range where the line exists, metres.
    pub s_range_m: [f64; 2],
    /// Lateral offset of the marking's middle: piecewise linear through (station, offset) knots.
    pub offset_knots_m: Vec<[f64; 2]>,
    /// Width of one stripe, metres.
    pub stripe_width_m: f64,
    /// Double line: distance between the two stripes' centres (0 = single); counts as one marking at
    /// its middle.
    pub double_spacing_m: f64,
    /// Dash period and painted length, metres (period 0 = solid); the phase is global (s = 0).
    pub dash_m: [f64; 2],
    pub material: Material,
    pub wear: Vec<Wear>,
}

impl PaintLine {
    /// Lateral offset of the marking's middle at station `s_m` (clamped to the knots).
    pub fn offset_at(&self, s_m: f64) -> f64 {
        let k = &self.offset_knots_m;
        match k.iter().position(|p| p[0] > s_m) {
            None => k.last().map_or(0.0, |p| p[1]),
            Some(0) => k[0][1],
            Some(i) => {
                let (a, b) = (k[i - 1], k[i]);
                a[1] + (b[1] - a[1]) * (s_m - a[0]) / (b[0] - a[0])
            }
        }
    }

    /// Whether paint lies at station `s_m` along the line (dashes, wear gaps and missing stretches
    /// accounted), ignoring the lateral extent; with the reflectivity factor of the wear there.
    pub fn paint_along(&self, s_m: f64) -> Option<f32> {
        if s_m < self.s_range_m[0] || s_m > self.s_range_m[1] {
            return None;
        }
        if self.dash_m[0] > 0.0 && s_m.rem_euclid(self.dash_m[0]) >= self.dash_m[1] {
            return None;
        }
        let mut factor = 1.0;
        for w in self.wear.iter().filter(|w| s_m >= w.s_range_m[0] && s_m <= w.s_range_m[1]) {
            if w.missing || hash3((s_m / 0.5).floor() as i64, i64::from(self.id), 77) < w.gap_fraction {
                return None;
            }
            factor *= w.reflectivity_factor;
        }
        Some(factor)
    }

    /// The painted material at road coordinates, or None.
    pub fn material_at(&self, s_m: f64, d_m: f64) -> Option<Material> {
        let factor = self.paint_along(s_m)?;
        let off = (d_m - self.offset_at(s_m)).abs();
        let half = 0.5 * self.stripe_width_m;
        let inside =
            if self.double_spacing_m > 0.0 { (off - 0.5 * self.double_spacing_m).abs() <= half } else { off <= half };
        inside.then_some(Material { reflectivity: self.material.reflectivity * factor, ..self.material })
    }
}

/// The paint and surface of a curved road: lines in road coordinates over an asphalt band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoadPaint {
    pub alignment: RoadAlignment,
    pub lines: Vec<PaintLine>,
    /// Surface within `surface_half_width_m` of the centre line.
    pub surface: Material,
    pub surface_half_width_m: f64,
    /// Station range of the surface, metres.
    pub s_range_m: [f64; 2],
}

impl RoadPaint {
    /// Material at world (x, y): paint, then the road surface; None off the road.
    pub fn material_at(&self, x_m: f64, y_m: f64) -> Option<Material> {
        let (s, d) = self.alignment.road_from_world(x_m, y_m);
        if d.abs() > self.surface_half_width_m || s < self.s_range_m[0] || s > self.s_range_m[1] {
            return None;
        }
        self.lines.iter().rev().find_map(|l| l.material_at(s, d)).or(Some(self.surface))
    }

    /// Whether world (x, y) is painted (the truth of a marking point).
    pub fn is_painted(&self, x_m: f64, y_m: f64) -> bool {
        let (s, d) = self.alignment.road_from_world(x_m, y_m);
        self.lines.iter().any(|l| l.material_at(s, d).is_some())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn road_coordinates_round_trip_through_curves() {
        let a = RoadAlignment::new(&[
            Curve { s_start_m: 20.0, s_end_m: 60.0, curvature_per_m: 1.0 / 150.0 },
            Curve { s_start_m: 60.0, s_end_m: 100.0, curvature_per_m: -1.0 / 150.0 },
        ]);
        for s in [-5.0, 0.0, 25.0, 59.9, 60.0, 80.0, 140.0] {
            for d in [-8.0, 0.0, 3.3] {
                let p = a.world_from_road(s, d);
                let (s2, d2) = a.road_from_world(p.x, p.y);
                assert!((s2 - s).abs() < 1e-7 && (d2 - d).abs() < 1e-7, "{s} {d} -> {s2} {d2}");
            }
        }
        // Arc length: stepping 1 mm along the line moves 1 mm.
        let (p0, p1) = (a.world_from_road(40.0, 0.0), a.world_from_road(40.001, 0.0));
        assert!(((p1 - p0).length() - 0.001).abs() < 1e-9);
        let (_, heading, _) = a.at(120.0);
        assert!(heading.abs() < 1e-12, "S-curve returns to heading 0");
    }
}
