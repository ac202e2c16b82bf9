#!/usr/bin/env bash
# Coverage-guided fuzzing with libFuzzer (docs/fuzzing.md).
#   scripts/fuzz.sh TARGET SECONDS [libFuzzer args...]   one target: scenario, care_json, learn_log, cli
#   scripts/fuzz.sh all SECONDS [libFuzzer args...]      every target, one per core at a time (SDRE_FUZZ_JOBS)
# Installs clang and libFuzzer when they are missing (as scripts/deps.sh does), configures and
# builds the CMake preset "fuzz" in build-sanitize/ (clang, ASan + UBSan: the tree of
# scripts/test-sanitize.sh, reused by later runs), writes the
# seed corpus into build-sanitize/seeds/TARGET (scripts/fuzz_seeds.py) and fuzzes with the corpus that
# grows across runs in build-sanitize/corpus/TARGET. Exits non-zero on any crash, leak, timeout (1 s)
# or out-of-memory (1 GiB); the input that did it is in build-sanitize/artifacts/TARGET/ and the whole
# log in build-sanitize/logs/TARGET.log. Extra arguments go to libFuzzer, e.g. -runs=1000000 instead
# of a time limit (SECONDS 0: no time limit).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=scripts/ccache_env.sh
. "$root/scripts/ccache_env.sh"
targets=(scenario care_json learn_log cli)
usage="usage: scripts/fuzz.sh TARGET|all SECONDS [libFuzzer args...]; targets: ${targets[*]}"
if [ $# -lt 2 ]; then
  echo "$usage" >&2
  exit 2
fi
target=$1 seconds=$2
shift 2
if [ "$target" != all ] && [[ ! " ${targets[*]} " == *" $target "* ]]; then
  echo "scripts/fuzz.sh: unknown target '$target'; $usage" >&2
  exit 2
fi
if ! [[ "$seconds" =~ ^[0-9]+$ ]]; then
  echo "scripts/fuzz.sh: SECONDS must be a whole number of seconds, got '$seconds'; $usage" >&2
  exit 2
fi

# clang, its runtime libraries (libclang_rt.fuzzer-x86_64.a is in libclang-rt-14-dev) and lld, besides
# what the library itself needs.
"$root/scripts/deps.sh" clang libclang-rt-14-dev lld-14

cd "$root"
build=$root/build-sanitize
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j"${SDRE_FUZZ_JOBS:-$(nproc)}"
rm -rf "$build/seeds"
mkdir -p "$build/logs"
/usr/bin/python3 "$root/scripts/fuzz_seeds.py" "$build/seeds"

# Longer inputs than these only slow the mutations down (every shipped seed but the large
# reproducers is shorter).
declare -A max_len=([scenario]=16384 [care_json]=8192 [learn_log]=16384 [cli]=1024)

run_one() {
  local t=$1
  shift
  local corpus=$build/corpus/$t artifacts=$build/artifacts/$t/ log=$build/logs/$t.log
  mkdir -p "$corpus" "$artifacts" "$build/logs"
  local args=(-max_total_time="$seconds" -timeout=1 -rss_limit_mb=1024 -detect_leaks=1 -max_len="${max_len[$t]}"
              -print_final_stats=1 -artifact_prefix="$artifacts")
  [ -f "$root/fuzz/$t.dict" ] && args+=(-dict="$root/fuzz/$t.dict")
  echo "fuzz $t: ${seconds} s; log $log"
  local rc=0
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/fuzz/sdre_fuzz_$t" "${args[@]}" "$@" "$corpus" "$build/seeds/$t" >"$log" 2>&1 || rc=$?
  # libFuzzer's last status line ("#N DONE cov: C ft: F corp: ... exec/s: E rss: R Mb") and its
  # final statistics.
  grep -E '^#[0-9]+[[:space:]]+(INITED|DONE)|^Done [0-9]+ runs|^stat::(number_of_executed_units|average_exec_per_sec|new_units_added|peak_rss_mb)' "$log" | sed "s/^/  $t: /" || true
  if [ "$rc" -eq 72 ]; then  # libFuzzer's -interrupted_exitcode: SIGINT or SIGTERM, not a finding
    echo "fuzz $t: interrupted (exit 72) before the end" >&2
    return 1
  fi
  if [ "$rc" -ne 0 ]; then
    echo "fuzz $t: FAILED (exit $rc): a crash, leak, timeout or out-of-memory; the input is in $artifacts" >&2
    grep -nE '^==[0-9]+==ERROR|SUMMARY:|runtime error:|broken promise|deadly signal|timeout after|out-of-memory' "$log" | head -5 >&2 || true
    tail -n 40 "$log" >&2
    return 1
  fi
  echo "fuzz $t: ok"
}

failed=()
if [ "$target" = all ]; then
  # One target per core at a time (SDRE_FUZZ_JOBS, default all cores): each fuzzer is one process
  # on one core for SECONDS of wall time, so on an idle machine every target gets the executions it
  # got one after another, in a fraction of the time. Each target's lines come out together, in order.
  jobs=${SDRE_FUZZ_JOBS:-$(nproc)}
  for ((first = 0; first < ${#targets[@]}; first += jobs)); do
    batch=("${targets[@]:first:jobs}")  # every target takes SECONDS: batches of equal length
    pids=()
    for t in "${batch[@]}"; do
      run_one "$t" "$@" >"$build/logs/$t.summary" 2>&1 &
      pids+=($!)
    done
    for i in "${!batch[@]}"; do
      rc=0
      wait "${pids[$i]}" || rc=$?
      cat "$build/logs/${batch[$i]}.summary"
      [ "$rc" -eq 0 ] || failed+=("${batch[$i]}")
    done
  done
else
  run_one "$target" "$@" || failed+=("$target")
fi
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: failed: ${failed[*]}" >&2
  exit 1
fi
