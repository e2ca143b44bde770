# Shared by the shell tests: a scratch folder removed at exit, counters, and `check NAME
# COMMAND...` (passes when the command succeeds). End a test with `finish`.
# usage: source checks.sh   (sets WORK)
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }
check() {
    local name="$1"; shift
    if "$@"; then ok; else bad "$name"; fi
}
finish() {
    echo "$pass passed, $fail failed"
    [ "$fail" -eq 0 ]
}
