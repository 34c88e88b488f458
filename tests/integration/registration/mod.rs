//! Registration: voxel-hash nearest neighbours vs brute force and kiddo, ICP on synthetic clouds with
//! known transforms, the point-to-point fallback, bad input, determinism and the real koide pair.

use georay::geometry::pose_from_matrix_text;
use georay::geometry::Pose;
use georay::gpu::ResolvedBackend;
use georay::reference::nearest::{brute_force_nearest, KdTreeReference};
use georay::registration::{
    estimate_normals, icp, IcpConfig, IcpMethod, IcpTarget, MultiScaleConfig, NormalConfig, RegistrationResult,
    VoxelHashGrid,
};
use georay::Error;
use glam::{DQuat, DVec3, EulerRot};

use crate::common::shared_data;

mod backends;
mod basin;
mod cli;
mod failure;
mod gpu_icp;
mod preprocess;

/// Multi-scale registration on the CPU, its result only.
fn register(
    source_m: &[DVec3],
    target_m: &[DVec3],
    init: Pose,
    config: &MultiScaleConfig,
) -> georay::Result<RegistrationResult> {
    georay::registration::register(source_m, target_m, init, config, ResolvedBackend::cpu()).map(|r| r.result)
}

/// Synthetic recovery bounds (the 1e-4 m / 1e-3 deg).
const SYNTHETIC_TRANSLATION_TOL_M: f64 = 1e-4;
const SYNTHETIC_ROTATION_TOL_DEG: f64 = 1e-3;
/// Real-pair bounds against `T_target_source.txt`.
const KOIDE_TRANSLATION_TOL_M: f64 = 0.05;
const KOIDE_ROTATION_TOL_DEG: f64 = 0.5;

/// Deterministic uniform numbers in [0, 1) (64-bit LCG, top 53 bits).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A room-like scene: floor, two walls, a tilted ramp and a box, about 6k points.
fn scene() -> Vec<DVec3> {
    let mut rng = Lcg(7);
    let mut pts = Vec::new();
    for _ in 0..2000 {
        pts.push(DVec3::new(rng.next() * 20.0 - 10.0, rng.next() * 16.0 - 8.0, -1.5));
    }
    for _ in 0..1200 {
        pts.push(DVec3::new(10.0, rng.next() * 16.0 - 8.0, rng.next() * 4.0 - 1.5));
        pts.push(DVec3::new(rng.next() * 20.0 - 10.0, 8.0, rng.next() * 4.0 - 1.5));
    }
    for _ in 0..800 {
        let (u, v) = (rng.next() * 4.0, rng.next() * 3.0);
        pts.push(DVec3::new(-6.0 + u, -5.0 + v, -1.5 + 0.4 * u));
    }
    for _ in 0..800 {
        let (u, v) = (rng.next() * 2.0, rng.next() * 2.0);
        match (rng.next() * 3.0) as u32 {
            0 => pts.push(DVec3::new(2.0 + u, 1.0 + v, 0.5)),
            1 => pts.push(DVec3::new(2.0, 1.0 + u, -1.5 + v)),
            _ => pts.push(DVec3::new(2.0 + u, 1.0, -1.5 + v)),
        }
    }
    pts
}

fn truth() -> Pose {
    Pose::new(
        DQuat::from_euler(EulerRot::ZYX, 3f64.to_radians(), -1.5f64.to_radians(), 1f64.to_radians()),
        DVec3::new(0.3, -0.2, 0.1),
    )
}

/// `(translation error m, rotation error deg)` of `estimate` against `reference`.
fn pose_error(estimate: &Pose, reference: &Pose) -> (f64, f64) {
    let d = reference.inverse() * *estimate;
    (d.translation.length(), d.rotation.angle_between(DQuat::IDENTITY).to_degrees())
}

/// Target = scene, source = the same points seen from the source frame.
fn synthetic_pair() -> (Vec<DVec3>, Vec<DVec3>, Pose) {
    let target = scene();
    let target_from_source = truth();
    let source_from_target = target_from_source.inverse();
    let source = target.iter().map(|&p| source_from_target * p).collect();
    (source, target, target_from_source)
}

