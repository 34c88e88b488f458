//! The first point where a distortion curve stops increasing, found by a fine scan then bisection.

/// Scan step of [`first_fold`], in the curve's argument (normalized radius or radians).
pub(crate) const DOMAIN_SCAN_STEP: f64 = 1e-3;

/// The largest `t` in `(0, cap]` such that `increasing` holds on all of `[0, t]`, to f64 precision:
/// `increasing` is sampled every [`DOMAIN_SCAN_STEP`] (a fold narrower than one step can be missed),
/// then the first failing interval is bisected. Returns `cap` when it never fails. `increasing(0)` is
/// assumed true.
pub(crate) fn first_fold(increasing: impl Fn(f64) -> bool, cap: f64) -> f64 {
    let steps = (cap / DOMAIN_SCAN_STEP).ceil() as u64;
    let mut good = 0.0;
    for i in 1..=steps {
        let t = (i as f64 * DOMAIN_SCAN_STEP).min(cap);
        if !increasing(t) {
            let mut bad = t;
            for _ in 0..200 {
                let mid = 0.5 * (good + bad);
                if mid <= good || mid >= bad {
                    break;
                }
                if increasing(mid) {
                    good = mid;
                } else {
                    bad = mid;
                }
            }
            return good;
        }
        good = t;
    }
    cap
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_fold_bisects_to_the_boundary_and_caps() {
        assert!((first_fold(|t| t < 0.123_456_789, 10.0) - 0.123_456_789).abs() < 1e-15);
        assert_eq!(first_fold(|_| true, 2.5), 2.5);
    }
}
