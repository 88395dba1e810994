#!/usr/bin/env python3
"""Checks an OpenDRIVE file written by trasse with tools that are not trasse's.

1. The ASAM Quality Checker for OpenDRIVE (PyPI `asam-qc-opendrive`, which ships the
   official XSDs): every checker of its bundle must complete (or be skipped for a
   precondition such as "no junctions") and report no issue at all.
2. An independent evaluator of the `planView` (lines and arcs in closed form,
   spirals by numerical quadrature of the heading, scipy.integrate.quad) and of the
   `elevationProfile` polynomials, compared with trasse's own evaluation of the
   alignment (a CSV `road,s_m,easting_m,northing_m,elevation_m` from the example
   `xodr_convert --samples`): every sample must agree within 1 mm.

Usage: xodr_check.py FILE.xodr [SAMPLES.csv]   (exit status 1 on any failure)
"""

import csv
import logging
import math
import sys
import xml.etree.ElementTree as ET

from scipy.integrate import quad

TOLERANCE_M = 1e-3


def asam_issues(path):
    """The ASAM checker's findings: a list of printable problems (empty when clean)."""
    from qc_baselib import Configuration, Result
    from qc_baselib.models.result import StatusType
    from qc_opendrive import constants
    from qc_opendrive.main import run_checks

    # The checker logs every step at INFO; its findings are printed below.
    logging.getLogger().setLevel(logging.WARNING)

    config = Configuration()
    config.set_config_param("InputFile", path)
    config.register_checker_bundle(constants.BUNDLE_NAME)
    result = Result()
    result.register_checker_bundle(
        name=constants.BUNDLE_NAME,
        description="OpenDrive checker bundle",
        version=constants.BUNDLE_VERSION,
        summary="",
    )
    result.set_result_version(version=constants.BUNDLE_VERSION)
    run_checks(config, result)
    problems, completed, skipped = [], 0, []
    for checker in result.get_checker_results(constants.BUNDLE_NAME):
        if checker.status == StatusType.ERROR:
            problems.append(f"{checker.checker_id}: checker error: {checker.summary}")
        elif checker.status == StatusType.SKIPPED:
            skipped.append(f"{checker.checker_id} ({checker.summary.strip()})")
        else:
            completed += 1
        for issue in checker.issues:
            where = "; ".join(
                x.xpath for loc in issue.locations for x in loc.xml_location
            )
            problems.append(
                f"{checker.checker_id}: {issue.level.name} {issue.description} at {where}"
            )
    return problems, completed, skipped


def spiral_xy(x0, y0, hdg, k0, k1, length, ds):
    """Position on a clothoid by quadrature of (cos θ, sin θ), θ = hdg + k0 t + c t²/2."""
    c = (k1 - k0) / length
    theta = lambda t: hdg + k0 * t + 0.5 * c * t * t
    opts = dict(epsabs=1e-12, epsrel=1e-12, limit=200)
    dx, _ = quad(lambda t: math.cos(theta(t)), 0.0, ds, **opts)
    dy, _ = quad(lambda t: math.sin(theta(t)), 0.0, ds, **opts)
    return x0 + dx, y0 + dy


def evaluate(geometries, s):
    """(x, y) at s along the reference line (the geometry with the largest start ≤ s)."""
    g = geometries[0]
    for cand in geometries:
        if cand["s"] <= s:
            g = cand
    ds = s - g["s"]
    x0, y0, h = g["x"], g["y"], g["hdg"]
    if g["kind"] == "line":
        return x0 + ds * math.cos(h), y0 + ds * math.sin(h)
    if g["kind"] == "arc":
        k = g["k0"]
        return (
            x0 + (math.sin(h + k * ds) - math.sin(h)) / k,
            y0 + (math.cos(h) - math.cos(h + k * ds)) / k,
        )
    return spiral_xy(x0, y0, h, g["k0"], g["k1"], g["length"], ds)


def read_roads(path):
    root = ET.parse(path).getroot()
    off = root.find("header/offset")
    ox, oy = (float(off.get("x")), float(off.get("y"))) if off is not None else (0.0, 0.0)
    roads = {}
    for road in root.findall("road"):
        geoms = []
        for g in road.findall("planView/geometry"):
            child = list(g)[0]
            item = {k: float(g.get(k)) for k in ("s", "x", "y", "hdg", "length")}
            item["kind"] = child.tag
            if child.tag == "arc":
                item["k0"] = item["k1"] = float(child.get("curvature"))
            elif child.tag == "spiral":
                item["k0"], item["k1"] = float(child.get("curvStart")), float(child.get("curvEnd"))
            elif child.tag != "line":
                raise SystemExit(f"{path}: unexpected geometry <{child.tag}>")
            geoms.append(item)
        elev = [
            tuple(float(e.get(k)) for k in ("s", "a", "b", "c", "d"))
            for e in road.findall("elevationProfile/elevation")
        ]
        roads[road.get("id")] = (geoms, elev, float(road.get("length")))
    return roads, ox, oy


def elevation(records, s):
    rec = records[0]
    for r in records:
        if r[0] <= s:
            rec = r
    ds = s - rec[0]
    return rec[1] + ds * (rec[2] + ds * (rec[3] + ds * rec[4]))


def compare(path, samples_path):
    roads, ox, oy = read_roads(path)
    worst_xy, worst_z, n, bad = 0.0, 0.0, 0, []
    with open(samples_path, newline="") as f:
        for row in csv.DictReader(f):
            geoms, elev, _ = roads[row["road"]]
            s = float(row["s_m"])
            x, y = evaluate(geoms, s)
            d = math.hypot(x + ox - float(row["easting_m"]), y + oy - float(row["northing_m"]))
            worst_xy = max(worst_xy, d)
            if d > TOLERANCE_M:
                bad.append(f"road {row['road']} s={s:.3f}: plan position {d * 1000:.3f} mm off")
            if row["elevation_m"]:
                if not elev:
                    bad.append(f"road {row['road']}: no elevationProfile but the alignment has a profile")
                    continue
                dz = abs(elevation(elev, s) - float(row["elevation_m"]))
                worst_z = max(worst_z, dz)
                if dz > TOLERANCE_M:
                    bad.append(f"road {row['road']} s={s:.3f}: elevation {dz * 1000:.3f} mm off")
            n += 1
    return n, worst_xy, worst_z, bad


def main():
    if len(sys.argv) not in (2, 3):
        raise SystemExit(__doc__)
    path = sys.argv[1]
    failed = False
    problems, completed, skipped = asam_issues(path)
    print(f"  {path}: ASAM QC {completed} checkers completed, {len(skipped)} skipped, {len(problems)} problems")
    for s in skipped:
        print(f"    skipped: {s}")
    for p in problems:
        print(f"    {p}")
        failed = True
    if len(sys.argv) == 3:
        n, worst_xy, worst_z, bad = compare(path, sys.argv[2])
        print(
            f"  {path}: {n} samples every 10 m, independent evaluation vs trasse: "
            f"max plan {worst_xy:.2e} m, max elevation {worst_z:.2e} m (tolerance {TOLERANCE_M} m)"
        )
        for b in bad[:20]:
            print(f"    {b}")
        failed |= bool(bad) or n == 0
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
