#!/usr/bin/env bash
# Runs the README's main command exactly as a newcomer copies it, and checks that the
# README's test command is the one .ci/run ran (`cargo test`).
set -euo pipefail
cd "$(dirname "$0")/.."
main=$(awk '/^# 1\. /{getline; print; exit}' README.md)
tests=$(awk '/^# 2\. /{getline; print; exit}' README.md)
[ -n "$main" ] || { echo "README has no '# 1.' main command"; exit 1; }
[ "$tests" = "cargo test" ] || { echo "README test command is '$tests', .ci/run runs 'cargo test'"; exit 1; }
rm -rf out
echo "+ $main"
bash -c "$main"
[ -n "$(ls -A out 2>/dev/null)" ] || { echo "main command wrote nothing under out/"; exit 1; }
ls -lR out | head -40
