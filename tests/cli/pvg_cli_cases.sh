#!/usr/bin/env bash
# `pvg` against bad input, as a new user would try it (issue 15): each case runs the real
# binary in a fresh folder and checks the exit code, the message and that no file was
# lost or half written.   usage: pvg_cli_cases.sh PVG DATA_DIR CASE
set -uo pipefail
pvg=$1 data=$2 case=$3
case_prefix=cli
source "$(dirname "${BASH_SOURCE[0]}")/case_lib.sh"
# unchanged FILE COPY: the file is still byte for byte its copy.
unchanged() { cmp -s "$1" "$2" || fail "$1 was changed"; }
absent() { [[ ! -e $1 ]] || fail "$1 was written"; }
no_temporaries() {
  local left
  left=$(find . -name '*.pvg-tmp' -o -name '*.pvg-journal')
  [[ -z $left ]] || fail "left behind: $left"
}

guides=$data/guides/two_guides.json
urdf=$data/robots/panda_like.urdf
train_fast=(--gaussians 2 --restarts 1 --samples 20 --no-progress --created 1700000000 --sequence 1)
cp "$guides" g.json && cp g.json g.copy
cp "$urdf" arm.urdf && cp arm.urdf arm.copy
cp -r "$data/demos" demos && cp -r demos demos.copy
printf '{"format": "pvg-controller-params", "force_cap_n": 40}\n' >p.json && cp p.json p.copy

