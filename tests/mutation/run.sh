#!/usr/bin/env bash
# Mutation testing of the code the safety claims rest on (docs/testing.md):
#
#   tests/mutation/run.sh            # every group (hours on 2 cores)
#   tests/mutation/run.sh agent      # one group: agent, books or trust
#   MUTANTS_ARGS=--iterate tests/mutation/run.sh trust
#                                    # again, only the mutants not caught
#                                    # last time (after adding tests)
#
# Each group runs cargo-mutants (`cargo install cargo-mutants`) in place
# over its files, with the tests of its own package that exercise them,
# and leaves cargo-mutants' lists (caught.txt, missed.txt, timeout.txt,
# unviable.txt) in tests/mutation/out/<group>/mutants.out/, each run's
# verdicts appended to tests/mutation/out/<group>/history.tsv. Then
# `python3 tests/mutation/report.py` writes docs/testing.md's table from
# those lists and tests/mutation/missed.toml, which says for every missed
# mutant why it is equivalent or which test now catches it.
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
if command -v mold >/dev/null; then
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
  # The group's mutants as the source stands: with --iterate, the report
  # takes an earlier run's verdict for those not tested again.
  cargo mutants --list -p "$package" "${files[@]}" > "$OUT/$name/list.txt"
  # A run that was killed can leave the package's incremental release
  # build broken (undefined symbols at link time), which would make every
  # mutant after it "unviable": start the package from clean (a minute).
  cargo clean --release -p "$package" --quiet
  echo "== $name: $package, $(( ${#files[@]} / 2 )) file globs"
  # Exit code 2 means "some mutants were missed", 3 "some timed out": the
  # lists say which. Anything else is a failure of the run itself.
  # shellcheck disable=SC2086 # MUTANTS_ARGS is a list of flags.
  cargo mutants --in-place --no-shuffle --profile release -p "$package" \
    "${files[@]}" --output "$OUT/$name" --timeout-multiplier 3 ${MUTANTS_ARGS:-} \
    -- "${tests[@]}" || {
      rc=$?
      [ "$rc" = 2 ] || [ "$rc" = 3 ] || { record "$name"; exit "$rc"; }
    }
  record "$name"
}

# Appends the run's verdicts to the group's history.tsv (verdict, tab,
# mutant), newest last: --iterate moves the run before aside and lists
# the mutants it skips only as "previously caught" (caught or unviable),
# so the history is what keeps each mutant's own verdict across runs.
record() {
  local dir="$OUT/$1/mutants.out" kind
  for kind in caught missed timeout unviable; do
    [ -f "$dir/$kind.txt" ] && sed "s/^/$kind\t/" "$dir/$kind.txt" >> "$OUT/$1/history.tsv"
  done
  return 0
}

want="${1:-all}"
# The per-robot filter, its rows, the consensus sequencer, the unicycle
# map and both QP solvers: the agent crate's unit tests and its
# integration tests but the Zenoh host's (`node`, exercised by the CLI).
if [ "$want" = all ] || [ "$want" = agent ]; then
  group agent baton-agent \
    'agent/src/constraints.rs' 'agent/src/safety.rs' 'agent/src/consensus.rs' \
    'agent/src/class_k.rs' 'agent/src/unicycle.rs' 'agent/src/qp/*.rs' \
    -- --lib --test it -- --skip node::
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
