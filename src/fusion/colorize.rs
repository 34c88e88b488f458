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

pub use super::colorize_options::{check_options, ColorizeOptions};
pub use super::colorize_summary::ColorizeSummary;

use super::colorize_bins::{bin_ranges, bin_slices};
use super::colorize_blend::{ColorPolicy, NearestViews, Observation, PointColor};
use super::colorize_diagnosis::{diagnose, PointExtent, DIAGNOSE_BELOW_COLORED_FRACTION};
use super::colorize_exposure::{usable_luma, Exposure, ExposurePairs, LumaObservation, SAMPLE_EVERY_POINTS};
use super::colorize_images::ImageCache;
use super::colorize_normals::{chunk_normals, faces_away, ScannerPath};
use super::colorize_occluders::{
    droppable, project_occluders, read_ahead_done, release_normal_grids, BufferedChunk, DepthCache,
};
use super::depth_map::{depth_growth_per_px, ImageView};
use super::image_catalog::ImageCatalog;
use super::visibility::{sample_view, splat_view_depth, DeviceImages, SamplingBackend, SamplingPipelines};
use crate::gpu::{GpuContext, ResolvedBackend};
use crate::io::{with_read_ahead, with_write_behind, LasWriter, PointChunk, READ_AHEAD_CHUNKS, WRITE_BEHIND_CHUNKS};
use crate::kernels::visibility_sample::STATUS_VISIBLE;
use crate::project::Project;
use crate::{Error, Result};

use super::colorize_output::colored_chunk;
pub use super::colorize_output::{colorize_write_options, IMAGE_ID_FIELD, VIEW_COUNT_FIELD};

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
    let exposure = if options.solve_exposure {
        // A first pass collects luminance over the images' shared points and solves the gains.
        let (first, stage) = with_read_ahead(input, options.chunk_points, READ_AHEAD_CHUNKS, |reader| {
            let total = reader.point_count;
            let mut next = |_: usize| Ok(reader.next_chunk()?.map(|points| StreamChunk { points, color: true }));
            let pass = Pass { next: &mut next, emit: &mut |_| Ok(()), total_points: total, progress: &mut *progress };
            stream_with(project, pass, options, backend, Exposure::Collect(ExposurePairs::default()))
        })?;
        tracing::info!(images = first.images_used, "exposure gains solved");
        stage
    } else {
        Exposure::Off
    };
    with_read_ahead(input, options.chunk_points, READ_AHEAD_CHUNKS, |reader| {
        let total = reader.point_count;
        let writer = LasWriter::create(output, colorize_write_options(reader.las_info.as_ref()))?;
        let mut next = |_: usize| Ok(reader.next_chunk()?.map(|points| StreamChunk { points, color: true }));
        let ((mut summary, exposure), _) = with_write_behind(writer, WRITE_BEHIND_CHUNKS, |emit| {
            let pass = Pass { next: &mut next, emit, total_points: total, progress };
            stream_with(project, pass, options, backend, exposure)
        })?;
        if let Exposure::Apply(solution) = exposure {
            summary.exposure = Some(solution);
        }
        Ok(summary)
    })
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
/// depends only on the points within [`ColorizeOptions::context_s`] of its time, never on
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
    if options.solve_exposure {
        return Err(Error::InvalidInput("solve_exposure reads the input twice: use colorize_file".into()));
    }
    let pass = Pass { next, emit, total_points, progress };
    stream_with(project, pass, options, backend, Exposure::Off).map(|(s, _)| s)
}

/// The streams of one pass: chunks in, coloured chunks out, progress.
struct Pass<'a> {
    next: &'a mut dyn FnMut(usize) -> Result<Option<StreamChunk>>,
    emit: &'a mut dyn FnMut(PointChunk) -> Result<()>,
    total_points: u64,
    progress: &'a mut dyn FnMut(u64, u64),
}

