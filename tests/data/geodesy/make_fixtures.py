"""Regenerate geodesy.json: WGS84 reference values from pyproj (PROJ) for georay's geodesy tests.

Run: python3 make_fixtures.py  (needs pyproj). Values: ECEF (EPSG:4979 -> EPSG:4978), UTM
(EPSG:326zz / 327zz), meridian convergence (Proj.get_factors, degrees), and local ENU through the
PROJ pipeline cart + topocentric about an origin.
"""

import json
import pyproj

POINTS = [  # name, lat deg, lon deg, h m
    ("sbet_sample_tijuana", 32.5452165915, -116.9781799034, 107.715),
    ("autzen_oregon", 44.05, -123.07, 130.0),
    ("karlsruhe_kitti", 49.011, 8.4234, 112.0),
    ("equator_zone_edge", 0.5, 2.999, 0.0),
    ("southern_sydney", -33.8688, 151.2093, 58.0),
    ("high_arctic", 78.2232, 15.6267, 10.0),
    ("deep_negative_h", -12.0, -77.0, -50.0),
    ("aircraft_altitude", 40.0, -105.0, 9000.0),
]
ORIGIN = (32.545, -116.978, 100.0)


def zone_of(lat, lon):
    zone = int((lon + 180) // 6) + 1
    if 56 <= lat < 64 and 3 <= lon < 12:
        zone = 32
    if 72 <= lat < 84 and 0 <= lon < 42:
        zone = 31 if lon < 9 else 33 if lon < 21 else 35 if lon < 33 else 37
    return zone, lat >= 0


to_ecef = pyproj.Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)
enu = pyproj.Transformer.from_pipeline(
    "+proj=pipeline +step +proj=axisswap +order=2,1 +step +proj=unitconvert +xy_in=deg +xy_out=rad "
    f"+step +proj=cart +ellps=WGS84 +step +proj=topocentric +ellps=WGS84 "
    f"+lat_0={ORIGIN[0]} +lon_0={ORIGIN[1]} +h_0={ORIGIN[2]}"
)
out = {"pyproj": pyproj.__version__, "proj": pyproj.proj_version_str, "enu_origin_lat_lon_h": ORIGIN, "points": []}
for name, lat, lon, h in POINTS:
    zone, north = zone_of(lat, lon)
    epsg = (32600 if north else 32700) + zone
    utm = pyproj.Transformer.from_crs("EPSG:4979", f"EPSG:{epsg}", always_xy=True)
    e, n = utm.transform(lon, lat)
    conv = pyproj.Proj(f"EPSG:{epsg}").get_factors(lon, lat).meridian_convergence
    x, y, z = to_ecef.transform(lon, lat, h)
    ee, en, eu = enu.transform(lat, lon, h)
    out["points"].append({
        "name": name, "lat_deg": lat, "lon_deg": lon, "h_m": h,
        "ecef_m": [x, y, z], "utm_zone": zone, "utm_north": north, "utm_m": [e, n],
        "meridian_convergence_deg": conv, "enu_m": [ee, en, eu],
    })
with open("geodesy.json", "w") as f:
    json.dump(out, f, indent=1)
    f.write("\n")
