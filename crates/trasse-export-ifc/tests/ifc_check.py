#!/usr/bin/env python3
"""Checks an IFC 4.3 alignment file written by trasse with IfcOpenShell's own tools.

usage: ifc_check.py FILE.ifc POINTS.csv [--tolerance-m 0.001]

1. ifcopenshell opens the file and its schema validator (ifcopenshell.validate:
   entity attribute types, WHERE rules, inverse attributes) reports no issue;
2. every IfcAlignment's geometry as IfcOpenShell's geometry kernel evaluates it --
   the IfcCompositeCurve (plan) and, with a profile, the IfcGradientCurve (height) --
   agrees with trasse's own evaluation in POINTS.csv (written by the writer's
   check_points_csv, every 10 m) within the tolerance, after the IfcMapConversion
   (false origin) is applied. Also checks the plan direction (heading) within 1e-6 rad.

Exit status 0 when everything agrees, 1 otherwise (each failure is printed).
"""

import csv
import logging
import math
import sys


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    path, points_path = argv[1], argv[2]
    tol = float(argv[argv.index("--tolerance-m") + 1]) if "--tolerance-m" in argv else 1e-3

    import ifcopenshell
    import ifcopenshell.geom
    import ifcopenshell.validate
    from ifcopenshell import ifcopenshell_wrapper as wrapper

    f = ifcopenshell.open(path)
    failures = []

    # 1. Schema validation.
    logger = logging.getLogger("ifc_check")
    handler = ifcopenshell.validate.json_logger()
    ifcopenshell.validate.validate(path, handler, express_rules=True)
    for issue in handler.statements:
        failures.append(f"validate: {issue}")
    print(f"{path}: schema {f.schema_identifier}, {len(handler.statements)} validation issues")

    # Map conversion: local → grid.
    e0 = n0 = h0 = 0.0
    cos_r, sin_r, scale = 1.0, 0.0, 1.0
    for mc in f.by_type("IfcMapConversion"):
        e0, n0, h0 = mc.Eastings, mc.Northings, mc.OrthogonalHeight
        a, o = (mc.XAxisAbscissa or 1.0), (mc.XAxisOrdinate or 0.0)
        norm = math.hypot(a, o)
        cos_r, sin_r, scale = a / norm, o / norm, (mc.Scale or 1.0)
        break

    def grid(x, y):
        return (e0 + scale * (cos_r * x - sin_r * y), n0 + scale * (sin_r * x + cos_r * y))

    # trasse's points by alignment name.
    ours = {}
    with open(points_path, newline="", encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            ours.setdefault(row["alignment"], []).append(row)

    settings = ifcopenshell.geom.settings()
    checked = 0
    for alignment in f.by_type("IfcAlignment"):
        name = alignment.Name
        rows = ours.get(name.replace(",", "_").replace('"', "_"))
        if rows is None:
            failures.append(f"alignment {name!r}: not in {points_path}")
            continue
        curves = {}
        for rep in alignment.Representation.Representations:
            for item in rep.Items:
                curves[item.is_a()] = item
        plan = curves.get("IfcCompositeCurve")
        if plan is None:
            failures.append(f"alignment {name!r}: no IfcCompositeCurve")
            continue
        plan_eval = wrapper.function_item_evaluator(settings, wrapper.map_shape(settings, plan))
        gradient = curves.get("IfcGradientCurve")
        grad_fn = wrapper.map_shape(settings, gradient) if gradient is not None else None
        grad_eval = wrapper.function_item_evaluator(settings, grad_fn) if grad_fn is not None else None
        max_d = max_z = max_h = 0.0
        for row in rows:
            u = float(row["distance_m"])
            m = plan_eval.evaluate(u)
            x, y = grid(m[0][3], m[1][3])
            d = math.hypot(x - float(row["easting_m"]), y - float(row["northing_m"]))
            # Tangent = first column; IFC angle counter-clockwise from x, trasse azimuth from north.
            az = math.atan2(cos_r * m[0][0] - sin_r * m[1][0], sin_r * m[0][0] + cos_r * m[1][0])
            dh = abs((az - float(row["heading_rad"]) + math.pi) % (2 * math.pi) - math.pi)
            max_d, max_h = max(max_d, d), max(max_h, dh)
            if d > tol:
                failures.append(f"alignment {name!r} at {u:.3f} m: plan position {d:.6f} m off")
            if dh > 1e-6:
                failures.append(f"alignment {name!r} at {u:.3f} m: direction {dh:.2e} rad off")
            if grad_eval is not None and row["elevation_m"] != "":
                # The gradient curve is parameterised by horizontal distance along.
                if u <= grad_fn.end() + 1e-9 and u >= grad_fn.start() - 1e-9:
                    g = grad_eval.evaluate(u)
                    dz = abs(g[2][3] + h0 - float(row["elevation_m"]))
                    dxy = math.hypot(*(a - b for a, b in zip(grid(g[0][3], g[1][3]), (x, y))))
                    max_z = max(max_z, dz, dxy)
                    if dz > tol or dxy > tol:
                        failures.append(f"alignment {name!r} at {u:.3f} m: height {dz:.6f} m, plan {dxy:.6f} m off")
            checked += 1
        print(
            f"  {name}: {len(rows)} points every 10 m, plan max {max_d * 1000:.4f} mm, "
            f"direction max {max_h:.2e} rad, gradient curve max {max_z * 1000:.4f} mm"
            + ("" if gradient is not None else " (no profile)")
        )
    for fl in failures[:50]:
        print("FAIL:", fl)
    if len(failures) > 50:
        print(f"... and {len(failures) - 50} more failures")
    print(f"{checked} points checked, {len(failures)} failures")
    return 1 if failures or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
