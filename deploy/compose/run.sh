#!/usr/bin/env bash
# The Baton docker-compose demo, in one command from a fresh clone:
#
#   deploy/compose/run.sh
#
# 1. makes sure docker and docker-compose work (installs the Debian packages
#    and starts dockerd when they are missing),
# 2. builds `baton` (cargo build --release -p baton) unless BATON_BIN names
#    a binary,
# 3. builds the `baton:local` image offline, FROM scratch: the stripped
#    binary plus the shared libraries ldd lists for it,
# 4. runs docker-compose.yml (router, world, two agent containers, viz),
#    waits for the world to exit, saves every container's log, and removes
#    the containers and their network again (also on error or Ctrl-C).
#
# It exits 0 only when the world exited 0 and the output folder holds the
# recording and a report that says "finished": true.
#
# With SECURE=1 it runs the secure variant (docker-compose.secure.yml on top):
# `baton certs` makes a CA and every part's key pair in $OUT/certs, each
# service gets a folder with only its own (BATON_CERTS/<service>), and every
# link is mutual TLS inside QUIC with access control (docs/security.md).
#
# Environment:
#   SECURE           1 for the secure variant (default 0)
#   BATON_BIN        use this baton binary instead of building one
#   OUT              output folder (default deploy/compose/out)
#   BATON_IMAGE      image tag (default baton:local)
#   PROJECT          compose project name (default baton-demo)
#   COMPOSE_OVERRIDE extra compose files, colon-separated, applied after
#                    docker-compose.yml (e.g. to change commands)
#   RUN_TIMEOUT      seconds to wait for the world (default 900)
#   RUST_LOG         the containers' log filter (default info)
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
PROJECT="${PROJECT:-baton-demo}"
BATON_IMAGE="${BATON_IMAGE:-baton:local}"
RUN_TIMEOUT="${RUN_TIMEOUT:-900}"
SCENARIO="securing-a-building"
SERVICES=(router world agents-a agents-b viz)

