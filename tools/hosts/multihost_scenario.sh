#!/usr/bin/env bash
# tools/hosts/multihost_scenario.sh — the demo scenario across the three hosts (nadine-hosts).
#
#   multihost_scenario.sh [--dds lan|discovery-server] [--text] [--fault none|delay|loss|partition]
#                         [--scenario FILE] [--bin-dir DIR] [--domain N] [--prefix P] [--subnet A.B.C]
#                         [--layout standard|thin-body] [--keystore DIR|auto|none] [--keep]
#
# Creates the hosts, starts brain's and body's services with `nadine up --only <host's services>`
# (and, with --dds discovery-server, `fastdds discovery` on brain), then runs `nadine demo --once
# --launch vision,asr-bridge` on perception: the demo is the world at the sensor boundary there
# (camera frames and microphone audio into vision and asr-bridge, as sensor-gateway would), and
# waits for the heartbeats of the whole mesh on the other hosts before the first visitor comes.
# --text: the visitors type (perception/utterance from perception; vision and asr-bridge idle).
#
# Faults, on every host's link: delay (50 ms ± 10 ms) from the start, loss (3 %) from the first
# reply on;
# partition: body's link is cut for 5 s once step 3 held, and comes back; it runs the thin-body
# layout (nadine-hosts services --layout thin-body: body is the servo controller, animation-engine
# on brain), so that the cut stops control/animation_frame, and the actuator bridge must reach
# its safe pose during the cut and be active again after it. (In the standard layout the animation
# engine sits beside the bridge on body and the frames never cross a link: with --layout standard
# the bridge must stay active throughout.) With a fault the memory
# store's turns are checked afterwards (with or without a fault): every line said (typed, or as
# asr-bridge heard it) is a turn in the memory store's data on brain.
# During a partition body's control/actuator_state is watched: the states the actuator bridge
# reported, in order, are printed.
#
# Security: every process gets NADINE_KEYSTORE (DDS Security, gRPC TLS) when there is a keystore:
# --keystore DIR uses DIR; auto (the default) makes one with `nadine security init` when
# nadine-security is built (and uses $NADINE_KEYSTORE when that is set); none runs without.
#
# Prints the transcript, then one line `RESULT key=value ...` (turn latency from the demo's
# "done" times, turns, lost turns, packets the fault injector saw and dropped). Exit 0 only when
# every step held and no turn was lost. Cleans up everything it made, also on failure or Ctrl-C;
# the working folder (logs, data) is kept when something failed, or with --keep.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
HOSTS_TOOL="$ROOT/tools/hosts/nadine-hosts"
dds=lan
text=0
fault=none
scenario="$ROOT/configs/demo/scenario.yaml"
bin="${NADINE_BIN_DIR:-$ROOT/build/bin}"
domain="${NADINE_DOMAIN:-0}"
prefix="nmh$$"
subnet="10.213.77"
keep=0
layout=""
keystore=auto
while [ $# -gt 0 ]; do
  case "$1" in
    --dds) dds="$2"; shift 2 ;;
    --text) text=1; shift ;;
    --fault) fault="$2"; shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    --bin-dir) bin="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --prefix) prefix="$2"; shift 2 ;;
    --subnet) subnet="$2"; shift 2 ;;
    --keep) keep=1; shift ;;
    --layout) layout="$2"; shift 2 ;;
    --keystore) keystore="$2"; shift 2 ;;
    -h|--help) sed -n '2,27p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "multihost_scenario.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
case "$fault" in none|delay|loss|partition) ;; *) echo "--fault: $fault is not none, delay, loss or partition" >&2; exit 2 ;; esac
if [ "$(id -u)" != 0 ]; then
  echo "multihost_scenario.sh: needs root (ip netns, iptables): skipped"
  exit 77
fi
[ -n "$layout" ] || { if [ "$fault" = partition ]; then layout=thin-body; else layout=standard; fi; }
programs=(nadine nadine-demo nadine-memory)
if [ "$fault" = partition ]; then programs+=(nadine-actuator-watch); fi
if [ "$fault" = delay ] || [ "$fault" = loss ]; then programs+=(nadine-netem); fi
for program in "${programs[@]}"; do
  [ -x "$bin/$program" ] || { echo "multihost_scenario.sh: $bin/$program is not built" >&2; exit 2; }
