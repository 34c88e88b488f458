#!/usr/bin/env python3
"""Write evo_parity.json: evo's own APE/RPE statistics on every trajectory pair of
../shared/data/evo_test_trajectories, for georay's parity test (tests/integration/eval_parity.rs).

Run with evo installed (pip install evo==1.38.1):
    python3 tests/data/eval/make_evo_fixtures.py ../shared/data/evo_test_trajectories

Each case reads the pair the way the evo CLI's sub-command does (kitti / tum / euroc), associates
timed pairs with evo.core.sync.associate_trajectories (max_diff 0.01 s, offset 0), then calls
evo.main_ape.ape / evo.main_rpe.rpe on fresh copies with the alignment of the case (none, origin =
--align_origin, se3 = -a, sim3 = -as, se3 with n_to_align) for several pose relations and deltas.
Only statistics are stored (no evo or dataset files are copied).
"""

import copy
import json
import sys
from pathlib import Path

import evo
from evo import main_ape, main_rpe
from evo.core import metrics, sync
from evo.tools import file_interface

PAIRS = [
    ("kitti", "KITTI_00_gt.txt", "KITTI_00_ORB.txt", 100.0),
    ("kitti", "KITTI_00_gt.txt", "KITTI_00_SPTAM.txt", 100.0),
    ("euroc", "V102_groundtruth.csv", "V102.txt", 1.0),
    ("tum", "fr2_desk_groundtruth.txt", "fr2_desk_ORB.txt", 0.5),
    ("tum", "fr2_desk_groundtruth.txt", "fr2_desk_ORB_kf_mono.txt", 0.5),
    ("tum", "freiburg1_xyz-groundtruth.txt", "freiburg1_xyz-rgbdslam.txt", 0.2),
    ("tum", "freiburg1_xyz-groundtruth.txt", "freiburg1_xyz-ORB_kf_mono.txt", 0.2),
]
ALIGNMENTS = [  # name, align, correct_scale, align_origin, n_to_align
    ("none", False, False, False, -1),
    ("origin", False, False, True, -1),
    ("se3", True, False, False, -1),
    ("sim3", True, True, False, -1),
    ("se3", True, False, False, 20),
]
RELATIONS = {
    "trans": metrics.PoseRelation.translation_part,
    "rot": metrics.PoseRelation.rotation_part,
    "full": metrics.PoseRelation.full_transformation,
    "angle_deg": metrics.PoseRelation.rotation_angle_deg,
}


def load(mode, folder, ref_name, est_name):
    ref_path, est_path = folder / ref_name, folder / est_name
    if mode == "kitti":
        return file_interface.read_kitti_poses_file(ref_path), file_interface.read_kitti_poses_file(est_path)
    if mode == "euroc":
        ref = file_interface.read_euroc_csv_trajectory(ref_path)
    else:
        ref = file_interface.read_tum_trajectory_file(ref_path)
    est = file_interface.read_tum_trajectory_file(est_path)
    return sync.associate_trajectories(ref, est, max_diff=0.01, offset_2=0.0)


def stats_of(result):
    return {k: float(v) for k, v in result.stats.items()}


def main():
    folder = Path(sys.argv[1])
    cases = []
    for mode, ref_name, est_name, delta_m in PAIRS:
        ref, est = load(mode, folder, ref_name, est_name)
        for align_name, align, scale, origin, n in ALIGNMENTS:
            for rel_name, relation in RELATIONS.items():
                flags = dict(align=align, correct_scale=scale, align_origin=origin, n_to_align=n)
                ape = main_ape.ape(copy.deepcopy(ref), copy.deepcopy(est), relation, **flags)
                base = dict(reference=ref_name, estimate=est_name, mode=mode, align=align_name,
                            n_align=None if n == -1 else n, pose_relation=rel_name, pairs=int(ref.num_poses))
                sim3 = ape.np_arrays.get("alignment_transformation_sim3")
                cases.append(dict(base, metric="ape", stats=stats_of(ape),
                                  alignment_sim3=None if sim3 is None else sim3.tolist()))
                for delta, unit in ((1, metrics.Unit.frames), (delta_m, metrics.Unit.meters)):
                    case = dict(base, metric="rpe", delta=delta,
                                delta_unit="frames" if unit == metrics.Unit.frames else "m")
                    try:
                        rpe = main_rpe.rpe(copy.deepcopy(ref), copy.deepcopy(est), relation,
                                           delta=delta, delta_unit=unit, **flags)
                        case["stats"] = stats_of(rpe)
                    except Exception as e:  # evo refuses, e.g. no pair delta metres apart
                        case["error"] = f"{type(e).__name__}: {e}"
                    cases.append(case)
        print(f"{ref_name} vs {est_name}: {ref.num_poses} pairs", file=sys.stderr)
    out = {
        "generator": "tests/data/eval/make_evo_fixtures.py",
        "evo_version": evo.__version__,
        "how": "evo's Python API: file_interface readers of the CLI sub-command (mode), "
               "sync.associate_trajectories(max_diff=0.01, offset_2=0) for timed files, then main_ape.ape "
               "and main_rpe.rpe (all_pairs=False, pairs from the estimate) on deep copies",
        "cases": cases,
    }
    path = Path(__file__).with_name("evo_parity.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {len(cases)} cases to {path}", file=sys.stderr)


if __name__ == "__main__":
    main()
