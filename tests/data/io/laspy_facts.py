"""Independent facts about the shared PDAL LAS/LAZ samples, computed with laspy (+ lazrs).

Run: python3 tests/data/io/laspy_facts.py /work/shared/data/pdal_las_sbet_samples/las > tests/data/io/laspy_facts.json
Writes, per file: header facts, computed bounds, integer checksums over all records and the
first three records, so the Rust reader is checked against another implementation.
"""
import json
import sys
from pathlib import Path

import laspy
import numpy as np


def record(las, i):
    r = {
        "x": float(las.x[i]),
        "y": float(las.y[i]),
        "z": float(las.z[i]),
        "intensity": int(las.intensity[i]),
        "classification": int(las.classification[i]),
        "return_number": int(las.return_number[i]),
        "number_of_returns": int(las.number_of_returns[i]),
    }
    dims = set(las.point_format.dimension_names)
    if "gps_time" in dims:
        r["gps_time"] = float(las.gps_time[i])
    if "red" in dims:
        r["rgb"] = [int(las.red[i]), int(las.green[i]), int(las.blue[i])]
    extra = {}
    for name in las.point_format.extra_dimension_names:
        v = np.asarray(las.points[name])[i]  # raw (unscaled) values
        extra[name] = v.tolist() if hasattr(v, "tolist") else v
    r["extra_raw"] = extra
    return r


def facts(path):
    las = laspy.read(path)
    h = las.header
    dims = set(las.point_format.dimension_names)
    f = {
        "version": str(h.version),
        "point_format": int(h.point_format.id),
        "point_count": int(h.point_count),
        "scale": [float(s) for s in h.scales],
        "offset": [float(o) for o in h.offsets],
        "header_min": [float(v) for v in h.mins],
        "header_max": [float(v) for v in h.maxs],
        "min": [float(las.x.min()), float(las.y.min()), float(las.z.min())],
        "max": [float(las.x.max()), float(las.y.max()), float(las.z.max())],
        "gps_time_standard": bool(int(h.global_encoding.value) & 1),
        "sum_raw_x": int(np.asarray(las.X, dtype=np.int64).sum()),
        "sum_raw_y": int(np.asarray(las.Y, dtype=np.int64).sum()),
        "sum_raw_z": int(np.asarray(las.Z, dtype=np.int64).sum()),
        "sum_intensity": int(np.asarray(las.intensity, dtype=np.int64).sum()),
        "sum_classification": int(np.asarray(las.classification, dtype=np.int64).sum()),
        "sum_return_number": int(np.asarray(las.return_number, dtype=np.int64).sum()),
        "extra_dims": list(las.point_format.extra_dimension_names),
        "vlrs": [[v.user_id, int(v.record_id)] for v in h.vlrs],
        "first_records": [record(las, i) for i in range(min(3, len(las.points)))],
    }
    if "gps_time" in dims:
        f["gps_time_min"] = float(las.gps_time.min())
        f["gps_time_max"] = float(las.gps_time.max())
    if "red" in dims:
        f["sum_rgb"] = int(sum(np.asarray(las[c], dtype=np.int64).sum() for c in ("red", "green", "blue")))
    return f


def main():
    folder = Path(sys.argv[1])
    out = {
        "computed_with": f"laspy {laspy.__version__} (lazrs backend for .laz), numpy {np.__version__}",
        "script": "tests/data/io/laspy_facts.py",
        "files": {p.name: facts(p) for p in sorted(folder.iterdir()) if p.suffix.lower() in (".las", ".laz")},
    }
    json.dump(out, sys.stdout, indent=1, sort_keys=True)
    print()


if __name__ == "__main__":
    main()
