#!/usr/bin/env bash
# QGIS check: the GeoPackage of a drive of two passes over one road
# (examples/tracks/there-and-back.toml, the simulated SBET as trajectory) opened in QGIS
# itself, headless (python3-qgis): every layer valid with SQLite's row count, the
# default styles from layer_styles (elements by kind, labels), the passes and the
# connector read back, and a rendered map with something on it (qgis_check.py).
# Runs after `cargo build --release` (binary target/release/trasse).
set -euo pipefail
cd "$(dirname "$0")/../.."
trasse=target/release/trasse
[ -x "$trasse" ] || { echo "qgis check: $trasse missing (run cargo build --release)"; exit 1; }
source .ci/lib.sh
py=$(python_with qgis.core) || { echo "qgis check: QGIS's Python bindings missing (apt-get install python3-qgis)"; exit 1; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$trasse" simulate --track examples/tracks/there-and-back.toml --out "$tmp/drive" --seed 1 >/dev/null
"$trasse" convert "$tmp/drive" --out "$tmp/out" --source reference --format gpkg --quiet
export QT_QPA_PLATFORM=offscreen XDG_RUNTIME_DIR="$tmp/runtime"
mkdir -m 700 "$tmp/runtime"
"$py" .ci/checks/qgis_check.py "$(ls "$tmp"/out/*.gpkg)" "$tmp/map.png"
