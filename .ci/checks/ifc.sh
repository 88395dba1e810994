#!/usr/bin/env bash
# IFC output check with IfcOpenShell's own tools (crates/trasse-export-ifc/tests/ifc_check.py):
# our IFC 4.3 opens in ifcopenshell, its validator (schema types, WHERE rules, inverses)
# reports no issue, and its geometry kernel's evaluation of every alignment's
# IfcCompositeCurve / IfcGradientCurve agrees with trasse's within 1 mm every 10 m.
# Also: the IFC reads back as the same alignment (`trasse compare`, offset < 1 mm).
# Sources: the example drive (trasse convert --format ifc), the thesis track, BC001
# (LandXML) and the real IFC files of ../shared/data/real/ifc/ rewritten by us.
# Needs a Python with ifcopenshell and pytest: .ci/run installs them in
# /opt/trasse-ifc-venv (used when present, else python3; TRASSE_PYTHON overrides). Runs after `cargo build --release`.
set -euo pipefail
cd "$(dirname "$0")/../.."
trasse=target/release/trasse
default_python=python3
[ -x /opt/trasse-ifc-venv/bin/python ] && default_python=/opt/trasse-ifc-venv/bin/python
python=${TRASSE_PYTHON:-$default_python}
checker=crates/trasse-export-ifc/tests/ifc_check.py
[ -x "$trasse" ] || { echo "ifc check: $trasse missing (run cargo build --release)"; exit 1; }
"$python" -c 'import ifcopenshell, ifcopenshell.geom, ifcopenshell.validate, _pytest' \
  || { echo "ifc check: $python cannot import ifcopenshell (pip install ifcopenshell pytest)"; exit 1; }
cargo build --release -q -p trasse-export-ifc --example ifc_convert
convert=target/release/examples/ifc_convert

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Round trip: every alignment of the points file compares with offset < 1 mm.
same() { # a b points.csv
  local name
  for name in $(python3 -c 'import csv,sys; print(" ".join(sorted({r["alignment"] for r in csv.DictReader(open(sys.argv[1]))})))' "$3"); do
    "$trasse" compare "$1" "$2" --alignment "$name" --json 2>/dev/null > "$tmp/cmp.json"
    python3 - "$tmp/cmp.json" "$name" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
bad = c["missing"] or c["extra"] or c["kind_agreement"] != 1.0 or c["lateral"]["max_abs_m"] > 1e-3
if bad:
    print(f'  round trip of {sys.argv[2]}: {len(c["pairs"])} pairs, offset {c["lateral"]["max_abs_m"]:.2e} m: FAILED')
sys.exit(1 if bad else 0)
PY
  done
  echo "  round trip: $1 = $2 (offset < 1 mm)"
}

echo "example drive (trasse convert --format ifc):"
"$trasse" convert examples/drives/short --out "$tmp/o" --format ifc,landxml --quiet > /dev/null
ex=$(ls "$tmp"/o/*.ifc)
"$convert" "$ex" "$tmp/ex-rewritten.ifc" --points "$tmp/ex.csv" 2>/dev/null
"$python" "$checker" "$ex" "$tmp/ex.csv"
same "${ex%.ifc}.xml" "$ex" "$tmp/ex.csv"

echo "thesis track (examples/tracks/thesis-ch5.toml):"
"$convert" examples/tracks/thesis-ch5.toml "$tmp/thesis.ifc" --points "$tmp/thesis.csv" 2>/dev/null
"$python" "$checker" "$tmp/thesis.ifc" "$tmp/thesis.csv"
"$trasse" simulate --track "$tmp/thesis.ifc" --out "$tmp/thesis-drive" --minutes 1 > /dev/null
same "$tmp/thesis-drive/truth.json" "$tmp/thesis.ifc" "$tmp/thesis.csv"

real=../shared/data/real
if [ -d "$real" ]; then
  echo "BC001 (LandXML) written as IFC:"
  "$convert" "$real/landxml/BC001_Alignment.xml" "$tmp/bc001.ifc" --points "$tmp/bc001.csv" 2>/dev/null
  "$python" "$checker" "$tmp/bc001.ifc" "$tmp/bc001.csv"
  same "$real/landxml/BC001_Alignment.xml" "$tmp/bc001.ifc" "$tmp/bc001.csv"
  for f in "$real"/ifc/*.ifc; do
    echo "real IFC $(basename "$f") read and written again:"
    out="$tmp/$(basename "$f")"
    "$convert" "$f" "$out" --points "$tmp/real.csv" 2>/dev/null
    "$python" "$checker" "$out" "$tmp/real.csv"
    same "$f" "$out" "$tmp/real.csv"
  done
else
  echo "skipping the real files: $real not found"
fi
echo "ifc check passed"
