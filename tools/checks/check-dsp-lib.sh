#!/usr/bin/env bash
# check-dsp-lib.sh ARCHIVE NM OBJDUMP ARCH
#
# Fails (exit 1) when the dsp static library (or any archive/object given)
#  - references the heap or C++ exception/RTTI machinery: malloc, calloc, realloc,
#    free, aligned_alloc, posix_memalign, memalign, valloc, pvalloc, every
#    operator new/delete (_Znw*/_Zna*/_Zdl*/_Zda*), __cxa_throw,
#    __cxa_allocate_exception, __cxa_begin_catch/__cxa_end_catch/__cxa_rethrow,
#    __gxx_personality_v0, typeinfo objects (_ZTI*), std::terminate;
#  - calls soft-float or libm helpers (__aeabi_fadd/__aeabi_dmul/__aeabi_i2d...,
#    libgcc __addsf3/__muldf3/__floatsidf/__fixdfsi..., sqrt/sin/floor...);
#  - contains any floating-point arithmetic, compare or conversion instruction:
#      x86_64   scalar/packed ss/sd/ps/pd/sh/ph arithmetic, fused multiply-add,
#               cvt*, (u)comis*, cmp*ss/sd/ps/pd, every x87 f* operation
#      aarch64  every f* mnemonic (fadd, fmul, fcvtzs, fcmp, frint...), scvtf,
#               ucvtf, bf16 ops, fmov except a bit move between x/w and a vector reg
#      arm      every v* mnemonic typed .f16/.f32/.f64, vcvt*, vsqrt, vcmp(e), vdiv,
#               and vmrs (reading FP flags after a compare)
#  - for portable objects (not *_sse41/*_avx2/*_neon) on x86_64 and aarch64:
#    touches any vector/FP register at all (they are built -mgeneral-regs-only).
# Integer SIMD objects (*_sse41, *_avx2, *_neon) may use vector registers, but the
# FP instruction rules still apply to them.
#
# Also fails if the disassembly is empty or the object format does not match ARCH
# (so a host objdump cannot vacuously "pass" a cross-built archive).
set -euo pipefail

if [ $# -ne 4 ]; then
	echo "usage: $0 ARCHIVE NM OBJDUMP ARCH(x86_64|aarch64|arm)" >&2
	exit 2
fi
lib=$1 nm=$2 objdump=$3 arch=$4
case "$arch" in
	x86_64|AMD64|amd64) arch=x86_64; fmt='elf64-x86-64' ;;
	aarch64|arm64) arch=aarch64; fmt='elf64-(little|big)aarch64' ;;
	arm|armhf|armv7*|armv6*|armv8l) arch=arm; fmt='elf32-(little|big)arm' ;;
	*) echo "check-dsp-lib: unknown arch '$arch'" >&2; exit 2 ;;
esac
[ -f "$lib" ] || { echo "check-dsp-lib: no such file $lib" >&2; exit 2; }

fail=0

# ---- 1. forbidden undefined symbols ----
forbidden_syms='^(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|memalign|valloc|pvalloc|reallocarray)$'
forbidden_syms+='|^_Zn[wa][mjy]'                    # operator new / new[] (all overloads)
forbidden_syms+='|^_Zd[la]Pv'                        # operator delete / delete[]
forbidden_syms+='|^__cxa_(throw|allocate_exception|free_exception|begin_catch|end_catch|rethrow|bad_cast|bad_typeid|throw_bad_array_new_length)$'
forbidden_syms+='|^__gxx_personality_v0$|^_Unwind_Resume$|^_ZTI|^_ZSt9terminatev$'
forbidden_syms+='|^__aeabi_(f|d|cf|cd|u?i2[fd]$|u?l2[fd]$|h2f|f2h)'   # ARM EABI soft-float
forbidden_syms+='|^__(add|sub|mul|div|neg|pow)[sdtxh]f[23]$|^__float(un)?[sdt]i[sdtxh]f$|^__fix(uns)?[sdtxh]f[sdt]i$'
forbidden_syms+='|^__(extend|trunc)[sdtxh]f[sdtxh]f2$|^__(eq|ne|lt|le|gt|ge|unord|cmp)[sdtxh]f2$'
forbidden_syms+='|^(sqrt|cbrt|hypot|sin|cos|tan|asin|acos|atan|atan2|exp|exp2|log|log2|log10|pow|floor|ceil|round|lround|llround|trunc|rint|lrint|nearbyint|fabs|fmod|modf|frexp|ldexp|fma|fmin|fmax|strtod|atof)[fl]?$'

undef=$("$nm" -A -u "$lib" 2>&1) || { echo "check-dsp-lib: $nm failed: $undef" >&2; exit 2; }
# nm -A lines: "lib.a:member.o:                 U sym" (or "member.o: U sym").
bad_syms=$(awk 'NF >= 2 && $(NF-1) == "U" { print $1 "\t" $NF }' <<<"$undef" | sed 's/:\t/\t/' |
	awk -F'\t' -v re="$forbidden_syms" '$2 ~ re { print "  " $1 ": forbidden symbol " $2 }' || true)
if [ -n "$bad_syms" ]; then
	echo "check-dsp-lib: FAIL: references to heap / exceptions / RTTI / soft-float / libm:"
	printf '%s\n' "$bad_syms"
	fail=1
fi