say() { printf '==> %s\n' "$*"; }
die() { printf 'error: %s\n' "$*" >&2; exit 1; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f s", b - a }'; }

T_START="$(now)"

# --- 1. docker ---------------------------------------------------------------

# The compose command: docker-compose, or the `docker compose` plugin.
compose_cmd() {
  if command -v docker-compose >/dev/null 2>&1; then
    COMPOSE=(docker-compose)
  elif docker compose version >/dev/null 2>&1; then
    COMPOSE=(docker compose)
  else
    return 1
  fi
}

# Debian packages for whatever is missing: the CLI, the daemon, compose.
missing=()
command -v docker >/dev/null 2>&1 || missing+=(docker.io)
if ! command -v dockerd >/dev/null 2>&1 && ! docker info >/dev/null 2>&1; then
  missing+=(docker.io)   # a CLI without a daemon to talk to
fi
compose_cmd || missing+=(docker-compose)
if ((${#missing[@]})); then
  say "installing ${missing[*]} (apt-get)"
  command -v apt-get >/dev/null 2>&1 || die "no apt-get here; install ${missing[*]} (or their equivalents) first"
  [ "$(id -u)" = 0 ] || die "installing packages needs root; install ${missing[*]} first"
  apt-get update -q
  # Duplicates in the list are harmless to apt-get.
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}"
  compose_cmd || die "docker-compose is still missing after installing it"
fi

# A daemon: start dockerd in the background when none answers.
if ! docker info >/dev/null 2>&1; then
  DOCKERD_LOG="/tmp/baton-demo-dockerd.log"
  say "starting dockerd (log: $DOCKERD_LOG)"
  # setsid: its own session, so a Ctrl-C here does not stop the daemon.
  setsid dockerd >"$DOCKERD_LOG" 2>&1 < /dev/null &
  DOCKERD_PID=$!
  for _ in $(seq 60); do
    docker info >/dev/null 2>&1 && break
    kill -0 "$DOCKERD_PID" 2>/dev/null || {
      tail -n 20 "$DOCKERD_LOG" >&2
      die "dockerd exited (see $DOCKERD_LOG)"
    }
    sleep 1
  done
  docker info >/dev/null 2>&1 || {
    tail -n 20 "$DOCKERD_LOG" >&2
    die "dockerd did not answer within 60 s (see $DOCKERD_LOG)"
  }
  say "dockerd is up (pid $DOCKERD_PID; it keeps running after this script)"
fi

# --- 2. the binary -----------------------------------------------------------

if [ -n "${BATON_BIN:-}" ]; then
  BIN="$BATON_BIN"
else
  command -v cargo >/dev/null 2>&1 || die "cargo not found (install Rust, or set BATON_BIN)"
  say "building baton (cargo build --release -p baton)"
  (cd "$REPO" && cargo build --release -p baton)
  TARGET="${CARGO_TARGET_DIR:-$REPO/target}"
  case "$TARGET" in /*) ;; *) TARGET="$REPO/$TARGET" ;; esac   # relative to the repository
  BIN="$TARGET/release/baton"
fi
[ -x "$BIN" ] || die "no baton binary at $BIN"

# --- 3. the image ------------------------------------------------------------

T_IMAGE="$(now)"
STAGE="$(mktemp -d /tmp/baton-image.XXXXXX)"
ROOTFS="$STAGE/rootfs"

# Stops the containers (SIGTERM, SIGKILL after 5 s), keeps each one's output
# (stdout and stderr) in $OUT/<service>.log, and removes the containers and
# their network. Stopping first means the logs hold each part's last lines.
STARTED=0
declare -A ID   # service -> container id, once they are up
teardown() {
  [ "$STARTED" = 1 ] || return 0
  STARTED=0
  say "stopping and removing the containers"
  compose stop -t 5 >/dev/null 2>&1 || true
  for s in "${SERVICES[@]}"; do
    id="${ID[$s]:-$(compose ps -q "$s" 2>/dev/null || true)}"
    if [ -n "$id" ]; then docker logs "$id" >"$OUT/$s.log" 2>&1 || true; fi
  done
  compose down --remove-orphans -t 5 >/dev/null 2>&1 || true
}
# Everything from here on is undone on exit (normal, error or Ctrl-C).
cleanup() {
  local rc=$?
  set +e
  teardown
  rm -rf "$STAGE"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

say "staging the image from $BIN"
mkdir -p "$ROOTFS/usr/local/bin" "$ROOTFS/tmp"
chmod 1777 "$ROOTFS/tmp"
# Without debug info the binary is a fraction of its size.
if command -v strip >/dev/null 2>&1; then
  strip -o "$ROOTFS/usr/local/bin/baton" "$BIN"
elif command -v objcopy >/dev/null 2>&1; then
  objcopy --strip-debug "$BIN" "$ROOTFS/usr/local/bin/baton"
else
  cp "$BIN" "$ROOTFS/usr/local/bin/baton"
fi
# The shared libraries and the loader, at the paths ldd resolved them to
# ("libc.so.6 => /lib/.../libc.so.6 (0x...)" and "/lib64/ld-linux-... (0x...)").
if ldd "$BIN" | grep -q 'not found'; then
  ldd "$BIN" >&2
  die "$BIN needs libraries this machine does not have"
fi
libs="$(ldd "$BIN" 2>/dev/null | awk '$2 == "=>" && $3 ~ /^\// { print $3 } $1 ~ /^\// { print $1 }' || true)"
for lib in $libs; do
  cp -L --parents "$lib" "$ROOTFS/"   # -L: the file, not its symlink
done
cp "$HERE/Dockerfile" "$STAGE/Dockerfile"
say "building $BATON_IMAGE ($(du -sh "$ROOTFS" | cut -f1); libraries: $(paste -sd ' ' - <<<"$libs"))"
docker build -q -t "$BATON_IMAGE" "$STAGE" >/dev/null
# The previous build, now untagged (only images of this Dockerfile's label).
docker image prune -f --filter label=org.baton.demo=1 >/dev/null
IMAGE_TIME="$(since "$T_IMAGE")"
say "image $BATON_IMAGE built in $IMAGE_TIME"

# --- 4. the run --------------------------------------------------------------

OUT="${OUT:-$HERE/out}"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
# No stale outputs: what is checked below must come from this run.
rm -f "$OUT/$SCENARIO.rrd" "$OUT/report.json" "$OUT"/*.log

FILES=(-f "$HERE/docker-compose.yml")
if [ "${SECURE:-0}" = 1 ]; then
  # A fresh CA and key pairs for this run; each service sees only its own.
  CERTS="$OUT/certs"
  rm -rf "$CERTS"
  "$BIN" certs "$CERTS/all" --agents 1..=8 >/dev/null
  part_files() {   # service, then the identities it holds
    local dir="$CERTS/$1"; shift
    mkdir -p "$dir"
    cp "$CERTS/all/ca.pem" "$CERTS/all/access.json5" "$dir/"
    for who in "$@"; do cp -p "$CERTS/all/$who.pem" "$CERTS/all/$who.key" "$dir/"; done
  }
  part_files router router
  part_files world world
  part_files viz viz
  part_files agents-a agent-1 agent-2 agent-3 agent-4
  part_files agents-b agent-5 agent-6 agent-7 agent-8
  export BATON_CERTS="$CERTS"
  FILES+=(-f "$HERE/docker-compose.secure.yml")
  say "secure variant: certificates in $CERTS (one folder per service)"
fi
IFS=: read -r -a extra <<<"${COMPOSE_OVERRIDE:-}"
for f in "${extra[@]}"; do [ -n "$f" ] && FILES+=(-f "$f"); done
export BATON_IMAGE BATON_OUT="$OUT" RUST_LOG="${RUST_LOG:-info}"
compose() { "${COMPOSE[@]}" -p "$PROJECT" "${FILES[@]}" "$@"; }

T_RUN="$(now)"
compose down --remove-orphans -t 5 >/dev/null 2>&1 || true   # leftovers of an interrupted run
STARTED=1
say "starting ${SERVICES[*]} (project $PROJECT)"
compose up -d
for s in "${SERVICES[@]}"; do ID[$s]="$(compose ps -q "$s")"; done
WORLD="${ID[world]}"
VIZ="${ID[viz]}"
[ -n "$WORLD" ] || die "no world container"

# Follow the world's stdout (phases, ticks, the summary) while it runs.
docker logs -f "$WORLD" 2>/dev/null | sed -u 's/^/world | /' &
FOLLOW=$!
# (--foreground keeps `timeout` in this shell's process group, so a Ctrl-C
# reaches `docker wait` at once and the trap above cleans up.)
if WORLD_RC="$(timeout --foreground "$RUN_TIMEOUT" docker wait "$WORLD")"; then
  wait "$FOLLOW" 2>/dev/null || true   # the last lines of the world's output
  # The viz stops by itself once the world has gone, after flushing the
  # recording.
  if [ -n "$VIZ" ] && ! timeout --foreground 30 docker wait "$VIZ" >/dev/null; then
    say "the viz did not exit within 30 s of the world"
  fi
else
  WORLD_RC="still running after $RUN_TIMEOUT s (RUN_TIMEOUT)"
  say "the world did not exit within $RUN_TIMEOUT s; stopping everything"
fi
RUN_TIME="$(since "$T_RUN")"

# How every part ended, for the record (the router runs until stopped).
for s in "${SERVICES[@]}"; do
  state="$(docker inspect -f '{{.State.Status}} {{.State.ExitCode}}' "${ID[$s]}" 2>/dev/null || echo '? ?')"
  case "$state" in exited*) state="exit ${state#exited }" ;; *) state="${state% *}" ;; esac
  printf '  %-9s %s\n' "$s" "$state"
done
teardown

# --- the verdict -------------------------------------------------------------

RRD="$OUT/$SCENARIO.rrd"
REPORT="$OUT/report.json"
ok=1
case "$WORLD_RC" in
  0) ;;
  [0-9]*) echo "FAIL: the world exited $WORLD_RC (see $OUT/world.log)"; ok=0 ;;
  *) echo "FAIL: the world was $WORLD_RC"; ok=0 ;;
esac
[ -s "$RRD" ] || { echo "FAIL: no recording at $RRD"; ok=0; }
if [ ! -s "$REPORT" ]; then
  echo "FAIL: no report at $REPORT"; ok=0
elif command -v python3 >/dev/null 2>&1; then
  python3 -c 'import json, sys; sys.exit(json.load(open(sys.argv[1])).get("finished") is not True)' "$REPORT" \
    || { echo "FAIL: $REPORT does not say \"finished\": true"; ok=0; }
else
  grep -Eq '"finished"[[:space:]]*:[[:space:]]*true' "$REPORT" \
    || { echo "FAIL: $REPORT does not say \"finished\": true"; ok=0; }
fi

echo
echo "outputs in $OUT:"
echo "  recording  $RRD"
echo "  report     $REPORT"
echo "  logs       $OUT/<service>.log (${SERVICES[*]})"
echo "image build $IMAGE_TIME, run $RUN_TIME, total $(since "$T_START")"
if [ "$ok" = 1 ]; then
  echo "OK: the world finished $SCENARIO$([ "${SECURE:-0}" = 1 ] && echo ' (secure variant)')"
else
  echo "the demo FAILED (see the logs above)"
  exit 1
fi
