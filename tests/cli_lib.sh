# Shared by the CLI tests: expect_error and the pass/fail tally.
fails=0; passes=0

# expect_error NAME PATTERN -- command...
expect_error() {
  local name=$1 pattern=$2; shift 3
  "$@" >"$T/out" 2>"$T/err"
  local rc=$?
  local lines; lines=$(wc -l <"$T/err")
  if [ $rc -eq 0 ]; then
    echo "FAIL $name: exit 0"; fails=$((fails+1))
  elif [ "$lines" -ne 1 ]; then
    echo "FAIL $name: expected one line on stderr, got $lines:"; cat "$T/err"; fails=$((fails+1))
  elif ! grep -qE -- "$pattern" "$T/err"; then
    echo "FAIL $name: stderr does not match /$pattern/:"; cat "$T/err"; fails=$((fails+1))
  else
    echo "ok   $name: $(cat "$T/err")"; passes=$((passes+1))
  fi
}

