#!/usr/bin/env bash
# LandXML output check: the written LandXML 1.2 validates against the official XSD
# (xmllint) and reads back to the same alignment (`trasse compare`, offset 0).
# Sources: the simulator's true alignment (trasse simulate → truth.json), and the real
# designs of ../shared/data/real/landxml/ when present, rewritten as LandXML 1.2.
# Runs after `cargo build --release` (binary target/release/trasse).
set -euo pipefail
cd "$(dirname "$0")/../.."
trasse=target/release/trasse
xsd=../shared/schemas/LandXML-1.2.xsd
[ -x "$trasse" ] || { echo "landxml check: $trasse missing (run cargo build --release)"; exit 1; }
command -v xmllint >/dev/null || { echo "landxml check: xmllint missing (apt-get install libxml2-utils)"; exit 1; }
[ -f "$xsd" ] || { echo "landxml check: $xsd missing"; exit 1; }

# The writer: the CLI has no plain "write LandXML" command yet, so the example binary
# of trasse-export-landxml converts truth.json / LandXML of any version to LandXML 1.2.
cargo build --release -q -p trasse-export-landxml --example landxml_convert
convert=target/release/examples/landxml_convert

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Checks one written file: XSD-valid, and the same alignment as its source.
check() { # source written [alignment]
  local src=$1 out=$2
  xmllint --noout --schema "$xsd" "$out"
  local args=("$src" "$out" --json)
  [ $# -ge 3 ] && args+=(--alignment "$3")
  "$trasse" compare "${args[@]}" 2>/dev/null > "$tmp/cmp.json"
  python3 - "$tmp/cmp.json" "$src" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
bad = c["missing"] or c["extra"] or c["kind_agreement"] != 1.0 or c["lateral"]["max_abs_m"] > 1e-6
print(f'  {sys.argv[2]}: {len(c["pairs"])} elements, max offset {c["lateral"]["max_abs_m"]:.2e} m')
sys.exit(1 if bad else 0)
PY
}

echo "simulated true alignment:"
"$trasse" simulate --track examples/tracks/short.toml --out "$tmp/drive" --minutes 1 > /dev/null
"$convert" "$tmp/drive/truth.json" "$tmp/truth.xml"
check "$tmp/drive/truth.json" "$tmp/truth.xml"

real=../shared/data/real/landxml
if [ -d "$real" ]; then
  echo "real designs rewritten as LandXML 1.2:"
  for f in "$real"/*.xml; do
    out="$tmp/$(basename "$f")"
    "$convert" "$f" "$out" 2>/dev/null
    # Compare the first alignment of each file (the CLI picks by name).
    name=$(python3 -c 'import re,sys; print(re.search(r"<Alignment [^>]*name=\"([^\"]*)\"", open(sys.argv[1], encoding="utf-8", errors="replace").read()).group(1))' "$out")
    check "$f" "$out" "$name"
  done
  echo "simulating a drive along a real design (trasse simulate --track design.xml):"
  "$trasse" simulate --track "$real/STN01_Alignment_exchange.xml" --crs EPSG:32633 --out "$tmp/stn01" --minutes 1 2>/dev/null > /dev/null
  "$convert" "$tmp/stn01/truth.json" "$tmp/stn01.xml"
  check "$real/STN01_Alignment_exchange.xml" "$tmp/stn01.xml"
else
  echo "skipping the real designs: $real not found"
fi
echo "landxml check passed"
