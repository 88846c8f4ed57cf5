#!/usr/bin/env bash
# Mutation testing of the code the safety claims rest on (docs/testing.md):
#
#   tests/mutation/run.sh            # every group (hours on 2 cores)
#   tests/mutation/run.sh agent      # one group: agent, books or trust
#
# Each group runs cargo-mutants (`cargo install cargo-mutants`) in place
# over its files, with the tests of its own package that exercise them.
# Every verdict is appended to tests/mutation/out/<group>/history.tsv
# (verdict, tab, mutant), committed with the group's list of mutants
# (list.txt): a group is measured over as many runs, sessions or machines
# as it takes. A run goes on where the history stops: it skips each
# listed mutant already caught or unviable and tests the rest, the
# missed ones again (after a test was added for them). `FRESH=1` tests
# every mutant again. cargo-mutants' own lists of the last run stay in
# tests/mutation/out/<group>/mutants.out/ (not committed).
# Then `python3 tests/mutation/report.py` writes docs/testing.md's table
# from the lists, the history and tests/mutation/missed.toml, which says
# for every missed mutant why it is equivalent or which test now catches it.
#
# In place: the mutants are applied to this checkout's files one at a
# time and restored after each (and on Ctrl-C); do not edit the checkout
# while it runs. Its builds go to MUTANTS_TARGET (default
# ~/.cache/baton-mutants-target), not the usual target folder, so a
# mutated build is never taken for a real one. The mold linker is used
# when installed (Debian's `mold`): linking the test binaries dominates
# each mutant's build.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT="tests/mutation/out"
export CARGO_TARGET_DIR="${MUTANTS_TARGET:-$HOME/.cache/baton-mutants-target}"
# (Not when the system's `ld` is mold already: the flag would change
# every crate's fingerprint for nothing.)
if command -v mold >/dev/null && ! ld --version 2>/dev/null | grep -q mold; then
  export RUSTFLAGS="${RUSTFLAGS:-} -C link-arg=-fuse-ld=mold"
fi
command -v cargo-mutants >/dev/null || {
  echo "cargo-mutants is not installed: cargo install cargo-mutants" >&2
  exit 2
}

group() {
  local name="$1"; shift
  local package="$1"; shift
  local files=() tests=()
  while [ "$#" -gt 0 ] && [ "$1" != "--" ]; do files+=(-f "$1"); shift; done
  shift
  tests=("$@")
  mkdir -p "$OUT/$name"
  # The group's mutants as the source stands (a mutant's name holds its
  # line: one moved by an edit above it is a new mutant, tested again).
  cargo mutants --list -p "$package" "${files[@]}" > "$OUT/$name/list.txt"
  local skip=()
  [ -n "${FRESH:-}" ] || mapfile -t skip < <(settled "$OUT/$name")
  echo "== $name: ${#skip[@]} mutants settled by earlier runs, skipped"
  local excludes=()
  for re in "${skip[@]}"; do excludes+=(--exclude-re "$re"); done
  [ "${#skip[@]}" -lt "$(wc -l < "$OUT/$name/list.txt")" ] || { echo "== $name: nothing left to test"; return 0; }
  # A run that was killed can leave the package's incremental release
  # build broken (undefined symbols at link time), which would make every
  # mutant after it "unviable": start the package from clean (a minute).
  cargo clean --release -p "$package" --quiet
  # Stopped with Ctrl-C, the run keeps what it measured so far.
  trap 'record "$name"; exit 130' INT
  echo "== $name: $package, $(( ${#files[@]} / 2 )) file globs"
  # Exit code 2 means "some mutants were missed", 3 "some timed out": the
  # lists say which. Anything else is a failure of the run itself.
  # shellcheck disable=SC2086 # MUTANTS_ARGS is a list of flags.
  cargo mutants --in-place --no-shuffle --profile release -p "$package" \
    "${files[@]}" "${excludes[@]}" --output "$OUT/$name" --timeout-multiplier 3 ${MUTANTS_ARGS:-} \
    -- "${tests[@]}" || {
      rc=$?
      [ "$rc" = 2 ] || [ "$rc" = 3 ] || { record "$name"; exit "$rc"; }
    }
  trap - INT
  record "$name"
}

# Appends the run's verdicts to the group's history.tsv (verdict, tab,
# mutant), newest last.
record() {
  local dir="$OUT/$1/mutants.out" kind
  for kind in caught missed timeout unviable; do
    [ -f "$dir/$kind.txt" ] && sed "s/^/$kind\t/" "$dir/$kind.txt" >> "$OUT/$1/history.tsv"
  done
  return 0
}

# One anchored regex (the regex crate's syntax) per listed mutant whose
# newest verdict in the history is caught or unviable.
settled() {
  python3 - "$1" <<'PY'
import pathlib, sys
out = pathlib.Path(sys.argv[1])
history = out / "history.tsv"
newest = {}
if history.exists():
    for line in history.read_text().splitlines():
        kind, _, name = line.partition("\t")
        newest[name] = kind
meta = set("\\.+*?()|[]{}^$#&-~")
for name in (out / "list.txt").read_text().splitlines():
    if newest.get(name) in ("caught", "unviable"):
        print("^" + "".join("\\" + c if c in meta else c for c in name) + "$")
PY
}

want="${1:-all}"
# The per-robot filter, its rows, the consensus sequencer, the unicycle
# map and both QP solvers: the agent crate's unit tests and its
# integration tests, built without the Zenoh host (feature `node`, which
# none of these files use and the CLI's tests exercise), so each mutant
# links no Zenoh.
if [ "$want" = all ] || [ "$want" = agent ]; then
  MUTANTS_ARGS="${MUTANTS_ARGS:-} --no-default-features" group agent baton-agent \
    'agent/src/constraints.rs' 'agent/src/safety.rs' 'agent/src/consensus.rs' \
    'agent/src/class_k.rs' 'agent/src/unicycle.rs' 'agent/src/qp/*.rs' \
    -- --lib --test it
fi
# The run's books (collisions, connectivity, keeps, transitions, the
# mission's outcome, provenance): the engine's unit tests and the
# in-process runs (`local`, golden reports, keeps, losses, occlusion),
# not the Zenoh runs (`swarm_run`, `secure`, `scale`), which keep the
# same books through the same code.
if [ "$want" = all ] || [ "$want" = books ]; then
  group books baton-engine 'deploy/engine/src/books/*.rs' \
    -- --lib --test it -- --skip swarm_run --skip secure --skip scale
fi
# Open mode's trust: its unit tests and the gate on a real session.
if [ "$want" = all ] || [ "$want" = trust ]; then
  group trust baton-net 'net/src/trust/*.rs' -- --lib --test gate --test loopback
fi
