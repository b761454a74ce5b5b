#!/usr/bin/env bash
# Proves that each gate of firmware/arm.mk bites: every case below must make its gate
# fail (and the gate must name the cause); the clean module passes them in their own
# make targets.
#   symbols: one library per deliberately bad object (tests/target/bad/*.c: malloc,
#            newlib's _malloc_r, double arithmetic, a double libm call, printf, and hardware
#            f64 code on the M7), the module's objects plus that one
#   size:    a budget of 1 byte
#   stack:   a budget of 1 byte; a frame reported "dynamic"; a libm callee with no figure
#   replay:  a reference with one flipped bit, on the host and in the image under QEMU
# usage: gates_selftest.sh ARM_BUILD LIB_M4 LIB_M7 BAD_OBJECT...   (tools from the environment)
# environment: ARM_AR ARM_NM ARM_OBJDUMP ARM_SIZE PYTHON3 QEMU_RUN BADREF_IMG REPLAY_HOST
#              FCV_IN FCV_REF STACK_LOG_M4 MAP_M4
set -uo pipefail
arm_build=$1
lib_m4=$2
lib_m7=$3
shift 3
work=$arm_build/selftest
mkdir -p "$work"
failures=0
cases=0

expect_fail() { # name, expected text in the output, command...
  local name=$1 pattern=$2 out rc
  shift 2
  cases=$((cases + 1))
  out=$("$@" 2>&1)
  rc=$?
  if [ $rc -eq 0 ]; then
    echo "gates-selftest: FAIL: $name: the gate passed" >&2
    printf '%s\n' "$out" | sed 's/^/    /' >&2
    failures=$((failures + 1))
  elif ! printf '%s\n' "$out" | grep -qE "$pattern"; then
    echo "gates-selftest: FAIL: $name: the gate failed without naming '$pattern'" >&2
    printf '%s\n' "$out" | sed 's/^/    /' >&2
    failures=$((failures + 1))
  else
    echo "gates-selftest: ok: $name bites ($(printf '%s\n' "$out" | grep -E "$pattern" | head -1 | sed 's/^ *//'))"
  fi
}

# --- symbols ---
declare -A bad_symbol=(
  [uses_malloc]='malloc' [uses_reent_heap]='_malloc_r' [uses_double_math]='__aeabi_d'
  [uses_double_libm]=': sqrt$' [uses_printf]='printf' [uses_f64_m7]='\.f64'
)
for obj in "$@"; do
  b=$(basename "$obj" .o)
  case $b in *_m7) lib=$lib_m7 ;; *) lib=$lib_m4 ;; esac
  bad_lib=$work/libfcswarm_$b.a
  rm -f "$bad_lib"
  cp "$lib" "$bad_lib"
  "$ARM_AR" rs "$bad_lib" "$obj" 2>/dev/null
  expect_fail "symbols: $b" "${bad_symbol[$b]:-.}" \
    bash tests/target/check_arm_symbols.sh "$ARM_NM" "$ARM_OBJDUMP" "$bad_lib"
done

# --- size ---
expect_fail "size: budget of 1 byte" "> budget 1" \
  "$PYTHON3" tests/target/size_report.py --size "$ARM_SIZE" --nm "$ARM_NM" \
  --budgets tests/target/budgets.txt --self-test-budget 1 "m4=$arm_build/m4:$MAP_M4"

# --- stack ---
expect_fail "stack: budget of 1 byte" "> budget 1" \
  "$PYTHON3" tests/target/stack_report.py --budgets tests/target/budgets.txt \
  --self-test-budget 1 "m4=$arm_build/m4/firmware:$STACK_LOG_M4"
dyn=$work/stack_dynamic
rm -rf "$dyn"
mkdir -p "$dyn"
cp "$arm_build"/m4/firmware/*.su "$arm_build"/m4/firmware/*.ci "$dyn"/
sed -i 's/\(fc_nitsm_equivalent\t[0-9]*\t\)static/\1dynamic,bounded/' "$dyn/nitsm.su"
expect_fail "stack: a dynamic frame" "dynamic" \
  "$PYTHON3" tests/target/stack_report.py --budgets tests/target/budgets.txt "m4=$dyn:$STACK_LOG_M4"
# (atan2f: a libm callee the step still has; powf, sinf and cosf are no longer called)
grep -v 'stack-callee atan2f' "$STACK_LOG_M4" > "$work/no_atan2f.log"
expect_fail "stack: a callee without a figure" "atan2f .*no measured stack" \
  "$PYTHON3" tests/target/stack_report.py --budgets tests/target/budgets.txt "m4=$arm_build/m4/firmware:$work/no_atan2f.log"

# --- replay: one flipped bit in the reference ---
expect_fail "replay (host): a flipped bit in the reference" "FAIL" \
  "$REPLAY_HOST" "$FCV_IN" "$work/vector_ref_bad.bin"
cases=$((cases + 1))
$QEMU_RUN -M mps2-an386 -kernel "$BADREF_IMG" > "$work/qemu-badref.log" 2>&1
rc=$?
if [ $rc -eq 0 ] || [ $rc -eq 124 ] || ! grep -q 'FAIL' "$work/qemu-badref.log"; then
  echo "gates-selftest: FAIL: replay (QEMU): a flipped bit in the reference gave exit status $rc" >&2
  failures=$((failures + 1))
else
  echo "gates-selftest: ok: replay (QEMU) bites (exit status $rc: $(grep -m1 'FAIL' "$work/qemu-badref.log"))"
fi

if [ $failures -ne 0 ]; then
  echo "gates-selftest: FAIL: $failures of $cases cases did not make their gate fail" >&2
  exit 1
fi
echo "gates-selftest: all $cases deliberately broken cases fail their gates"
