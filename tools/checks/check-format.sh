#!/usr/bin/env bash
# check-format.sh CLANG_FORMAT ROOT PENDING_LIST [EXCLUDE_REGEX]
#
# The .clang-format ratchet. Every C/C++ source under ROOT (the files git tracks there, plus
# the untracked ones it does not ignore; every file when ROOT is not in a git work tree) must
# be exactly as clang-format writes it, except the files PENDING_LIST names (paths relative
# to ROOT, one a line, # comments): those predate the check and are formatted when they are
# next edited at length, then taken off the list. A new file is therefore formatted from its
# first commit, and a formatted file stays formatted. Fails (exit 1) naming each file that
# differs, and each list entry that names no file (the list only shrinks). One clang-format
# process checks all the files, so the check takes seconds.
set -euo pipefail
if [ $# -lt 3 ] || [ $# -gt 4 ]; then
	echo "usage: $0 CLANG_FORMAT ROOT PENDING_LIST [EXCLUDE_REGEX]" >&2
	exit 2
fi
cf=$1 root=$2 pending=$3 exclude=${4:-}
[ -d "$root" ] || { echo "check-format: no directory $root" >&2; exit 2; }
[ -f "$pending" ] || { echo "check-format: no list $pending" >&2; exit 2; }
pending=$(cd "$(dirname "$pending")" && pwd)/$(basename "$pending")
cd "$root"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
	files=$(git ls-files --cached --others --exclude-standard -- '*.cpp' '*.hpp' '*.h' '*.c' '*.cc')
else
	files=$(find . -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.c' -o -name '*.cc' \) |
		sed 's|^\./||' | sort)
fi
if [ -n "$exclude" ]; then
	files=$(grep -Ev -- "$exclude" <<<"$files" || true)
fi
listed=$(sed -e 's/#.*//' -e 's/[[:space:]]*$//' "$pending" | grep -v '^$' || true)
fail=0
while IFS= read -r f; do
	[ -n "$f" ] || continue
	if [ ! -f "$f" ]; then
		echo "check-format: $pending names $f, which is not a file: take it off the list"
		fail=1
	fi
done <<<"$listed"
check=$(grep -Fxv -f <(printf '%s\n' "$listed") <<<"$files" || true)
if [ -z "$check" ]; then
	echo "check-format: FAIL: no file to check under $root"
	exit 1
fi
n=$(wc -l <<<"$check")
if ! out=$(xargs -d '\n' "$cf" --dry-run -Werror <<<"$check" 2>&1); then
	echo "check-format: FAIL: not as clang-format writes them (clang-format -i FILE):"
	grep -E '^[^ ]+:[0-9]+:[0-9]+: error' <<<"$out" | cut -d: -f1 | sort -u | sed 's/^/  /'
	fail=1
fi
if [ "$fail" -ne 0 ]; then
	exit 1
fi
echo "check-format: $n files as clang-format writes them ($(wc -l <<<"$listed") pending on $(basename "$pending"))"
