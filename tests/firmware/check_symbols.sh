#!/usr/bin/env bash
# Fails when the firmware library's objects need a forbidden symbol: the heap
# (malloc family, newlib's reentrant forms) or double-precision code (libm
# double entry points, soft-float / AEABI double helpers).
# usage: check_symbols.sh NM LIBRARY
set -euo pipefail
nm_tool=$1
lib=$2
forbidden='^(malloc|calloc|realloc|free|_malloc_r|_calloc_r|_realloc_r|_free_r|memalign|_memalign_r|posix_memalign|aligned_alloc|valloc|pvalloc|sbrk|_sbrk|_sbrk_r|sqrt|pow|exp|exp2|expm1|log|log2|log10|log1p|sin|cos|tan|sinh|cosh|tanh|atan|atan2|asin|acos|hypot|cbrt|fabs|floor|ceil|round|trunc|fmod|ldexp|frexp|modf|[a-z0-9]+l|__aeabi_d[a-z0-9]*|__aeabi_f2d|__aeabi_i2d|__aeabi_ui2d|__aeabi_l2d|__aeabi_ul2d|__[a-z]*df[0-9]*|__fix[a-z]*df[a-z]*|__float[a-z]*df|__extendsfdf2|__truncdfsf2)$'
undef=$("$nm_tool" -u "$lib" | awk 'NF>=2 {print $2} NF==1 && $1 !~ /:$/ {print $1}' | sort -u)
bad=$(printf '%s\n' "$undef" | grep -E "$forbidden" || true)
if [ -n "$bad" ]; then
  echo "check_symbols: FAIL: $lib needs forbidden symbols:" >&2
  printf '  %s\n' $bad >&2
  exit 1
fi
echo "check_symbols: ok: $lib ($(printf '%s\n' "$undef" | grep -c . || true) undefined symbols, none forbidden)"
