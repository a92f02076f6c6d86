#!/usr/bin/env bash
# Accuracy over a matrix of rendered takes (the figures in the README's status section):
# renders each take with tools/synth (300 frames, 640x480, 60 fps), calibrates it from its
# calibration points, replays it through the board's pipeline and prints one line of scores
# per take (markers counted where >= 40 px show in both views; definitions in
# firmware/src/score/score.hpp).
#   tools/accuracy/matrix.sh [--hostile] [--tune|--tune-more|--tune-extra] [--frames N] [BUILD_DIR [OUT_DIR]]
#   (defaults build/host, build/accuracy)
# --hostile renders the same list with mocapi-synth --hostile (glossy, blurred, MJPEG-compressed
# takes with backdrop regions in the markers' colours and generic HSV boxes; tools/synth/README.md)
# into build/accuracy-hostile by default.
# Seeds: the 13 takes below are the *report* set (seeds 1-16): the README's figures come from
# them, and no constant is tuned on them. --tune replays the *tune* set instead: four other
# set-ups with seeds 201-204, 120 frames by default (seconds per replay), into
# build/accuracy[-hostile]-tune; tune on these only. --tune-more replays nine more tune set-ups
# (seeds 205-213, 120 frames, the report set's motions and backdrops in other combinations;
# prefix x-) into build/accuracy[-hostile]-tune-more. --tune-extra replays twelve further tune
# set-ups (seeds 214-225, 120 frames, the same ingredients in new combinations; prefix y-) into
# build/accuracy[-hostile]-tune-extra. --frames overrides the frame count
# (a take already rendered is reused whatever its length: use a fresh OUT_DIR).
# Needs mocapi and mocapi-synth built (cmake --build --preset host). Takes are kept in
# OUT_DIR and reused on a second run; delete it to render afresh.
set -euo pipefail
cd "$(dirname "$0")/../.."
hostile=()
tune=
frames=
while [ $# -gt 0 ]; do
	case $1 in
	--hostile) hostile=(--hostile) ;;
	--tune) tune=-tune ;;
	--tune-more) tune=-tune-more ;;
	--tune-extra) tune=-tune-extra ;;
	--frames) frames=$2; shift ;;
	*) break ;;
	esac
	shift
done
build=${1:-build/host}
out=${2:-build/accuracy${hostile:+-hostile}$tune}
synth=$build/tools/synth/mocapi-synth
mocapi=$build/firmware/mocapi
for b in "$synth" "$mocapi"; do
	[ -x "$b" ] || { echo "matrix.sh: $b not built (cmake --build --preset host)" >&2; exit 1; }
done
mkdir -p "$out"

# name  motion-or-clip  backdrop  calibration-points  camera-distance-mm  seed  chroma  extra synth options
takes=(
	"spread24   spread  procedural 24 1800  1 422"
	"reach24    reach   procedural 24 1800 11 422"
	"wave8      wave    coffee      8 2000 12 420jpeg"
	"cross24    cross   chelsea    24 1700 13 422"
	"punch8     002_05  coffee      8 1800  2 422     --exposure-drift 0.15"
	"punch24    002_05  chelsea    24 2000  3 420jpeg --exposure-drift 0.15 --bvh-start 100"
	"punch24d   002_05  chelsea    24 1900 14 422     --exposure-drift 0.3 --bvh-start 200"
	"wash8      002_10  chelsea     8 1700  4 422     --exposure-drift 0.15"
	"wash24     002_10  coffee     24 1900  5 422     --exposure-drift 0.15 --bvh-start 50"
	"wash24b    002_10  chelsea    24 2000 16 422     --exposure-drift 0.1 --bvh-start 250 --baseline 800"
	"dance24    005_02  coffee     24 1800  6 420jpeg --exposure-drift 0.15"
	"dance8     005_02  chelsea     8 2000  7 422     --exposure-drift 0.15 --bvh-start 150"
	"dance8n    005_02  coffee      8 1700 15 420jpeg --exposure-drift 0.1 --bvh-start 300 --noise 4"
)
if [ "$tune" = -tune-extra ]; then
	# Further tune set-ups: seeds used by no report take.
	takes=(
		"y-spread8  spread  coffee      8 1900 214 420jpeg --exposure-drift 0.15"
		"y-reach8   reach   chelsea     8 1700 215 422     --exposure-drift 0.1"
		"y-wave24   wave    procedural 24 1800 216 422"
		"y-cross8   cross   coffee      8 2000 217 420jpeg --exposure-drift 0.15"
		"y-punch8c  002_05  chelsea     8 1700 218 422     --exposure-drift 0.3 --bvh-start 240"
		"y-punch24p 002_05  procedural 24 1800 219 420jpeg --bvh-start 60"
		"y-wash8c   002_10  coffee      8 2000 220 420jpeg --exposure-drift 0.15 --bvh-start 300 --noise 4"
		"y-wash24p  002_10  procedural 24 1700 221 422     --bvh-start 90"
		"y-dance24c 005_02  chelsea    24 2000 222 422     --exposure-drift 0.1 --bvh-start 260 --baseline 800"
		"y-dance8p  005_02  procedural  8 1800 223 420jpeg --exposure-drift 0.15 --bvh-start 100"
		"y-dance24n 005_02  coffee     24 1900 224 422     --exposure-drift 0.15 --bvh-start 40 --noise 4"
		"y-cross24c cross   chelsea    24 2000 225 420jpeg --exposure-drift 0.15"
	)
	frames=${frames:-120}
