#!/usr/bin/env bash
# Accuracy under hostile calibration (compact calibration objects, strong and differing lenses):
# renders each take with tools/synth, then scores the replay with four calibrations:
#   before  `mocapi calibrate` of BEFORE_BUILD (e.g. main's build), replayed by that build
#   after   `mocapi calibrate` of BUILD_DIR
#   dlt     `mocapi calibrate --no-distortion` (plain DLT)
#   truth   the renderer's true cameras (tools/synth truth_calib.txt), the tracker's floor
# Prints one line of scores per take and calibration (markers counted where >= 40 px show in
# both views; definitions in firmware/src/score/score.hpp), plus the kept k1 per camera.
#   tools/accuracy/calib-matrix.sh [BUILD_DIR [OUT_DIR [BEFORE_BUILD]]]
#   (defaults build/host, build/calib-accuracy, no "before" rows)
# Takes are kept in OUT_DIR and reused on a second run; delete it to render afresh.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build/host}
out=${2:-build/calib-accuracy}
before=${3:-}
synth=$build/tools/synth/mocapi-synth
mocapi=$build/firmware/mocapi
for b in "$synth" "$mocapi" ${before:+"$before/firmware/mocapi"}; do
	[ -x "$b" ] || { echo "calib-matrix.sh: $b not built (cmake --build --preset host)" >&2; exit 1; }
done
mkdir -p "$out"

# name  object  motion-or-clip  backdrop  camera-distance-mm  frames  seed  lens options...
takes=(
	"box8-a   box8  002_05 coffee     1800 300 21 --lens-random 1"
	"box8-b   box8  spread procedural 2200 150 22 --k1=-0.2,-0.12 --k2=0.03,0.01 --principal-offset=10,-8,-12,6"
	"box8-c   box8  reach  chelsea    2000 300 23 --lens-random 4 --cam-roll=2,-1.5 --cam-height=100,20"
	"box24-a  box24 005_02 chelsea    2000 300 24 --lens-random 2"
	"box24-b  box24 cross  procedural 1800 150 25 --k1=-0.08,-0.15 --k2=0.01,0.02 --principal-offset=-9,5,8,-10"
	"box24-c  box24 002_10 coffee     2200 300 26 --lens-random 8 --cam-pan=1.5,-1.5 --baseline 900"
)

# truth_calib.txt (INI) -> calib.txt v1.
truth_to_calib() {
	awk 'BEGIN { print "mocapi-calib 1" }
	/^\[camera\./ { if (name != "") emit(); name = substr($1, 9, length($1) - 9); next }
	/=/ { k = $1; sub(/^[^=]*= */, ""); v[k] = $0 }
	function emit() {
		print "camera " name; print "size " v["width"] " " v["height"]; print "dlt " v["dlt"]
		print "distortion " v["cx"] " " v["cy"] " " v["s"] " " v["k1"] " " v["k2"]
		print "rms_px 0"; print "loo_rms_px 0"; print "points 0"
	}
	END { emit() }' "$1"
}

score() {  # mocapi take calib-file label
	local m=$1 dir=$2 cal=$3 label=$4 k s
	cp "$cal" "$dir/calib.txt"
	k=$(awk '$1 == "distortion" { printf "%s%.3f", n++ ? "," : "", $5 * (320 / $4) ^ 2 }' "$cal")
	if ! "$m" replay "$dir" --no-progress >"$dir/replay-$label.txt" 2>&1; then
		s="replay refused: $(grep -m1 -iE 'error|camera' "$dir/replay-$label.txt" | cut -c1-80)"
	else
		s=$(grep -E 'RMS|reported|correct pose|identity' "$dir/replay-$label.txt" | tr -s ' ' | tr '\n' ' ' |
			sed -E 's/3D error RMS/RMS/; s/95th percentile/p95/; s/ visible markers//; s/; every visible bone within 10 deg//; s/swapped marker-frames/swaps/')
	fi
	printf '%-8s %-6s %-15s | %s\n' "$(basename "$dir")" "$label" "$k" "$s"
}

printf '%-8s %-6s %-15s | %s\n' take calib "k1 (s=W/2) L,R" "scores"
for t in "${takes[@]}"; do
	read -r name obj motion bg dist frames seed lens <<<"$t"
	dir=$out/$name
	if [ ! -f "$dir/mocapi.conf" ]; then  # written last: a complete take
		if [[ $motion == 0* ]]; then mo=(--bvh "$motion"); else mo=(--motion "$motion"); fi
		# shellcheck disable=SC2086
		"$synth" -o "$dir" "${mo[@]}" --background "$bg" --calib-object "$obj" --cam-distance "$dist" \
			--seed "$seed" --frames "$frames" -q $lens
	fi
	truth_to_calib "$dir/truth_calib.txt" >"$dir/calib-truth.txt"
	if [ -n "$before" ]; then
		"$before/firmware/mocapi" calibrate "$dir" -o "$dir/calib-before.txt" >"$dir/calibrate-before.txt"
		score "$before/firmware/mocapi" "$dir" "$dir/calib-before.txt" before
	fi
	"$mocapi" calibrate "$dir" -o "$dir/calib-after.txt" >"$dir/calibrate-after.txt"
	score "$mocapi" "$dir" "$dir/calib-after.txt" after
	"$mocapi" calibrate "$dir" --no-distortion -o "$dir/calib-dlt.txt" >/dev/null
	score "$mocapi" "$dir" "$dir/calib-dlt.txt" dlt
	score "$mocapi" "$dir" "$dir/calib-truth.txt" truth
done
