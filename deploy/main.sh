#!/usr/bin/env bash
# README command (1): set up, build, and run the main job — the HTTP service on an embedded
# SQLite store (./rockdem.sqlite) with a small run of the default configuration (the paper's
# experiment as reproduced, at N = 2000) queued, so the page has
# a live run to show. Re-running it reuses the store and does not queue the run twice (the
# submission carries a fixed Idempotency-Key). Ctrl-C stops the service gracefully.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh
bash deploy/build.sh

db="${ROCKDEM_DB:-rockdem.sqlite}"
port="${ROCKDEM_PORT:-8080}"
url="http://127.0.0.1:${port}"

./build/service/rockdem serve --db "$db" --port "$port" &
server=$!
trap 'kill -TERM "$server" 2>/dev/null; wait "$server"' INT TERM

for _ in $(seq 1 150); do
  curl -fsS "$url/healthz" >/dev/null 2>&1 && break
  kill -0 "$server" 2>/dev/null || { echo "rockdem serve exited early" >&2; exit 1; }
  sleep 0.2
done

echo "submitting the paper's experiment at N = 2000 (the default configuration, preset kun2014):" >&2
curl -fsS -X POST "$url/jobs" -H 'Content-Type: application/json' \
     -H 'Idempotency-Key: readme-kun2014-n2000' \
     --data '{"sample": {"particles": 2000}}' >&2
echo >&2
cat >&2 <<MSG

rockdem is serving on $url/  (store: $db)
  the page:        $url/
  jobs and runs:   $url/jobs   $url/runs
  API description: $url/openapi.json
  the store:       sqlite3 $db 'SELECT id, status, breaks FROM runs'
Ctrl-C stops the service; queued jobs go on at the next start.
MSG
wait "$server"
