#!/usr/bin/env bash
# The paper and CARE benchmarks (benchmarks/paper_benchmark.cpp, care_benchmark.cpp) of a Release
# build, each printed as the ratio of its median CPU time (and wall time) to BM_Baseline's of the
# same process run: ratios, not times, because the machines are shared and a loaded one moves
# absolute times by 10x. Repetitions are randomly interleaved, so the baseline and the rows see the
# same load.
#
#   scripts/bench.sh [--build DIR] [--repetitions N] [--min-time S]
#                    [--check FILE] [--tolerance X] [--write FILE] [--scale NAME=F]
#
#   --check FILE   fail (exit 1) when a CPU ratio exceeds X (default 1.5) times its value in FILE
#                  (benchmarks/expected.json), naming the benchmark and by how much
#   --write FILE   write the measured CPU ratios as a new expected file
#   --scale NAME=F multiply NAME's measured ratio by F before the check (to see the check fail on
#                  an injected slowdown without changing code: --scale BM_PaperRowSdre=2)
#
# Exit 77 (ctest's skip) with a message when DIR is not a Release build without sanitizers:
# the ratios of a Debug or sanitized tree mean nothing.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build
repetitions=9
min_time=0.05
check=""
write=""
tolerance=1.5
scales=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --build) build=$2; shift 2 ;;
    --repetitions) repetitions=$2; shift 2 ;;
    --min-time) min_time=$2; shift 2 ;;
    --check) check=$2; shift 2 ;;
    --write) write=$2; shift 2 ;;
    --tolerance) tolerance=$2; shift 2 ;;
    --scale) scales+=("$2"); shift 2 ;;
    *) echo "bench.sh: unknown argument '$1' (see the usage at the top of scripts/bench.sh)" >&2; exit 2 ;;
  esac
done

cache=$build/CMakeCache.txt
if [[ ! -f $cache ]]; then
  echo "bench.sh: $build is not a CMake build directory (no CMakeCache.txt)" >&2
  exit 2
fi
build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$cache")
if [[ $build_type != Release ]] || grep -q '^CMAKE_CXX_FLAGS:[A-Z]*=.*sanitize' "$cache"; then
  echo "bench.sh: skipped: $build is a '${build_type:-no type}' build$(grep -q '^CMAKE_CXX_FLAGS:[A-Z]*=.*sanitize' "$cache" && echo ' with sanitizers'); the ratios are defined for a Release build without sanitizers only"
  exit 77
fi

# The benchmarks the guard covers: the fast ones (not SLICOT's, not CAREX #20 at n = 421).
paper_filter='^BM_(Baseline|CarePaper2x2|CareSolverPaper2x2|PaperRow.*|CartPoleRow.*)$'
care_filter='^BM_(Baseline|SolveCareFastPath/.*|SolveCareSchur/(2|10|50)|SolveCarePencil/(2|10))$'
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for program in paper_benchmark care_benchmark; do
  binary=$build/benchmarks/$program
  if [[ ! -x $binary ]]; then
    echo "bench.sh: $binary is missing (build the target $program)" >&2
    exit 2
  fi
  filter=$paper_filter
  [[ $program == care_benchmark ]] && filter=$care_filter
  "$binary" --benchmark_filter="$filter" --benchmark_repetitions="$repetitions" \
    --benchmark_min_time="$min_time" --benchmark_enable_random_interleaving=true \
    --benchmark_report_aggregates_only=true --benchmark_format=json >"$out/$program.json" 2>"$out/$program.err" || {
    echo "bench.sh: $program failed:" >&2
    cat "$out/$program.err" >&2
    exit 2
  }
done

python3 - "$out" "$check" "$write" "$tolerance" "${scales[@]}" <<'PY'
import json, sys
out, check, write, tolerance = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
scales = dict((s.split("=")[0], float(s.split("=")[1])) for s in sys.argv[5:])
ratios = {}
print(f"{'benchmark':34} {'cpu median':>12} {'wall median':>12} {'cpu ratio':>10} {'wall ratio':>10}")
for program in ("paper_benchmark", "care_benchmark"):
    runs = json.load(open(f"{out}/{program}.json"))["benchmarks"]
    median = {b["run_name"]: b for b in runs if b.get("aggregate_name") == "median"}
    base = median["BM_Baseline"]
    for name, b in median.items():
        # Times are in each benchmark's own unit: to seconds for the ratios.
        unit = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
        cpu = b["cpu_time"] * unit[b["time_unit"]] / (base["cpu_time"] * unit[base["time_unit"]])
        wall = b["real_time"] * unit[b["time_unit"]] / (base["real_time"] * unit[base["time_unit"]])
        print(f"{program[:5] + ':' + name:34} {b['cpu_time']:10.4g}{b['time_unit']:>2} {b['real_time']:10.4g}{b['time_unit']:>2}"
              f" {cpu:10.4g} {wall:10.4g}")
        if name != "BM_Baseline":
            ratios[f"{program}:{name}"] = cpu * scales.get(name, 1.0)
if write:
    with open(write, "w") as f:
        json.dump({"note": "median CPU time / BM_Baseline's of the same run (scripts/bench.sh)",
                   "ratios": {k: float(f"{v:.4g}") for k, v in sorted(ratios.items())}}, f, indent=2)
        f.write("\n")
    print(f"wrote {write}")
if check:
    expected = json.load(open(check))["ratios"]
    failed = []
    for key, want in sorted(expected.items()):
        if key not in ratios:
            failed.append(f"{key}: in {check} but not measured (renamed or removed? update the file)")
        elif ratios[key] > tolerance * want:
            failed.append(f"{key}: CPU ratio {ratios[key]:.4g} is {ratios[key] / want:.2f}x its expected {want:.4g}"
                          f" (limit {tolerance}x)")
    for key in sorted(set(ratios) - set(expected)):
        print(f"note: {key} has no expected ratio in {check}")
    if failed:
        print("bench.sh: slower than expected:\n  " + "\n  ".join(failed))
        sys.exit(1)
    print(f"bench.sh: every ratio within {tolerance}x of {check}")
PY