#[test]
fn nn_grid_indices_match_brute_force_on_near_and_far_queries() {
    let mut rng = Lcg(11);
    let mut cloud: Vec<DVec3> =
        (0..3000).map(|_| DVec3::new(rng.next(), rng.next(), rng.next()) * 10.0 - 5.0).collect();
    // Exact duplicates and a lattice make distance ties.
    cloud.extend_from_within(..50);
    cloud.extend((0..27).map(|i| DVec3::new((i % 3) as f64, ((i / 3) % 3) as f64, (i / 9) as f64) * 0.25 + 6.0));
    let radius_m = 0.4;
    let grid = VoxelHashGrid::new(&cloud, radius_m).expect("grid");
    let kd = KdTreeReference::new(&cloud).expect("kd-tree");
    let mut queries: Vec<DVec3> = cloud.iter().step_by(7).copied().collect();
    queries.extend(cloud.iter().step_by(5).map(|&p| p + DVec3::new(rng.next(), rng.next(), rng.next()) * 0.3 - 0.15));
    queries.extend((0..300).map(|_| DVec3::new(rng.next(), rng.next(), rng.next()) * 40.0 - 20.0));
    queries.push(DVec3::new(6.125, 6.125, 6.125)); // equidistant from 8 lattice points
    let (mut hits, mut ties) = (0, 0);
    for (qi, &q) in queries.iter().enumerate() {
        let got = grid.nearest(q);
        let want = brute_force_nearest(&cloud, q, radius_m);
        match (got, want) {
            (None, None) => {
                assert!(kd.nearest(q).distance_sq_m2 > radius_m * radius_m, "query {qi}: kd-tree has a hit")
            }
            (Some(g), Some(w)) => {
                hits += 1;
                assert_eq!(g.distance_sq_m2.to_bits(), w.distance_sq_m2.to_bits(), "query {qi}: distance");
                assert_eq!(g.distance_sq_m2, kd.nearest(q).distance_sq_m2, "query {qi}: kd-tree distance");
                if g.index != w.index {
                    // A tie is allowed only when both indices are truly at the same distance.
                    let dg = (q - cloud[g.index as usize]).length_squared();
                    assert_eq!(dg, w.distance_sq_m2, "query {qi}: index {} vs {}", g.index, w.index);
                    ties += 1;
                }
            }
            _ => panic!("query {qi}: grid {got:?} vs brute force {want:?}"),
        }
    }
    assert!(hits > queries.len() / 2, "only {hits} hits");
    assert_eq!(ties, 0, "both take the smallest index at a tie");
    let tied_queries = queries
        .iter()
        .filter(|&&q| {
            let best = brute_force_nearest(&cloud, q, radius_m).map(|b| b.distance_sq_m2);
            best.is_some_and(|d| cloud.iter().filter(|&&p| (q - p).length_squared() == d).count() > 1)
        })
        .count();
    assert!(tied_queries >= 5, "the query set must exercise exact ties, has {tied_queries}");
    let batch = grid.nearest_all(&queries);
    assert!(batch.iter().zip(&queries).all(|(b, &q)| *b == grid.nearest(q)));
}

#[test]
fn nn_clearance_bounds_every_other_point_from_below() {
    // The clearance certifies cached correspondences: no target point but the answer may be nearer.
    let mut rng = Lcg(23);
    let mut cloud: Vec<DVec3> =
        (0..2000).map(|_| DVec3::new(rng.next(), rng.next(), rng.next() * 0.2) * 8.0 - 4.0).collect();
    cloud.extend_from_within(..20); // duplicates: the clearance of their queries must be the answer's distance
    let radius_m = 0.5;
    let grid = VoxelHashGrid::new(&cloud, radius_m).expect("grid");
    let mut queries: Vec<DVec3> = cloud.iter().step_by(3).map(|&p| p + DVec3::splat(0.01)).collect();
    queries.extend(cloud[..20].iter().copied());
    queries.extend((0..400).map(|_| DVec3::new(rng.next(), rng.next(), rng.next()) * 10.0 - 5.0));
    let (mut useful, mut checked) = (0, 0);
    for (qi, &q) in queries.iter().enumerate() {
        let (hit, clearance_m) = grid.nearest_with_clearance(q);
        assert_eq!(hit, grid.nearest(q), "query {qi}: same answer as the plain search");
        assert!(clearance_m.is_finite() && clearance_m >= 0.0, "query {qi}: clearance {clearance_m}");
        let answer = hit.map(|h| h.index as usize);
        let nearest_other_m = (0..cloud.len())
            .filter(|&i| Some(i) != answer)
            .map(|i| (q - cloud[i]).length())
            .fold(f64::INFINITY, f64::min);
        assert!(clearance_m <= nearest_other_m, "query {qi}: clearance {clearance_m} m > {nearest_other_m} m");
        checked += 1;
        if let Some(h) = hit {
            if clearance_m > h.distance_sq_m2.sqrt() + 0.01 {
                useful += 1;
            }
        }
    }
    assert_eq!(checked, queries.len());
    assert!(useful > queries.len() / 3, "only {useful} clearances exceed the answer's distance by 1 cm");
}

