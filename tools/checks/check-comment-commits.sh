#!/usr/bin/env bash
# check-comment-commits.sh ROOT [EXCLUDE_REGEX]
#
# No comment names a commit: history belongs in commit messages, and a comment citing a
# commit id ("fixed in ...") goes stale once that commit is rebased, squashed or forgotten.
# Reads the comments of every C/C++ and JavaScript source, CMake file and script under ROOT
# (the files git tracks there plus the untracked ones it does not ignore; every file when ROOT
# is not in a git work tree; paths matching EXCLUDE_REGEX, relative to ROOT, skipped) and
# fails (exit 1) naming each comment holding a word of 7 to 40 lower-case hex digits with at
# least one digit and one letter: an abbreviated or full commit id as git prints it. Not
# counted: 0x constants, upper-case words (termios' B4000000), longer hex strings (a sha256
# is not a commit id). Comments are found by line: in C-like files from "//" or inside
# "/* */"; in CMake, shell and Python files from a "#" at the line's start or after a blank.
set -euo pipefail
if [ $# -lt 1 ] || [ $# -gt 2 ] || [ ! -d "$1" ]; then
	echo "usage: $0 ROOT [EXCLUDE_REGEX]" >&2
	exit 2
fi
root=$(cd "$1" && pwd)
exclude=${2:-}
cd "$root"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
	list=$(git ls-files -co --exclude-standard -- .)
else
	list=$(find . -type f | sed 's|^\./||')
fi
files=()
while IFS= read -r f; do
	[ -n "$f" ] && [ -f "$f" ] || continue
	if [ -n "$exclude" ] && [[ "$f" =~ $exclude ]]; then continue; fi
	case "$f" in
	*.c | *.cc | *.cpp | *.h | *.hpp | *.inc | *.js | *.mjs) files+=("c:$f") ;;
	*CMakeLists.txt | *.cmake | *.sh | *.py | *.bash) files+=("sh:$f") ;;
	.ci/*) files+=("sh:$f") ;;
	esac
done <<<"$list"
if [ "${#files[@]}" -eq 0 ]; then
	echo "check-comment-commits: FAIL: no sources under $root"
	exit 1
fi
paths=()
styles=""
for entry in "${files[@]}"; do
	paths+=("${entry#*:}")
	styles+="${entry%%:*} "
done
hits=$(awk -v styles="$styles" '
	function report(text,    w, n, i) {
		n = split(text, w, /[^0-9A-Za-z_]+/)
		for (i = 1; i <= n; i++)
			if (w[i] ~ /^[0-9a-f]+$/ && length(w[i]) >= 7 && length(w[i]) <= 40 &&
			    w[i] ~ /[0-9]/ && w[i] ~ /[a-f]/ && index(text, "0x" w[i]) == 0) {
				printf "  %s:%d: %s\n", FILENAME, FNR, w[i]
				return
			}
	}
	BEGIN { split(styles, style, " ") }
	FNR == 1 { ++nfile; inblock = 0 }
	style[nfile] == "c" {
		line = $0
		if (inblock) {
			e = index(line, "*/")
			if (e == 0) { report(line); next }
			report(substr(line, 1, e)); inblock = 0; line = substr(line, e + 2)
		}
		s = index(line, "//"); b = index(line, "/*")
		if (s > 0 && (b == 0 || s < b)) { report(substr(line, s + 2)); next }
		if (b > 0) {
			rest = substr(line, b + 2); e = index(rest, "*/")
			if (e == 0) { inblock = 1; report(rest) } else report(substr(rest, 1, e))
		}
		next
	}
	style[nfile] == "sh" && match($0, /(^|[ \t])#/) { report(substr($0, RSTART + RLENGTH)) }
' "${paths[@]}")
if [ -n "$hits" ]; then
	printf '%s\n' "$hits"
	echo "check-comment-commits: FAIL: comments name commits (history goes in commit messages)"
	exit 1
fi
echo "check-comment-commits: OK: ${#files[@]} files, no comment names a commit"
