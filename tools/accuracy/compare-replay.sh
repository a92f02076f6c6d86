#!/usr/bin/env bash
# Byte-identity of two builds' replays: every take under TAKES_DIR (a directory holding
# calib.txt) is replayed by BUILD_A's and BUILD_B's mocapi with the same calib.txt, and the
# poses CSVs and --trace logs (blobs, pairings, marker decisions) are compared with cmp.
#   tools/accuracy/compare-replay.sh BUILD_A BUILD_B TAKES_DIR
# A build's outputs are kept beside each take under .replay-<first 12 hex of the binary's
# sha256>/ and reused while the binary is unchanged, so a fixed reference (say, main's
# build) is replayed once. Exit 0 when every take is identical, 1 otherwise.
set -euo pipefail
if [ $# -ne 3 ]; then
	echo "usage: $0 BUILD_A BUILD_B TAKES_DIR" >&2
	exit 2
fi
bins=()
for b in "$1" "$2"; do
	m=$b/firmware/mocapi
	[ -x "$m" ] || { echo "compare-replay: $m not built" >&2; exit 2; }
	bins+=("$m")
done
takes=$3
replay() {  # BIN TAKE -> prints the output directory
	local bin=$1 take=$2 key out
	key=$(sha256sum "$bin" | cut -c1-12)
	out=$take/.replay-$key
	if [ ! -f "$out/done" ]; then
		rm -rf "$out"
		mkdir -p "$out"
		"$bin" replay "$take" --csv "$out/poses.csv" --trace "$out/trace.txt" --no-progress >"$out/stdout.txt"
		touch "$out/done"
	fi
	echo "$out"
}
n=0 same=0 frames=0
for take in "$takes"/*/; do
	take=${take%/}
	[ -f "$take/calib.txt" ] || continue
	n=$((n + 1))
	a=$(replay "${bins[0]}" "$take")
	b=$(replay "${bins[1]}" "$take")
	rows=$(($(wc -l <"$a/poses.csv") - 1))
	if cmp -s "$a/poses.csv" "$b/poses.csv" && cmp -s "$a/trace.txt" "$b/trace.txt"; then
		same=$((same + 1))
		frames=$((frames + rows))
		printf '%-16s identical  (%d frames, trace %d lines)\n' "$(basename "$take")" "$rows" "$(wc -l <"$a/trace.txt")"
	else
		printf '%-16s DIFFERENT  csv: %s  trace: %s\n' "$(basename "$take")" \
			"$(cmp "$a/poses.csv" "$b/poses.csv" 2>&1 | head -1 || true)" \
			"$(cmp "$a/trace.txt" "$b/trace.txt" 2>&1 | head -1 || true)"
	fi
done
echo "compare-replay: $same of $n takes identical ($frames frames)"
[ "$n" -gt 0 ] && [ "$same" -eq "$n" ]