fn check_recovered(estimate: &Pose, truth: &Pose, what: &str) {
    let (t_m, r_deg) = pose_error(estimate, truth);
    assert!(t_m < SYNTHETIC_TRANSLATION_TOL_M, "{what}: translation error {t_m:e} m >= {SYNTHETIC_TRANSLATION_TOL_M}");
    assert!(r_deg < SYNTHETIC_ROTATION_TOL_DEG, "{what}: rotation error {r_deg:e} deg >= {SYNTHETIC_ROTATION_TOL_DEG}");
}

#[test]
fn point_to_plane_recovers_known_transform_with_and_without_robust_kernel() {
    let (source, target, truth) = synthetic_pair();
    let normals = estimate_normals(&target, &NormalConfig::default()).expect("normals");
    let indexed = IcpTarget::new(target, normals, 1.0).expect("target");
    for huber_delta_m in [None, Some(0.05)] {
        let config = IcpConfig { huber_delta_m, ..IcpConfig::default() };
        let result = icp(&source, &indexed, Pose::IDENTITY, &config, ResolvedBackend::cpu()).expect("icp");
        assert_eq!(result.method_used, IcpMethod::PointToPlane);
        assert!(result.converged && !result.degenerate, "{huber_delta_m:?}: {result:?}");
        check_recovered(&result.target_from_source, &truth, &format!("point-to-plane, Huber {huber_delta_m:?}"));
    }
}

#[test]
fn point_to_plane_falls_back_to_point_to_point_without_normals() {
    let (source, target, truth) = synthetic_pair();
    let indexed = IcpTarget::new(target, Vec::new(), 1.0).expect("target");
    let config = IcpConfig { max_iterations: 200, ..IcpConfig::default() };
    let result = icp(&source, &indexed, Pose::IDENTITY, &config, ResolvedBackend::cpu()).expect("icp");
    assert_eq!(result.method_used, IcpMethod::PointToPoint, "no normals: fallback");
    assert!(result.converged, "{result:?}");
    check_recovered(&result.target_from_source, &truth, "point-to-point fallback");
    assert!(result.fitness > 0.99 && result.inlier_rmse_m < 1e-6, "{result:?}");
}

#[test]
fn multiscale_recovers_known_transform_and_is_thread_count_independent() {
    let (source, target, truth) = synthetic_pair();
    let config = MultiScaleConfig { voxel_m: 0.2, outliers: None, ..MultiScaleConfig::default() };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        pool.install(|| register(&source, &target, Pose::IDENTITY, &config)).expect("register")
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(one, two, "same result whatever the thread count");
    let uncached =
        MultiScaleConfig { icp: IcpConfig { reuse_certified_correspondences: false, ..config.icp }, ..config.clone() };
    let searched = register(&source, &target, Pose::IDENTITY, &uncached).expect("register without the cache");
    assert_eq!(one, searched, "the correspondence cache changes speed only");
    // Downsampled clouds no longer share points: planes still pin the pose down.
    let (t_m, r_deg) = pose_error(&one.target_from_source, &truth);
    assert!(t_m < 2e-3 && r_deg < 2e-2, "multiscale: {t_m} m, {r_deg} deg, {one:?}");
    let point = MultiScaleConfig { icp: IcpConfig { method: IcpMethod::PointToPoint, ..config.icp }, ..config.clone() };
    let p = register(&source, &target, Pose::IDENTITY, &point).expect("point-to-point");
    assert_eq!(p.method_used, IcpMethod::PointToPoint);
}

