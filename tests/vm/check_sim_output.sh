#!/usr/bin/env bash
# Host side of the VM's "sim" group (sim.vm.sh): checks what `pvg sim --can vcan0`
# printed after driving `pvg app --can vcan0` through the cupboard sequence (lower
# shelf, then upper shelf, hard mode). The figures are the lockstep simulation's
# (docs/simulation.md) with room for real-time pacing and 50 Hz telemetry:
#   every episode completed, no collision, mean position error under 3 cm;
#   the goal's guide holds the weight at the end (guide 0 lower shelf, 1 upper);
#   no drive saw a corrupted or malformed command; the host link saw no bad frame.
# Usage: check_sim_output.sh SIM_OUT
set -euo pipefail
out=$1
fail=0
bad() { echo "FAIL: $*"; fail=1; }

grep -E '^(ep |[0-9]+ |summary:|real-time|pvg sim: host link)' "$out" || true
summary=$(grep '^summary:' "$out") || { echo "FAIL: no summary line in $out"; exit 1; }
[[ "$summary" == "summary: 2 episodes, completed 2,"* ]] || bad "not every episode completed: $summary"
[[ "$summary" == *"collisions 0 "* ]] || bad "a collision: $summary"

# ep task behaviour done time_s err_cm max_err_cm collision maxF_N rtf w0 w1
while read -r ep task _ done _ err _ collision _ _ w0 w1 _; do
  [[ "$done" == yes ]] || bad "episode $ep ($task) did not complete"
  [[ "$collision" == no ]] || bad "episode $ep ($task) collided"
  awk -v e="$err" 'BEGIN { exit !(e < 3.0) }' || bad "episode $ep ($task): mean position error $err cm (over 3 cm)"
  case "$task" in
    lower_shelf) goal=$w0 ;;
    upper_shelf) goal=$w1 ;;
    *) bad "episode $ep: unexpected task $task"; continue ;;
  esac
  awk -v w="$goal" 'BEGIN { exit !(w > 0.9) }' || bad "episode $ep ($task): its guide's final weight is $goal"
done < <(grep -E '^[0-9]+ +(lower|upper)_shelf ' "$out")
[[ $(grep -cE '^[0-9]+ +(lower|upper)_shelf ' "$out") == 2 ]] || bad "expected 2 episode lines"

drives=$(grep -c '^pvg sim: node [0-9]*:' "$out" || true)
[[ "$drives" == 7 ]] || bad "expected the counters of 7 drives, found $drives"
if grep '^pvg sim: node' "$out" | grep -vq 'bad_crc 0, bad_format 0,'; then
  bad "a drive saw corrupted or malformed commands: $(grep '^pvg sim: node' "$out" | grep -v 'bad_crc 0, bad_format 0,' | head -n1)"
fi
grep -q '^pvg sim: host link: [0-9]* status frames, 0 bad frames;' "$out" || bad "bad host-link frames: $(grep 'host link' "$out")"
((fail == 0)) && echo "pvg sim over vcan0: both episodes as in the lockstep simulation"
exit "$fail"
