#!/usr/bin/env bash
# ab_critic.sh OLD NEW [THREADS] [ROUNDS] [-- BENCH ARGS...]: A/B of two onsac binaries on
# `onsac bench critic --task Hopper-v5` (the whole 5000-update phase on a full replay buffer).
# The rounds alternate which binary goes first, so a drift of the machine's speed (this VM's
# single-core speed moves by tens of percent between minutes) hits both alike. Prints each round's
# phase means, NEW / OLD, and the median ratio. Run it under scripts/bench_quiet.sh to pause
# trainings:
#
#   scripts/bench_quiet.sh scripts/ab_critic.sh <old-prefix>/bin/onsac build/bin/onsac 2 8
set -eu
if [ $# -lt 2 ]; then
  sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
old=$1
new=$2
threads=${3:-1}
rounds=${4:-6}
shift $(($# < 4 ? $# : 4))
[ "${1:-}" = "--" ] && shift
for b in "$old" "$new"; do
  [ -x "$b" ] || { echo "ab_critic.sh: $b is not an executable" >&2; exit 2; }
done

phase_mean() {
  local out
  out=$("$1" bench critic --task Hopper-v5 --threads "$threads" "${@:2}" | tail -1 |
    sed -n 's/.*"phase_mean_ms":\([0-9.eE+-]*\).*/\1/p')
  if [ -z "$out" ]; then
    echo "ab_critic.sh: '$1 bench critic' printed no phase_mean_ms (its error is above; an installed" \
      "binary needs its prefix's share/onsac, or ONSAC_DATA_DIR)" >&2
    exit 1
  fi
  echo "$out"
}

ratios=()
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
for ((r = 1; r <= rounds; r++)); do
  if ((r % 2)); then
    o=$(phase_mean "$old" "$@")
    n=$(phase_mean "$new" "$@")
  else
    n=$(phase_mean "$new" "$@")
    o=$(phase_mean "$old" "$@")
  fi
  ratio=$(awk -v n="$n" -v o="$o" 'BEGIN { printf "%.3f", n / o }')
  ratios+=("$ratio")
  printf 'round %d, %d thread(s): old %.3f ms, new %.3f ms, new/old %s\n' "$r" "$threads" "$o" "$n" \
    "$ratio"
done
printf '%s\n' "${ratios[@]}" | sort -g |
  awk '{ v[NR] = $1 } END { m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2;
         printf "median new/old over %d rounds: %.3f\n", NR, m }'
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