done

work=$(mktemp -d "/tmp/nadine-multihost-XXXXXX")
pids=()
ok=0
# on HOST CMD...: CMD on HOST with the host's environment.
on() { local host=$1; shift; "$HOSTS_TOOL" exec "$host" --prefix "$prefix" --dds "$dds" -- "$@"; }
cleanup() {
  local status=$?
  set +e
  # Our own children first (SIGTERM: nadine up stops its services), then whatever is left in the
  # namespaces, then the namespaces.
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null; done
  "$HOSTS_TOOL" destroy --prefix "$prefix" >/dev/null 2>&1
  if [ "$ok" = 1 ] && [ "$keep" = 0 ]; then
    rm -rf "$work"
  else
    echo "(logs and data kept in $work)"
  fi
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

case "$keystore" in
  none) unset NADINE_KEYSTORE ;;
  auto)
    if [ -n "${NADINE_KEYSTORE:-}" ]; then
      :
    elif [ -x "$bin/nadine-security" ]; then
      # Every host's address in every certificate: gRPC clients check the address they dial.
      "$bin/nadine" security init "$work/keystore" --host-address "$subnet.11" --host-address "$subnet.12" \
        --host-address "$subnet.13" >"$work/keystore.log" 2>&1 ||
        { cat "$work/keystore.log"; echo "✗ nadine security init failed"; exit 1; }
      # The partition's watcher is a tool of this script: an identity of its own, read-only.
      "$bin/nadine" security add nadine-actuator-watch --keystore "$work/keystore" \
        --subscribe control/actuator_state >>"$work/keystore.log" 2>&1 ||
        { cat "$work/keystore.log"; echo "✗ nadine security add failed"; exit 1; }
      export NADINE_KEYSTORE="$work/keystore"
    fi
    ;;
  *) export NADINE_KEYSTORE="$keystore" ;;
esac
if [ -n "${NADINE_KEYSTORE:-}" ]; then echo "security: keystore $NADINE_KEYSTORE"; else echo "security: off"; fi

"$HOSTS_TOOL" create --prefix "$prefix" --subnet "$subnet"
brain_ip=$("$HOSTS_TOOL" address brain --prefix "$prefix")
config="$ROOT/configs/demo/robot.yaml"
mkdir -p "$work/brain" "$work/body" "$work/perception"

if [ "$dds" = discovery-server ]; then
  "$HOSTS_TOOL" discovery-server --prefix "$prefix" >"$work/discovery-server.log" 2>&1 &
  pids+=($!)
fi
start_host() {
  local host=$1
  local only
  only=$("$HOSTS_TOOL" services "$host" --layout "$layout" | tr ' ' ',')
  on "$host" env NADINE_DATA_DIR="$work/$host" \
    "$bin/nadine" up --config "$config" --only "$only" --domain "$domain" >"$work/$host.log" 2>&1 &
  pids+=($!)
}
start_host brain
start_host body

watcher_pid=""

demo_args=(--once --domain "$domain" --bin-dir "$bin" --config "$config" --scenario "$scenario"
  --knowledge "$ROOT/configs/knowledge" --data-dir "$work/perception")
if [ "$text" = 1 ]; then demo_args+=(--text --launch none); else demo_args+=(--launch vision,asr-bridge); fi
echo "three hosts ($dds DDS, $layout layout, fault: $fault): brain $brain_ip; transcript follows"
set +e
on perception "$bin/nadine-demo" "${demo_args[@]}" >"$work/demo.log" 2>&1 &
demo_pid=$!
pids+=($demo_pid)
if [ "$fault" = delay ]; then
  for host in perception brain body; do "$HOSTS_TOOL" fault "$host" delay --prefix "$prefix"; done