elif [ "$tune" = -tune-more ]; then
	# More tune set-ups: seeds used by no report take.
	takes=(
		"x-wash8    002_10  chelsea     8 1700 205 422     --exposure-drift 0.15 --bvh-start 120"
		"x-spread24 spread  procedural 24 1800 206 422"
		"x-reach24  reach   procedural 24 1900 207 422"
		"x-wave8    wave    coffee      8 2000 208 420jpeg"
		"x-wash24   002_10  coffee     24 1900 209 422     --exposure-drift 0.15 --bvh-start 180"
		"x-punch24  002_05  chelsea    24 2000 210 420jpeg --exposure-drift 0.15 --bvh-start 160"
		"x-dance24  005_02  coffee     24 1800 211 420jpeg --exposure-drift 0.15 --bvh-start 220"
		"x-dance8n  005_02  coffee      8 1700 212 420jpeg --exposure-drift 0.1 --bvh-start 20 --noise 4"
		"x-cross24  cross   coffee     24 1900 213 422"
	)
	frames=${frames:-120}
elif [ -n "$tune" ]; then
	# The tune set: seeds used by no report take.
	takes=(
		"t-punch8   002_05  coffee      8 1900 201 422     --exposure-drift 0.15 --bvh-start 40"
		"t-cross24  cross   chelsea    24 1800 202 420jpeg"
		"t-dance24  005_02  chelsea    24 1800 203 422     --exposure-drift 0.15 --bvh-start 80"
		"t-dance8   005_02  chelsea     8 2000 204 422     --exposure-drift 0.15 --bvh-start 150"
	)
	frames=${frames:-120}
fi
frames=${frames:-300}
printf '%-10s %-7s %-10s %3s %5s | %s\n' take motion backdrop pts cam-mm "scores"
for t in "${takes[@]}"; do
	read -r name motion bg pts dist seed chroma extra <<<"$t"
	dir=$out/$name
	if [ ! -f "$dir/truth.csv" ]; then
		if [[ $motion == 0* ]]; then mo=(--bvh "$motion"); else mo=(--motion "$motion"); fi
		# shellcheck disable=SC2086
		"$synth" -o "$dir" "${mo[@]}" --background "$bg" --calib-points "$pts" --cam-distance "$dist" \
			--seed "$seed" --chroma "$chroma" --frames "$frames" -q "${hostile[@]}" $extra
	fi
	"$mocapi" calibrate "$dir" >/dev/null
	"$mocapi" replay "$dir" --no-progress >"$dir/replay.txt"
	scores=$(grep -E 'RMS|reported|correct pose|identity|ok=1 beyond' "$dir/replay.txt" | tr -s ' ' | tr '\n' ' ' |
		sed -E 's/3D error RMS/RMS/; s/95th percentile/p95/; s/ visible markers//; s/; every visible bone within 10 deg//; s/swapped marker-frames/swaps/; s/ok=1 beyond 50 mm ([0-9]+) marker-frames/ok=1 >50mm \1/')
	printf '%-10s %-7s %-10s %3s %5s | %s\n' "$name" "$motion" "$bg" "$pts" "$dist" "$scores"
done