/// [`colorize_stream`] with an exposure stage (returned, solved, after a collecting pass).
fn stream_with(
    project: &Project,
    pass: Pass<'_>,
    options: &ColorizeOptions,
    backend: ResolvedBackend,
    exposure: Exposure,
) -> Result<(ColorizeSummary, Exposure)> {
    let started = Instant::now();
    check_options(options)?;
    let trajectory = super::sensors::project_trajectory(project)?;
    let catalogue = ImageCatalog::for_colorize(project, &trajectory)?;
    let ctx = backend.kernel_device();
    let pipelines = ctx.map(SamplingPipelines::new).transpose()?;
    let gpu = ctx.zip(pipelines.as_ref());
    let lever_arm_m = project.lidars.first().map_or(glam::DVec3::ZERO, |l| l.mounting.mounting().lever_arm_m);
    let mut run = Run {
        scanner: ScannerPath { trajectory: &trajectory, lever_arm_m },
        catalogue: &catalogue,
        cache: ImageCache::default(),
        device_images: DeviceImages::default(),
        depth_maps: DepthCache::default(),
        options,
        gpu,
        used: BTreeSet::new(),
        summary: ColorizeSummary::default(),
        exposure,
    };
    run.summary.images_outside_trajectory = catalogue.images_outside_trajectory as u64;
    run.summary.images_in_project = catalogue.images.len() as u64 + run.summary.images_outside_trajectory;
    // Chunks read but not yet written, and every read chunk some later image may need as occluders.
    let (mut pending, mut context) = (VecDeque::<StreamChunk>::new(), VecDeque::<BufferedChunk>::new());
    let ahead_s = options.context_s();
    let (mut eof, mut extent) = (false, PointExtent::new(&trajectory));
    loop {
        while !eof && (pending.is_empty() || !read_ahead_done(&context, context.len() - pending.len(), ahead_s)) {
            match (pass.next)(options.chunk_points)? {
                Some(mut chunk) => {
                    let buffered = BufferedChunk::new(&chunk.points);
                    if chunk.color {
                        extent.add(&chunk.points.positions_m, buffered.span_s);
                    }
                    // The buffered copy holds the positions until the chunk is coloured (memory:
                    // ~10 chunks wait here).
                    chunk.points.positions_m = Vec::new();
                    context.push_back(buffered);
                    pending.push_back(chunk);
                }
                None => eof = true,
            }
        }
        let at = context.len() - pending.len();
        let Some(chunk) = pending.pop_front() else { break };
        if chunk.color {
            let mut points = chunk.points;
            points.positions_m = context.get(at).map(BufferedChunk::positions_in_chunk_order).unwrap_or_default();
            let n = points.len() as u64;
            let colored = run.color_chunk(&context, at, points)?;
            (pass.emit)(colored)?;
            run.summary.points_in += n;
            (pass.progress)(run.summary.points_in, pass.total_points);
        }
        release_normal_grids(&mut context, at + 1);
        let drop = droppable(&context, at + 1, ahead_s).min(at + 1);
        context.drain(..drop);
    }
    let mut s = std::mem::take(&mut run.summary);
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
    let exposure = match run.exposure {
        Exposure::Collect(pairs) => {
            let mut solution = pairs.solve(catalogue.images.len());
            solution.images = catalogue
                .images
                .iter()
                .map(|im| format!("{}/{}", catalogue.cameras[im.camera_index].name, im.image))
                .collect();
            Exposure::Apply(solution)
        }
        other => other,
    };
    Ok((s, exposure))
}

struct Run<'a> {
    scanner: ScannerPath<'a>,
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
    exposure: Exposure,
}

