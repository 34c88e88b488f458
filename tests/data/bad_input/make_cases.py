#!/usr/bin/env python3
"""Writes the bad-input corpus: >= 20 hand-made broken files per format georay reads.

    python3 tests/data/bad_input/make_cases.py      (from the repository root; rewrites the folder)

Each case is one defect, placed on purpose, in an otherwise valid file: the binary ones patch the
valid seeds of tests/data/fuzz/<format>/seed-* (written by georay's own writers), the text ones are
written here. <format>/cases.txt lists `file<TAB>expected<TAB>what is wrong`: `expected` is the
place the error must name (a line, record, byte, header field or TOML key) and the test
(tests/integration/io_bad_corpus.rs) checks that the library error and `georay inspect FILE` both
name the file and that place, that the exit code is 3 (bad input) and that nothing panics.
"""
import math
import os
import shutil
import struct

ROOT = os.path.dirname(os.path.abspath(__file__))
SEEDS = os.path.join(ROOT, "..", "fuzz")


class Cases:
    def __init__(self, fmt):
        self.dir = os.path.join(ROOT, fmt)
        shutil.rmtree(self.dir, ignore_errors=True)
        os.makedirs(self.dir)
        self.rows = []

    def add(self, name, content, expected, what):
        path = os.path.join(self.dir, f"{len(self.rows) + 1:02d}-{name}")
        with open(path, "wb") as f:
            f.write(content.encode() if isinstance(content, str) else content)
        self.rows.append(f"{os.path.basename(path)}\t{expected}\t{what}")

    def close(self):
        assert len(self.rows) >= 20, (self.dir, len(self.rows))
        with open(os.path.join(self.dir, "cases.txt"), "w") as f:
            f.write("\n".join(self.rows) + "\n")


def seed(fmt, name):
    with open(os.path.join(SEEDS, fmt, name), "rb") as f:
        return bytearray(f.read())


def patch(data, at, fmt, value):
    out = bytearray(data)
    struct.pack_into("<" + fmt, out, at, value)
    return bytes(out)


def lines_with(lines, index, replacement):
    """`lines` with line `index` (0-based) replaced (None removes it), newline-joined."""
    out = list(lines)
    if replacement is None:
        del out[index]
    else:
        out[index] = replacement
    return "\n".join(out) + "\n"


