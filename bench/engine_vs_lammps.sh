#!/usr/bin/env bash
# Engine throughput, Chute against LAMMPS at its best setting, on flowing chutes of
# alpha = 1, 2, 4, 8.
#
# For each alpha (f_c = 0.5; alpha = 1 is monodisperse, f_c = 0, no coarse base) Chute
# builds a 40 x 40 pile of resting height 22 (one tile settled with softer, more dissipative
# contacts to save time, then copied 4x4, or 2x2 for alpha 8 whose box must span two
# interaction ranges), tilts it to 22 degrees and lets it flow 2000 steps with the paper's
# contacts; the state is written as state.data + in.chute. Then the same STEPS steps from that
# file are timed, REPS times, interleaved (one repetition runs every code and setting once, so
# the ratios within a repetition share the machine's state of that moment):
#   Chute 1 thread, Chute 2 threads (and BASELINE's 1 thread, when given);
#   two Chute 1-thread runs at once, on CPUs 0 and 1: their summed rate over one alone says
#   what two independent processes get from this machine's two cores (which share caches,
#   memory and, on a VM, whatever the host shares), a reference for the 2-thread rate (two
#   threads share one copy of the data, and can do somewhat better);
#   LAMMPS 1 rank with each of `neighbor 0.15 bin` and `multi`, `newton on` and `off`;
#   LAMMPS 2 ranks (when mpirun exists) with the setting that was best on 1 rank, and
#   Chute 2 ranks x 1 thread (mpirun -np 2 bench_engine), whose digest must equal 1 thread's.
# Ratios are Chute over the best LAMMPS setting of the same repetition; the summary gives
# their range and median. On a shared machine each process gets only part of a core, so
# every rate is also divided by the CPU share the run got ("per CPU-second"); the best
# LAMMPS setting is the one best per CPU-second. Results go to bench/results/engine_vs_lammps.md.
#
# usage: bench/engine_vs_lammps.sh [BUILD_DIR]     (default: ./build; needs bench_engine)
#   STEPS=2000     timed steps per run
#   REPS=3         interleaved repetitions
#   WORK=DIR       keep the prepared states here (default: a temporary folder)
#   REUSE=1        reuse WORK/alpha*/state.data from an earlier run (skips preparation)
#   ALPHAS="1 2"   a subset of the cases
#   SIZE="40 40 22"  base length, width and resting height (a quick check: "24 24 8"; the
#                  paper's alpha = 2 system: "100 100 22", 1.5e5 particles)
#   RESULTS=FILE   where the tables go (default bench/results/engine_vs_lammps.md)
#   BASELINE=PATH  another bench_engine binary, timed in the same repetitions (A/B): its
#                  1 thread and, with mpirun, its 2 ranks (digest checked like Chute's)
#   SETTINGS="bin_on bin_off multi_on multi_off"  the LAMMPS settings to try
#   WAIT_POLICY=PASSIVE  OMP_WAIT_POLICY of Chute's 2-thread runs. PASSIVE sleeps at once in
#                  a barrier, which a shared machine needs (a spinning thread waits a whole
#                  time slice for a descheduled one); on free cores ACTIVE (spinning) is the
#                  fair setting: on a VM every wake-up is an inter-processor interrupt, and
#                  the engine has three parallel regions per step (bench/results/round5.md).
#   PIN=0          run every 1-thread and 1-rank process on this CPU (taskset; PIN= for none).
#                  On a VM the two vCPUs' speeds drift apart by up to 1.3x from moment to
#                  moment (bench/results/round3.md); on one vCPU, back to back, the ratios of a
#                  repetition compare like with like.
# Timings on a shared machine drift by tens of percent; the table records the CPU share
# each run got (Chute: process CPU time / wall time / threads; LAMMPS: its own "% CPU use").
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:-$here/../build}" && pwd)
bench=$build/bench/bench_engine
steps=${STEPS:-2000}
reps=${REPS:-3}
alphas=${ALPHAS:-"1 2 4 8"}
settings=${SETTINGS:-"bin_on bin_off multi_on multi_off"}
baseline=${BASELINE:-}
wait_policy=${WAIT_POLICY:-PASSIVE}
pin_cpu=${PIN-0}
pin=()
if [ -n "$pin_cpu" ] && command -v taskset > /dev/null; then pin=(taskset -c "$pin_cpu"); fi
read -r length width height <<< "${SIZE:-40 40 22}"
work=${WORK:-$(mktemp -d -t chute-engine-vs-lammps-XXXXXX)}
results=${RESULTS:-$here/results/engine_vs_lammps.md}
mkdir -p "$here/results" "$work"

