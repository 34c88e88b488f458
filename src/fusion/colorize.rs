//! Streaming colorization: LAS/LAZ in, per image depth-tested bilinear colour, LAS/LAZ out with RGB.
//!
//! Per chunk of points (bounded memory whatever the corridor length): candidate images by time
//! window, then per image (ascending id) project the chunk and run `visibility_sample` (GPU kernel
//! or CPU twin, see [`super::visibility`]) against the image's depth map: the points within
//! `time_window_s` of the image, in view, unmasked and not behind the map (DepthTolerance) get the
//! bilinear colour, which feeds [`PointColor`] under the policy on the CPU. Each image's depth map
//! is built once, from every point scanned within `occluder_window_s` of it (read ahead and kept
//! behind in [`super::colorize_occluders`]), so for time-ordered input the answer does not depend
//! on the chunk size or thread count. Input without GPS times falls back to the chunk and its two
//! neighbours as occluders (then the chunk size matters).

use std::collections::{BTreeSet, VecDeque};
use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;

pub use super::colorize_summary::ColorizeSummary;

use super::colorize_bins::{bin_ranges, bin_slices};
use super::colorize_blend::{rgb_u16_of, ColorPolicy, NearestViews, Observation, PointColor, UNCOLORED_IMAGE_ID};
use super::colorize_diagnosis::{diagnose, PointExtent, DIAGNOSE_BELOW_COLORED_FRACTION};
use super::colorize_images::ImageCache;
use super::colorize_occluders::{droppable, project_occluders, read_ahead_done, BufferedChunk, DepthCache};
use super::depth_map::{depth_growth_per_px, DepthTolerance, ImageView};
use super::image_catalog::ImageCatalog;
use super::visibility::{sample_view, splat_view_depth, DeviceImages, SamplingBackend, SamplingPipelines};
use crate::gpu::{GpuContext, ResolvedBackend};
use crate::io::{
    with_read_ahead, with_write_behind, ExtraField, ExtraValues, LasWriter, PointChunk, READ_AHEAD_CHUNKS,
    WRITE_BEHIND_CHUNKS,
};
use crate::kernels::visibility_sample::STATUS_VISIBLE;
use crate::project::Project;
use crate::{Error, Result};

pub use super::colorize_output::{colorize_write_options, IMAGE_ID_FIELD, VIEW_COUNT_FIELD};

/// Colorize options; `Default` is what `georay colorize` uses (serialized in shard plans).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ColorizeOptions {
    /// Image choice / blend policy.
    pub policy: ColorPolicy,
    /// Points per streamed chunk (peak memory is the chunks of the occluder window, one read ahead
    /// and one being written, plus the window's images and depth maps; the answer does not depend
    /// on it). Default 2^18: 450 MiB peak on the 200 m corridor (2^20: 782 MiB; 100,000: 334 MiB),
    /// same output bytes.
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
            uncolored_rgb: [0; 3],
        }
    }
}