fi
if [ "$fault" = loss ]; then
  (
    # Loss from the first reply on: the agent and the demo have met. Under 3 % loss during
    # discovery a writer can stay unmatched with a reader that already matched it, and its first
    # volatile sample (the greeting) is then lost for good (docs/performance.md).
    until grep -q "step 1 held" "$work/demo.log" 2>/dev/null; do
      kill -0 "$demo_pid" 2>/dev/null || exit 0
      sleep 0.05
    done
    for host in perception brain body; do "$HOSTS_TOOL" fault "$host" loss --prefix "$prefix"; done
  ) &
  watcher_pid=$!
  pids+=($watcher_pid)
fi
intruder_pid=""
if [ -n "${NADINE_KEYSTORE:-}" ] && [ "$fault" = none ]; then
  (
    # An intruder on perception, on the robot's LAN profile but without a certificate, while the
    # robot talks: it must match no writer and hear no heartbeat.
    until grep -q "step 1 held" "$work/demo.log" 2>/dev/null; do
      kill -0 "$demo_pid" 2>/dev/null || exit 0
      sleep 0.2
    done
    NADINE_KEYSTORE="" on perception "$bin/nadine" status --domain "$domain" --wait-ms 5000 --verbose \
      >"$work/intruder.log" 2>&1
    echo "intruder_exit $?" >>"$work/intruder.log"
  ) &
  intruder_pid=$!
  pids+=($intruder_pid)
fi
if [ "$fault" = partition ]; then
  (
    # Watch the actuator bridge from body itself, then cut body off once step 3 held.
    # Its log lines (security on, ...) apart: actuator_states.log holds only "<time> <state>" lines.
    on body "$bin/nadine-actuator-watch" --domain "$domain" \
      >"$work/actuator_states.log" 2>"$work/actuator_watch.log" &
    observer=$!
    until grep -q "step 3 held" "$work/demo.log" 2>/dev/null; do
      kill -0 "$demo_pid" 2>/dev/null || { kill "$observer"; exit 0; }
      sleep 0.2
    done
    echo "partition_start $(date +%s.%N)" >>"$work/partition.log"
    "$HOSTS_TOOL" fault body partition --prefix "$prefix"
    sleep 5
    "$HOSTS_TOOL" fault body clear --prefix "$prefix"
    echo "partition_end $(date +%s.%N)" >>"$work/partition.log"
    sleep 5
    kill "$observer" 2>/dev/null
    wait "$observer" 2>/dev/null
  ) &
  watcher_pid=$!
  pids+=($watcher_pid)
fi
wait "$demo_pid"
demo_status=$?
[ -n "$watcher_pid" ] && wait "$watcher_pid"
[ -n "$intruder_pid" ] && wait "$intruder_pid"
set -e
cat "$work/demo.log"

# Stop the other hosts before reading their data: memory-store flushes on SIGTERM.
for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
pids=()
for host in perception brain body; do
  if [ -f "/run/nadine-hosts/$prefix/netem_$host.pid" ]; then "$HOSTS_TOOL" fault "$host" clear --prefix "$prefix"; fi
done

failed=0
[ "$demo_status" = 0 ] || { echo "✗ the demo failed (exit $demo_status)"; failed=1; }
grep -q "PASS" "$work/demo.log" || failed=1

if [ -n "$intruder_pid" ]; then
  if ! grep -q "intruder_exit" "$work/intruder.log" 2>/dev/null; then
    echo "✗ the intruder never ran (step 1 did not hold?)"; failed=1
  elif grep -qE "^ *[0-9.]+ s +[1-9][0-9]* heartbeat writers matched|first beat from" "$work/intruder.log" ||
      ! grep -q "no service is running" "$work/intruder.log"; then
    echo "✗ an intruder without a certificate heard the robot:"; cat "$work/intruder.log"; failed=1
  else
    echo "✓ an intruder without a certificate on perception matched no writer and heard nothing"
  fi
fi

