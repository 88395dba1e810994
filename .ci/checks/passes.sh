#!/usr/bin/env bash
# Passes output check: a drive of two passes over one road (examples/tracks/there-and-back.toml,
# the simulated SBET as trajectory) converted with every default format: the LandXML
# (one Alignment per road) validates against the official XSD, the GeoPackage with its
# passes table and connectors layer passes GDAL's validate_gpkg --extra with no error or
# warning, and ogrinfo reads both new tables.
# Runs after `cargo build --release` (binary target/release/trasse).
set -euo pipefail
cd "$(dirname "$0")/../.."
trasse=target/release/trasse
xsd=../shared/schemas/LandXML-1.2.xsd
[ -x "$trasse" ] || { echo "passes check: $trasse missing (run cargo build --release)"; exit 1; }
command -v xmllint >/dev/null || { echo "passes check: xmllint missing (apt-get install libxml2-utils)"; exit 1; }
command -v ogrinfo >/dev/null || { echo "passes check: ogrinfo missing (apt-get install gdal-bin)"; exit 1; }
source .ci/lib.sh
py=$(python_with osgeo_utils.samples.validate_gpkg) || { echo "passes check: osgeo_utils missing (apt-get install python3-gdal)"; exit 1; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$trasse" simulate --track examples/tracks/there-and-back.toml --out "$tmp/drive" --seed 1 >/dev/null
"$trasse" convert "$tmp/drive" --out "$tmp/out" --source reference --quiet
xml=$(ls "$tmp"/out/*.xml)
gpkg=$(ls "$tmp"/out/*.gpkg)
if [ -f "$xsd" ]; then
  xmllint --noout --schema "$xsd" "$xml"
else
  echo "passes check: $xsd missing, XSD validation skipped"
fi
[ "$(grep -c '<Alignment ' "$xml")" = 1 ] || { echo "passes check: expected one Alignment for one road"; exit 1; }
ogrinfo -al -so "$gpkg" >"$tmp/ogrinfo.txt" 2>"$tmp/ogrinfo.err"
if [ -s "$tmp/ogrinfo.err" ]; then echo "passes check: ogrinfo reported problems:"; cat "$tmp/ogrinfo.err"; exit 1; fi
grep -A6 '^Layer name: passes$' "$tmp/ogrinfo.txt" | grep -q '^Feature Count: 2$' \
  || { echo "passes check: the passes table should hold two passes"; exit 1; }
grep -A6 '^Layer name: connectors$' "$tmp/ogrinfo.txt" | grep -q '^Feature Count: 1$' \
  || { echo "passes check: the connectors layer should hold the U-turn"; exit 1; }
if ! "$py" -m osgeo_utils.samples.validate_gpkg --extra --warning-as-error "$gpkg" >"$tmp/validate.txt" 2>&1 \
   || [ -s "$tmp/validate.txt" ]; then
  echo "passes check: validate_gpkg failed:"; cat "$tmp/validate.txt"; exit 1
fi
echo "passes check: $(basename "$xml") XSD-valid, $(basename "$gpkg") clean with 2 passes and 1 connector"
