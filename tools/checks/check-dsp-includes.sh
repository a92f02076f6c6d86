#!/usr/bin/env bash
# check-dsp-includes.sh DSP_DIR
#
# dsp/ is pure compute that must build freestanding-ish for any board, so its
# sources (DSP_DIR/include/**, DSP_DIR/src/**) may include only:
#   <cstdint> <cstddef> <cstring> <climits> <type_traits> <limits> <array> <utility> <bit>
#   (fixed-width integers, size_t, memcpy/memset, integer limits, compile-time
#   helpers, count-leading/trailing-zeros); nothing that allocates (<vector>,
#   <string>, <memory>, <functional>, <algorithm> whose stable_sort/inplace_merge
#   take a heap buffer), throws (<stdexcept>), does I/O, or is floating point (<cmath>);
# plus, only in instruction-set files (*_sse41.cpp, *_avx2.cpp, *_neon.cpp), the
#   intrinsics headers <immintrin.h> <smmintrin.h> <emmintrin.h> <tmmintrin.h> <arm_neon.h>;
# "dsp/..." headers that exist under DSP_DIR/include, and, in DSP_DIR/src, headers that sit
# in DSP_DIR/src itself ("tracker_views.hpp": private to the library). Anything else (OS
# headers, hal/, firmware/, tools/, computed #include) fails.
set -euo pipefail
if [ $# -ne 1 ] || [ ! -d "$1" ]; then
	echo "usage: $0 DSP_DIR" >&2
	exit 2
fi
dir=$1
allowed=' cstdint cstddef cstring climits type_traits limits array utility bit '
allowed_simd=' immintrin.h smmintrin.h emmintrin.h tmmintrin.h arm_neon.h '
fail=0 nfiles=0
while IFS= read -r -d '' f; do
	nfiles=$((nfiles + 1))
	simd=0
	case "$f" in *_sse41.cpp|*_avx2.cpp|*_neon.cpp) simd=1 ;; esac
	n=0
	while IFS= read -r line; do
		n=$((n + 1))
		# Only preprocessor include lines (leading whitespace and "# include" allowed).
		[[ "$line" =~ ^[[:space:]]*#[[:space:]]*include[[:space:]]*(.*)$ ]] || continue
		arg=${BASH_REMATCH[1]}
		if [[ "$arg" =~ ^\<([^>]+)\> ]]; then
			h=${BASH_REMATCH[1]}
			if [[ "$allowed" == *" $h "* ]]; then continue; fi
			if [ $simd -eq 1 ] && [[ "$allowed_simd" == *" $h "* ]]; then continue; fi
			echo "  $f:$n: <$h> is not on the dsp allowlist"
			fail=1
		elif [[ "$arg" =~ ^\"([^\"]+)\" ]]; then
			h=${BASH_REMATCH[1]}
			if [[ "$h" == dsp/* ]] && [[ "$h" != *..* ]] && [ -f "$dir/include/$h" ]; then continue; fi
			# A source's private header beside it in src/ (a stage of a larger unit, say tracker_*.hpp).
			if [[ "$f" == "$dir/src/"* ]] && [[ "$h" != */* ]] && [ -f "$dir/src/$h" ]; then continue; fi
			echo "  $f:$n: \"$h\" is not a dsp/ header of this tree"
			fail=1
		else
			echo "  $f:$n: computed or malformed include: $line"
			fail=1
		fi
	done <"$f"
done < <(find "$dir/include" "$dir/src" -type f \( -name '*.hpp' -o -name '*.h' -o -name '*.cpp' -o -name '*.inc' -o -name '*.ipp' \) -print0 2>/dev/null)
if [ "$nfiles" -eq 0 ]; then
	echo "check-dsp-includes: FAIL: no sources under $dir/include or $dir/src"
	exit 1
fi
if [ "$fail" -ne 0 ]; then
	echo "check-dsp-includes: FAIL: forbidden includes in $dir"
	exit 1
fi
echo "check-dsp-includes: OK: $nfiles files in $dir include only the allowlist and dsp/ headers"