# Every line said must be a turn in the memory store's own data on brain.
lost=0
turns=0
{
  export_all="$work/memory_export.json"
  : >"$export_all"
  # Typed, the user ids are the scenario's labels; seen, they are the ids vision gave.
  if [ "$text" = 1 ]; then
    users=$(grep -oE '^ *- arrive: [A-Za-z0-9_-]+' "$scenario" | awk '{print $NF}' | sort -u)
    grep -E '^ *- say: "' "$scenario" | sed -E 's/^ *- say: "(.*)"$/\1/' >"$work/said.txt"
  else
    users=$(grep -oE 'vision: [^ ]+ (enrolled|recognised)' "$work/demo.log" | awk '{print $2}' | sort -u)
    grep -oE '\[heard: "[^"]*"' "$work/demo.log" | sed -E 's/^\[heard: "(.*)"$/\1/' >"$work/said.txt"
  fi
  for id in $users; do
    "$bin/nadine-memory" --data-dir "$work/brain/memory" export "$id" >>"$export_all" 2>&1 || true
  done
  while IFS= read -r said; do
    turns=$((turns + 1))
    if ! grep -qF -- "$said" "$export_all"; then
      echo "✗ lost turn: \"$said\" is not in the memory store"
      lost=$((lost + 1))
    fi
  done <"$work/said.txt"
  [ "$lost" = 0 ] || failed=1
}

latencies=$(grep -oE 'done [0-9]+ ms' "$work/demo.log" | awk '{print $2}' | sort -n)
replies=$(echo "$latencies" | grep -c . || true)
median=$(echo "$latencies" | awk '{a[NR]=$1} END {if (NR) print a[int((NR+1)/2)]; else print "-"}')
worst=$(echo "$latencies" | tail -1)
packets=0; dropped=0
for stats in "/run/nadine-hosts/$prefix"/netem_*.stats; do
  [ -f "$stats" ] || continue
  packets=$((packets + $(awk '{print $2}' "$stats")))
  dropped=$((dropped + $(awk '{print $4}' "$stats")))
done
states=""
if [ "$fault" = partition ]; then
  # The actuator bridge's states in order of change (one line per change).
  states=$(awk '{print $2}' "$work/actuator_states.log" 2>/dev/null | uniq | tr '\n' ',' | sed 's/,$//')
  echo "actuator bridge states around the partition: $states"
  # In order: active before the cut, safe_pose after the cut began, active again after it.
  cut=$(awk '/partition_start/ {print $2}' "$work/partition.log" 2>/dev/null)
  back=$(awk '/partition_end/ {print $2}' "$work/partition.log" 2>/dev/null)
  if [ -z "$cut" ] || [ -z "$back" ]; then
    echo "✗ the partition never happened (step 3 did not hold?)"; failed=1
  else
    safe_at=$(awk -v cut="$cut" '$1 >= cut && $2 == "safe_pose" {print $1; exit}' "$work/actuator_states.log")
    if [ "$layout" = standard ]; then
      # The animation engine is on body too: its frames never cross the cut link, so the bridge
      # must stay active throughout (the idle life goes on while body is cut off).
      before=$(awk -v cut="$cut" '$1 < cut {s = $2} END {print s}' "$work/actuator_states.log")
      changed=$(awk -v cut="$cut" '$1 >= cut && $2 != "active"' "$work/actuator_states.log" | wc -l)
      if [ "$before" = active ] && [ "$changed" = 0 ]; then
        echo "✓ active throughout the partition (frames from body's own animation engine)"
      else
        echo "✗ the actuator bridge left active while body was cut off: $states"; failed=1
      fi
    elif [ -z "$safe_at" ]; then
      echo "✗ the actuator bridge did not reach its safe pose while body was cut off"; failed=1
    elif ! awk -v after="$safe_at" '$1 > after && $2 == "active" {found=1} END {exit !found}' "$work/actuator_states.log"; then
      echo "✗ the actuator bridge did not come back to active after the partition"; failed=1
    else
      echo "✓ safe pose during the partition, active again after it"
    fi
  fi
fi
echo "RESULT dds=$dds layout=$layout fault=$fault replies=$replies median_done_ms=$median max_done_ms=${worst:--} said=$turns lost_turns=$lost packets=$packets dropped=$dropped actuator_states=${states:--}"
[ "$failed" = 0 ] && ok=1
[ "$ok" = 1 ]