[ -x "$bench" ] || { echo "no $bench: build the bench_engine target first" >&2; exit 2; }
command -v lmp > /dev/null || { echo "lmp not on PATH (apt install lammps)" >&2; exit 2; }
have_mpi=0
if command -v mpirun > /dev/null; then have_mpi=1; fi

# alpha -> "f_c tile coverage"
case_args() {
  case "$1" in
    1) echo "0.0 4x4 0.0" ;;
    2) echo "0.5 4x4 0.28" ;;
    4) echo "0.5 4x4 0.28" ;;
    8) echo "0.5 2x2 0.28" ;;
    *) echo "unknown alpha $1" >&2; exit 2 ;;
  esac
}

# The written in.chute (bin, newton on) turned into one LAMMPS setting. Newton on or off
# changes who computes ghost pairs (once across ranks, or on both); `multi` bins each type
# by its own cutoff, which matters at large alpha. With multi, `comm_modify mode multi` (after the
# neighbor command, which it needs) sizes the ghost exchange per type as well.
lammps_input() {
  local setting=$1 src=$2
  local neigh=${setting%_*} newton=${setting#*_}
  sed -e "s/^newton on$/newton $newton/" \
    -e "s/^neighbor \([0-9.e+-]*\) bin$/neighbor \1 $neigh/" \
    -e "$([ "$neigh" = multi ] && echo '/^neighbor /a comm_modify mode multi' || echo '')" \
    "$src"
}

# "RESULT threads=1 ... rate=5.1e+06 cpu=97% ..." -> the value of one field
field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" | head -1; }

# Atom-steps/s and CPU share of a LAMMPS log: "Loop time of T on P procs for N steps with M atoms"
lammps_rate() {
  awk '/^Loop time of/ {t=$4; n=$9; m=$12} /CPU use with/ {c=$1}
       END {if (t > 0) printf "%.4g %s\n", m*n/t, c; else print "nan nan"}' "$1"
}

# The rate of BENCH on 2 ranks x 1 thread from DATA (nan if it failed); exits the script if
# it ends with another digest than DIGEST (the 1-thread run's): then it fails.
two_ranks() {
  local out rate
  out=$(mpirun -np 2 --allow-run-as-root --oversubscribe --mca mpi_yield_when_idle 1 \
    "$1" --data "$2" --steps "$steps" --threads 1) || out=""
  rate=$(echo "$out" | field rate)
  if [ -n "$out" ] && [ "$(echo "$out" | field digest)" != "$3" ]; then
    echo "$1 on 2 ranks ended with another digest than Chute on 1: $out" >&2
    exit 1
  fi
  echo "${rate:-nan}"
}

median() { sort -g | awk '{v[NR]=$1} END {if (NR == 0) print "nan"; else if (NR % 2) print v[(NR+1)/2]; else print (v[NR/2]+v[NR/2+1])/2}'; }
m() { awk -v x="$1" 'BEGIN { if (x == "nan") print "n/a"; else printf "%.2f M", x / 1e6 }'; }
q() { awk -v x="$1" -v y="$2" 'BEGIN { if (x == "nan" || y == "nan" || x == "n/a" || y == "n/a") print "n/a"; else printf "%.2f", x / y }'; }
# rate / CPU share ("97%" or "97.0%"): the rate per second the process actually ran
per_cpu() { awk -v x="$1" -v c="${2%\%}" 'BEGIN { if (x == "nan" || c == "nan" || c + 0 <= 0) print "nan"; else printf "%.6g", x / (c / 100) }'; }

rep_rows=()
summary_rows=()
contended=0
start_load=$(cut -d' ' -f1-3 /proc/loadavg)
t_start=$(date +%s)
for a in $alphas; do
  read -r fc tile coverage <<< "$(case_args "$a")"
  dir=$work/alpha$a
  mkdir -p "$dir"
  if [ -z "${REUSE:-}" ] || [ ! -f "$dir/state.data" ]; then
    echo "== alpha $a: preparing (settle one tile, tile $tile, tilt, flow 2000 steps)" >&2
    # one thread: on a shared machine a second OpenMP thread often waits more than it works
    OMP_NUM_THREADS=1 "$bench" --alpha "$a" --fc "$fc" --length "$length" --width "$width" \
      --height "$height" \
      --tile "$tile" --coverage "$coverage" --settle 12 --flow 2000 --steps "$steps" -o "$dir" \
      --prepare-only 2> "$dir/prepare.txt"
  fi
  for s in $settings; do lammps_input "$s" "$dir/in.chute" > "$dir/in.$s"; done
  r1s=() r2s=() rbs=() ratios=() ratios_cpu=() ratios_base=() scal=() best_names=() l2s=()
  two_runs=() of_two_runs=()
  rank_vs_thread=() rank_vs_lammps=() rank_vs_rank=() ranks_base=()
  for rep in $(seq 1 "$reps"); do
    echo "== alpha $a, repetition $rep: Chute 1 and 2 threads" >&2
    c1=$(OMP_NUM_THREADS=1 "${pin[@]}" "$bench" --data "$dir/state.data" --steps "$steps" --threads 1)
    # Where another process holds a core, a spinning OpenMP barrier waits a whole time slice
    # for the descheduled thread; passive waiting yields instead (WAIT_POLICY above).
    c2=$(OMP_WAIT_POLICY=$wait_policy "$bench" --data "$dir/state.data" --steps "$steps" --threads 2)
    r1=$(echo "$c1" | field rate) r2=$(echo "$c2" | field rate)
    rp=nan
    if [ "$(nproc)" -ge 2 ] && command -v taskset > /dev/null; then
      echo "== alpha $a, repetition $rep: two 1-thread Chute runs at once, on CPUs 0 and 1" >&2
      pa=$(mktemp) pb=$(mktemp)
      OMP_NUM_THREADS=1 taskset -c 0 "$bench" --data "$dir/state.data" --steps "$steps" --threads 1 > "$pa" &
      ja=$!
      OMP_NUM_THREADS=1 taskset -c 1 "$bench" --data "$dir/state.data" --steps "$steps" --threads 1 > "$pb" &
      jb=$!
      wait "$ja" "$jb" || true
      rp=$(awk -v x="$(field rate < "$pa")" -v y="$(field rate < "$pb")" \
        'BEGIN { if (x == "" || y == "") print "nan"; else printf "%.6g", x + y }')
      rm -f "$pa" "$pb"
    fi
    n=$(echo "$c1" | field particles) touching=$(echo "$c1" | field touching)
    rb=nan rbcpu=nan
    if [ -n "$baseline" ]; then
      cb=$(OMP_NUM_THREADS=1 "${pin[@]}" "$baseline" --data "$dir/state.data" --steps "$steps" --threads 1)
      rb=$(echo "$cb" | field rate) rbcpu=$(echo "$cb" | field cpu)
    fi
    c1cpu=$(echo "$c1" | field cpu) c2cpu=$(echo "$c2" | field cpu)
    line="| $a | $rep | $n | $touching | $(m "$r1") ($c1cpu) | $(m "$r2") ($c2cpu) | $(m "$rp") |"
    [ -n "$baseline" ] && line="$line $(m "$rb") ($rbcpu) |"
    best=nan best_name=none best_cpu=nan
    for s in $settings; do
      echo "== alpha $a, repetition $rep: LAMMPS 1 rank, $s" >&2
      (cd "$dir" && "${pin[@]}" lmp -in "in.$s" -var steps "$steps" -log "lammps1_$s.log" -screen none) ||
        echo "LAMMPS failed with $s" >&2
      read -r l lcpu <<< "$(lammps_rate "$dir/lammps1_$s.log")"
      line="$line $(m "$l") ($lcpu) |"
      lc=$(per_cpu "$l" "$lcpu")
      if [ "$lc" != nan ] && awk -v x="$lc" -v y="$best_cpu" 'BEGIN { exit !(y == "nan" || x > y) }'; then
        best=$l best_name=$s best_cpu=$lc
      fi
    done
    l2=nan l2cpu=nan
    if [ $have_mpi = 1 ] && [ "$best_name" != none ]; then
      echo "== alpha $a, repetition $rep: LAMMPS 2 ranks, $best_name" >&2
      (cd "$dir" && mpirun -np 2 --allow-run-as-root --oversubscribe --mca mpi_yield_when_idle 1 \
        lmp -in "in.$best_name" -var steps "$steps" -log lammps2.log -screen none > /dev/null) || true
      read -r l2 l2cpu <<< "$(lammps_rate "$dir/lammps2.log")"
    fi
    rr=nan rrb=nan
    if [ $have_mpi = 1 ] && [ -n "$baseline" ]; then
      echo "== alpha $a, repetition $rep: baseline 2 ranks x 1 thread" >&2
      rrb=$(two_ranks "$baseline" "$dir/state.data" "$(echo "$c1" | field digest)") || exit 1
    fi
    if [ $have_mpi = 1 ]; then
      echo "== alpha $a, repetition $rep: Chute 2 ranks x 1 thread" >&2
      rr=$(two_ranks "$bench" "$dir/state.data" "$(echo "$c1" | field digest)") || exit 1
    fi
    for share in "$(echo "$c2" | field cpu)" "$l2cpu"; do
      if [ "$share" != nan ] && [ "${share%%[.%]*}" -lt 75 ]; then contended=1; fi
    done
    r1c=$(per_cpu "$r1" "$c1cpu") rbc=$(per_cpu "$rb" "$rbcpu")
    line="$line $(m "$l2") ($l2cpu) | $(m "$rr") | $best_name | $(q "$r1" "$best") | $(q "$r1c" "$best_cpu") | $(q "$r2" "$r1") | $(q "$rp" "$r1") | $(q "$r2" "$rp") | $(q "$rr" "$r2") | $(q "$rr" "$r1") | $(q "$rr" "$l2") |"
    [ -n "$baseline" ] && line="$line $(q "$r1c" "$rbc") | $(m "$rrb") | $(q "$rr" "$rrb") |"
    rep_rows+=("$line")
    echo "$line" >&2
    r1s+=("$r1") r2s+=("$r2") l2s+=("$l2") best_names+=("$best_name")
    ratios+=("$(q "$r1" "$best")") ratios_cpu+=("$(q "$r1c" "$best_cpu")") scal+=("$(q "$r2" "$r1")")
    two_runs+=("$(q "$rp" "$r1")") of_two_runs+=("$(q "$r2" "$rp")")
    rank_vs_thread+=("$(q "$rr" "$r2")") rank_vs_lammps+=("$(q "$rr" "$l2")")
    rank_vs_rank+=("$(q "$rr" "$r1")")
    [ -n "$baseline" ] && ratios_base+=("$(q "$r1c" "$rbc")") && ranks_base+=("$(q "$rr" "$rrb")")
  done
  med() { printf '%s\n' "$@" | grep -v '^n/a$' | median; }
  range() { printf '%s\n' "$@" | grep -v '^n/a$' | sort -g | awk 'NR==1{lo=$1} {hi=$1} END {printf "%s–%s", lo, hi}'; }
  srow="| $a | $n | $(range "${ratios[@]}") (median $(med "${ratios[@]}")) | $(range "${ratios_cpu[@]}") (median $(med "${ratios_cpu[@]}")) | $(range "${scal[@]}") (median $(med "${scal[@]}")) | $(range "${two_runs[@]}") (median $(med "${two_runs[@]}")) | $(range "${of_two_runs[@]}") (median $(med "${of_two_runs[@]}")) | $(range "${rank_vs_thread[@]}") (median $(med "${rank_vs_thread[@]}")) | $(range "${rank_vs_rank[@]}") (median $(med "${rank_vs_rank[@]}")) | $(range "${rank_vs_lammps[@]}") (median $(med "${rank_vs_lammps[@]}")) | $(printf '%s\n' "${best_names[@]}" | sort | uniq -c | awk '{printf "%s%s×%s", (NR>1?", ":""), $1, $2}') |"
  [ -n "$baseline" ] && srow="$srow $(range "${ratios_base[@]}") (median $(med "${ratios_base[@]}")) | $(range "${ranks_base[@]}") (median $(med "${ranks_base[@]}")) |"
  summary_rows+=("$srow")
done
t_end=$(date +%s)

base_head="" base_sep="" base_sum_head="" base_sum_sep="" base_rep_tail="" base_rep_sep=""
if [ -n "$baseline" ]; then
  base_head=" baseline 1 thread |" base_sep="---|"
  base_sum_head=" Chute 1 thread / baseline, per CPU-second | Chute 2 ranks / baseline 2 ranks |" base_sum_sep="---|---|"
  base_rep_tail=" Chute 1 thread / baseline, per CPU-second | baseline 2 ranks | Chute 2 ranks / baseline 2 ranks |"
  base_rep_sep="---|---|---|"
fi
lmp_heads="" lmp_seps=""
for s in $settings; do lmp_heads="$lmp_heads LAMMPS 1 rank $s |" lmp_seps="$lmp_seps---|"; done
{
  echo "# Engine throughput: Chute vs LAMMPS at its best setting"
  echo
  echo "Particle-steps per second (M = 10^6) over $steps steps of a flowing chute at 22 degrees,"
  echo "from the same data file in both codes (fresh contacts). Model: k_n 2e5, e 0.9, mu 0.5,"
  echo "k_t = 2/7 k_n, dt 5e-5, flat floor; $length x $width base, resting height $height."
  echo "LAMMPS settings: \`neighbor 0.15 bin|multi\` (multi with \`comm_modify mode multi\`), \`newton on|off\`."
  echo "$reps interleaved repetitions; each ratio is within one repetition; LAMMPS 2 ranks use the"
  echo "repetition's best 1-rank setting. Chute 2 threads run with OMP_WAIT_POLICY=$wait_policy."
  echo "\"Two 1-thread runs at once\": two Chute processes on CPUs 0 and 1 together, their rates"
  echo "summed: what two independent processes get from this machine's cores, which share caches and memory."
  if [ ${#pin[@]} -gt 0 ]; then
    echo "Every 1-thread and 1-rank run is pinned to CPU $pin_cpu (\`taskset -c $pin_cpu\`)."
  else
    echo "No run is pinned to a CPU."
  fi
  echo "In brackets: the CPU share each run got (low values: the cores were shared); \"per CPU-second\""
  echo "divides each rate by it, which removes time slicing by other processes but not their cache traffic."
  echo
  echo "## Summary (ranges over repetitions)"
  echo
  echo "| alpha | particles | Chute 1 thread / best LAMMPS 1 rank | the same per CPU-second | Chute 2 / 1 thread | two 1-thread runs at once / one alone | Chute 2 threads / two runs at once | Chute 2 ranks / 2 threads | Chute 2 ranks / 1 rank | Chute 2 ranks / LAMMPS 2 ranks | best LAMMPS setting |$base_sum_head"
  echo "|---|---|---|---|---|---|---|---|---|---|---|$base_sum_sep"
  printf '%s\n' "${summary_rows[@]}"
  echo
  echo "## Every repetition"
  echo
  echo "| alpha | rep | particles | touching | Chute 1 thread | Chute 2 threads | two 1-thread runs at once (sum) |$base_head$lmp_heads LAMMPS 2 ranks (best setting) | Chute 2 ranks | best | Chute 1 / best LAMMPS 1 | per CPU-second | Chute 2 / 1 | two runs / one | Chute 2 threads / two runs | Chute 2 ranks / 2 threads | Chute 2 ranks / 1 rank | Chute 2 ranks / LAMMPS 2 ranks |${base_rep_tail}"
  echo "|---|---|---|---|---|---|---|$base_sep$lmp_seps---|---|---|---|---|---|---|---|---|---|---|$base_rep_sep"
  printf '%s\n' "${rep_rows[@]}"
  echo
  echo "Machine: $(nproc) cores, $(sed -n 's/^model name[^:]*: //p' /proc/cpuinfo | head -1);"
  echo "load average $start_load at the start, $(cut -d' ' -f1-3 /proc/loadavg) at the end;"
  echo "LAMMPS $(lmp -h | sed -n 's/^Large-scale[^-]*- //p' | head -1), $(date -u +%Y-%m-%d);"
  echo "total $((t_end - t_start)) s."
  if [ "$contended" = 1 ]; then
    echo
    echo "Some 2-thread or 2-rank runs got less than 75% of two cores: another process held"
    echo "a core, so those columns show behaviour under contention, not parallel scaling."
  fi
} > "$results"
cat "$results"
echo "prepared states kept in $work" >&2
