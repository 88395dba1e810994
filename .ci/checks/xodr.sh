#!/usr/bin/env bash
# OpenDRIVE output check: the written .xodr passes the ASAM Quality Checker for
# OpenDRIVE (asam-qc-opendrive, with the official 1.8 XSDs) without an issue, and an
# independent evaluation of its planView and elevationProfile (xodr_check.py:
# closed-form lines and arcs, spirals by scipy quadrature) agrees with trasse's own
# evaluation of the alignment within 1 mm at every 10 m.
# Sources: `trasse convert` of the example drive, the thesis track
# (examples/tracks/thesis-ch5.toml) and BC001 (../shared/data/real/landxml, via the
# LandXML reader) plus the other real LandXML designs when present.
# Runs after `cargo build --release` (binary target/release/trasse).
set -euo pipefail
cd "$(dirname "$0")/../.."
trasse=target/release/trasse
[ -x "$trasse" ] || { echo "xodr check: $trasse missing (run cargo build --release)"; exit 1; }
# The Python with the checker: $TRASSE_XODR_PYTHON, else the virtual environment .ci/run
# makes (Debian's python3 refuses pip installs, PEP 668), else python3.
python=${TRASSE_XODR_PYTHON:-/opt/trasse-xodr-venv/bin/python}
[ -x "$python" ] || python=python3
"$python" -c 'import qc_opendrive, scipy' 2>/dev/null \
  || { echo "xodr check: $python cannot import qc_opendrive and scipy (pip install asam-qc-opendrive scipy)"; exit 1; }
check=.ci/checks/xodr_check.py

cargo build --release -q -p trasse-export-xodr --example xodr_convert
convert=target/release/examples/xodr_convert

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "example drive (trasse convert --format landxml,xodr):"
"$trasse" convert examples/drives/short --out "$tmp/short" --format landxml,xodr --quiet > /dev/null
xodr=$(ls "$tmp"/short/*.xodr)
# trasse's own evaluation of the same alignment, from the LandXML written beside it.
"$convert" "${xodr%.xodr}.xml" --samples "$tmp/short.csv"
"$python" "$check" "$xodr" "$tmp/short.csv"

echo "thesis track:"
"$convert" examples/tracks/thesis-ch5.toml --xodr "$tmp/thesis.xodr" --samples "$tmp/thesis.csv"
"$python" "$check" "$tmp/thesis.xodr" "$tmp/thesis.csv"

real=../shared/data/real/landxml
if [ -d "$real" ]; then
  echo "real designs (LandXML reader):"
  for f in "$real"/*.xml; do
    out="$tmp/$(basename "${f%.xml}")"
    "$convert" "$f" --xodr "$out.xodr" --samples "$out.csv" 2>/dev/null
    "$python" "$check" "$out.xodr" "$out.csv"
  done
else
  echo "skipping the real designs: $real not found"
fi
echo "xodr check passed"
