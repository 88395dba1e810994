#!/usr/bin/env bash
# Feature gdal of trasse-export-gpkg: writes through GDAL/OGR (system libgdal) and reads
# rusqlite-written GeoPackages back through libgdal in the same process — the combination
# that needs build.rs's --exclude-libs link argument. Then a GeoPackage written through
# OGR must pass validate_gpkg as well.
set -euo pipefail
cd "$(dirname "$0")/../.."
command -v gdal-config >/dev/null || { echo "gpkg-gdal check: libgdal-dev missing (apt-get install libgdal-dev pkg-config)"; exit 1; }
cargo test -q -p trasse-export-gpkg --features gdal

source .ci/lib.sh
py=$(python_with osgeo_utils.samples.validate_gpkg) || { echo "gpkg-gdal check: osgeo_utils missing (apt-get install python3-gdal)"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cargo run --release -q -p trasse-export-gpkg --features gdal --example write_sample -- "$tmp/ogr.gpkg" --ogr GPKG
if ! "$py" -m osgeo_utils.samples.validate_gpkg --extra --warning-as-error "$tmp/ogr.gpkg" >"$tmp/v.txt" 2>&1 \
   || [ -s "$tmp/v.txt" ]; then
  echo "gpkg-gdal check: validate_gpkg failed on the OGR-written GeoPackage:"; cat "$tmp/v.txt"; exit 1
fi
echo "gpkg-gdal check: tests pass, OGR-written GeoPackage clean ($(stat -c %s "$tmp/ogr.gpkg") bytes)"
