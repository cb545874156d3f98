#!/usr/bin/env bash
# How long `chute report` takes on a store of N runs (issue 31), first from nothing and
# then again with nothing changed, beside `chute ls` of the same store. The runs are tiny
# piles (297 particles) settled 0.05 tau and flowed 0.1 tau, each with its profiles: the
# report's cost is per run (its log, profile file and page), not per particle.
#   bench/report_speed.sh CHUTE_BINARY [N=1000] [WORK_DIR]
# Building the store takes about one second per run on a loaded 2-core machine.
set -euo pipefail
chute=$(realpath "$1")
n=${2:-1000}
work=${3:-$(mktemp -d)}
mkdir -p "$work"
store="$work/store"
have=$(ls "$store/runs" 2>/dev/null | wc -l || true)
for ((seed = have + 1; seed <= n; ++seed)); do
  cat > "$work/m.toml" <<TOML
preset = "tiny"
[particles]
seed = $seed
[run]
duration = 0.1
settle_max_time = 0.05
checkpoint_every = 0.05
[output]
profile_every = 0.05
kinetic_energy_every = 0.05
average_window = 0.05
TOML
  "$chute" run "$work/m.toml" --store "$store" --threads 1 > /dev/null 2>&1
done
rm -rf "$work/report"
timed() {  # label, command...: wall and CPU seconds
  local label=$1; shift
  /usr/bin/time -f "$label: %e s wall, %U s user + %S s system" "$@" > /dev/null
}
timed "report, first" "$chute" report --store "$store" -o "$work/report"
timed "report, again" "$chute" report --store "$store" -o "$work/report"
timed "ls" "$chute" ls --store "$store"
echo "RESULT runs=$(ls "$store/runs" | wc -l) (store and report in $work)"
