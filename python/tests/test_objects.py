"""`objects` on the simulated corridor against the simulator's exact truth (trunk / pole axis at
ground level, traffic-light housing centre): every confirmed object within the design's 0.3 m of a
true object of its class, one per true object, and the files it writes agree with what it returns;
bad options raise before any work."""

import csv
import json
import math

import pytest

import georay

MAX_ERROR_M = 0.3


def truth(folder):
    return json.loads((folder / "ground_truth" / "object_map_truth.json").read_text())["objects"]


def error_m(true_object, p):
    t = true_object["position_m"]
    dz = 0.0 if true_object["anchor"] == "vertical_axis" else p[2] - t[2]
    return math.sqrt((p[0] - t[0]) ** 2 + (p[1] - t[1]) ** 2 + dz * dz)


def test_objects_map_matches_the_simulated_truth(corridor, tmp_path):
    folder, summary = corridor
    project = georay.Project.open(summary["project"])
    out = tmp_path / "objects"
    result = georay.objects(project, folder / "detections", out, frame_origin=(45.0, 7.0, 250.0), backend="cpu")
    confirmed = [o for o in result["map"] if o["confirmed"]]
    assert result["confirmed_objects"] == len(confirmed) >= 3
    assert result["with_lidar_support"] > 10
    truths = truth(folder)
    matched = set()
    for o in confirmed:
        same_class = [(error_m(t, o["position_world"]), k) for k, t in enumerate(truths) if t["class"] == o["class"]]
        e, k = min(same_class)
        assert e <= MAX_ERROR_M, f"{o['class']} at {o['position_world']}: {e:.3f} m from the nearest true one"
        assert k not in matched, f"two objects for the true {o['class']} at {truths[k]['position_m']}"
        matched.add(k)
    # The files hold the same map: objects.csv rows, the GeoJSON's confirmed features.
    with open(out / "objects.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(result["map"])
    for row, o in zip(rows, result["map"]):
        assert row["class"] == o["class"]
        assert abs(float(row["x"]) - o["position_world"][0]) < 1e-3
    geojson = json.loads((out / "objects.geojson").read_text())
    assert len(geojson["features"]) == len(confirmed)
    assert json.loads((out / "summary.json").read_text())["confirmed_objects"] == len(confirmed)


def test_objects_bad_arguments_raise(corridor, tmp_path):
    folder, summary = corridor
    project = georay.Project.open(summary["project"])
    with pytest.raises(georay.InvalidInputError, match="central_fraction"):
        georay.objects(project, folder / "detections", tmp_path / "a", central_fraction=0.0)
    with pytest.raises(georay.InvalidInputError, match="backend"):
        georay.objects(project, folder / "detections", tmp_path / "b", backend="tpu")
    with pytest.raises(georay.Error, match="missing"):
        georay.objects(project, folder / "missing", tmp_path / "c", backend="cpu")
