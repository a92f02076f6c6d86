#!/usr/bin/env bash
# expect-fail.sh NEEDLE... -- COMMAND ARGS...
# Inverted wrapper for the negative tests: succeeds only if COMMAND exits with
# status 1 (a check failure, not a usage error) and its output contains every NEEDLE
# (extended regex), proving that each violation planted in the fixture was caught.
set -uo pipefail
needles=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
	needles+=("$1")
	shift
done
[ $# -gt 1 ] || { echo "usage: $0 NEEDLE... -- COMMAND ARGS..." >&2; exit 2; }
shift
out=$("$@" 2>&1)
rc=$?
printf '%s\n' "$out"
if [ $rc -ne 1 ]; then
	echo "expect-fail: expected exit status 1 from the checker, got $rc"
	exit 1
fi
for n in "${needles[@]}"; do
	if ! grep -qE -- "$n" <<<"$out"; then
		echo "expect-fail: the checker failed but did not report: $n"
		exit 1
	fi
done
echo "expect-fail: OK: the checker rejected the fixture for every planted violation"
