#!/usr/bin/env bash
# status_critic.sh [ONSAC] [ROUNDS] [-- BENCH ARGS...]: the critic step against the issue's targets
# (at most 4.5 ms on 1 thread, 3.0 ms on 2): ROUNDS alternating runs of
# `onsac bench critic --task Hopper-v5 --threads T` for T = 1, 2 (the whole 5000-update phase on
# a full replay buffer), each round's phase mean and block median, then per thread count the
# median phase mean and how many rounds met the target. The FMA peak of the core
# (`onsac_nn_bench --benchmark_filter=PeakFma`, if built next to ONSAC) is printed before and
# after: it tells a quiet minute of a virtual machine from a slow one. Defaults: build/bin/onsac, 6.
#
#   scripts/status_critic.sh build/bin/onsac 6
set -eu
cd "$(dirname "$0")/.."
onsac=${1:-build/bin/onsac}
rounds=${2:-6}
shift $(($# < 2 ? $# : 2))
[ "${1:-}" = "--" ] && shift
[ -x "$onsac" ] || { echo "status_critic.sh: $onsac is not an executable" >&2; exit 2; }
peak_bench="$(dirname "$onsac")/onsac_nn_bench"

peak() {
  if [ -x "$peak_bench" ]; then
    "$peak_bench" --benchmark_filter=PeakFma 2>/dev/null |
      sed -n 's/.*GFLOP\/s=\([0-9.]*\).*/FMA peak: \1 GFLOP\/s/p'
  fi
}

declare -A phases
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
peak
for ((r = 1; r <= rounds; r++)); do
  for t in 1 2; do
    line=$("$onsac" bench critic --task Hopper-v5 --threads "$t" "$@" | tail -1)
    phase=$(sed -n 's/.*"phase_mean_ms":\([0-9.eE+-]*\).*/\1/p' <<<"$line")
    median=$(sed -n 's/.*"median_ms":\([0-9.eE+-]*\).*/\1/p' <<<"$line")
    if [ -z "$phase" ]; then
      echo "status_critic.sh: '$onsac bench critic' printed no phase_mean_ms (its error is above)" >&2
      exit 1
    fi
    phases[$t]+="$phase "
    printf '%s round %d, %d thread(s): phase mean %.3f ms, block median %.3f ms\n' \
      "$(date +%H:%M:%S)" "$r" "$t" "$phase" "$median"
  done
done
for t in 1 2; do
  target=$([ "$t" = 1 ] && echo 4.5 || echo 3.0)
  printf '%s\n' ${phases[$t]} | sort -g |
    awk -v t="$t" -v target="$target" '{ v[NR] = $1; if ($1 <= target) met++ }
      END { m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2;
            printf "%d thread(s): median %.3f ms over %d rounds, at most %s ms in %d\n",
                   t, m, NR, target, met }'
done
peak
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
