"""evaluate() equals evo's own numbers, computed here with evo's Python API (the calls of the evo
CLI's sub-commands: file_interface readers, sync.associate_trajectories, main_ape.ape and
main_rpe.rpe on deep copies), on evo's test trajectories."""

import copy
import sys

import pytest
from evo import main_ape, main_rpe
from evo.core import metrics

import georay
from conftest import REPO, shared_data

# The evo reading of the Rust parity fixtures' generator: the readers of the evo CLI's sub-command
# (kitti / tum / euroc), then sync.associate_trajectories(max_diff=0.01) for timed files.
sys.path.insert(0, str(REPO / "tests" / "data" / "eval"))
from make_evo_fixtures import load as evo_pair  # noqa: E402

REL = 1e-6  # relative bound, as the Rust parity test (tests/integration/eval_parity.rs)
ABS = 1e-12

CASES = [  # evo mode, reference, estimate, align, correct_scale, align_origin
    ("kitti", "KITTI_00_gt.txt", "KITTI_00_ORB.txt", "se3", True, False, False),
    ("euroc", "V102_groundtruth.csv", "V102.txt", "se3", True, False, False),
    ("tum", "fr2_desk_groundtruth.txt", "fr2_desk_ORB.txt", "none", False, False, False),
    ("tum", "freiburg1_xyz-groundtruth.txt", "freiburg1_xyz-ORB_kf_mono.txt", "sim3", True, True, False),
    ("tum", "freiburg1_xyz-groundtruth.txt", "freiburg1_xyz-rgbdslam.txt", "origin", False, False, True),
]


def assert_stats(label, ours, evo_stats):
    for name in ["rmse", "mean", "median", "std", "min", "max", "sse"]:
        want = float(evo_stats[name])
        assert abs(ours[name] - want) <= REL * abs(want) + ABS, f"{label} {name}: {ours[name]} vs evo {want}"


@pytest.mark.parametrize("case", CASES, ids=[f"{c[2]}-{c[3]}" for c in CASES])
def test_evaluate_equals_evo(case):
    mode, ref_name, est_name, align, evo_align, scale, origin = case
    folder = shared_data("evo_test_trajectories")
    ref, est = evo_pair(mode, folder, ref_name, est_name)
    flags = dict(align=evo_align, correct_scale=scale, align_origin=origin)
    # KITTI poses without times pair by index, as evo's kitti mode does.
    ours = georay.evaluate(folder / ref_name, folder / est_name, align=align)
    assert ours.pairs == ref.num_poses
    relation = metrics.PoseRelation.translation_part
    ape = main_ape.ape(copy.deepcopy(ref), copy.deepcopy(est), relation, **flags)
    assert_stats(f"{est_name} APE", ours.ape["stats"], ape.stats)
    rpe = main_rpe.rpe(copy.deepcopy(ref), copy.deepcopy(est), relation, delta=1, delta_unit=metrics.Unit.frames,
                       **flags)
    assert_stats(f"{est_name} RPE", ours["rpe"]["stats"], rpe.stats)
    if scale:
        evo_scale = ape.np_arrays["alignment_transformation_sim3"][:3, :3]
        import numpy as np

        s = np.cbrt(np.linalg.det(evo_scale))
        assert abs(ours.alignment["scale"] - s) <= REL * s


def test_evaluate_angle_relation_and_bad_options():
    folder = shared_data("evo_test_trajectories")
    ref, est = evo_pair("tum", folder, "fr2_desk_groundtruth.txt", "fr2_desk_ORB.txt")
    relation = metrics.PoseRelation.rotation_angle_deg
    ape = main_ape.ape(copy.deepcopy(ref), copy.deepcopy(est), relation, align=True, correct_scale=False)
    ours = georay.evaluate(folder / "fr2_desk_groundtruth.txt", folder / "fr2_desk_ORB.txt", align="se3",
                           pose_relation="angle_deg")
    assert_stats("angle_deg", ours.ape["stats"], ape.stats)
    with pytest.raises(georay.InvalidInputError, match="align must be one of none, origin, 4dof, se3, sim3"):
        georay.evaluate(folder / "fr2_desk_groundtruth.txt", folder / "fr2_desk_ORB.txt", align="se2")
    with pytest.raises(georay.FormatError, match="not a trajectory file"):
        georay.evaluate(folder / "SOURCE.md", folder / "fr2_desk_ORB.txt")
