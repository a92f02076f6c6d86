#!/usr/bin/env bash
# Instructions per frame, load-free (a noisy shared machine cannot disturb them):
#   tools/bench/count-instructions.sh TAKE [MOCAPI [FRAMES]]
# Runs `mocapi bench TAKE --frames FRAMES --passes 1 --seconds 0 --only PART` under
# valgrind's callgrind twice, collecting only inside one function each time:
#   detect    mocapi::dsp::Detector::detect   (--only detect: 2 * FRAMES calls, both views)
#   pipeline  mocapi::fw::Pipeline::process   (--only pipeline: FRAMES stereo frames on one
#             thread: both detections + tracker)
# and prints instructions per camera frame (detect) and per stereo frame (pipeline), plus
# the top functions of the detection count. Extra environment for mocapi (e.g. a SIMD
# level, see firmware/src/app/README.md) passes through.
# valgrind runs on x86-64 here; for aarch64 see tools/bench/README.md.
set -euo pipefail
take=${1:?usage: count-instructions.sh TAKE [MOCAPI [FRAMES]]}
mocapi=${2:-build/host/firmware/mocapi}
frames=${3:-20}
command -v valgrind >/dev/null || { echo "count-instructions: valgrind not installed" >&2; exit 1; }
[ -x "$mocapi" ] || { echo "count-instructions: $mocapi not built" >&2; exit 1; }
# glibc's memset clears blocks of 2 KB or more with `rep stosb`, which callgrind counts as one
# instruction per byte stored; with the threshold out of reach memset stores 32 bytes per
# vector instruction (as aarch64's does), so a large clear counts what it executes.
export GLIBC_TUNABLES=${GLIBC_TUNABLES:-glibc.cpu.x86_rep_stosb_threshold=1073741824}
tmp=$(mktemp -d /tmp/mocapi-count.XXXXXX)
trap 'rm -rf "$tmp"' EXIT

# count NAME FUNCTION CALLS: total Ir collected inside FUNCTION, divided by CALLS.
count() {
	local name=$1 fn=$2 calls=$3 out=$tmp/$1.out
	valgrind --tool=callgrind --callgrind-out-file="$out" --collect-atstart=no \
		--toggle-collect="$fn" "$mocapi" bench "$take" --frames "$frames" --passes 1 \
		--seconds 0 --only "$name" >"$tmp/$name.log" 2>&1 || { cat "$tmp/$name.log" >&2; exit 1; }
	local total
	total=$(awk '/^(summary|totals):/ { print $2; exit }' "$out")
	[ -n "$total" ] && [ "$total" -gt 0 ] || { echo "count-instructions: nothing collected in $fn" >&2; exit 1; }
	# The bench's own frame count (it may load fewer frames than asked).
	local n
	n=$(sed -n 's/^frames: \([0-9]*\) of.*/\1/p' "$tmp/$name.log")
	echo "$name: $((total / (n * calls))) instructions per frame ($total over $n x $calls calls)"
	if [ "$name" = detect ]; then
		callgrind_annotate --inclusive=no "$out" 2>/dev/null | awk '/^-+$/ { d++; next } d == 3 && NF' |
			head -n 12 | sed 's/^/    /'
	fi
}
count detect 'mocapi::dsp::Detector::detect*' 2
count pipeline 'mocapi::fw::Pipeline::process*' 1
