# Shared helpers of the command-line test scripts (sourced): counters and the two checks.
passed=0
failed=0

ok() { passed=$((passed + 1)); }
bad() { failed=$((failed + 1)); echo "FAIL: $*"; }

# expect_ok NAME COMMAND...: exit 0
expect_ok() {
  local name="$1"; shift
  if "$@" >out.log 2>err.log; then ok; else bad "$name: exit $? ($(head -c 300 err.log))"; fi
}

# expect_error NAME PATTERN COMMAND...: non-zero exit, exactly one stderr line matching PATTERN,
# no stray output files left in the folder.
expect_error() {
  local name="$1" pattern="$2"; shift 2
  local before after
  before=$(ls -A | grep -v -e '^out.log$' -e '^err.log$' | sort)
  timeout 120 "$@" >out.log 2>err.log
  local status=$?
  after=$(ls -A | grep -v -e '^out.log$' -e '^err.log$' | sort)
  if [[ $status -eq 0 ]]; then bad "$name: exit 0, expected an error"; return; fi
  if [[ $status -eq 124 ]]; then bad "$name: timed out"; return; fi
  if [[ $status -gt 128 ]]; then bad "$name: crashed (status $status)"; return; fi
  if [[ $(wc -l <err.log) -ne 1 ]]; then bad "$name: stderr has $(wc -l <err.log) lines: $(cat err.log)"; return; fi
  if ! grep -q -- "$pattern" err.log; then bad "$name: stderr '$(cat err.log)' lacks '$pattern'"; return; fi
  if [[ "$before" != "$after" ]]; then bad "$name: left files behind: $after"; return; fi
  ok
}

