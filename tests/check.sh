# Sourced by the shell test scripts (tests/c/run.sh, tests/packaging/run.sh), with OUT set:
#   check NAME COMMAND...  runs COMMAND, logs to $OUT/NAME.log, prints PASS/FAIL (with the
#                          log's tail) and counts the outcome
#   finish LABEL           prints "LABEL: N passed, M failed"; fails if any check failed
passed=0
failed=0
check() {
  local name=$1
  shift
  if "$@" >"$OUT/$name.log" 2>&1; then
    echo "PASS $name"
    passed=$((passed + 1))
  else
    echo "FAIL $name (log: $OUT/$name.log)"
    sed 's/^/    /' "$OUT/$name.log" | tail -20
    failed=$((failed + 1))
  fi
}
finish() {
  echo "$1: $passed passed, $failed failed"
  [ "$failed" -eq 0 ]
}
