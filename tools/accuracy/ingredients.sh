#!/usr/bin/env bash
# One hostile ingredient at a time (tools/synth/README.md, "Accuracy on hostile takes"): renders
# the spread24 and dance24 set-ups of matrix.sh (90 frames) clean and with each of
# mocapi-synth's hostile options alone, at the values --hostile gives them, calibrates and
# replays each and prints one line of scores per take.
#   tools/accuracy/ingredients.sh [BUILD_DIR [OUT_DIR]]   (defaults build/host, build/ingredients)
# Takes are kept in OUT_DIR and reused on a second run; delete it to render afresh.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build/host}
out=${2:-build/ingredients}
synth=$build/tools/synth/mocapi-synth
mocapi=$build/firmware/mocapi
for b in "$synth" "$mocapi"; do
	[ -x "$b" ] || { echo "ingredients.sh: $b not built (cmake --build --preset host)" >&2; exit 1; }
done
mkdir -p "$out"
# name  synth options of the set-up
setups=(
	"spread24 --motion spread --background procedural --calib-points 24 --cam-distance 1800 --seed 1 --chroma 422"
	"dance24  --bvh 005_02 --background coffee --calib-points 24 --cam-distance 1800 --seed 6 --chroma 420jpeg --exposure-drift 0.15"
)
# name  the option alone (as --hostile sets it)
options=(
	"clean"
	"specular --specular 0.9"
	"shape --irregular-glove --sleeve-folds"
	"patches --backdrop-patches"
	"blur --blur 0.0166667 --motion-speed 1.5"
	"mjpeg --jpeg 75 --noise 3 --awb-drift 0.05"
	"boxes --generic-boxes --marker-mm 48 --glove-mm 90"
)
for s in "${setups[@]}"; do
	read -r sname sopts <<<"$s"
	for o in "${options[@]}"; do
		read -r oname oopts <<<"$o"
		dir=$out/$sname-$oname
		if [ ! -f "$dir/truth.csv" ]; then
			# shellcheck disable=SC2086
			"$synth" -o "$dir" $sopts --frames 90 -q $oopts
		fi
		"$mocapi" calibrate "$dir" >/dev/null
		"$mocapi" replay "$dir" --no-progress >"$dir/replay.txt"
		scores=$(grep -E 'RMS|reported|correct pose|identity|ok=1 beyond' "$dir/replay.txt" | tr -s ' ' | tr '\n' ' ' |
			sed -E 's/3D error RMS/RMS/; s/95th percentile/p95/; s/ visible markers//; s/; every visible bone within 10 deg//; s/swapped marker-frames/swaps/; s/ok=1 beyond 50 mm ([0-9]+) marker-frames/ok=1 >50mm \1/')
		printf '%-18s | %s\n' "$sname-$oname" "$scores"
	done
done