def text_cases(c, lines, bad_line, ext, extra):
    """Shared defects of the numeric line formats; `bad_line` is the 0-based line broken."""
    n = bad_line + 1
    good = lines[bad_line]
    sep = "," if "," in good else " "
    parts = good.split(sep)
    c.add(f"too-few{ext}", lines_with(lines, bad_line, sep.join(parts[:-1])), f"line {n}", "one number missing")
    c.add(f"too-many{ext}", lines_with(lines, bad_line, good + sep + "7"), f"line {n}", "one number too many")
    c.add(f"nan{ext}", lines_with(lines, bad_line, sep.join(parts[:2] + ["nan"] + parts[3:])), f"line {n}", "NaN")
    c.add(f"inf{ext}", lines_with(lines, bad_line, sep.join(parts[:2] + ["inf"] + parts[3:])), f"line {n}", "inf")
    c.add(f"word{ext}", lines_with(lines, bad_line, sep.join(parts[:2] + ["abc"] + parts[3:])), f"line {n}", "text")
    c.add(f"overflow{ext}", lines_with(lines, bad_line, sep.join(parts[:2] + ["1e400"] + parts[3:])),
          f"line {n}", "1e400 overflows to infinity")
    c.add(f"hex{ext}", lines_with(lines, bad_line, sep.join(parts[:2] + ["0x10"] + parts[3:])), f"line {n}", "hex")
    c.add(f"two-dots{ext}", lines_with(lines, bad_line, sep.join(parts[:2] + ["1.0.0"] + parts[3:])),
          f"line {n}", "1.0.0")
    c.add(f"only-one{ext}", lines_with(lines, bad_line, parts[0]), f"line {n}", "a line with one number")
    c.add(f"hundred{ext}", lines_with(lines, bad_line, sep.join(["1"] * 100)), f"line {n}", "100 numbers")
    c.add(f"quoted{ext}", lines_with(lines, bad_line, sep.join(parts[:2] + ['"2"'] + parts[3:])),
          f"line {n}", "a quoted number")
    text = lines_with(lines, bad_line, good).encode()
    at = text.index(good.encode()) + 2
    c.add(f"binary{ext}", text[:at] + b"\xff\xfe\x00\x81" + text[at:], f"line {n}", "bytes that are not UTF-8")
    c.add(f"nul{ext}", lines_with(lines, bad_line, good.replace(parts[1], parts[1] + "\0", 1)), f"line {n}", "NUL")
    last = len(lines) - 1
    c.add(f"truncated-last{ext}", lines_with(lines, last, lines[last][: len(lines[last]) // 2]),
          f"line {last + 1}", "the last line cut in the middle")
    for name, content, expected, what in extra:
        c.add(name + ext, content, expected, what)


def text_format(fmt, ext, lines, bad_line, extra):
    c = Cases(fmt)
    text_cases(c, lines, bad_line, ext, extra)
    c.close()


def tum():
    lines = ["# timestamp tx ty tz qx qy qz qw", "0 0 0 0 0 0 0 1", "0.1 1 0.5 0 0 0 0.0499792 0.99875",
             "0.2 2 1 0 0 0 0.0998334 0.995004", "0.3 3 1.5 0 0 0 0.149438 0.988771"]
    extra = [
        ("decreasing", lines_with(lines, 3, "0.05 2 1 0 0 0 0.0998334 0.995004"), "line 4", "time goes back"),
        ("zero-quat", lines_with(lines, 2, "0.1 1 0.5 0 0 0 0 0"), "line 3", "zero quaternion"),
        ("norm-two", lines_with(lines, 2, "0.1 1 0.5 0 0 0 0 2"), "line 3", "quaternion norm 2"),
        ("nan-time", lines_with(lines, 4, "nan 3 1.5 0 0 0 0.149438 0.988771"), "line 5", "NaN time"),
        ("comments-only", "# timestamp tx ty tz qx qy qz qw\n# nothing\n", "no poses", "no data line"),
        ("empty", "", "no poses", "an empty file"),
        ("first-line-short", lines_with(lines, 1, "0 0 0 0 0 0 1"), "line 2", "the first data line short"),
    ]
    text_format("tum", ".tum", lines, 2, extra)


def kitti_poses():
    lines = ["1 0 0 0 0 1 0 0 0 0 1 0", "0.995004 -0.0998334 0 1 0.0998334 0.995004 0 0.5 0 0 1 0",
             "0.980067 -0.198669 0 2 0.198669 0.980067 0 1 0 0 1 0",
             "0.955336 -0.29552 0 3 0.29552 0.955336 0 1.5 0 0 1 0"]
    extra = [
        ("scaled", lines_with(lines, 2, "2 0 0 2 0 2 0 1 0 0 2 0"), "line 3", "rotation scaled by 2"),
        ("reflection", lines_with(lines, 2, "-1 0 0 2 0 1 0 1 0 0 1 0"), "line 3", "a reflection (det -1)"),
        ("zeros", lines_with(lines, 1, "0 0 0 1 0 0 0 0.5 0 0 0 0"), "line 2", "an all-zero rotation"),
        ("sheared", lines_with(lines, 3, "1 0.5 0 3 0 1 0 1.5 0 0 1 0"), "line 4", "a sheared rotation"),
        ("empty", "", "no poses", "an empty file"),
        ("blank-lines", "\n\n\n", "no poses", "blank lines only"),
        ("first-line-short", lines_with(lines, 0, "1 0 0 0 0 1 0 0 0 0 1"), "line 1", "the first line short"),
    ]
    text_format("kitti_poses", "_poses.txt", lines, 1, extra)


def euroc():
    head = "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []"
    lines = [head, "0,0,0,0,1,0,0,0", "100000000,1,0.5,0,0.99875,0,0,0.0499792",
             "200000000,2,1,0,0.995004,0,0,0.0998334", "300000000,3,1.5,0,0.988771,0,0,0.149438"]
    extra = [
        ("decreasing", lines_with(lines, 3, "50000000,2,1,0,0.995004,0,0,0.0998334"), "line 4", "time goes back"),
        ("float-ns", lines_with(lines, 2, "100000000.5,1,0.5,0,0.99875,0,0,0.0499792"), "line 3",
         "a fractional nanosecond timestamp"),
        ("ns-overflow", lines_with(lines, 2, "99999999999999999999,1,0.5,0,0.99875,0,0,0.0499792"), "line 3",
         "a timestamp beyond i64"),
        ("zero-quat", lines_with(lines, 2, "100000000,1,0.5,0,0,0,0,0"), "line 3", "zero quaternion"),
        ("empty", "", "no poses", "an empty file"),
        ("header-only", head + "\n", "no poses", "the header and no row"),
    ]
    text_format("euroc", "_euroc.csv", lines, 2, extra)


def csv():
    head = "time_s,x_m,y_m,z_m,qw,qx,qy,qz"
    lines = [head, "0,0,0,0,1,0,0,0", "0.1,1,0.5,0,0.99875,0,0,0.0499792", "0.2,2,1,0,0.995004,0,0,0.0998334",
             "0.3,3,1.5,0,0.988771,0,0,0.149438"]
    extra = [
        ("decreasing", lines_with(lines, 3, "0.05,2,1,0,0.995004,0,0,0.0998334"), "line 4", "time goes back"),
        ("no-time", lines_with(lines, 0, "t,x_m,y_m,z_m,qw,qx,qy,qz"), "line 1", "no time_s column"),
        ("no-orientation", lines_with(lines, 0, "time_s,x_m,y_m,z_m,a,b,c,d"), "line 1", "no orientation columns"),
        ("half-rph", lines_with(lines, 0, "time_s,x_m,y_m,z_m,roll_rad,pitch_rad,c,d"), "line 1",
         "roll and pitch without heading"),
        ("zero-quat", lines_with(lines, 2, "0.1,1,0.5,0,0,0,0,0"), "line 3", "zero quaternion"),
        ("empty", "", "no poses", "an empty file"),
        ("header-only", head + "\n", "no poses", "the header and no row"),
    ]
    text_format("csv", ".csv", lines, 2, extra)


CALIB = {
    "P0": "707.0493 0 604.0814 0 0 707.0493 180.5066 0 0 0 1 0",
    "P1": "707.0493 0 604.0814 -379.7842 0 707.0493 180.5066 0 0 0 1 0",
    "P2": "707.0493 0 604.0814 45.75831 0 707.0493 180.5066 -0.3454157 0 0 1 0.004981016",
    "P3": "707.0493 0 604.0814 -334.1081 0 707.0493 180.5066 2.33066 0 0 1 0.00201383",
    "R0_rect": "0.9999128 0.01009263 -0.008511932 -0.01012729 0.9999406 -0.004037671 0.008470675 0.004123522 "
               "0.9999556",
    "Tr_velo_to_cam": "0.006927964 -0.9999722 -0.002757829 -0.02457729 -0.001162699 0.002749586 -0.9999955 "
                      "-0.06127237 0.9999753 0.006931141 -0.001143748 -0.3321029",
}


def calib_text(changes):
    keys = list(CALIB)
    out = []
    for k in keys:
        v = changes.get(k, CALIB[k])
        if v is not None:
            out.append(f"{k}: {v}")
    for k, v in changes.items():
        if k not in CALIB:
            out.append(v)
    return "\n".join(out) + "\n"


def kitti_calib():
    c = Cases("kitti_calib")
    p2 = CALIB["P2"].split()
    add = lambda name, changes, exp, what: c.add("calib-" + name + ".txt", calib_text(changes), exp, what)
    add("no-p2", {"P2": None}, "P2", "P2 missing")
    add("no-p0", {"P0": None}, "P0", "P0 missing")
    add("p2-eleven", {"P2": " ".join(p2[:11])}, "line 3", "P2 with 11 numbers")
    add("p2-thirteen", {"P2": " ".join(p2 + ["1"])}, "line 3", "P2 with 13 numbers")
    add("p2-word", {"P2": " ".join(["abc"] + p2[1:])}, "line 3", "a word in P2")
    add("p2-nan", {"P2": " ".join(["nan"] + p2[1:])}, "line 3", "NaN fx in P2")
    add("p2-inf", {"P2": " ".join(p2[:5] + ["inf"] + p2[6:])}, "line 3", "inf fy in P2")
    add("p2-fx-negative", {"P2": " ".join(["-707"] + p2[1:])}, "P2", "negative fx")
    add("p2-fy-zero", {"P2": " ".join(p2[:5] + ["0"] + p2[6:])}, "P2", "zero fy")
    add("p2-not-rectified", {"P2": " ".join(p2[:10] + ["2"] + p2[11:])}, "P2", "P[2][2] = 2")
    add("r0-eight", {"R0_rect": " ".join(CALIB["R0_rect"].split()[:8])}, "line 5", "R0_rect with 8 numbers")
    add("no-r0", {"R0_rect": None}, "R0_rect", "object calib without R0_rect")
    add("tr-thirteen", {"Tr_velo_to_cam": CALIB["Tr_velo_to_cam"] + " 1"}, "line 6", "Tr_velo_to_cam 13 numbers")
    add("tr-missing", {"Tr_velo_to_cam": None}, "Tr", "no Tr_velo_to_cam nor Tr")
    add("no-colon", {"extra": "P4 1 2 3"}, "line 7", "a line without 'KEY:'")
    add("tr-nan", {"Tr_velo_to_cam": "nan " + " ".join(CALIB["Tr_velo_to_cam"].split()[1:])}, "line 6",
        "NaN in Tr_velo_to_cam")
    add("imu-short", {"imu": "Tr_imu_to_velo: 1 0 0"}, "line 7", "Tr_imu_to_velo with 3 numbers")
    c.add("calib-empty.txt", "", "P0", "an empty file")
    text = calib_text({}).encode()
    c.add("calib-binary.txt", text[:40] + b"\xff\xfe" + text[40:], "line 1", "bytes that are not UTF-8")
    add("tr-scaled", {"Tr_velo_to_cam": "2 0 0 0 0 2 0 0 0 0 2 0"}, "Tr_velo_to_cam", "a scaled rotation")
    add("r0-zero", {"R0_rect": "0 0 0 0 0 0 0 0 0"}, "R0_rect", "an all-zero R0_rect")
    add("p2-hex", {"P2": " ".join(["0x2c3"] + p2[1:])}, "line 3", "hex fx")
    c.close()


def sbet():
    c = Cases("sbet")
    data = seed("sbet", "seed.sbet")
    rec = 136
    c.add("empty.sbet", b"", "no poses", "an empty file")
    for cut in (1, 8, 68, 135):
        c.add(f"cut-{cut}.sbet", bytes(data[: rec + cut]), "record 1", f"{cut} bytes of a second record")
    c.add("cut-last.sbet", bytes(data[:-1]), "record 2", "the last record one byte short")
    # fields: 0 time, 1 lat, 2 lon, 3 alt, 4-6 velocity, 7 roll, 8 pitch, 9 heading, 10 wander, 11-16
    for k, (field, value, what) in enumerate([
        (0, math.nan, "NaN time"), (1, math.nan, "NaN latitude"), (2, math.inf, "inf longitude"),
        (3, -math.inf, "-inf altitude"), (1, 2.0, "latitude 2 rad"), (1, -1.6, "latitude -1.6 rad"),
        (2, 7.0, "longitude 7 rad"), (9, math.nan, "NaN heading"), (7, math.inf, "inf roll"),
        (8, math.nan, "NaN pitch"), (10, math.nan, "NaN wander"), (4, math.nan, "NaN velocity"),
        (1, 90.0, "latitude in degrees")]):
        record = k % 3
        c.add(f"field{field}-{k}.sbet", patch(data, record * rec + 8 * field, "d", value), f"record {record}", what)
    c.add("time-back.sbet", patch(data, 2 * rec, "d", 999.0), "record 2", "time goes back")
    c.add("time-repeat.sbet", patch(data, 1 * rec, "d", 1000.0), "record 1", "time repeats")
    c.add("time-huge.sbet", patch(data, 1 * rec, "d", 1e300), "record 2", "a time jump of 1e300 s then back")
    c.close()


def kitti_bin():
    c = Cases("kitti_bin")
    data = seed("kitti_bin", "seed.bin")
    for cut in (1, 3, 4, 7, 8, 12, 15, 17, 20, 24, 28, 31, 33, 40, 47, 49, 63):
        c.add(f"size-{cut}.bin", bytes(data[:cut]), f"record {cut // 16}", f"{cut} bytes: not whole records")
    c.add("one-byte-more.bin", bytes(data) + b"\0", "record 4", "one byte after 4 records")
    nan = struct.pack("<4f", math.nan, math.nan, math.nan, 0.0)
    c.add("all-nan.bin", nan * 4, "all 4 records", "every record NaN")
    c.add("all-inf.bin", struct.pack("<4f", math.inf, 0, 0, 0) * 3, "all 3 records", "every record inf")
    c.add("empty.bin", b"", "no points", "an empty scan")
    c.close()


def ply():
    c = Cases("ply")
    head = ["ply", "format ascii 1.0", "element vertex 3", "property float x", "property float y",
            "property float z", "end_header"]
    body = ["1 2 3", "4 5 6", "7 8 9"]
    doc = lambda h, b: "\n".join(h + b) + "\n"
    c.add("no-magic.ply", doc(["plx"] + head[1:], body), "line 1", "'plx' instead of 'ply'")
    c.add("format-unknown.ply", doc(head[:1] + ["format text 1.0"] + head[2:], body), "line 2", "format 'text'")
    c.add("no-end-header.ply", doc(head[:-1], body), "header", "no end_header")
    c.add("count-more.ply", doc(head[:2] + ["element vertex 5"] + head[3:], body), "5 vertices", "5 vertices, 3 given")
    c.add("count-negative.ply", doc(head[:2] + ["element vertex -1"] + head[3:], body), "line 3", "count -1")
    c.add("count-huge.ply", doc(head[:2] + ["element vertex 4000000000"] + head[3:], body), "vertex",
          "4e9 vertices claimed")
    c.add("count-word.ply", doc(head[:2] + ["element vertex three"] + head[3:], body), "line 3", "count 'three'")
    c.add("type-unknown.ply", doc(head[:3] + ["property float128 x"] + head[4:], body), "line 4",
          "property type float128")
    c.add("no-x.ply", doc(head[:3] + head[4:], ["2 3", "5 6", "8 9"]), "x", "no x property")
    c.add("short-row.ply", doc(head, ["1 2 3", "4 5", "7 8 9"]), "vertex 1", "row 2 has 2 values")
    c.add("long-row.ply", doc(head, ["1 2 3", "4 5 6 7", "7 8 9"]), "vertex 1", "row 2 has 4 values")
    c.add("word-row.ply", doc(head, ["1 2 3", "4 five 6", "7 8 9"]), "vertex 1", "a word in row 2")
    c.add("empty.ply", "", "magic", "an empty file")
    c.add("header-only.ply", doc(head, []), "vertex", "3 vertices claimed, none given")
    c.add("list-x.ply", doc(head[:3] + ["property list uchar float x"] + head[4:], body), "x", "x as a list")
    bhead = ["ply", "format binary_little_endian 1.0", "element vertex 3", "property float x", "property float y",
             "property float z", "end_header"]
    pts = struct.pack("<9f", 1, 2, 3, 4, 5, 6, 7, 8, 9)
    bdoc = lambda h: ("\n".join(h) + "\n").encode()
    c.add("binary-cut.ply", bdoc(bhead) + pts[:30], "vertex", "binary data cut inside vertex 2")
    c.add("binary-empty.ply", bdoc(bhead), "vertex", "binary header, no data")
    c.add("binary-count-huge.ply", bdoc(bhead[:2] + ["element vertex 1000000000"] + bhead[3:]) + pts, "vertex",
          "1e9 binary vertices claimed")
    c.add("version-two.ply", doc(head[:1] + ["format ascii 2.0"] + head[2:], body), "version 2.0", "version 2.0")
    c.add("face-list-first.ply", doc(head[:2] + ["element face 1", "property list uchar int vertex_indices"] + head[2:],
                                     ["3 0 1 2"] + body), "face", "a list element before the vertices")
    c.add("x-twice.ply", doc(head[:4] + ["property float x"] + head[4:], ["1 1 2 3", "4 4 5 6", "7 7 8 9"]),
          "repeated", "x declared twice")
    c.close()


def pcd():
    c = Cases("pcd")
    head = ["VERSION 0.7", "FIELDS x y z intensity", "SIZE 4 4 4 4", "TYPE F F F F", "COUNT 1 1 1 1", "WIDTH 3",
            "HEIGHT 1", "VIEWPOINT 0 0 0 1 0 0 0", "POINTS 3", "DATA ascii"]
    body = ["1 2 3 0.5", "4 5 6 0.25", "7 8 9 1"]
    doc = lambda h, b: "\n".join(h + b) + "\n"
    rep = lambda i, line: head[:i] + [line] + head[i + 1:]
    c.add("no-fields.pcd", doc(head[:1] + head[2:], body), "header", "FIELDS missing")
    c.add("size-count.pcd", doc(rep(2, "SIZE 4 4 4"), body), "header", "3 sizes for 4 fields")
    c.add("type-unknown.pcd", doc(rep(3, "TYPE F F F Q"), body), "header", "type Q")
    c.add("size-three.pcd", doc(rep(2, "SIZE 4 4 3 4"), body), "header", "a 3-byte float")
    c.add("points-mismatch.pcd", doc(rep(8, "POINTS 5"), body), "header", "POINTS 5 vs WIDTH 3")
    c.add("data-unknown.pcd", doc(rep(9, "DATA zip"), body), "header", "DATA zip")
    c.add("width-word.pcd", doc(rep(5, "WIDTH three"), body), "header", "WIDTH three")
    c.add("no-x.pcd", doc(rep(1, "FIELDS a y z intensity"), body), "x y z", "no x field")
    c.add("short-row.pcd", doc(head, ["1 2 3 0.5", "4 5 6", "7 8 9 1"]), "line 12", "row 2 has 3 values")
    c.add("long-row.pcd", doc(head, ["1 2 3 0.5", "4 5 6 0.25 9", "7 8 9 1"]), "line 12", "row 2 has 5 values")
    c.add("word-row.pcd", doc(head, ["1 2 3 0.5", "4 five 6 0.25", "7 8 9 1"]), "line 12", "a word in row 2")
    c.add("missing-row.pcd", doc(head, body[:2]), "point", "3 points claimed, 2 given")
    c.add("empty.pcd", "", "header", "an empty file")
    c.add("count-two.pcd", doc(rep(4, "COUNT 2 1 1 1"), body), "promises 3 points", "COUNT 2 for x, rows of 4 values")
    c.add("points-huge.pcd", doc(rep(5, "WIDTH 4000000000")[:8] + ["POINTS 4000000000", "DATA ascii"], body),
          "point", "4e9 points claimed")
    c.add("version-bad.pcd", doc(rep(0, "VERSION x"), body), "header", "VERSION x")
    bhead = rep(9, "DATA binary")
    pts = struct.pack("<12f", 1, 2, 3, 0.5, 4, 5, 6, 0.25, 7, 8, 9, 1)
    bdoc = lambda h: ("\n".join(h) + "\n").encode()
    c.add("binary-cut.pcd", bdoc(bhead) + pts[:40], "point", "binary data cut inside point 2")
    c.add("binary-empty.pcd", bdoc(bhead), "point", "binary header, no data")
    c.add("binary-huge.pcd", bdoc(bhead[:5] + ["WIDTH 1000000000", "HEIGHT 1", bhead[7], "POINTS 1000000000",
                                               bhead[9]]) + pts, "point", "1e9 binary points claimed")
    c.add("compressed-corrupt.pcd", bdoc(rep(9, "DATA binary_compressed")) + struct.pack("<II", 48, 1000) + b"\0" * 8,
          "uncompressed size", "binary_compressed with a corrupt block")
    c.add("height-zero.pcd", doc(rep(6, "HEIGHT 0"), body), "header", "HEIGHT 0 with 3 points")
    c.close()


def las(fmt, ext):
    c = Cases(fmt)
    d12 = seed(fmt, f"seed-pf1.{ext}")
    d14 = seed(fmt, f"seed-pf6.{ext}")
    add = lambda name, data, exp, what: c.add(f"{name}.{ext}", bytes(data), exp, what)
    add("signature", b"LASX" + d12[4:], "signature", "'LASX' signature")
    add("version-2", patch(d12, 24, "B", 2), "version", "LAS 2.2")
    add("version-1-9", patch(d12, 25, "B", 9), "version", "LAS 1.9")
    add("header-size-small", patch(d12, 94, "H", 100), "header size", "header size 100")
    add("header-size-big", patch(d12, 94, "H", 5000), "header size", "header size beyond the point data")
    add("offset-beyond", patch(d12, 96, "I", 1 << 20), "offset to point data", "point data offset beyond the file")
    add("offset-small", patch(d12, 96, "I", 200), "offset to point data", "point data offset inside the header")
    add("point-format-11", patch(d12, 104, "B", (d12[104] & 0xC0) | 11), "point format", "point format 11")
    add("point-format-4", patch(d12, 104, "B", (d12[104] & 0xC0) | 4), "point format", "point format 4 (waveforms)")
    add("record-short", patch(d12, 105, "H", 10), "record length", "record length 10 for format 1")
    add("count-huge", patch(d12, 107, "I", 0xFFFFFFFF), "4294967295", "4e9 points claimed")
    add("scale-zero", patch(d12, 131, "d", 0.0), "x scale", "x scale 0")
    add("scale-nan", patch(d12, 139, "d", math.nan), "y scale", "y scale NaN")
    add("scale-negative", patch(d12, 147, "d", -0.001), "z scale", "z scale negative")
    add("offset-nan", patch(d12, 155, "d", math.nan), "x scale", "x offset NaN")
    add("vlr-count-huge", patch(d12, 100, "I", 100000), "VLRs", "100000 VLRs claimed")
    add("header-cut", d12[:100], "signature", "the file ends inside the header")
    add("empty", b"", "signature", "an empty file")
    add("header14-cut", d14[:300], "375", "a LAS 1.4 header cut at 300 bytes")
    add("count14-huge", patch(patch(d14, 107, "I", 0), 247, "Q", 10**12), "1000000000000", "1e12 points claimed")
    add("count14-overflow", patch(patch(d14, 107, "I", 0), 247, "Q", 2**64 - 1), "overflow", "a count overflowing")
    add("evlr-beyond", patch(patch(d14, 235, "Q", len(d14) + 1000), 243, "I", 1), "EVLR", "EVLR beyond the file")
    if ext == "las":
        add("cut-in-points", d12[:-10], "record", "the last point cut")
        add("count-more", patch(d12, 107, "I", 6), "6 points", "6 points claimed, 4 stored")
    else:
        add("cut-in-chunk", d12[:-30], "chunk", "the compressed chunk cut")
        table_at = struct.unpack_from("<q", d12, struct.unpack_from("<I", d12, 96)[0])[0]
        data_at = struct.unpack_from("<I", d12, 96)[0]
        add("table-beyond", patch(d12, data_at, "q", len(d12) + 100), "chunk table offset",
            "chunk table offset beyond the file")
        add("table-count-huge", patch(d12, table_at + 4, "I", 100000), "chunks", "100000 chunks claimed")
        vlr_user = d12.find(b"laszip encoded")
        add("no-laszip-vlr", d12[:vlr_user] + b"laszip_encoded" + d12[vlr_user + 14:], "laszip", "LASzip VLR renamed")
        data14 = struct.unpack_from("<I", d14, 96)[0]
        # Layer sizes of chunk 0 start after the 30-byte first point (format 6) and the 4-byte count.
        add("layer-size-huge", patch(d14, data14 + 8 + 30 + 4, "I", 0xFFFFFFF0), "layer sizes",
            "a layer size of 4 GiB in chunk 0")
        flip = bytearray(d14)
        for i in range(data14 + 8 + 30 + 4 + 36, len(d14) - 16):
            flip[i] ^= 0x5A
        add("chunk-garbage", flip, "chunk 0", "chunk 0's compressed bytes scrambled")
    c.close()


def project():
    c = Cases("project")
    base = {
        "traj": '[trajectory]\npath = "traj.tum"\nformat = "tum"\n',
        "lidar": '[[lidars]]\nname = "front"\npaths = ["scan.bin"]\nformat = "kitti_bin"\n'
                 'mounting = { lever_arm_m = [1.2, 0.0, -1.8], boresight_rad = [0.0, 0.0, 0.0] }\n',
        "camera": '[[cameras]]\nname = "cam0"\nimages = "images"\ntimestamps = "images_times.csv"\n'
                  'model = { model = "pinhole", fx = 1000.0, fy = 1000.0, cx = 960.0, cy = 600.0, distortion = [], '
                  'width = 1920, height = 1200 }\n'
                  'mounting = { lever_arm_m = [1.5, 0.0, -1.9], view_in_body = [1.0, 0.0, 0.0] }\n',
    }
    full = lambda **kw: "\n".join(kw.get(k, v) for k, v in base.items())
    add = lambda name, text, exp, what: c.add(name + ".toml", text, exp, what)
    add("syntax", full(traj='[trajectory\npath = "traj.tum"\nformat = "tum"\n'), "line 1", "an unclosed table")
    add("unknown-key", full(traj=base["traj"] + 'speed = 3\n'), "speed", "an unknown key")
    add("no-trajectory", base["lidar"], "trajectory", "no [trajectory] table")
    add("traj-missing-file", full(traj=base["traj"].replace("traj.tum", "nope.tum")), "trajectory.path",
        "a trajectory file that does not exist")
    add("traj-format", full(traj=base["traj"].replace('"tum"', '"gpx"')), "gpx", "format 'gpx'")
    add("utm-zone-0", full(traj=base["traj"] + 'frame = { kind = "utm", zone = 0, north = true }\n'),
        "trajectory.frame", "UTM zone 0")
    add("utm-zone-61", full(traj=base["traj"] + 'frame = { kind = "utm", zone = 61, north = true }\n'),
        "trajectory.frame", "UTM zone 61")
    add("lidar-format", full(lidar=base["lidar"].replace("kitti_bin", "xyz")), "lidars[0].format", "format 'xyz'")
    add("lidar-glob-none", full(lidar=base["lidar"].replace("scan.bin", "scans/*.laz")), "lidars[0].paths[0]",
        "a glob matching no file")
    add("lever-nan", full(lidar=base["lidar"].replace("[1.2, 0.0, -1.8]", "[nan, 0.0, -1.8]")),
        "lidars[0].mounting", "a NaN lever arm")
    add("clock-inf", full(lidar=base["lidar"] + "clock_offset_s = inf\n"), "lidars[0].clock_offset_s",
        "an infinite clock offset")
    add("camera-model", full(camera=base["camera"].replace('"pinhole"', '"orthographic"')), "orthographic",
        "camera model 'orthographic'")
    add("fx-negative", full(camera=base["camera"].replace("fx = 1000.0", "fx = -1000.0")), "cameras[0].model",
        "a negative fx")
    add("width-zero", full(camera=base["camera"].replace("width = 1920", "width = 0")), "cameras[0].model",
        "image width 0")
    add("images-missing", full(camera=base["camera"].replace('images = "images"', 'images = "nope"')),
        "cameras[0].images", "an images folder that does not exist")
    add("timestamps-missing", full(camera=base["camera"].replace("images_times.csv", "nope.csv")),
        "cameras[0].timestamps", "a timestamps file that does not exist")
    add("date-bad", '[[datasets]]\nname = "a"\ndate = "2024-13-45"\n\n' + full(), "datasets[0].date",
        "month 13, day 45")
    add("dataset-twice", '[[datasets]]\nname = "a"\n\n[[datasets]]\nname = "a"\n\n' + full(), "datasets",
        "two datasets named 'a'")
    add("lidar-twice", full(lidar=base["lidar"] + "\n" + base["lidar"]), "lidars", "two lidars named 'front'")
    add("view-and-base", full(camera=base["camera"].replace("view_in_body = [1.0, 0.0, 0.0]",
                                                            "view_in_body = [1.0, 0.0, 0.0], "
                                                            "base_rotation_xyzw = [0.0, 0.0, 0.0, 1.0]")),
        "cameras[0].mounting", "both view_in_body and base_rotation_xyzw")
    add("base-not-unit", full(lidar=base["lidar"].replace("boresight_rad = [0.0, 0.0, 0.0]",
                                                          "base_rotation_xyzw = [0.0, 0.0, 0.0, 3.0]")),
        "lidars[0].mounting", "a base rotation of norm 3")
    add("distortion-count", full(camera=base["camera"].replace("distortion = []", "distortion = [0.1, 0.2, 0.3]")),
        "cameras[0].model", "3 distortion coefficients")
    add("empty", "", "trajectory", "an empty file")
    text = full().encode()
    c.add("binary.toml", text[:20] + b"\xff\xfe" + text[20:], "line 2", "bytes that are not UTF-8")
    c.close()


if __name__ == "__main__":
    for make in (tum, kitti_poses, euroc, csv, kitti_calib, sbet, kitti_bin, ply, pcd, project):
        make()
    las("las", "las")
    las("laz", "laz")
