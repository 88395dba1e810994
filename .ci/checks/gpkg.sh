#!/usr/bin/env bash
# GeoPackage output check: a GeoPackage written by trasse-export-gpkg (the example
# write_sample: a thesis-like 4.3 km drive in EPSG:25832) opens in ogrinfo and passes
# GDAL's validate_gpkg with --extra checks, with no error or warning at all — once as
# a new file and again after upserting the same drive into it. The GeoJSON the example
# writes beside it must open in ogrinfo as well.
set -euo pipefail
cd "$(dirname "$0")/../.."
command -v ogrinfo >/dev/null || { echo "gpkg check: ogrinfo missing (apt-get install gdal-bin)"; exit 1; }
# validate_gpkg ships with python3-gdal, i.e. for the system Python (pyenv's may lack it).
source .ci/lib.sh
py=$(python_with osgeo_utils.samples.validate_gpkg) || { echo "gpkg check: osgeo_utils missing (apt-get install python3-gdal)"; exit 1; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
out=$tmp/sample.gpkg

check() { # label
  # GDAL reports problems as "ERROR n: …" / "Warning n: …" on stderr; anything there fails.
  ogrinfo -al -so "$out" >"$tmp/ogrinfo.txt" 2>"$tmp/ogrinfo.err"
  if [ -s "$tmp/ogrinfo.err" ] || grep -qE '^(ERROR|Warning) [0-9]+:' "$tmp/ogrinfo.txt"; then
    echo "gpkg check ($1): ogrinfo reported problems:"; cat "$tmp/ogrinfo.err"; grep -E '^(ERROR|Warning)' "$tmp/ogrinfo.txt" || true
    exit 1
  fi
  for layer in alignment_elements tangent_points trajectory vertical_elements curvature drives passes connectors \
               gdf_attributes adas_profile layer_styles; do
    grep -q "^Layer name: $layer\$" "$tmp/ogrinfo.txt" || { echo "gpkg check ($1): layer $layer missing"; exit 1; }
  done
  grep -A6 '^Layer name: alignment_elements$' "$tmp/ogrinfo.txt" | grep -q '^Feature Count: 13$' \
    || { echo "gpkg check ($1): alignment_elements should hold the sample's 13 elements"; exit 1; }
  # validate_gpkg prints nothing when the file is clean; any output is an error or a warning.
  if ! "$py" -m osgeo_utils.samples.validate_gpkg --extra --warning-as-error "$out" >"$tmp/validate.txt" 2>&1 \
     || [ -s "$tmp/validate.txt" ]; then
    echo "gpkg check ($1): validate_gpkg failed:"; cat "$tmp/validate.txt"; exit 1
  fi
  echo "gpkg check ($1): ogrinfo and validate_gpkg clean ($(stat -c %s "$out") bytes)"
}

cargo run --release -q -p trasse-export-gpkg --example write_sample -- "$out" --all
check "new file"
# The GeoJSON written beside it (RFC 7946, WGS84) must open cleanly too.
ogrinfo -al -so "$tmp/sample.geojson" >"$tmp/geojson.txt" 2>"$tmp/geojson.err"
if [ -s "$tmp/geojson.err" ] || ! grep -q '^Feature Count: 13$' "$tmp/geojson.txt"; then
  echo "gpkg check: GeoJSON problems:"; cat "$tmp/geojson.err" "$tmp/geojson.txt"; exit 1
fi
cargo run --release -q -p trasse-export-gpkg --example write_sample -- "$out"
check "after upsert"
