# Shared by the CLI case scripts (pvg_cli_cases.sh, pvg_record.sh, pvg_teach.sh, tests/trust/pvg_cli_trust.sh):
# sourced after `case` is set. Runs the case in a fresh folder, removed on exit.
#   fail MESSAGE             the case fails, naming itself
#   expect CODE REGEX cmd... the exit code is CODE and stdout+stderr match the extended regex
#   one_guide_set SET OUT    guide 1 of a guide set alone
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

# one_guide_set SET OUT: guide 1 of SET alone (the paper's VI-C block A), as OUT.
one_guide_set() {
  /usr/bin/python3 - "$1" "$2" <<'PY' || fail "one-guide set"
import json, sys
d = json.load(open(sys.argv[1])); d["guides"] = d["guides"][:1]; json.dump(d, open(sys.argv[2], "w"))
PY
}

