#!/usr/bin/env bash
# Every benchmark pvg has, in one table (docs/timing.md, "All figures in one table"):
#   tick per scalar        tests/fixed/fixed_tick_benchmark (Google Benchmark; per mode)
#   plain vs core tick     tests/timing/pvg_tick_latency_bench (medians; dynamic- and
#                          fixed-size-Eigen plain implementations, float with FTZ+DAZ)
#   GMR evaluation         tests/timing/pvg_gmr_bench (16 Gaussians, double and float)
#   DTW, EM, BIC, training tests/train/bench_train
#   sim real-time factor   pvg sim --scenario sequence --episodes 4, without and with
#                          --log/--canlog, the best of 3 runs each
#   M4F / M3 instructions  the timing images' worst ticks and the worst case's hot swap
#                          (largest step, install poll) under QEMU -icount (ctest in the
#                          cortex-m4f / cortex-m3 build trees); on the M4F also the worst
#                          ticks' cycles (the insn_mix estimate, low and upper)
#   M4F / M3 footprint     arm-none-eabi-size of the core footprint, app test and upload
#                          test images
# Prints the table and writes it as JSON. Timings are not tests: not part of .ci/run.
#
#   tools/bench.sh [-o FILE.json] [--quick]
#
# --quick: fewer ticks and shorter benchmark runs (a rough table in under a minute on the host).
# Build trees: PVG_BENCH_HOST (default build/host-release; targets pvg,
# fixed_tick_benchmark, pvg_tick_latency_bench, pvg_gmr_bench, bench_train),
# PVG_BENCH_M4F and PVG_BENCH_M3 (default build/cortex-m4f, build/cortex-m3). A benchmark
# whose program is not built is listed as not run, with the reason.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
out=bench.json quick=0
while (($#)); do
  case $1 in
    -o) out=${2:?-o needs a file}; shift 2 ;;
    --quick) quick=1; shift ;;
    *) echo "usage: tools/bench.sh [-o FILE.json] [--quick]" >&2; exit 2 ;;
  esac
