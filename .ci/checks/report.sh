#!/usr/bin/env bash
# Drive report check: the sample report of trasse-export-report (example write_report_sample:
# a 2.9 km drive built with Alignment::from_chain) renders in headless Chromium. The
# screenshot must be a 1200×2000 PNG carrying far more detail than a blank page, and the
# DOM Chromium builds must hold the four inline SVG plots (map, curvature, heading, height).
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
cargo run --release -q -p trasse-export-report --example write_report_sample -- "$tmp/sample.report.html"

flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking
       --disable-component-update --disable-sync --window-size=1200,2000)
shoot() { # html png
  "$browser" "${flags[@]}" --user-data-dir="$(mktemp -d -p "$tmp")" --screenshot="$2" "file://$1" \
    >"$tmp/chromium.log" 2>&1 || { echo "report check: chromium failed:"; tail -20 "$tmp/chromium.log"; exit 1; }
  [ -s "$2" ] || { echo "report check: no screenshot $2"; tail -20 "$tmp/chromium.log"; exit 1; }
}
printf '<!DOCTYPE html><html><head><meta charset="utf-8"/></head><body></body></html>\n' >"$tmp/blank.html"
shoot "$tmp/sample.report.html" "$tmp/report.png"
shoot "$tmp/blank.html" "$tmp/blank.png"

# PNG signature and IHDR size (bytes 16..24, big-endian width and height).
python3 - "$tmp/report.png" "$tmp/blank.png" <<'PY'
import struct, sys
report, blank = (open(p, "rb").read() for p in sys.argv[1:3])
assert report[:8] == b"\x89PNG\r\n\x1a\n", "report check: screenshot is not a PNG"
w, h = struct.unpack(">II", report[16:24])
assert (w, h) == (1200, 2000), f"report check: screenshot is {w}x{h}, expected 1200x2000"
# A blank page compresses to almost nothing; plots, tables and text do not.
ratio = len(report) / max(len(blank), 1)
assert ratio > 5, f"report check: screenshot ({len(report)} B) hardly differs from a blank page ({len(blank)} B)"
print(f"report check: screenshot {w}x{h}, {len(report)} bytes ({ratio:.0f}x a blank page)")
PY

"$browser" "${flags[@]}" --user-data-dir="$(mktemp -d -p "$tmp")" --dump-dom "file://$tmp/sample.report.html" \
  >"$tmp/dom.html" 2>>"$tmp/chromium.log"
svgs=$(grep -o '<svg' "$tmp/dom.html" | wc -l)
[ "$svgs" -eq 4 ] || { echo "report check: Chromium's DOM holds $svgs <svg> plots, expected 4"; exit 1; }
grep -q 'Curvature diagram' "$tmp/dom.html" || { echo "report check: curvature diagram missing from the DOM"; exit 1; }
echo "report check: sample report renders in $("$browser" --version 2>/dev/null | head -1): 4 inline SVG plots"
