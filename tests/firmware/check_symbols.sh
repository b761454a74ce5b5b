#!/usr/bin/env bash
# Fails when the firmware library's objects need a forbidden symbol: the heap
# (malloc family, newlib's reentrant forms) or double-precision code (libm
# double entry points, soft-float / AEABI double helpers).
# usage: check_symbols.sh NM LIBRARY
set -euo pipefail
nm_tool=$1
lib=$2
forbidden='^(malloc|calloc|realloc|free|_malloc_r|_calloc_r|_realloc_r|_free_r|memalign|posix_memalign|aligned_alloc|sbrk|_sbrk|_sbrk_r|sqrt|pow|exp|log|log10|sin|cos|tan|atan|atan2|asin|acos|fabs|floor|ceil|fmod|__aeabi_d[a-z0-9]*|__aeabi_f2d|__aeabi_i2d|__aeabi_ui2d|__aeabi_l2d|__[a-z]*df[0-9]*|__extendsfdf2|__truncdfsf2)$'
undef=$("$nm_tool" -u "$lib" | awk 'NF>=2 {print $2} NF==1 && $1 !~ /:$/ {print $1}' | sort -u)
bad=$(printf '%s\n' "$undef" | grep -E "$forbidden" || true)
if [ -n "$bad" ]; then
  echo "check_symbols: FAIL: $lib needs forbidden symbols:" >&2
  printf '  %s\n' $bad >&2
  exit 1
fi
echo "check_symbols: ok: $lib ($(printf '%s\n' "$undef" | grep -c . || true) undefined symbols, none forbidden)"