/// Colorize `input` (LAS/LAZ or any point format georay reads) with `project`'s images into
/// `output` (.las/.laz, written atomically). Projection, depth splatting and visibility sampling
/// run where `backend` says (its kernel device, or the CPU twins); no device is opened here.
/// `progress(points_done, points_total)` is called per chunk.
pub fn colorize_file(
    project: &Project,
    input: &Path,
    output: &Path,
    options: &ColorizeOptions,
    backend: ResolvedBackend,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<ColorizeSummary> {
    check_options(options)?;
    // Decoding the next chunk and encoding the last overlap the colouring (same bytes, in order).
    with_read_ahead(input, options.chunk_points, READ_AHEAD_CHUNKS, |reader| {
        let total = reader.point_count;
        let writer = LasWriter::create(output, colorize_write_options(reader.las_info.as_ref()))?;
        let mut next = |_: usize| Ok(reader.next_chunk()?.map(|points| StreamChunk { points, color: true }));
        let (summary, _) = with_write_behind(writer, WRITE_BEHIND_CHUNKS, |emit| {
            colorize_stream(project, &mut next, emit, options, backend, total, progress)
        })?;
        Ok(summary)
    })
}

/// Errors for a zero chunk size and negative or non-finite windows, tolerances and angles.
pub fn check_options(options: &ColorizeOptions) -> Result<()> {
    let t = &options.depth_tolerance;
    let windows =
        [options.time_window_s, options.occluder_window_s, t.absolute_m, t.relative, options.max_incidence_deg];
    if options.chunk_points == 0 || !windows.iter().all(|w| w.is_finite() && *w >= 0.0) {
        return Err(Error::InvalidInput(
            "chunk_points must be > 0; time and occluder windows, depth tolerances and the incidence angle finite and >= 0".into(),
        ));
    }
    Ok(())
}

/// A chunk read by [`colorize_stream`]: points in input order and whether to colour and emit them
/// (`color: false`: occluder context only, as a tile's buffer).
#[derive(Debug, Clone)]
pub struct StreamChunk {
    pub points: PointChunk,
    pub color: bool,
}

/// The engine of [`colorize_file`]: `next(max_points)` yields time-ordered chunks (None at the
/// end), `emit` takes each coloured chunk in order. For time-ordered input a point's colour
/// depends only on the points within `time_window_s + occluder_window_s` of its time, never on
/// the chunking, so a tile that feeds its points plus that much context (as `color: false` chunks)
/// emits the same colours as the whole run. `total_points` feeds `progress` only.
pub fn colorize_stream(
    project: &Project,
    next: &mut dyn FnMut(usize) -> Result<Option<StreamChunk>>,
    emit: &mut dyn FnMut(PointChunk) -> Result<()>,
    options: &ColorizeOptions,
    backend: ResolvedBackend,
    total_points: u64,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<ColorizeSummary> {
    let started = Instant::now();
    check_options(options)?;
    let trajectory = super::sensors::project_trajectory(project)?;
    let catalogue = ImageCatalog::for_colorize(project, &trajectory)?;
    let ctx = backend.kernel_device();
    let pipelines = ctx.map(SamplingPipelines::new).transpose()?;
    let gpu = ctx.zip(pipelines.as_ref());
    let mut run = Run {
        catalogue: &catalogue,
        cache: ImageCache::default(),
        device_images: DeviceImages::default(),
        depth_maps: DepthCache::default(),
        options,
        gpu,
        used: BTreeSet::new(),
        summary: ColorizeSummary::default(),
    };
    run.summary.images_outside_trajectory = catalogue.images_outside_trajectory as u64;
    run.summary.images_in_project = catalogue.images.len() as u64 + run.summary.images_outside_trajectory;
    // Chunks read but not yet written, and every read chunk some later image may need as occluders.
    let (mut pending, mut context) = (VecDeque::<StreamChunk>::new(), VecDeque::<BufferedChunk>::new());
    let ahead_s = options.time_window_s + options.occluder_window_s;
    let (mut eof, mut extent) = (false, PointExtent::new(&trajectory));
    loop {
        while !eof && (pending.is_empty() || !read_ahead_done(&context, context.len() - pending.len(), ahead_s)) {
            match next(options.chunk_points)? {
                Some(chunk) => {
                    let buffered = BufferedChunk::new(&chunk.points);
                    if chunk.color {
                        extent.add(&chunk.points.positions_m, buffered.span_s);
                    }
                    context.push_back(buffered);
                    pending.push_back(chunk);
                }
                None => eof = true,
            }
        }
        let at = context.len() - pending.len();
        let Some(chunk) = pending.pop_front() else { break };
        if chunk.color {
            let colored = run.color_chunk(&context, at, &chunk.points)?;
            emit(colored)?;
            run.summary.points_in += chunk.points.len() as u64;
            progress(run.summary.points_in, total_points);
        }
        let drop = droppable(&context, at + 1, ahead_s).min(at + 1);
        context.drain(..drop);
    }
    let mut s = run.summary;
    s.images_used = run.used.len() as u64;
    s.images_undecodable = run.cache.undecodable_count();
    s.points_uncolored = s.points_in - s.points_colored;
    s.elapsed_s = started.elapsed().as_secs_f64();
    s.points_per_s = s.points_in as f64 / s.elapsed_s.max(1e-9);
    s.visibility_tests_per_s = s.visibility_tests as f64 / s.elapsed_s.max(1e-9);
    s.backend = if gpu.is_some() { "gpu" } else { "cpu" }.into();
    s.policy = options.policy;
    s.depth_test = options.depth_test;
    if s.colored_fraction() < DIAGNOSE_BELOW_COLORED_FRACTION {
        s.diagnosis = Some(diagnose(&extent, &trajectory, &catalogue, options.time_window_s));
    }
    Ok(s)
}

struct Run<'a> {
    catalogue: &'a ImageCatalog,
    cache: ImageCache,
    /// GPU copies of the cached images (empty on the CPU backend).
    device_images: DeviceImages,
    /// Each image's depth map, built once while it is a candidate.
    depth_maps: DepthCache,
    options: &'a ColorizeOptions,
    gpu: Option<(&'a GpuContext, &'a SamplingPipelines)>,
    used: BTreeSet<u32>,
    summary: ColorizeSummary,
}

impl Run<'_> {
    /// Colour `cur`, which is `context[at]`; the rest of `context` is occluder context.
    fn color_chunk(&mut self, context: &VecDeque<BufferedChunk>, at: usize, cur: &PointChunk) -> Result<PointChunk> {
        self.summary.chunks += 1;
        let Some(buffered) = context.get(at) else {
            return Err(Error::InvalidInput(format!("chunk {at} is not buffered")));
        };
        let (binned, span) = (&buffered.binned, buffered.span_s);
        let candidates = self.catalogue.candidates(span, self.options.time_window_s);
        if candidates.is_empty() {
            self.summary.chunks_without_images += 1;
            tracing::warn!(chunk = self.summary.chunks, "no image timestamp within the chunk's time window");
        }
        self.cache.retain(&candidates);
        // Every candidate decoded at once, in parallel (PNG decoding is serial per image).
        self.cache.decode_ahead(self.catalogue, &candidates, self.options.normalize_exposure);
        self.device_images.retain(&candidates);
        self.depth_maps.retain(&candidates);
        if span.is_none() {
            // Without times the occluders are this chunk and its neighbours: maps are per chunk.
            self.depth_maps.clear();
        }
        // Colours in `binned` order; scattered back to the chunk's order at the end.
        let o = self.options;
        let mut sorted_colors = vec![PointColor::default(); cur.len()];
        let medoid = o.policy == ColorPolicy::Medoid;
        let needs_angle = matches!(o.policy, ColorPolicy::BestAngle | ColorPolicy::Weighted);
        let mut sorted_views = if medoid { vec![NearestViews::default(); cur.len()] } else { Vec::new() };
        let (mut scratch, mut projected) = (Vec::new(), Vec::new());
        let times = buffered.times_s.as_deref();
        for id in candidates {
            let Some(im) = self.catalogue.images.get(id as usize) else { continue };
            let camera = &self.catalogue.cameras[im.camera_index].camera;
            let project_gpu = self.gpu.map(|(c, p)| (c, p.splat.project_pipeline()));
            let view = ImageView::new(camera, &im.camera_from_world)?;
            projected.clear();
            let kept = view.project_bins(project_gpu, binned, &mut scratch, &mut projected)?;
            // Frustum test before decoding: skip images none of the chunk's points fall in.
            if !projected.iter().any(|p| p.code == 0) {
                continue;
            }
            let Some(img) = self.cache.get(self.catalogue, id, o.normalize_exposure) else { continue };
            let backend = match self.gpu {
                Some((ctx, pipelines)) => {
                    let image = self.device_images.get_or_upload(ctx, pipelines, id, img)?;
                    SamplingBackend::Gpu { ctx, pipelines, image }
                }
                None => SamplingBackend::Cpu,
            };
            let depth = if o.depth_test {
                Some(self.depth_maps.get_or_build(id, || {
                    let mut occluders = Vec::new();
                    let (t, w) = (im.trajectory_time_s, o.occluder_window_s);
                    let chunks = context.range(at.saturating_sub(1)..context.len().min(at + 2));
                    match span {
                        Some(_) => {
                            project_occluders(&view, project_gpu, context.iter(), t, w, &mut scratch, &mut occluders)?
                        }
                        None => project_occluders(&view, project_gpu, chunks, t, w, &mut scratch, &mut occluders)?,
                    }
                    let growth = depth_growth_per_px(camera, o.max_incidence_deg);
                    splat_view_depth(backend, camera, &occluders, o.splat_radius_px, growth)
                })?)
            } else {
                None
            };
            let samples = sample_view(backend, camera, img, &projected, depth, &o.depth_tolerance)?;
            let ranges = bin_ranges(binned, &kept);
            let jobs = bin_slices(&mut sorted_colors, binned, &kept);
            let view_jobs = bin_slices(&mut sorted_views, binned, &kept);
            let (tests, seen) = jobs
                .into_par_iter()
                .zip(view_jobs)
                .zip(ranges)
                .map(|((colors, views), (start, offset, len))| {
                    let proj = &projected[offset..offset + len];
                    let samples = &samples[offset..offset + len];
                    let mut counts = (0u64, 0u64);
                    for (k, ((pc, p), sample)) in colors.iter_mut().zip(proj).zip(samples).enumerate() {
                        let j = start + k;
                        let time_gap_s = times.map(|t| (t[j] - im.trajectory_time_s).abs());
                        // Per point, not per chunk, so the chunking does not change the candidates.
                        if p.code != 0 || time_gap_s.is_some_and(|g| g.is_nan() || g > o.time_window_s) {
                            continue;
                        }
                        counts.0 += 1;
                        if sample.status != STATUS_VISIBLE {
                            continue;
                        }
                        counts.1 += 1;
                        let in_camera = im.camera_from_world.transform_point(binned.positions_m[j]);
                        let range_m = in_camera.length();
                        // Only the angle policies read the off-axis angle (acos was 5 % of a run).
                        let off_axis_rad = if needs_angle {
                            (in_camera.z / range_m.max(1e-12)).clamp(-1.0, 1.0).acos()
                        } else {
                            f64::NAN
                        };
                        let rgb = sample.rgb;
                        let seen = Observation { image_id: id, rgb, time_gap_s, range_m, off_axis_rad };
                        pc.add(o.policy, &seen);
                        if let Some(v) = views.get_mut(k) {
                            v.add_ranked(&seen, time_gap_s.is_none_or(|g| g <= o.occluder_window_s));
                        }
                    }
                    counts
                })
                .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
            self.summary.visibility_tests += tests;
            if seen > 0 {
                self.used.insert(id);
            }
        }
        // Scatter back to the chunk's order; uncoloured points keep the input's RGB where it has one.
        let n = cur.len();
        let fallback = o.uncolored_rgb.map(|c| u16::from(c) * 257);
        let mut rgb: Vec<[u16; 3]> = cur.rgb_u16.clone().unwrap_or_else(|| vec![fallback; n]);
        let (mut image_id, mut view_count) = (vec![UNCOLORED_IMAGE_ID; n], vec![0u16; n]);
        for (j, (&i, c)) in binned.order.iter().zip(&sorted_colors).enumerate() {
            view_count[i] = c.view_count;
            let chosen = match sorted_views.get(j).and_then(NearestViews::medoid) {
                Some((id, medoid_rgb)) => Some((id, rgb_u16_of(medoid_rgb))),
                None => c.is_colored().then(|| (c.image_id, c.rgb_u16())),
            };
            if let Some((id, color)) = chosen {
                (image_id[i], rgb[i]) = (id, color);
            }
        }
        self.summary.points_colored += image_id.iter().filter(|&&id| id != UNCOLORED_IMAGE_ID).count() as u64;
        let mut out = cur.clone();
        out.rgb_u16 = Some(rgb);
        out.extra.retain(|f| f.name != IMAGE_ID_FIELD && f.name != VIEW_COUNT_FIELD);
        out.extra.push(ExtraField::new(IMAGE_ID_FIELD, ExtraValues::U32(image_id)));
        out.extra.push(ExtraField::new(VIEW_COUNT_FIELD, ExtraValues::U16(view_count)));
        Ok(out)
    }
}