done
host=${PVG_BENCH_HOST:-$root/build/host-release}
m4f=${PVG_BENCH_M4F:-$root/build/cortex-m4f}
m3=${PVG_BENCH_M3:-$root/build/cortex-m3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
rows=$tmp/rows.tsv
: >"$rows"
load_before=$(cut -d' ' -f1-3 /proc/loadavg)

# add GROUP NAME VALUE UNIT COMMAND
add() { printf '%s\t%s\t%s\t%s\t%s\n' "$1" "$2" "$3" "$4" "$5" >>"$rows"; }
not_run() { add "$1" "$2" "" "" "not run: $3"; }
note() { echo "bench: $*" >&2; }

# A Google Benchmark program's results as rows: name, real time per iteration.
gbench() {  # GROUP PROGRAM [ARGS...]
  local group=$1 prog=$2
  shift 2
  local min_time=0.5
  ((quick)) && min_time=0.05
  "$prog" --benchmark_format=json --benchmark_min_time="$min_time" "$@" >"$tmp/gb.json" 2>/dev/null
  /usr/bin/python3 - "$tmp/gb.json" "$group" "${prog#"$root"/} $*" >>"$rows" <<'EOF'
import json, sys
data = json.load(open(sys.argv[1]))
# Repeated benchmarks report aggregates only: their median stands for them.
medians = {b["run_name"] for b in data["benchmarks"] if b.get("aggregate_name") == "median"}
for b in data["benchmarks"]:
    if b.get("error_occurred"):
        continue
    if b.get("run_type") == "aggregate":
        if b.get("aggregate_name") != "median":
            continue
        name = b["run_name"] + " (median of " + str(b.get("repetitions", "?")) + ")"
    elif b.get("run_name", b["name"]) in medians:
        continue
    else:
        name = b["name"]
    if b.get("label"):
        name += " [" + b["label"] + "]"
    print(f'{sys.argv[2]}\t{name}\t{b["real_time"]:.6g}\t{b["time_unit"]}\t{sys.argv[3]}')
EOF
}

# ---- host: tick per scalar ----
note "tick per scalar"
if [[ -x $host/tests/fixed/fixed_tick_benchmark ]]; then
  gbench "tick per scalar" "$host/tests/fixed/fixed_tick_benchmark"
else
  not_run "tick per scalar" fixed_tick_benchmark "build the target fixed_tick_benchmark"
fi

# ---- host: plain implementations vs the core ----
note "plain vs core tick"
ticks=300000
((quick)) && ticks=30000
if [[ -x $host/tests/timing/pvg_tick_latency_bench ]]; then
  "$host/tests/timing/pvg_tick_latency_bench" --ticks "$ticks" >"$tmp/tick.txt"
  /usr/bin/python3 - "$tmp/tick.txt" "tests/timing/pvg_tick_latency_bench --ticks $ticks" >>"$rows" <<'EOF'
import re, sys
for line in open(sys.argv[1]):
    m = re.match(r"^(\S.*?)\s{2,}(\d+)\s+(\d+)\s+(\d+)\s+(\d+)\s+(\d+)\s*$", line)
    if m and not line.startswith("implementation"):
        print(f"plain vs core tick\t{m.group(1)} (median)\t{m.group(2)}\tns\t{sys.argv[2]}")
        print(f"plain vs core tick\t{m.group(1)} (p99)\t{m.group(3)}\tns\t{sys.argv[2]}")
    m = re.match(r"^core double median speed-up: ([\d.]+)x the dynamic-Eigen one, ([\d.]+)x the fixed-size-Eigen one", line)
    if m:
        print(f"plain vs core tick\tcore double vs dynamic-Eigen (median)\t{m.group(1)}\tx\t{sys.argv[2]}")
        print(f"plain vs core tick\tcore double vs fixed-size-Eigen (median)\t{m.group(2)}\tx\t{sys.argv[2]}")
EOF
else
  not_run "plain vs core tick" pvg_tick_latency_bench "build the target pvg_tick_latency_bench"
fi

# ---- host: one GMR evaluation ----
note "GMR evaluation"
if [[ -x $host/tests/timing/pvg_gmr_bench ]]; then
  gbench "GMR evaluation" "$host/tests/timing/pvg_gmr_bench"
else
  not_run "GMR evaluation" pvg_gmr_bench "build the target pvg_gmr_bench"
fi

# ---- host: training (DTW, EM, BIC, the bundled demonstrations) ----
note "training (DTW, EM, BIC)"
if [[ -x $host/tests/train/bench_train ]]; then
  if ((quick)); then
    gbench "training" "$host/tests/train/bench_train" --benchmark_filter='BM_DtwMatrix/threads:2/band%:10/|BM_EmFit/threads:2|BM_BicSweep/restarts:1'
  else
    gbench "training" "$host/tests/train/bench_train"
  fi
else
  not_run "training" bench_train "build the target bench_train"
fi

# ---- host: the lockstep simulation's real-time factor ----
note "sim real-time factor"
if [[ -x $host/tools/pvg ]]; then
  pvg=$host/tools/pvg
  "$pvg" pack --guides host/data/guides/two_guides.json --sequence 1 --created 0 -o "$tmp/pack.pvgimg" >/dev/null
  sim="pvg sim --image two_guides.img --scenario sequence --episodes 4"
  rtf() {  # the best of 3 (the machine may be shared)
    local best=0 r
    for _ in 1 2 3; do
      r=$("$pvg" sim --image "$tmp/pack.pvgimg" --scenario sequence --episodes 4 "$@" |
        sed -n 's/^real-time factor \([0-9.]*\).*/\1/p')
      best=$(/usr/bin/python3 -c "print(max($best, $r))")
    done
    echo "$best"
  }
  add "sim real-time factor" "1 kHz lockstep, no logs (best of 3)" "$(rtf)" "x" "$sim"
  add "sim real-time factor" "1 kHz lockstep, --log and --canlog (best of 3)" \
    "$(rtf --log "$tmp/run.csv" --canlog "$tmp/run.candump")" "x" "$sim --log run.csv --canlog run.candump"
else
  not_run "sim real-time factor" "pvg sim" "build the target pvg"
fi

# ---- Cortex-M: instructions per worst tick (QEMU -icount) and footprint ----
for board in m4f m3; do
  dir=$m4f label="M4F (mps2-an386, float)"
  [[ $board == m3 ]] && dir=$m3 label="M3 (mps2-an385, fixed point)"
  note "$label: instructions, footprint"
  if [[ -f $dir/CTestTestfile.cmake ]] && command -v qemu-system-arm >/dev/null; then
    for sc in worst_soft worst_hard worst_soft_absurd_angles; do
      ok=1
      (cd "$dir" && ctest -R "^timing\.$sc\$" -V) >"$tmp/q.txt" 2>&1 || ok=0
      n=$(sed -n 's/.*worst tick \([0-9][0-9]*\).*/\1/p' "$tmp/q.txt" | tail -1)  # not the check's "ok   worst tick within …" line
      if [[ -n $n ]]; then
        add "$label" "worst tick, $sc$( ((ok)) || echo ' (the test failed: over its budget?)')" "$n" "instructions" \
          "ctest -R '^timing\\.$sc\$' -V (in ${dir#"$root"/})"
      else
        not_run "$label" "worst tick, $sc" "ctest -R timing.$sc printed no count in ${dir#"$root"/} (image built?)"
      fi
    done
    # The Cortex-M4F's cycles per worst tick, by the TRM's timings on the exact instruction mix.
    if [[ $board == m4f ]]; then
      for sc in worst_soft worst_soft_absurd_angles; do
        ok=1
        (cd "$dir" && ctest -R "^timing\.cycles\.$sc\$" -V) >"$tmp/q.txt" 2>&1 || ok=0
        mix=$(grep -o 'insn_mix: total per region.*' "$tmp/q.txt" | tail -1)
        if [[ -n $mix ]]; then
          read -r low high < <(awk '{print $(NF-1), $NF}' <<<"$mix")
          failed=$( ((ok)) || echo ' (the test failed: over its budget?)')
          add "$label" "worst tick, $sc: cycles, low estimate$failed" "$low" "cycles" \
            "ctest -R '^timing\\.cycles\\.$sc\$' -V (in ${dir#"$root"/})"
          add "$label" "worst tick, $sc: cycles, upper estimate (goal 33 600: 20 % of 1 ms at 168 MHz)$failed" "$high" \
            "cycles" "ctest -R '^timing\\.cycles\\.$sc\$' -V (in ${dir#"$root"/})"
        else
          not_run "$label" "worst tick cycles, $sc" "ctest -R timing.cycles.$sc printed no mix in ${dir#"$root"/} (insn_mix plugin built?)"
        fi
      done
    fi
    # The hot swap of the worst case's 8 x 16 set, all new, in the app's idle-poll steps.
    ok=1
    (cd "$dir" && ctest -R '^timing\.swap$' -V) >"$tmp/q.txt" 2>&1 || ok=0
    stepped=$(grep -o 'swap stepped .*' "$tmp/q.txt" | tail -1)
    step=$(sed -n 's/.*largest_step=\([0-9]*\).*/\1/p' <<<"$stepped")
    install=$(sed -n 's/.* install=\([0-9]*\).*/\1/p' <<<"$stepped")
    if [[ -n $step && -n $install ]]; then
      failed=$( ((ok)) || echo ' (the test failed: over its budget?)')
      add "$label" "hot swap 8 x 16 all new: largest search step$failed" "$step" "instructions" \
        "ctest -R '^timing\\.swap\$' -V (in ${dir#"$root"/})"
      add "$label" "hot swap 8 x 16 all new: install poll (every guide read back)$failed" "$install" "instructions" \
        "ctest -R '^timing\\.swap\$' -V (in ${dir#"$root"/})"
    else
      not_run "$label" "hot swap" "ctest -R timing.swap printed no count in ${dir#"$root"/} (image built?)"
    fi
  else
    not_run "$label" "worst tick" "no cross build tree at ${dir#"$root"/} (cmake --preset cortex-$board) or no qemu-system-arm"
  fi
  for image in footprint/pvg_core_footprint app/pvg_app_test app/pvg_app_upload_test; do
    elf=$dir/targets/cortex-m/images/$image.elf
    if [[ -f $elf ]] && command -v arm-none-eabi-size >/dev/null; then
      read -r text data bss _ < <(arm-none-eabi-size "$elf" | tail -1)
      add "$label" "${image#*/} flash (text + data)" "$((text + data))" "B" "arm-none-eabi-size ${elf#"$root"/}"
      add "$label" "${image#*/} RAM (data + bss)" "$((data + bss))" "B" "arm-none-eabi-size ${elf#"$root"/}"
    else
      not_run "$label" "${image#*/} footprint" "${elf#"$root"/} not built"
    fi
  done
done

load_after=$(cut -d' ' -f1-3 /proc/loadavg)
/usr/bin/python3 - "$rows" "$out" "$load_before" "$load_after" "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)" \
  "$(nproc)" "$quick" <<'EOF'
import json, sys, datetime
rows_path, out, load_before, load_after, rev, cores, quick = sys.argv[1:]
rows = []
for line in open(rows_path):
    group, name, value, unit, command = line.rstrip("\n").split("\t")
    rows.append({"group": group, "name": name, "value": float(value) if value else None, "unit": unit,
                 "command": command})
width = min(64, max(len(r["name"]) for r in rows))  # the JSON keeps the full names
group = None
for r in rows:
    if r["group"] != group:
        group = r["group"]
        print(f"\n{group}")
    v = r["value"]
    value = "—" if v is None else (f"{v:.0f}" if abs(v) >= 100 else f"{v:.3g}")
    name = r["name"] if len(r["name"]) <= width else r["name"][:width - 1] + "…"
    print(f'  {name:<{width}}  {value:>10} {r["unit"]:<12}  {r["command"]}')
meta = {"revision": rev, "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "cores": int(cores), "load_average_before": load_before, "load_average_after": load_after,
        "quick": quick == "1"}
tmp = out + ".tmp"
with open(tmp, "w") as f:
    json.dump({"meta": meta, "results": rows}, f, indent=1)
    f.write("\n")
import os
os.replace(tmp, out)  # a failed write leaves the previous table whole
print(f"\nbench: {len(rows)} rows, load average {load_before} -> {load_after} on {cores} cores; wrote {out}")
EOF
