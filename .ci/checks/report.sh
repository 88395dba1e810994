#!/usr/bin/env bash
# Drive report check: the sample report of trasse-export-report (example write_report_sample:
# a 2.9 km drive built with Alignment::from_chain) renders in headless Chromium at a
# laptop's 900 px and a desktop's 1400 px. Each screenshot must be a PNG of that size
# carrying far more detail than a blank page, and the DOM Chromium builds must hold the
# four inline SVG plots (map, curvature, heading, height), the map's station labels and
# scale bar and the element table's scrolling box. The screenshots stay in the test
# output folder ($TRASSE_TEST_OUTPUT, default target/test-output/report) to be looked at.
# Chromium runs offline: the report needs no network and loads nothing.
set -euo pipefail
cd "$(dirname "$0")/../.."
browser=""
for candidate in chromium chromium-browser google-chrome; do
  if command -v "$candidate" >/dev/null; then browser=$candidate; break; fi
done
[ -n "$browser" ] || { echo "report check: chromium missing (apt-get install -y chromium)"; exit 1; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
out=${TRASSE_TEST_OUTPUT:-target/test-output}/report
mkdir -p "$out"
cargo run --release -q -p trasse-export-report --example write_report_sample -- "$tmp/sample.report.html"

flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking
       --disable-component-update --disable-sync)
shoot() { # html png width
  "$browser" "${flags[@]}" --window-size="$3,2000" --user-data-dir="$(mktemp -d -p "$tmp")" --screenshot="$2" "file://$1" \
    >"$tmp/chromium.log" 2>&1 || { echo "report check: chromium failed:"; tail -20 "$tmp/chromium.log"; exit 1; }
  [ -s "$2" ] || { echo "report check: no screenshot $2"; tail -20 "$tmp/chromium.log"; exit 1; }
}
printf '<!DOCTYPE html><html><head><meta charset="utf-8"/></head><body></body></html>\n' >"$tmp/blank.html"
for width in 900 1400; do
  shoot "$tmp/sample.report.html" "$out/report-$width.png" "$width"
  shoot "$tmp/blank.html" "$tmp/blank-$width.png" "$width"
  # PNG signature and IHDR size (bytes 16..24, big-endian width and height).
  python3 - "$out/report-$width.png" "$tmp/blank-$width.png" "$width" <<'PY'
import struct, sys
report, blank = (open(p, "rb").read() for p in sys.argv[1:3])
width = int(sys.argv[3])
assert report[:8] == b"\x89PNG\r\n\x1a\n", "report check: screenshot is not a PNG"
w, h = struct.unpack(">II", report[16:24])
assert (w, h) == (width, 2000), f"report check: screenshot is {w}x{h}, expected {width}x2000"
# A blank page compresses to almost nothing; plots, tables and text do not.
ratio = len(report) / max(len(blank), 1)
assert ratio > 5, f"report check: screenshot ({len(report)} B) hardly differs from a blank page ({len(blank)} B)"
print(f"report check: screenshot {w}x{h}, {len(report)} bytes ({ratio:.0f}x a blank page)")
PY
done
cp "$tmp/sample.report.html" "$out/"

"$browser" "${flags[@]}" --user-data-dir="$(mktemp -d -p "$tmp")" --dump-dom "file://$tmp/sample.report.html" \
  >"$tmp/dom.html" 2>>"$tmp/chromium.log"
svgs=$(grep -o '<svg' "$tmp/dom.html" | wc -l)
[ "$svgs" -eq 4 ] || { echo "report check: Chromium's DOM holds $svgs <svg> plots, expected 4"; exit 1; }
grep -q 'Curvature diagram' "$tmp/dom.html" || { echo "report check: curvature diagram missing from the DOM"; exit 1; }
for text in '1+000.00' '500 m' '#3 R 600' 'K 205' '<div class="scroll">'; do
  grep -qF "$text" "$tmp/dom.html" || { echo "report check: '$text' missing from the DOM"; exit 1; }
done
echo "report check: sample report renders in $("$browser" --version 2>/dev/null | head -1): 4 inline SVG plots;" \
  "screenshots at 900 and 1400 px in $out"
