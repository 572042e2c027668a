#!/usr/bin/env bash
# The loading slowdown of checkpoints measured on whole runs of `rockdem run` (docs/performance.md
# "Checkpoints"): the same loading run of a sample from files, stopped at --max-strain
# (loading.max_strain; 7.2e-4 is 12 486 steps of the N = 20000 peer sample), once with
# a checkpoint every --every steps (A) and once without (B: every_seconds 1e7, no step trigger),
# alternated A B A B ... for --pairs pairs on one store, so the sample is stored once and both
# runs make the same steps. Prints each run's loading wall time (the store's load_seconds), the
# process CPU time, the steps and checkpoints, then the cost per checkpoint (A - B over the
# checkpoints A wrote, per pair and median) and the slowdown at --every steps and at one
# checkpoint per --interval seconds, with the load average before and after.
#   bench/checkpoint_slowdown.sh ROCKDEM SAMPLE.txt BONDS.txt [--every 100] [--max-strain 7.2e-4]
#                                [--pairs 3] [--threads 2] [--interval 300] [--dir D]
set -euo pipefail
[ $# -ge 3 ] || { sed -n '2,11p' "$0" >&2; exit 2; }
rockdem=$1 sample=$2 bonds=$3
shift 3
every=100 max_strain=7.2e-4 pairs=3 threads=2 interval=300 dir=""
while [ $# -gt 0 ]; do
  case $1 in
    --every) every=$2 ;;
    --max-strain) max_strain=$2 ;;
    --pairs) pairs=$2 ;;
    --threads) threads=$2 ;;
    --interval) interval=$2 ;;
    --dir) dir=$2 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
  shift 2
done
own_dir=0
if [ -z "$dir" ]; then dir=$(mktemp -d /tmp/rockdem-bench-ckpt-run.XXXXXX); own_dir=1; fi
mkdir -p "$dir"
db="$dir/bench.sqlite"
config() {  # $1: the checkpoint section
  printf '{"seed": 1, "sample": {"file": "%s", "beams_file": "%s"}, "threads": %s,
  "loading": {"wave_speed": "affine", "max_strain": %s}, "checkpoint": %s}\n' \
    "$sample" "$bonds" "$threads" "$max_strain" "$1"
}
config "{\"every_steps\": $every, \"every_seconds\": 1e7}" >"$dir/with.json"
config '{"every_steps": null, "every_seconds": 1e7}' >"$dir/without.json"
# The sample is loaded and stored once, outside the measured pairs, by a run of one step.
sed "s/\"max_strain\": $max_strain/\"max_strain\": 1e-12/" "$dir/without.json" >"$dir/warm.json"
"$rockdem" run "$dir/warm.json" --db "$db" >/dev/null 2>"$dir/warm.log"

echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-4s %-8s %8s %10s %10s %7s %6s\n' pair run steps load_s cpu_s ckpts load
results=()
for p in $(seq "$pairs"); do
  for which in with without; do
    /usr/bin/time -f '%U %S' -o "$dir/time.txt" "$rockdem" run "$dir/$which.json" --db "$db" >"$dir/id.txt" 2>"$dir/run.log"
    id=$(cat "$dir/id.txt")
    read -r user sys <"$dir/time.txt"
    read -r steps load < <(sqlite3 -separator ' ' "$db" "SELECT steps, load_seconds FROM runs WHERE id = $id")
    cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.2f", u + s }')
    ckpts=0
    [ "$which" = with ] && ckpts=$((steps / every))
    printf '%-4s %-8s %8s %10.2f %10s %7s %6s\n' "$p" "$which" "$steps" "$load" "$cpu" "$ckpts" "$(cut -d' ' -f1 /proc/loadavg)"
    results+=("$p $which $steps $load $cpu $ckpts")
  done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%s\n' "${results[@]}" | awk -v every="$every" -v interval="$interval" '
  { load[$1, $2] = $4; cpu[$1, $2] = $5; steps[$1] = $3; if ($2 == "with") ck[$1] = $6; n = $1 }
  function median(a, m,   i, j, t) {
    for (i = 1; i <= m; i++) for (j = i + 1; j <= m; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
    return m % 2 ? a[(m + 1) / 2] : (a[m / 2] + a[m / 2 + 1]) / 2
  }
  END {
    for (p = 1; p <= n; p++) {
      w[p] = (load[p, "with"] - load[p, "without"]) / ck[p]
      c[p] = (cpu[p, "with"] - cpu[p, "without"]) / ck[p]
      r[p] = load[p, "with"] / load[p, "without"] - 1
      rc[p] = cpu[p, "with"] / cpu[p, "without"] - 1
      step[p] = load[p, "without"] / steps[p]
      printf "pair %d: +%.1f ms wall, +%.1f ms CPU per checkpoint; slowdown %.2f %% wall, %.2f %% CPU at one per %d steps\n",
             p, 1e3 * w[p], 1e3 * c[p], 100 * r[p], 100 * rc[p], every
    }
    mw = median(w, n); mc = median(c, n); mr = median(r, n); mrc = median(rc, n); ms = median(step, n)
    printf "median: +%.1f ms wall, +%.1f ms CPU per checkpoint; slowdown %.2f %% wall, %.2f %% CPU at one per %d steps (%.2f s of loading)\n",
           1e3 * mw, 1e3 * mc, 100 * mr, 100 * mrc, every, every * ms
    printf "scaled to one checkpoint per %d s of loading: %.3f %% (the median wall cost per checkpoint over %d s)\n",
           interval, 100 * mw / interval, interval
  }'
[ $own_dir = 1 ] && rm -rf "$dir"
exit 0
