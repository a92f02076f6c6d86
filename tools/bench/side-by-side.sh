#!/usr/bin/env bash
# The side-by-side figures of the README's speed section: renders four short takes (a
# parametric motion and a CMU clip, each at 640x480 and 1280x720), calibrates them and runs
# mocapi-bench-opencv on each, plus the 640x480 parametric take with every pixel foreground.
#   tools/bench/side-by-side.sh [BUILD_DIR [OUT_DIR]]   (defaults build/host, build/bench)
# Takes are kept in OUT_DIR and reused. Run it on a quiet machine, not while compiling;
# compare ratios from one run, and run it more than once to see the spread.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build/host}
out=${2:-build/bench}
synth=$build/tools/synth/mocapi-synth
mocapi=$build/firmware/mocapi
bench=$build/tools/bench/mocapi-bench-opencv
for b in "$mocapi" "$bench"; do
	[ -x "$b" ] || { echo "side-by-side.sh: $b not built (needs libopencv-dev for the bench)" >&2; exit 1; }
done
mkdir -p "$out"
# name  size  focal  motion-or-clip  backdrop  seed
takes=(
	"vga-spread 640x480   550 spread procedural 21"
	"vga-punch  640x480   550 002_05 chelsea    22"
	"hd-spread  1280x720 1100 spread procedural 23"
	"hd-punch   1280x720 1100 002_05 chelsea    24"
)
for t in "${takes[@]}"; do
	read -r name size focal motion bg seed <<<"$t"
	dir=$out/$name
	if [ ! -f "$dir/calib.txt" ]; then
		[ -x "$synth" ] || { echo "side-by-side.sh: $synth not built" >&2; exit 1; }
		if [[ $motion == 0* ]]; then mo=(--bvh "$motion"); else mo=(--motion "$motion"); fi
		"$synth" -o "$dir" --size "$size" --focal "$focal" "${mo[@]}" --background "$bg" --seed "$seed" \
			--frames 60 -q
		"$mocapi" calibrate "$dir" >/dev/null
	fi
done
for t in "${takes[@]}"; do
	read -r name _ <<<"$t"
	"$bench" "$out/$name" --frames 60 --passes 3
	echo
done
"$bench" "$out/vga-spread" --frames 60 --passes 3 --all-foreground
