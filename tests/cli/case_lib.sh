# Shared by the CLI case scripts (pvg_cli_cases.sh, pvg_record.sh, tests/trust/pvg_cli_trust.sh):
# sourced after `case` is set. Runs the case in a fresh folder, removed on exit.
#   fail MESSAGE             the case fails, naming itself
#   expect CODE REGEX cmd... the exit code is CODE and stdout+stderr match the extended regex
work=$(mktemp -d "${TMPDIR:-/tmp}/pvg_${case_prefix:-cli}_${case}_XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1

fail() { echo "FAIL [$case]: $*"; exit 1; }
expect() {
  local code=$1 regex=$2 out status
  shift 2
  out=$("$@" 2>&1)
  status=$?
  printf '%s\n' "$out" | head -c 3000
  [[ $status -eq $code ]] || fail "exit $status, expected $code: $*"
  grep -qE -- "$regex" <<<"$out" || fail "no match for /$regex/ in the output of: $*"
}