# ---- 2. floating-point instructions ----
dis=$("$objdump" -d --no-show-raw-insn "$lib" 2>&1) || { echo "check-dsp-lib: $objdump failed: $dis" >&2; exit 2; }
formats=$(grep -E 'file format' <<<"$dis" | sed 's/.*file format //' | sort -u)
if [ -z "$formats" ] || grep -qvE "^$fmt\$" <<<"$formats"; then
	echo "check-dsp-lib: FAIL: object format is not $fmt for ARCH=$arch (wrong objdump or archive?)"
	echo "  formats seen: ${formats:-none}"
	exit 1
fi

bad_insns=$(awk -v arch="$arch" '
	function trim(s) { sub(/^[ \t]+/, "", s); sub(/[ \t]+$/, "", s); return s }
	/file format/ {
		member = $1; sub(/:$/, "", member)
		simd = (member ~ /_(sse41|avx2|neon)\.cpp\.o$/ || member ~ /_(sse41|avx2|neon)\.o$/)
		next
	}
	/^[0-9a-f]+ <.*>:$/ { fn = $2; sub(/:$/, "", fn); next }
	/^[ \t]+[0-9a-f]+:\t/ {
		line = $0
		sub(/^[ \t]+[0-9a-f]+:\t/, "", line)
		line = trim(line)
		if (line == "" || line ~ /^\(bad\)/) next
		ninsn++
		# mnemonic = first token; operands = the rest without the symbolic comment.
		split(line, tok, /[ \t]+/)
		mn = tok[1]
		ops = substr(line, length(mn) + 1)
		# Branch/adr targets print as "hexaddr <symbol+off>": drop them whole, or an
		# address like "d18" would read as a register.
		sub(/(0x)?[0-9a-f]+[ \t]+<.*$/, "", ops); sub(/<.*$/, "", ops)
		sub(/\/\/.*$/, "", ops); sub(/[;@#] .*$/, "", ops)
		ops = trim(ops)
		why = ""
		if (arch == "x86_64") {
			vec = (ops ~ /%[xyz]mm[0-9]/)
			if (mn ~ /^v?(add|sub|mul|div|sqrt|min|max|rcp(14|28)?|rsqrt(14|28)?|round|rndscale|hadd|hsub|addsub|dp|getexp|getmant|scalef|reduce|range|fixupimm)(ss|sd|ps|pd|sh|ph)$/ && vec) why = "SSE/AVX FP arithmetic"
			else if (mn ~ /^v?f(n)?m(add|sub|addsub|subadd)(132|213|231)?(ss|sd|ps|pd|sh|ph)$/) why = "FP fused multiply-add"
			else if (mn ~ /^v?cvt/) why = "FP conversion"
			else if (mn ~ /^v?u?comis[sdh]$/) why = "FP compare"
			else if (mn ~ /^v?cmp[a-z]*(ss|sd|ps|pd|sh|ph)$/ && vec) why = "FP compare"
			else if (mn ~ /^f(ld|st|ild|ist|isttp|add|iadd|sub|isub|mul|imul|div|idiv|sqrt|u?comi?|xch|chs|abs|rndint|n?init|n?stcw|ldcw|n?stsw|n?stenv|ldenv|cmov|prem|scale|xtract|sin|cos|ptan|patan|yl2x|2xm1|free|tst|xam|bld|bstp)/) why = "x87 FP"
			else if (!simd && (vec || ops ~ /%mm[0-9]|%st(\(|$|,)/)) why = "vector/FP register in a portable object"
		} else if (arch == "aarch64") {
			if (mn == "fmov") {
				if (!(ops ~ /(^|[ ,])[xw]([0-9]+|zr)([ ,]|$)/)) why = "FP move/immediate"
			} else if (mn ~ /^f/) why = "FP instruction"
			else if (mn ~ /^[su]cvtf$/) why = "int-to-FP conversion"
			else if (mn ~ /^bf(cvt|dot|mmla|mlal)/) why = "bf16 FP"
			if (why == "" && !simd && (ops ~ /(^|[ ,{\[])[vqdsbh][0-9]+([ ,.}\]]|$)/ || mn == "fmov")) why = "vector/FP register in a portable object"
		} else {
			if (mn ~ /^v[a-z0-9]*(\.[a-z0-9]+)*\.f(16|32|64)(\.|$)/) why = "VFP/NEON FP instruction"
			else if (mn ~ /^vcvt/ || mn ~ /^v(sqrt|div|cmpe?|nmul|nmla|nmls|fma|fms|fnma|fnms)(\.|$)/) why = "VFP FP instruction"
			else if (mn ~ /^vmrs/) why = "FP status read"
			else if (mn ~ /^(bl|blx|b)(\.[a-z]+)?$/ && line ~ /<__aeabi_(f|d|cf|cd|u?i2[fd]|u?l2[fd])/) why = "soft-float call"
		}
		if (why != "") {
			nbad++
			if (nbad <= 40) printf "  %s %s: %s: %s\n", member, fn, why, line
		}
	}
	END {
		if (ninsn == 0) print "  NO-INSTRUCTIONS"
		if (nbad > 40) printf "  ... and %d more\n", nbad - 40
	}' <<<"$dis" || true)
if grep -q 'NO-INSTRUCTIONS' <<<"$bad_insns"; then
	echo "check-dsp-lib: FAIL: no instructions disassembled from $lib"
	exit 1
fi
if [ -n "$bad_insns" ]; then
	echo "check-dsp-lib: FAIL: floating-point instructions or registers ($arch):"
	printf '%s\n' "$bad_insns"
	fail=1
fi

if [ "$fail" -ne 0 ]; then
	exit 1
fi
members=$(grep -c 'file format' <<<"$dis" || true)
echo "check-dsp-lib: OK: $lib ($arch, $members objects): no heap, exceptions, RTTI, soft-float or FP instructions"
