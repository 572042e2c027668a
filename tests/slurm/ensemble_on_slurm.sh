#!/usr/bin/env bash
# A 3-member ensemble as one Slurm array job on a real single-node Slurm started here
# (slurm_cluster.sh), with a time limit from the command line and further sbatch flags: one task
# gets SIGTERM (scancel --signal=TERM) mid-run, checkpoints, is requeued and resumes from its
# checkpoint; another gets it while preparing its sample and is requeued to run again;
# `rockdem ensemble status` shows it; `collect` gathers all three (twice: the same counts and hashes, nothing copied the second time); and the
# ensemble's pooled statistics equal `rockdem stats --run a,b,c` of the same three runs made
# without Slurm. Exits 77 (ctest SKIP) without slurm-wlm, munge or root.
#   tests/slurm/ensemble_on_slurm.sh ROCKDEM_BINARY
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
rockdem=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
source "$here/slurm_cluster.sh"
if ! why=$(slurm_cluster_available); then echo "SKIP: $why"; exit 77; fi

tmp=$(mktemp -d /tmp/rockdem-slurm-test.XXXXXX)
fail() { echo "FAIL: $*" >&2; exit 1; }
cleanup() {
  local rc=$?
  if [ -n "${SLURM_CONF:-}" ]; then
    # Every job of this cluster, its steps and batch shells, before the daemons go.
    scancel --full --quiet --signal=KILL --user=root 2>/dev/null
    scancel --quiet --user=root 2>/dev/null
    for _ in $(seq 50); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  if [ $rc -ne 0 ] && [ -d "$tmp" ]; then
    echo "--- logs ---" >&2
    tail -n 30 "$tmp"/ens/logs/*.log "$tmp/cluster/slurmctld.log" "$tmp/cluster/slurmd.log" 2>/dev/null >&2
  fi
  slurm_cluster_stop
  if [ -n "${ROCKDEM_KEEP_TEST_DIR:-}" ]; then echo "kept $tmp" >&2; else rm -rf "$tmp"; fi
  exit $rc
}
trap cleanup EXIT
trap 'exit 1' TERM INT

slurm_cluster_start "$tmp/cluster" || fail "the test cluster did not start"
echo "cluster up: $(sinfo -h -o '%P %a %D %T %c')"

main="$tmp/main.sqlite"
# N = 400 prepares in a few seconds; the slow platen keeps the loading going long enough to be
# interrupted mid-run. One engine thread: a run is deterministic for a seed and thread count.
cat >"$tmp/ensemble.json" <<'JSON'
{"preset": "literal", "sample": {"particles": 400}, "loading": {"strain_rate_per_step": 3e-7}, "threads": 1,
 "checkpoint": {"every_steps": 4000},
 "slurm": {"cpus_per_task": 1, "time": "00:20:00", "signal_seconds": 60}}
JSON
# The command line's --time beats the configuration's; --sbatch-args reach sbatch verbatim.
ens=$("$rockdem" ensemble "$tmp/ensemble.json" --seeds 1-3 --executor slurm --db "$main" --work-dir "$tmp/ens" \
      --partition test --time 00:25:00 --sbatch-args "--comment=rockdem-ensemble-test --nice=10") \
  || fail "rockdem ensemble --executor slurm failed"
[ "$ens" = 1 ] || fail "expected ensemble id 1, got '$ens'"
job=$(sqlite3 "$main" "SELECT slurm_job_id FROM ensembles WHERE id = 1")
[ -n "$job" ] || fail "the ensemble has no array job id"
[ "$(squeue -h -r -j "$job" | wc -l)" -eq 3 ] || fail "squeue does not list 3 array tasks: $(squeue -r -j "$job")"
grep -q -- '--array=0-2' "$tmp/ens/ensemble.sbatch" || fail "the batch script is not a 3-task array"
grep -q -- '--requeue' "$tmp/ens/ensemble.sbatch" || fail "the batch script does not ask for --requeue"
job_line=$(scontrol show job -o "$job" | head -n 1)
for want in 'Partition=test' 'TimeLimit=00:25:00' 'Comment=rockdem-ensemble-test' 'Nice=10' 'CPUs/Task=1' 'Requeue=1'; do
  case " $job_line " in *" $want "*) ;; *) fail "scontrol show job lacks $want: $job_line" ;; esac
done


# Task 1 is sent SIGTERM mid-run: once its store holds a running run past its first steps.
member1="$tmp/ens/member-1-seed-2.sqlite"
for _ in $(seq 600); do
  steps=$(sqlite3 "$member1" "SELECT steps FROM runs WHERE status = 'running'" 2>/dev/null || true)
  [ -n "$steps" ] && [ "$steps" -gt 3000 ] && break
  sleep 0.2
done
[ -n "${steps:-}" ] && [ "$steps" -gt 3000 ] || fail "member 1 never ran past step 3000"
scancel --signal=TERM "${job}_1" || fail "scancel --signal=TERM failed"
echo "task ${job}_1 sent SIGTERM at step $steps"

# Task 2 waited for a cpu (two on the node): it starts now. It is sent SIGTERM while it prepares
# its sample (its store exists, no run in it yet): nothing resumable exists, so the run exits 75,
# the task is requeued and runs the member again.
member2="$tmp/ens/member-2-seed-3.sqlite"
for _ in $(seq 12000); do [ -e "$member2" ] && break; sleep 0.05; done
[ -e "$member2" ] || fail "task 2 never opened its store"
scancel --signal=TERM "${job}_2" || fail "scancel --signal=TERM of task 2 failed"
runs2=$(sqlite3 "$member2" "SELECT count(*) FROM runs" 2>/dev/null || echo 0)
[ "$runs2" = 0 ] || fail "task 2 had begun its run before the SIGTERM (runs: $runs2): the test missed the preparation"
echo "task ${job}_2 sent SIGTERM while preparing its sample"

# The status shows the interrupted, requeued task.
seen=""
for _ in $(seq 120); do
  st=$("$rockdem" ensemble status 1 --db "$main" --format json) || fail "rockdem ensemble status failed"
  restarts=$(echo "$st" | python3 -c 'import json,sys; m=json.load(sys.stdin)["members"][1]; print(m["slurm"]["restarts"] or 0)')
  member_status=$(echo "$st" | python3 -c 'import json,sys; m=json.load(sys.stdin)["members"][1]; print((m["member_store"] or {}).get("status"))')
  if [ "$restarts" -ge 1 ]; then seen="restarts=$restarts member run $member_status"; break; fi
  sleep 0.5
done
[ -n "$seen" ] || fail "rockdem ensemble status never showed task 1 requeued: $st"
echo "status after the SIGTERM: $seen"
"$rockdem" ensemble status 1 --db "$main"

# Everything finishes; the interrupted member resumed its run (one run, resumed once).
for _ in $(seq 900); do [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break; sleep 0.5; done
[ -z "$(squeue -h -j "$job")" ] || fail "the array did not finish: $(squeue -r -j "$job")"
for k in 0 1 2; do
  seed=$((k + 1))
  s=$(sqlite3 "$tmp/ens/member-$k-seed-$seed.sqlite" "SELECT count(*), group_concat(status), sum(resumes) FROM runs")
  if [ $k -eq 1 ]; then
    [ "$s" = "1|succeeded|1" ] || fail "member 1 should hold one run, succeeded after one resume: $s"
  else
    [ "$s" = "1|succeeded|0" ] || fail "member $k should hold one succeeded run: $s"
  fi
done
grep -q "resume run 1 from its checkpoint" "$tmp/ens/logs/task-1.log" || fail "task 1 did not resume from its checkpoint: $(cat "$tmp/ens/logs/task-1.log")"
grep -q "requeued" "$tmp/ens/logs/task-1.log" || fail "task 1 was not requeued"
grep -q "stopped while preparing the sample" "$tmp/ens/logs/task-2.log" || fail "task 2 was not stopped while preparing: $(cat "$tmp/ens/logs/task-2.log")"
grep -q "requeued" "$tmp/ens/logs/task-2.log" || fail "task 2 was not requeued after its stop: $(cat "$tmp/ens/logs/task-2.log")"
"$rockdem" ensemble status 1 --db "$main" --format json | python3 -c '
import json, sys
s = json.load(sys.stdin)
states = [m["slurm"]["state"] for m in s["members"]]
assert states == ["COMPLETED"] * 3, states
assert s["members"][1]["slurm"]["restarts"] == 1, s["members"][1]
assert s["members"][2]["slurm"]["restarts"] == 1, s["members"][2]
' || fail "status after the end does not show three completed tasks, tasks 1 and 2 restarted once"

# Collect, twice: the same runs, counts and hashes; nothing copied the second time.
c1=$("$rockdem" ensemble collect 1 --db "$main" --format json) || fail "collect failed"
c2=$("$rockdem" ensemble collect 1 --db "$main" --format json) || fail "the second collect failed"
python3 - "$c1" "$c2" <<'PY' || fail "collect results"
import json, sys
a, b = json.loads(sys.argv[1]), json.loads(sys.argv[2])
assert a["collected"] == 3 and a["copied"] == 3, a
assert b["collected"] == 3 and b["copied"] == 0, b
for x, y in zip(a["members"], b["members"]):
    assert x["collected"] and not x["already"] and y["already"], (x, y)
    for k in ("run_id", "events", "curve_points", "content_hash"):
        assert x[k] == y[k], (k, x, y)
    assert x["events"] > 100, x
PY
[ "$(sqlite3 "$main" "SELECT count(*) FROM runs")" = 3 ] || fail "the main store should hold exactly 3 runs"
for k in 0 1 2; do
  seed=$((k + 1))
  src=$(sqlite3 "$tmp/ens/member-$k-seed-$seed.sqlite" "SELECT count(*), sum(energy), max(t) FROM break_events")
  run=$(sqlite3 "$main" "SELECT run_id FROM ensemble_members WHERE ensemble_id = 1 AND idx = $k")
  dst=$(sqlite3 "$main" "SELECT count(*), sum(energy), max(t) FROM break_events WHERE run_id = $run")
  [ "$src" = "$dst" ] || fail "member $k: events differ after collect ($src vs $dst)"
done

# The same three runs without Slurm, into their own store, two at a time.
local_db="$tmp/local.sqlite"
"$rockdem" run "$tmp/ens/member-0.json" --db "$local_db" >/dev/null 2>"$tmp/local-0.log" || fail "local run 0 failed"
"$rockdem" run "$tmp/ens/member-1.json" --db "$local_db" >/dev/null 2>"$tmp/local-1.log" &
p1=$!
"$rockdem" run "$tmp/ens/member-2.json" --db "$local_db" >/dev/null 2>"$tmp/local-2.log" || fail "local run 2 failed"
wait $p1 || fail "local run 1 failed"
ids=$(sqlite3 "$local_db" "SELECT group_concat(r.id) FROM (SELECT r.id FROM runs r JOIN samples s ON s.id = r.sample_id ORDER BY s.seed) r")
# Run by run first, so a difference names its member.
k=0
for id in ${ids//,/ }; do
  seed=$((k + 1))
  q="SELECT count(*), sum(energy), sum(x * y), max(t) FROM break_events WHERE run_id ="
  here_events=$(sqlite3 "$local_db" "$q $id")
  slurm_events=$(sqlite3 "$tmp/ens/member-$k-seed-$seed.sqlite" "$q 1")
  qc="SELECT count(*), sum(stress), sum(strain), max(step) FROM curve_points WHERE run_id ="
  qr="SELECT peak_step, peak_stress, peak_strain, steps, breaks, first_break_strain FROM runs WHERE id ="
  [ "$(sqlite3 "$local_db" "$qc $id")" = "$(sqlite3 "$tmp/ens/member-$k-seed-$seed.sqlite" "$qc 1")" ] || fail "member $k (seed $seed): the curve made on Slurm differs from the local one: $(sqlite3 "$tmp/ens/member-$k-seed-$seed.sqlite" "$qc 1") vs $(sqlite3 "$local_db" "$qc $id")"
  [ "$(sqlite3 "$local_db" "$qr $id")" = "$(sqlite3 "$tmp/ens/member-$k-seed-$seed.sqlite" "$qr 1")" ] || fail "member $k (seed $seed): the run's summary made on Slurm differs from the local one: $(sqlite3 "$tmp/ens/member-$k-seed-$seed.sqlite" "$qr 1") vs $(sqlite3 "$local_db" "$qr $id")"
  [ "$here_events" = "$slurm_events" ] || fail "member $k (seed $seed): the run made on Slurm differs from the local one: $slurm_events vs $here_events ($(sqlite3 "$tmp/ens/member-$k-seed-$seed.sqlite" "SELECT resumes, threads, steps FROM runs") vs $(sqlite3 "$local_db" "SELECT resumes, threads, steps FROM runs WHERE id = $id"))"
  k=$((k + 1))
done
"$rockdem" stats --run "$ids" --db "$local_db" >"$tmp/local-stats.json" || fail "rockdem stats --run $ids failed"
"$rockdem" ensemble stats 1 --db "$main" >"$tmp/ensemble-stats.json" || fail "rockdem ensemble stats failed"
ens_ids=$(sqlite3 "$main" "SELECT group_concat(run_id) FROM (SELECT run_id FROM ensemble_members WHERE ensemble_id = 1 ORDER BY idx)")
python3 - "$tmp/local-stats.json" "$tmp/ensemble-stats.json" "$ids" "$ens_ids" <<'PY' || fail "the ensemble's pooled statistics differ from those of the same runs made locally"
import json, sys
local = json.load(open(sys.argv[1]))
ens = json.load(open(sys.argv[2]))
pooled = ens["pooled"]
# The local runs 2 and 3 are made at once, so their ids follow whichever started first: name each
# run by the ensemble's id of the same seed before comparing.
as_ensemble_id = dict(zip(map(int, sys.argv[3].split(",")), map(int, sys.argv[4].split(","))))
def renamed(x):
    if isinstance(x, dict):
        return {k: (as_ensemble_id.get(v, v) if k == "run" else renamed(v)) for k, v in x.items()}
    if isinstance(x, list):
        return [renamed(v) for v in x]
    return x
local["phases"] = renamed(local["phases"])
def differences(a, b, path=""):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            yield from differences(a.get(k), b.get(k), path + "/" + str(k))
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            yield from differences(x, y, "%s[%d]" % (path, i))
    elif a != b:
        yield "%s: ensemble %r, local %r" % (path, a, b)
diff = list(differences(pooled["phases"], local["phases"]))
assert not diff, "phases differ:\n" + "\n".join(diff[:20])
assert [r["bursts"] for r in pooled["runs"]] == [r["bursts"] for r in local["runs"]]
size = pooled["phases"]["all"]["size"]["fit"]
assert size is not None and size["n"] > 20, size
spread = ens["spread"]["all"]["size"]["exponent"]
# Members whose fit is unreliable stay out of the mean and sd, and are counted.
fits = [m["exponents"]["all"]["size"] for m in ens["members"] if m["exponents"]["all"]["size"]["exponent"] is not None]
vals = [f["exponent"] for f in fits if f["reliable"]]
assert spread["n"] == len(vals) and spread["values"] == vals, (spread, vals)
assert spread["excluded"] == len(fits) - len(vals), (spread, fits)
mean = sum(vals) / len(vals) if vals else None
sd = (sum((v - mean) ** 2 for v in vals) / (len(vals) - 1)) ** 0.5 if len(vals) >= 2 else None
assert (spread["mean"] is None) == (mean is None) and (mean is None or abs(spread["mean"] - mean) < 1e-12), (spread, mean)
assert (spread["sd"] is None) == (sd is None) and (sd is None or abs(spread["sd"] - sd) < 1e-12), (spread, sd)
print("pooled size exponent %.4f; members' reliable fits %s (mean %s, sd %s), %d left out" % (
    size["exponent"], ["%.4f" % v for v in vals], mean, sd, spread["excluded"]))
PY
echo "PASS"
