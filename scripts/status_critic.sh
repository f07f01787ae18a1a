#!/usr/bin/env bash
# status_critic.sh [ONSAC] [ROUNDS] [-- BENCH ARGS...]: the critic step against the issue's targets
# (at most 4.5 ms on 1 thread, 3.0 ms on 2): ROUNDS alternating runs of
# `onsac bench critic --task Hopper-v5 --threads T` for T = 1, 2 (the whole 5000-update phase on
# a full replay buffer), each round's phase mean and block median, then per thread count the
# median phase mean and how many rounds met the target. The FMA peak of the core
# (`onsac_nn_bench --benchmark_filter=PeakFma`, if built next to ONSAC) is printed before and
# after: a partial indicator of a virtual machine's quiet and slow minutes. Defaults:
# build/bin/onsac (from the repository root), 6.
#
#   scripts/status_critic.sh build/bin/onsac 6
set -eu
export LC_ALL=C
positional=()
while (($#)) && [ "$1" != "--" ]; do
  positional+=("$1")
  shift
done
[ "${1:-}" = "--" ] && shift
if ((${#positional[@]} > 2)); then
  sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
onsac=${positional[0]:-build/bin/onsac}
rounds=${positional[1]:-6}
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "status_critic.sh: ROUNDS must be a positive integer, not '$rounds'" >&2; exit 2; }
# ONSAC is resolved before moving to the repository root (the default is relative to it).
if ((${#positional[@]} > 0)); then onsac=$(realpath -e "$onsac" 2>/dev/null || echo "$onsac"); fi
cd "$(dirname "$0")/.."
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