case $case in
  # ---- 1: an output is never an input or another output (compared by identity) ----
  pack_guides_as_output)
    expect 1 "pvg pack: -o g.json is the same file as the input --guides g.json; nothing written" \
      "$pvg" pack --guides g.json -o g.json
    unchanged g.json g.copy ;;
  pack_params_as_output)
    expect 1 "-o ./p.json is the same file as the input --params p.json" "$pvg" pack --guides g.json --params p.json -o ./p.json
    unchanged p.json p.copy ;;
  pack_urdf_as_output)
    expect 1 "-o arm.urdf is the same file as the input --urdf arm.urdf" "$pvg" pack --guides g.json --urdf arm.urdf -o arm.urdf
    unchanged arm.urdf arm.copy ;;
  pack_output_hard_link_to_input)
    ln g.json link.img
    expect 1 "-o link.img is the same file as the input --guides g.json" "$pvg" pack --guides g.json -o link.img
    unchanged g.json g.copy ;;
  train_report_is_the_output)
    echo keep >a.json && cp a.json a.keep
    expect 1 "--report ./a.json is the same file as the output -o a.json" "$pvg" train demos -o a.json --report ./a.json "${train_fast[@]}"
    unchanged a.json a.keep ;;
  train_report_is_a_demonstration)
    expect 1 "--report demos/lower_shelf_01.csv is the same file as the input demonstration demos/lower_shelf_01.csv" \
      "$pvg" train demos -o a.json --report demos/lower_shelf_01.csv "${train_fast[@]}"
    diff -r demos demos.copy >/dev/null || fail "a demonstration was changed"
    absent a.json ;;
  train_output_given_twice)
    expect 1 "-o ./a.json is the same file as the output -o a.json" "$pvg" train demos -o a.json -o ./a.json "${train_fast[@]}"
    absent a.json ;;
  train_output_is_a_symlinked_demonstration)
    ln -s demos/upper_shelf_02.csv u.json
    expect 1 "-o u.json is the same file as the input demonstration demos/upper_shelf_02.csv" "$pvg" train demos -o u.json "${train_fast[@]}"
    diff -r demos demos.copy >/dev/null || fail "a demonstration was changed" ;;

  # ---- 2, 3: the URDF is checked before urdfdom reads it ----
  pack_urdf_mass_not_a_number)
    sed 's|<mass value="3.228604"/>|<mass value="3,2"/>|' arm.urdf >bad.urdf
    expect 1 "bad.urdf:31: link 'panda_link3' <mass>: value=\"3,2\": '3,2' is not a number" \
      "$pvg" pack --guides g.json --urdf bad.urdf -o out.img
    absent out.img ;;
  pack_urdf_link_with_two_parents)
    sed 's|</robot>|<joint name="again" type="fixed"><parent link="panda_link1"/><child link="panda_link5"/></joint></robot>|' \
      arm.urdf >two.urdf
    expect 1 "two.urdf:[0-9]+: joint 'again': link 'panda_link5' already has the parent joint 'panda_joint5'" \
      timeout 20 "$pvg" pack --guides g.json --urdf two.urdf -o out.img
    absent out.img ;;

  # ---- 4: no exception escapes; JSON errors name the file and the JSON pointer ----
  pack_params_number_overflows)
    printf '{"format": "pvg-controller-params", "force_cap_n": 1e400}\n' >big.json
    expect 1 "big.json: /force_cap_n: not valid JSON \(byte [0-9]+\): number overflow parsing '1e400'" \
      "$pvg" pack --guides g.json --params big.json -o out.img
    absent out.img ;;
  pack_guides_prior_overflows)
    sed '0,/"prior": [0-9.e-]*/s//"prior": 1e400/' g.json >big.json
    expect 1 "big.json: /guides/0/gaussians/0/prior: not valid JSON \(byte [0-9]+\): number overflow" \
      "$pvg" pack --guides big.json -o out.img ;;
  pack_params_wrong_type)
    printf '{"format": 7}\n' >seven.json
    expect 1 "seven.json: /format: expected a string" "$pvg" pack --guides g.json --params seven.json -o out.img ;;
  train_label_not_utf8)
    { echo "demo,t,x,y,z"; for i in 0 1 2 3 4 5 6 7 8 9 10 11; do printf 'd\xff,%s,0.4,0.0,0.3\n' "0.0$i"; done; } >bad.csv
    expect 1 "bad.csv:2: column 'demo': the label is not valid UTF-8 \(nothing written\)" "$pvg" train bad.csv -o a.json "${train_fast[@]}"
    absent a.json ;;
  train_file_name_not_utf8)
    cp demos/lower_shelf_01.csv "$(printf 'x\xfe.csv')"
    expect 1 "the file's path is not valid UTF-8" "$pvg" train demos "$(printf 'x\xfe.csv')" -o a.json "${train_fast[@]}"
    absent a.json ;;
  train_negative_samples)
    expect 1 "^--samples: -5 is outside 10..2000" "$pvg" train demos --samples -5 -o a.json ;;
  last_resort_handler)
    # Out of memory (an address-space limit below a 200 MB input) is no abort: exit 1.
    truncate -s 200M huge.csv
    expect 1 "^pvg: unexpected error: std::bad_alloc" bash -c "ulimit -v 400000 && exec \"\$0\" train huge.csv -o a.json" "$pvg" ;;

  # ---- 5: every integer has a range, in the message ----
  params_version_does_not_wrap)
    printf '{"format": "pvg-controller-params", "version": 4294967297}\n' >v.json
    expect 1 "v.json: /version: this pvg reads version 1, not 4294967297" "$pvg" pack --guides g.json --params v.json -o out.img ;;
  guide_id_does_not_wrap)
    sed '0,/"id": 1/s//"id": 4294967303/' g.json >id.json
    expect 1 "id.json: /guides/0/id: 4294967303 is outside 0..65535" "$pvg" pack --guides id.json -o out.img ;;
  integer_options_have_ranges)
    expect 1 "^--created: -5 is outside 0..253402300799" "$pvg" pack --guides g.json -o out.img --created -5
    expect 1 "^--threads: -4 is outside 0..1024" "$pvg" train demos -o a.json --threads -4
    expect 1 "^--samples: 1000000 is outside 10..2000" "$pvg" train demos -o a.json --samples 1000000
    expect 1 "^--sequence: 4294967296 is outside 0..4294967295" "$pvg" pack --guides g.json -o out.img --sequence 4294967296
    expect 1 "^--tick-rate: '0x100' is not a whole number in 100..10000" "$pvg" pack --guides g.json -o out.img --tick-rate 0x100
    expect 1 "^--per-task: -1 is outside 1..1000" "$pvg" demos synth -o d --per-task -1
    absent out.img ;;

  # ---- 6: inspect reads regular files, and no more than the largest image ----
  inspect_a_folder)
    expect 1 "pvg inspect: demos: not a regular file \(a folder\)" "$pvg" inspect demos ;;
  inspect_dev_zero)
    expect 1 "pvg inspect: /dev/zero: not a regular file \(a character device\)" timeout 10 "$pvg" inspect /dev/zero ;;
  inspect_a_huge_file)
    truncate -s 256M huge.img
    expect 1 "pvg inspect: huge.img: too large \(268435456 bytes; at most [0-9]+ are read\)" timeout 10 "$pvg" inspect huge.img ;;

  # ---- 7: what a write leaves ----
  replaced_file_keeps_its_mode)
    echo old >out.img && chmod 640 out.img
    expect 0 "wrote out.img" "$pvg" pack --guides g.json -o out.img
    [[ $(stat -c %a out.img) == 640 ]] || fail "mode $(stat -c %a out.img), expected 640" ;;
  output_name_at_name_max)
    long=$(printf 'n%.0s' {1..251}).img
    expect 0 "wrote $long" "$pvg" pack --guides g.json -o "$long"
    no_temporaries ;;
  stale_temporary_removed)
    echo half >.out.img.999999999.0.pvg-tmp  # from a pvg process that no longer exists
    expect 0 "wrote out.img" "$pvg" pack --guides g.json -o out.img
    no_temporaries ;;
  journal_of_a_killed_train_finished)
    # A train killed after its journal: the next run finishes the renames, even when it fails itself.
    printf 'new json' >.a.json.999999999.0.pvg-tmp
    printf 'new report' >.a.report.json.999999999.1.pvg-tmp
    echo old >a.json && echo old >a.report.json
    j() { printf '%s:%s\n' "${#1}" "$1"; }
    { printf 'pvg-journal 1\n'; j "$PWD/.a.json.999999999.0.pvg-tmp"; j "$PWD/a.json"
      j "$PWD/.a.report.json.999999999.1.pvg-tmp"; j "$PWD/a.report.json"; } >.a.json.999999999.pvg-journal
    expect 1 "no-such-folder: no such file or folder" "$pvg" train no-such-folder -o a.json
    [[ $(cat a.json) == "new json" && $(cat a.report.json) == "new report" ]] || fail "the journal was not finished"
    no_temporaries ;;
  train_killed_leaves_old_or_new)
    # kill -9 at random times while pvg train writes; after the next run's recovery the
    # three files are one run's: all of the seed-1 run or all of the seed-2 run.
    out=(-o a.json -o a.img)
    for s in 1 2; do
      "$pvg" train demos "${out[@]}" "${train_fast[@]}" --seed $s >/dev/null || fail "train --seed $s"
      cat a.json a.img a.report.json | md5sum >"set$s"
    done
    for i in $(seq 1 25); do
      s=$(( i % 2 + 1 ))
      "$pvg" train demos "${out[@]}" "${train_fast[@]}" --seed $s >/dev/null 2>&1 &
      sleep "0.0$(( RANDOM % 9 ))$(( RANDOM % 10 ))"
      kill -9 $! 2>/dev/null
      wait $! 2>/dev/null
      "$pvg" train no-such-folder "${out[@]}" >/dev/null 2>&1  # recovers, then fails
      sum=$(cat a.json a.img a.report.json | md5sum)
      [[ $sum == "$(cat set1)" || $sum == "$(cat set2)" ]] || fail "a mixed set after kill $i"
      no_temporaries
    done ;;

  # ---- 8: exit codes and messages ----
  unknown_subcommand)
    expect 1 "^pvg: unknown subcommand 'nosuch'; the subcommands are demo, pack, inspect" "$pvg" nosuch ;;
  version)
    expect 0 "^pvg [0-9]+\.[0-9]+\.[0-9]+, flash image format versions [0-9]+ \(unsigned\) and [0-9]+ \(signed\)$" "$pvg" --version ;;
  *) fail "no such case" ;;
esac
no_temporaries
echo "PASS [$case]"
