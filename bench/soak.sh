#!/usr/bin/env bash
# Soak: the daemon (release binary) under `v2xgw loadgen` for DURATION_S seconds (default 60)
# at 1,000 datagrams a second from 200 stations (CAMs, and CPM v2s of their 2 nearest road
# users: 200 road users, 600 tracks), on loopback ports of its own. Fails if the daemon loses a datagram (kernel or queue
# drops), if its resident memory passes 64 MiB, or grows by more than 4 MiB from a quarter of
# the run to its end. Prints loadgen's JSON summary.
#   bench/soak.sh [DURATION_S] [RATE] [STATIONS] [OBJECTS]   (docs/reliability.md: 3600)
set -euo pipefail
cd "$(dirname "$0")/.."
duration=${1:-60}
rate=${2:-1000}
stations=${3:-200}
objects=${4:-2}
bin=${V2XGW_BIN:-target/release/v2xgw}
# Ports of its own: input BASE+1, planner BASE+2, metrics BASE+3.
base=${SOAK_PORT_BASE:-$((20000 + ($$ % 4000) * 10))}
dir=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill "$pid" 2>/dev/null; rm -rf "$dir"' EXIT
# The NDJSON output rotates at 64 MiB; a track per station and per perceived object; each
# station may send twice its share of the rate (at least the default 100 a second), so that
# the per-station limit measures nothing here.
per_station=$(( (rate + stations - 1) / stations * 2 ))
[ "$per_station" -ge 100 ] || per_station=100
sed -e "s|bind = \"0.0.0.0:7943\"|bind = \"127.0.0.1:$((base + 1))\"|" \
    -e "s|planner = \"127.0.0.1:7950\"|planner = \"127.0.0.1:$((base + 2))\"|" \
    -e "s|listen = \"127.0.0.1:9187\"|listen = \"127.0.0.1:$((base + 3))\"|" \
    -e 's|level = "info"|level = "warn"|' \
    -e "s|ndjson = \"stdout\"|ndjson = \"$dir/out.ndjson\"\nrotate_bytes = 67108864|" \
    -e 's|max_objects = 256|max_objects = 4096|' \
    -e "s|# station_rate_hz = 100|station_rate_hz = $per_station|" \
    config/v2xgw.toml > "$dir/v2xgw.toml"
"$bin" run --config "$dir/v2xgw.toml" 2>"$dir/daemon.log" &
pid=$!
for _ in $(seq 50); do
  "$bin" status --metrics "127.0.0.1:$((base + 3))" >/dev/null 2>&1 && break
  sleep 0.1
done
status=0
"$bin" loadgen --to "127.0.0.1:$((base + 1))" --planner "127.0.0.1:$((base + 2))" \
  --metrics "127.0.0.1:$((base + 3))" \
  --pid "$pid" --stations "$stations" --objects "$objects" --rate "$rate" --duration-s "$duration" \
  --max-rss-mib 64 --max-rss-growth-mib 4 || status=$?
kill -TERM "$pid"
wait "$pid" || status=$?
pid=
# The daemon's WARN lines (rate-limited), if any.
tail -n 20 "$dir/daemon.log" >&2
exit "$status"
