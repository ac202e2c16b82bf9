# shellcheck shell=bash
# Sourced by .ci/run and the test scripts: `sdre_phase NAME COMMAND...` runs COMMAND as one phase of
# CI, with a line before it (the UTC time and the name) and one after it (the wall time, and the CPU
# time, user + system, of everything it ran: on a loaded machine the CPU time is the number to
# compare). When SDRE_PHASE_LOG names a file, a line "NAME<TAB>WALL<TAB>CPU<TAB>EXIT" is appended
# to it, for .ci/run's table at the end. The phase's exit status is COMMAND's.
sdre_phase_cpu() {  # the user + system seconds of this shell's finished children so far, from `times`
  # (into a file: in a command substitution it would report the subshell's children, none)
  local file=${TMPDIR:-/tmp}/sdre_phase.$$
  times >"$file"
  awk 'NR == 2 { n = split($0, f, /[ ms]+/); printf "%.1f\n", f[1] * 60 + f[2] + f[3] * 60 + f[4] }' "$file"
  rm -f "$file"
}
sdre_phase() {
  local name=$1 rc=0 start cpu0 wall cpu
  shift
  start=$(date +%s.%N)
  sdre_phase_cpu >"${TMPDIR:-/tmp}/sdre_phase_cpu0.$$"
  cpu0=$(cat "${TMPDIR:-/tmp}/sdre_phase_cpu0.$$")
  echo "== $(date -u +%H:%M:%S) $name"
  "$@" || rc=$?
  wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.0f", b - a }')
  sdre_phase_cpu >"${TMPDIR:-/tmp}/sdre_phase_cpu1.$$"
  cpu=$(awk -v a="$cpu0" '{ printf "%.0f", $1 - a }' "${TMPDIR:-/tmp}/sdre_phase_cpu1.$$")
  rm -f "${TMPDIR:-/tmp}/sdre_phase_cpu0.$$" "${TMPDIR:-/tmp}/sdre_phase_cpu1.$$"
  echo "== $(date -u +%H:%M:%S) $name: ${wall} s wall, ${cpu} s CPU$([ "$rc" -eq 0 ] || echo ", FAILED (exit $rc)")"
  if [ -n "${SDRE_PHASE_LOG:-}" ]; then
    printf '%s\t%s\t%s\t%s\n' "$name" "$wall" "$cpu" "$rc" >>"$SDRE_PHASE_LOG"
  fi
  return "$rc"
}
