//! Colorize options (`georay colorize`'s flags, serialized in shard plans) and their checks.

use super::colorize_blend::ColorPolicy;
use super::colorize_normal_grid::NORMAL_WINDOW_S;
use super::depth_map::DepthTolerance;
use crate::{Error, Result};

/// Colorize options; `Default` is what `georay colorize` uses (serialized in shard plans).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ColorizeOptions {
    /// Image choice / blend policy.
    pub policy: ColorPolicy,
    /// Points per streamed chunk (peak memory is about three chunks plus the window's images and
    /// depth maps; the answer does not depend on it). Default 2^18: 364 MiB peak on the 200 m
    /// corridor (2^20: 702 MiB), same output bytes.
    pub chunk_points: usize,
    /// Images within this many seconds of a point's time may colour it (per point, so chunking does
    /// not change it). Default 4 s: on the 200 m corridor 2 s per point left 13 % of the visible
    /// points uncoloured, 4 s 6.3 % (benches/README.md, colorize_quality.py).
    pub time_window_s: f64,
    /// An image's depth map holds every point scanned within this many seconds of it.
    pub occluder_window_s: f64,
    /// Depth-map splat radius: each point covers (2r+1)^2 pixels so sparse scan lines close up.
    pub splat_radius_px: u32,
    /// Sloped splats: surfaces seen up to this angle from their normal (grazing road, facades
    /// along the street) do not hide themselves; the depth a splat writes grows by
    /// `tan(angle) / f_px` per pixel from its centre ([`super::depth_map::depth_growth_per_px`]).
    /// 0 = flat splats. Default 88 deg (a road 1.6 m below the camera up to 46 m ahead).
    pub max_incidence_deg: f64,
    /// How far behind the depth map a point may be and still be seen. Default 0.20 m + 2 % of the
    /// depth: with sloped splats the range part need not cover grazing surfaces (it was 5 % with
    /// flat ones). On the 200 m corridor (benches/README.md) 88 deg + 2 % leave 2.7 % of the truly
    /// visible points uncoloured (flat + 5 %: 6.3 %) and paint 0.57 % through (0.74 %); 87 deg + 5 %
    /// 2.6 % / 0.61 % but 1.1 % through on the 60 m ray-cast test (tests/integration/colorize.rs).
    /// Those corridor figures used object-level truth, which counts a point hidden by its own
    /// object (a box's side face, a pole's far side) as visible; with surface-level truth the
    /// default leaves 0.78 % uncoloured and paints 1.63 % through (benches/README.md, issue 13).
    pub depth_tolerance: DepthTolerance,
    /// false = naive projection without occlusion test (for comparisons only: paints through).
    pub depth_test: bool,
    /// Scale each image to the same mean luminance before sampling.
    pub normalize_exposure: bool,
    /// Solve one exposure gain per image by least squares over the points several images see
    /// ([`super::colorize_exposure`]) in a first pass over the input, and divide each image's
    /// colours by it (a second pass). Default off (doubles the run time). Only `colorize_file` (not `colorize_stream`).
    #[serde(default)]
    pub solve_exposure: bool,
    /// Back-face test ([`super::colorize_normals`]): a point whose PCA normal (oriented towards
    /// the scanner) faces away from a camera by more than this cosine (`n . v < -cos`, v the unit
    /// vector to the camera) is not visible to it. None = off (input without GPS times: off).
    /// Default `Some(0.0)`: on the 200 m corridor painted-through 1.22 % -> 0.64 %, visible-uncoloured
    /// 0.78 % -> 0.79 %, at about twice the run time (benches/README.md, issue 13 fourth pass).
    #[serde(default = "default_backface_min_cos")]
    pub backface_min_cos: Option<f64>,
    /// RGB (8-bit) of the points no image colours when the input has no RGB (input RGB is kept
    /// where there is one); their image id is `u32::MAX` ("none") either way. Default black.
    pub uncolored_rgb: [u8; 3],
}

impl Default for ColorizeOptions {
    fn default() -> Self {
        Self {
            policy: ColorPolicy::default(),
            chunk_points: 1 << 18,
            time_window_s: 4.0,
            occluder_window_s: 2.0,
            splat_radius_px: 3,
            max_incidence_deg: 88.0,
            depth_tolerance: DepthTolerance { absolute_m: 0.20, relative: 0.02 },
            depth_test: true,
            normalize_exposure: false,
            solve_exposure: false,
            backface_min_cos: default_backface_min_cos(),
            uncolored_rgb: [0; 3],
        }
    }
}

fn default_backface_min_cos() -> Option<f64> {
    Some(0.0)
}

impl ColorizeOptions {
    /// Seconds of scan on either side of a point its colour may depend on (read ahead and kept
    /// behind; a shard tile's time context): the time plus occluder windows, and at least the
    /// back-face test's normal window when that test is on.
    pub fn context_s(&self) -> f64 {
        let windows = self.time_window_s + self.occluder_window_s;
        if self.backface_min_cos.is_some() {
            windows.max(NORMAL_WINDOW_S)
        } else {
            windows
        }
    }
}

/// Errors for a zero chunk size and negative or non-finite windows, tolerances and angles.
pub fn check_options(options: &ColorizeOptions) -> Result<()> {
    let t = &options.depth_tolerance;
    let windows =
        [options.time_window_s, options.occluder_window_s, t.absolute_m, t.relative, options.max_incidence_deg];
    if options.backface_min_cos.is_some_and(|c| !(-1.0..=1.0).contains(&c)) {
        return Err(Error::InvalidInput("backface_min_cos must be within -1..=1".into()));
    }
    if options.solve_exposure && options.normalize_exposure {
        return Err(Error::InvalidInput("solve_exposure and normalize_exposure exclude each other".into()));
    }
    if options.chunk_points == 0 || !windows.iter().all(|w| w.is_finite() && *w >= 0.0) {
        return Err(Error::InvalidInput(
            "chunk_points must be > 0; time and occluder windows, depth tolerances and the incidence angle finite and >= 0".into(),
        ));
    }
    Ok(())
}
