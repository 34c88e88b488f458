//! Simple polygons in the horizontal plane: area, containment, distance, self-intersection.

use glam::DVec2;

/// Twice the signed area of a ring (shoelace; positive when counter-clockwise), square metres.
pub fn twice_signed_area_m2(ring: &[DVec2]) -> f64 {
    let n = ring.len();
    (0..n).map(|i| ring[i].perp_dot(ring[(i + 1) % n])).sum()
}

/// Area of a ring, square metres.
pub fn area_m2(ring: &[DVec2]) -> f64 {
    0.5 * twice_signed_area_m2(ring).abs()
}

/// Axis-aligned bounds (min, max) of a ring.
pub fn bounds(ring: &[DVec2]) -> (DVec2, DVec2) {
    ring.iter().fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
}

/// Whether `p` lies inside the ring (crossing number). Edges are half-open (an edge owns its
/// lower end, not its upper one), so a point on the shared edge of two adjacent plots belongs
/// to exactly one of them.
pub fn contains(ring: &[DVec2], p: DVec2) -> bool {
    let n = ring.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        if (a.y <= p.y) != (b.y <= p.y) {
            // x of the edge at height p.y; the point is left of it -> a crossing to the right.
            let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Distance from `p` to the ring's boundary, metres.
pub fn boundary_distance_m(ring: &[DVec2], p: DVec2) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            let ab = b - a;
            let t =
                if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
            p.distance(a + t * ab)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Orientation of (a, b, c): > 0 counter-clockwise, < 0 clockwise, 0 collinear.
fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

/// Whether closed segments ab and cd share a point.
fn segments_touch(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let (o1, o2, o3, o4) = (orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b));
    let on = |p: DVec2, q: DVec2, r: DVec2| {
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    (o1 == 0.0 && on(a, b, c)) || (o2 == 0.0 && on(a, b, d)) || (o3 == 0.0 && on(c, d, a)) || (o4 == 0.0 && on(c, d, b))
}

/// The first pair of edges (i, j), i < j, that cross or touch other than at their shared vertex
/// (edge k runs from vertex k to vertex k + 1), or None for a simple ring.
pub fn self_intersection(ring: &[DVec2]) -> Option<(usize, usize)> {
    let n = ring.len();
    for i in 0..n {
        for j in i + 1..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            let (a, b, c, d) = (ring[i], ring[(i + 1) % n], ring[j], ring[(j + 1) % n]);
            if adjacent {
                // Neighbours share one vertex; they intersect only when they fold back onto each other.
                let (p, q, r) = if j == i + 1 { (a, b, d) } else { (c, d, b) };
                if orient(p, q, r) == 0.0 && (r - q).dot(p - q) > 0.0 {
                    return Some((i, j));
                }
                continue;
            }
            if segments_touch(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Vec<DVec2> {
        vec![DVec2::new(0.0, 0.0), DVec2::new(2.0, 0.0), DVec2::new(2.0, 2.0), DVec2::new(0.0, 2.0)]
    }

    #[test]
    fn area_containment_and_distance_of_a_square() {
        let s = square();
        assert_eq!(area_m2(&s), 4.0);
        assert!(contains(&s, DVec2::new(1.0, 1.0)));
        assert!(!contains(&s, DVec2::new(2.5, 1.0)));
        assert!((boundary_distance_m(&s, DVec2::new(3.0, 1.0)) - 1.0).abs() < 1e-12);
        assert_eq!(self_intersection(&s), None);
    }

    #[test]
    fn shared_edge_belongs_to_one_plot() {
        let left = square();
        let right: Vec<DVec2> = square().iter().map(|p| *p + DVec2::new(2.0, 0.0)).collect();
        for y in [0.1, 0.5, 1.0, 1.7] {
            let p = DVec2::new(2.0, y);
            assert_eq!(u8::from(contains(&left, p)) + u8::from(contains(&right, p)), 1, "{p}");
        }
    }

    #[test]
    fn a_bow_tie_crosses_itself() {
        let bow = vec![DVec2::new(0.0, 0.0), DVec2::new(2.0, 2.0), DVec2::new(2.0, 0.0), DVec2::new(0.0, 2.0)];
        assert_eq!(self_intersection(&bow), Some((0, 2)));
        let spike = vec![DVec2::new(0.0, 0.0), DVec2::new(2.0, 0.0), DVec2::new(1.0, 0.0), DVec2::new(1.0, 1.0)];
        assert!(self_intersection(&spike).is_some());
    }
}
