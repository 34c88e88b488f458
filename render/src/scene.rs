//! What to draw (points and their colours) and how to look at it (plain matrices, no camera model).

use glam::{Mat4, Vec2, Vec3};

use crate::colormap::ColorMap;

/// How points are coloured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointColors<'a> {
    /// Every point the same RGBA colour.
    Uniform([u8; 4]),
    /// One RGB colour per point (same length as the positions).
    Rgb(&'a [[u8; 3]]),
    /// One scalar per point (height, intensity, time, ...) through a colour map; values are
    /// clamped to `[min, max]`; points whose value is NaN are not drawn.
    Scalar {
        /// One value per point (same length as the positions).
        values: &'a [f32],
        /// The colour map.
        map: ColorMap,
        /// Value drawn with the map's first colour.
        min: f32,
        /// Value drawn with the map's last colour.
        max: f32,
    },
}

/// A point cloud to draw. Positions are f32 metres **relative to a local origin chosen by the
/// caller** (subtract it in f64 before converting): mapping-frame coordinates such as UTM
/// northings (~4e6 m) lose decimetres in f32. Points with a non-finite coordinate are skipped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointScene<'a> {
    /// Point positions in the local frame ("world" in [`View::view_from_world`]).
    pub positions: &'a [[f32; 3]],
    /// Their colours.
    pub colors: PointColors<'a>,
}

/// Eye-dome lighting: darkens pixels whose neighbours are nearer, in log depth (Boucheny 2009),
/// so shape is readable without normals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EyeDomeLighting {
    /// Shade factor is `exp(-strength * 300 * mean(max(0, log2 d_centre - log2 d_neighbour)))`
    /// over the 8 neighbours (background neighbours count 0). The default 0.15 keeps slanted
    /// ground readable and outlines depth edges; larger values darken slopes too.
    pub strength: f32,
    /// Distance of the 8 neighbours sampled, pixels.
    pub radius_px: f32,
}

impl Default for EyeDomeLighting {
    fn default() -> Self {
        Self { strength: 0.15, radius_px: 1.5 }
    }
}

/// How to look at the scene. Matrices follow glam's right-handed conventions: view space has x
/// right, y up and looks down `-z`; `clip_from_view` maps depth to wgpu's [0, 1] (glam's `*_rh`
/// projections). Pixel (0, 0) is the top-left corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Image width, pixels.
    pub width_px: u32,
    /// Image height, pixels.
    pub height_px: u32,
    /// Local frame to view space.
    pub view_from_world: Mat4,
    /// View space to clip space (perspective or orthographic).
    pub clip_from_view: Mat4,
    /// Side of the square (or diameter of the disc) drawn per point, pixels.
    pub point_size_px: f32,
    /// Draw discs instead of squares.
    pub round_points: bool,
    /// Colour of pixels no point covers.
    pub background: [u8; 4],
    /// Eye-dome lighting, when wanted.
    pub eye_dome: Option<EyeDomeLighting>,
}

impl View {
    /// A perspective view: vertical field of view `fov_y_rad`, clipping at `near_m` and `far_m`.
    pub fn perspective(
        width_px: u32,
        height_px: u32,
        view_from_world: Mat4,
        fov_y_rad: f32,
        near_m: f32,
        far_m: f32,
    ) -> Self {
        let aspect = width_px.max(1) as f32 / height_px.max(1) as f32;
        Self::with_matrices(
            width_px,
            height_px,
            view_from_world,
            Mat4::perspective_rh(fov_y_rad, aspect, near_m, far_m),
        )
    }

    /// A perspective view from `eye_m` towards `target_m` with `up` (often +z in ENU frames; it
    /// must not be parallel to the view direction). Near and far planes are 1e-3 and 1e3 times
    /// the eye-target distance.
    pub fn look_at(width_px: u32, height_px: u32, eye_m: Vec3, target_m: Vec3, up: Vec3, fov_y_rad: f32) -> Self {
        let distance_m = (target_m - eye_m).length().max(1e-3);
        let view_from_world = Mat4::look_at_rh(eye_m, target_m, up);
        Self::perspective(width_px, height_px, view_from_world, fov_y_rad, distance_m * 1e-3, distance_m * 1e3)
    }

    /// An orthographic top view (looking down `-z`, +y up the image, +x to the right) centred on
    /// `center_m`, `metres_per_px` per pixel, showing heights in `[z_min_m, z_max_m]`. A point
    /// (x, y) lands at pixel `((x - cx) / m + w / 2, h / 2 - (y - cy) / m)`.
    pub fn top_orthographic(
        width_px: u32,
        height_px: u32,
        center_m: Vec2,
        metres_per_px: f32,
        z_min_m: f32,
        z_max_m: f32,
    ) -> Self {
        // The eye sits 1 m above the top; the far plane 1 m below the bottom, so both ends draw.
        let eye_z_m = z_max_m + 1.0;
        let view_from_world = Mat4::from_translation(Vec3::new(-center_m.x, -center_m.y, -eye_z_m));
        let half_w = width_px as f32 * metres_per_px * 0.5;
        let half_h = height_px as f32 * metres_per_px * 0.5;
        let far_m = (z_max_m - z_min_m).max(0.0) + 2.0;
        let clip_from_view = Mat4::orthographic_rh(-half_w, half_w, -half_h, half_h, 0.5, far_m);
        Self::with_matrices(width_px, height_px, view_from_world, clip_from_view)
    }

    /// A view from plain matrices, 3 px square points on a black opaque background.
    pub fn with_matrices(width_px: u32, height_px: u32, view_from_world: Mat4, clip_from_view: Mat4) -> Self {
        Self {
            width_px,
            height_px,
            view_from_world,
            clip_from_view,
            point_size_px: 3.0,
            round_points: false,
            background: [0, 0, 0, 255],
            eye_dome: None,
        }
    }

    /// Clip space from the local frame (what the shader applies).
    pub fn clip_from_world(&self) -> Mat4 {
        self.clip_from_view * self.view_from_world
    }

    /// Where `point_m` lands in the image (pixel coordinates, continuous: the centre of pixel
    /// (i, j) is (i + 0.5, j + 0.5)) and its depth in [0, 1]; None behind the eye.
    pub fn project_px(&self, point_m: Vec3) -> Option<(Vec2, f32)> {
        let clip = self.clip_from_world() * point_m.extend(1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        let x = (ndc.x * 0.5 + 0.5) * self.width_px as f32;
        let y = (0.5 - ndc.y * 0.5) * self.height_px as f32;
        Some((Vec2::new(x, y), ndc.z))
    }
}
