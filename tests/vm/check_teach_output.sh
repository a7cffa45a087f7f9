#!/usr/bin/env bash
# Host side of the VM's "teach" group (teach.vm.sh): what `pvg teach` and `pvg app`
# printed. Checked:
#   three demonstrations recorded after an escape, one guide trained, the current guide
#   byte-identical in the new image (sequence 2);
#   the upload committed and hot swapped in by the app while its loop ran, the trial
#   confirmed, no fault latched;
#   no control cycle without feedback during the upload and swap (the app's counters
#   before and after);
#   the new guide's weight reported over a motion after the swap.
# Reported, not asserted: the overrun count during the upload (the VM's scheduling) and
# the new guide's smallest weight over the middle 80 % (the bar of issue 16's A.1, which
# the soft weight of eq. 15 cannot meet: docs/simulation.md, "Acceptance").
# Usage: check_teach_output.sh TEACH_OUT APP_OUT
set -euo pipefail
teach=$1 app=$2
fail=0
bad() { echo "FAIL: $*"; fail=1; }
cat "$teach"
grep -qE '^pvg teach: escape at [0-9.]+ s$' "$teach" || bad "no escape reported"
[[ $(grep -cE '^  taught_[0-9]+: [0-9]+ samples' "$teach") == 3 ]] || bad "not three demonstrations"
grep -q "trained from 3 demonstrations (6 Gaussians); image sequence 2, .* the 1 current guides byte-identical" "$teach" ||
  bad "no new image with the current guide byte-identical"
grep -q "the app hot swapped it in" "$teach" || bad "pvg teach did not see the swap"
grep -qE "during the upload and swap the app counted [0-9]+ overrun, 0 feedback_missing, 0 feedback_late, 0 hold_ticks" "$teach" ||
  bad "the loop missed feedback during the upload: $(grep 'during the upload' "$teach" || echo 'no counters')"
grep -qE "^pvg teach: motion 1 .*smallest [0-9.]+, mean [0-9.]+" "$teach" || bad "no weight of the new guide over a motion"
grep -q "hot swap: 2 guides (1 kept their phase), image 2 on trial" "$app" || bad "the app did not hot swap"
grep -q "trial image confirmed" "$app" || bad "the app did not confirm the trial"
grep -q ' fault_latched=0 ' "$app" || bad "the app latched a fault: $(grep -o 'fault_latched=[0-9]*' "$app")"
((fail == 0)) && echo "pvg teach over vcan0: escape, 3 demonstrations, train, pack, upload and hot swap while the loop ran"
exit $fail
