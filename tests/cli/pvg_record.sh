#!/usr/bin/env bash
# `pvg record` end to end on a lockstep simulation's candump log (issue 18 item 5): the app
# with only guide 1 in soft mode, tool telemetry and escape events on; the simulated
# person does the upper-shelf task three times, escaping guide 1 each time. The log gives
# three demonstrations that `pvg train` takes.   usage: pvg_record.sh PVG DATA_DIR CASE
set -uo pipefail
pvg=$1 data=$2 case=$3
case_prefix=record
source "$(dirname "${BASH_SOURCE[0]}")/case_lib.sh"
one_guide_set "$data/guides/two_guides.json" one.json
"$pvg" pack --guides one.json -o one.img --mode soft --sequence 1 --created 1700000000 >/dev/null || fail "pack"
sim() { "$pvg" sim --image one.img --mode soft --task 1 --episodes 3 "$@" >/dev/null || fail "sim $*"; }

case $case in
  three_escapes_three_demonstrations)
    sim --tool-telemetry 100 --escape-ms 300 --canlog a2.candump
    mkdir demos
    # Lockstep episodes end 0.3 s after the goal: a rest of 0.2 s ends each demonstration.
    expect 0 "3 escape events" "$pvg" record --candump a2.candump -o demos --name upper --rest 0.2 --count 3
    [[ $(ls demos | wc -l) == 3 ]] || fail "expected 3 files: $(ls demos)"
    for f in demos/upper_01.csv demos/upper_02.csv demos/upper_03.csv; do
      [[ $(head -1 "$f") == "t,x,y,z" ]] || fail "$f: not the demonstration CSV form"
      [[ $(wc -l < "$f") -gt 200 ]] || fail "$f: fewer than 2 s at 100 Hz"
    done
    # Each ends near the upper shelf's spot (the person's goal, z = 0.62 m +- 3 cm).
    for f in demos/*.csv; do
      tail -1 "$f" | awk -F, '{ if ($4 < 0.59 || $4 > 0.65) exit 1 }' || fail "$f ends at z $(tail -1 "$f")"
    done
    expect 0 "guide 1 'upper': 3 demos" "$pvg" train demos -o new.json --gaussians 4
    # A second recording never replaces the first.
    expect 0 "demos/upper_04.csv" "$pvg" record --candump a2.candump -o demos --name upper --rest 0.2 --count 1
    ;;
  no_tool_telemetry_is_named)
    sim --canlog plain.candump
    mkdir demos
    expect 1 "no tool telemetry frames \(0x693\)" "$pvg" record --candump plain.candump -o demos
    [[ -z $(ls demos) ]] || fail "wrote files"
    ;;
  motion_without_escape_is_not_recorded)
    sim --tool-telemetry 100 --canlog noescape.candump  # tool frames, but no escape events
    mkdir demos
    expect 2 "0 of 1 demonstrations recorded" "$pvg" record --candump noescape.candump -o demos --rest 0.2
    expect 0 "demos/demo_01.csv" "$pvg" record --candump noescape.candump -o demos --rest 0.2 --start motion
    ;;
  *) fail "unknown case" ;;
esac
echo "PASS [$case]"