#[test]
fn bad_input_errors_or_flags_never_nan() {
    let config = MultiScaleConfig::default();
    let (source, target, _) = synthetic_pair();
    let empty: Vec<DVec3> = Vec::new();
    assert!(matches!(register(&empty, &target, Pose::IDENTITY, &config), Err(Error::InvalidInput(_))));
    assert!(matches!(register(&source, &empty, Pose::IDENTITY, &config), Err(Error::InvalidInput(_))));
    let mut with_nan = source.clone();
    with_nan[3].y = f64::NAN;
    assert!(matches!(register(&with_nan, &target, Pose::IDENTITY, &config), Err(Error::InvalidInput(_))));
    let mut with_inf = target.clone();
    with_inf[9].z = f64::INFINITY;
    assert!(matches!(register(&source, &with_inf, Pose::IDENTITY, &config), Err(Error::InvalidInput(_))));
    let identical = vec![DVec3::new(1.0, 2.0, 3.0); 500];
    assert!(matches!(register(&identical, &identical, Pose::IDENTITY, &config), Err(Error::Degenerate(_))));
    let few = source[..5].to_vec();
    assert!(matches!(register(&few, &target, Pose::IDENTITY, &config), Err(Error::Degenerate(_))));
    let far = Pose::new(DQuat::IDENTITY, DVec3::new(500.0, 0.0, 0.0));
    assert!(matches!(register(&source, &target, far, &config), Err(Error::Degenerate(_))), "no overlap");
    // A single plane: in-plane translation and rotation about the normal are unconstrained.
    let mut rng = Lcg(3);
    let plane: Vec<DVec3> = (0..4000).map(|_| DVec3::new(rng.next() * 20.0, rng.next() * 20.0, 0.0)).collect();
    let shifted: Vec<DVec3> = plane.iter().map(|p| *p + DVec3::new(0.1, 0.0, 0.05)).collect();
    for method in [IcpMethod::PointToPlane, IcpMethod::PointToPoint] {
        let c = MultiScaleConfig { icp: IcpConfig { method, ..config.icp }, ..config.clone() };
        let r = register(&shifted, &plane, Pose::IDENTITY, &c).expect("plane");
        assert!(r.target_from_source.is_finite(), "{method:?}: {r:?}");
        assert!(r.degeneracy_min_eigenvalue.is_finite() && r.inlier_rmse_m.is_finite(), "{r:?}");
        if method == IcpMethod::PointToPlane {
            assert!(r.degenerate, "a single plane is degenerate for point-to-plane: {r:?}");
            assert!((r.target_from_source.translation.z + 0.05).abs() < 1e-6, "the normal direction is solved: {r:?}");
        }
    }
}

#[test]
fn koide_pair_within_published_reference() {
    let Some(dir) = shared_data("koide_gicp_pair") else { return };
    let read = |name: &str| georay::io::read_point_cloud(&dir.join(name)).expect(name).positions_m;
    let (source, target) = (read("source.ply"), read("target.ply"));
    let text = |name: &str| std::fs::read_to_string(dir.join(name)).expect(name);
    let small_gicp = pose_from_matrix_text(&text("T_target_source.txt")).expect("T_target_source");
    let fast_gicp = pose_from_matrix_text(&text("fast_gicp_relative.txt")).expect("fast_gicp_relative");
    for method in [IcpMethod::PointToPlane, IcpMethod::PointToPoint] {
        let config =
            MultiScaleConfig { icp: IcpConfig { method, ..IcpConfig::default() }, ..MultiScaleConfig::default() };
        let start = std::time::Instant::now();
        let result = register(&source, &target, Pose::IDENTITY, &config).expect("register");
        let elapsed_s = start.elapsed().as_secs_f64();
        let (t_m, r_deg) = pose_error(&result.target_from_source, &small_gicp);
        let (ft_m, fr_deg) = pose_error(&result.target_from_source, &fast_gicp);
        eprintln!(
            "koide {method:?}: vs T_target_source {t_m:.4} m {r_deg:.3} deg; vs fast_gicp_relative {ft_m:.4} m \
             {fr_deg:.3} deg; {elapsed_s:.2} s; {result:?}"
        );
        assert!(t_m < KOIDE_TRANSLATION_TOL_M, "{method:?}: {t_m} m >= {KOIDE_TRANSLATION_TOL_M} m");
        assert!(r_deg < KOIDE_ROTATION_TOL_DEG, "{method:?}: {r_deg} deg >= {KOIDE_ROTATION_TOL_DEG} deg");
        assert!(result.converged && !result.degenerate, "{result:?}");
    }
}
