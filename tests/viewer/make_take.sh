#!/usr/bin/env bash
# Fixture of the viewer tests: a small synthetic take, calibrated and replayed, with the
# packets' serial byte stream (--capture) and `mocapi decode` of it.
# Usage: make_take.sh MOCAPI MOCAPI_SYNTH OUTDIR
set -euo pipefail
mocapi=$1 synth=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
"$synth" -o "$out/take" --size 320x240 --frames 90 --fps 30 --motion wave --supersample 2 >/dev/null
"$mocapi" calibrate "$out/take" >/dev/null
"$mocapi" replay "$out/take" --csv "$out/poses.csv" --capture "$out/capture.bin" --no-progress >/dev/null
"$mocapi" decode "$out/capture.bin" >"$out/decode.csv"
echo "make_take: $(($(wc -l <"$out/decode.csv") - 1)) packets in $out/capture.bin"
