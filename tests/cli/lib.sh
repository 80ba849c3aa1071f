# Shared by the CLI test scripts (sourced): counters, expect(), the closing
# line. The sourcing script sets BIN (the perimeter binary) and WORK.
# shellcheck shell=bash
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# expect CODE PATTERN ARGS...: `$BIN ARGS...` exits CODE and its
# stdout+stderr matches the extended regex PATTERN, with no NaN in it.
expect() {
  local code=$1 pattern=$2
  shift 2
  local out c
  out=$("$BIN" "$@" 2>&1); c=$?
  if [ "$c" -ne "$code" ]; then bad "$*: exit $c, expected $code"; echo "$out" | head -20; return; fi
  if ! grep -Eq -- "$pattern" <<<"$out"; then bad "$*: output does not match /$pattern/"; echo "$out" | head -20; return; fi
  if grep -qiw 'nan' <<<"$out"; then bad "$*: NaN in output"; return; fi
  ok
}

# finish NAME: the closing line ("N passed, N failed") and the exit status.
finish() {
  echo "$1: $pass passed, $fail failed"
  [ "$fail" -eq 0 ]
}