impl Run<'_> {
    /// Colour `cur`, which is `context[at]`; the rest of `context` is occluder context.
    fn color_chunk(&mut self, context: &VecDeque<BufferedChunk>, at: usize, cur: PointChunk) -> Result<PointChunk> {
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
        let first_point = self.summary.points_in;
        let collect = matches!(self.exposure, Exposure::Collect(_));
        let mut lumas = Vec::new();
        let normals = match (o.backface_min_cos, span) {
            (Some(_), Some(_)) => chunk_normals(&context.iter().collect::<Vec<_>>(), at, &self.scanner),
            _ => Vec::new(),
        };
        let min_cos = o.backface_min_cos.unwrap_or(1.0);
        for &id in &candidates {
            let Some(im) = self.catalogue.images.get(id as usize) else { continue };
            let camera = &self.catalogue.cameras[im.camera_index].camera;
            let project_gpu = self.gpu.map(|(c, p)| (c, p.splat.project_pipeline()));
            let view = ImageView::new(camera, &im.camera_from_world)?;
            projected.clear();
            // Only the points that may lie within the time window of the image are projected.
            let bins = buffered.bins_within(im.trajectory_time_s, o.time_window_s);
            let kept = view.project_bin_list(project_gpu, &binned.positions_m, &bins, &mut scratch, &mut projected)?;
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
            let ranges = bin_ranges(&bins, &kept);
            let jobs = bin_slices(&mut sorted_colors, &bins, &kept);
            let view_jobs = bin_slices(&mut sorted_views, &bins, &kept);
            // Exposure: the first pass samples every SAMPLE_EVERY_POINTS-th input point's luma, the
            // second divides this image's colours by its solved gain.
            let inv_gain = match &self.exposure {
                Exposure::Apply(s) => s.gains.get(id as usize).map_or(1.0, |g| (1.0 / g) as f32),
                _ => 1.0,
            };
            let cam_m = im.camera_from_world.inverse().translation;
            let per_bin: Vec<((u64, u64), Vec<LumaObservation>)> = jobs
                .into_par_iter()
                .zip(view_jobs)
                .zip(ranges)
                .map(|((colors, views), (start, offset, len))| {
                    let proj = &projected[offset..offset + len];
                    let samples = &samples[offset..offset + len];
                    let mut counts = (0u64, 0u64);
                    let mut lumas = Vec::new();
                    for (k, ((pc, p), sample)) in colors.iter_mut().zip(proj).zip(samples).enumerate() {
                        let j = start + k;
                        let time_gap_s = times.map(|t| (t[j] - im.trajectory_time_s).abs());
                        // Per point, not per chunk, so the chunking does not change the candidates.
                        if p.code != 0 || time_gap_s.is_some_and(|g| g.is_nan() || g > o.time_window_s) {
                            continue;
                        }
                        counts.0 += 1;
                        if sample.status != STATUS_VISIBLE
                            || normals.get(j).is_some_and(|n| faces_away(*n, binned.positions_m[j], cam_m, min_cos))
                        {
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
                        let point = first_point + u64::from(binned.order[j]);
                        if collect && point % SAMPLE_EVERY_POINTS == 0 {
                            if let Some(luma) = usable_luma(sample.rgb) {
                                lumas.push(LumaObservation { point, image_id: id, luma });
                            }
                        }
                        let rgb = sample.rgb.map(|c| c * inv_gain);
                        let seen = Observation { image_id: id, rgb, time_gap_s, range_m, off_axis_rad };
                        pc.add(o.policy, &seen);
                        if let Some(v) = views.get_mut(k) {
                            v.add_ranked(&seen, time_gap_s.is_none_or(|g| g <= o.occluder_window_s));
                        }
                    }
                    (counts, lumas)
                })
                .collect();
            let (mut tests, mut seen) = (0, 0);
            for ((t, v), l) in per_bin {
                (tests, seen) = (tests + t, seen + v);
                lumas.extend(l);
            }
            self.summary.visibility_tests += tests;
            if seen > 0 {
                self.used.insert(id);
            }
        }
        if let Exposure::Collect(pairs) = &mut self.exposure {
            pairs.add(lumas);
            pairs.close_unused(&candidates);
        }
        let (out, colored) = colored_chunk(cur, &binned.order, &sorted_colors, &sorted_views, o.uncolored_rgb);
        self.summary.points_colored += colored;
        Ok(out)
    }
}
