#!/usr/bin/env python3
"""Writes the mutation-testing results into docs/testing.md.

    python3 tests/mutation/report.py

Reads cargo-mutants' lists in tests/mutation/out/<group>/mutants.out/
(written by tests/mutation/run.sh) and tests/mutation/missed.toml (why
each missed mutant is equivalent, or which test catches it now), and
replaces everything below the results marker of docs/testing.md with a
table per group and file and the list of missed mutants with their
reasons. Exits 1, naming them, when a missed mutant has no reason.
"""

import collections
import datetime
import pathlib
import platform
import re
import subprocess
import sys
import tomllib

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = ROOT / "tests/mutation/out"
DOC = ROOT / "docs/testing.md"
REASONS = ROOT / "tests/mutation/missed.toml"
MARKER = "<!-- results: written by tests/mutation/report.py; edit above this line -->"
GROUPS = ["agent", "books", "trust"]
KINDS = ["caught", "missed", "timeout", "unviable"]
NAME = re.compile(r"^(?P<file>[^:]+):(?P<line>\d+):(?P<col>\d+): (?P<what>.*)$")


def read(group, kind, run="mutants.out"):
    path = OUT / group / run / f"{kind}.txt"
    if not path.exists():
        return None
    return [l for l in path.read_text().splitlines() if l.strip()]


def verdicts(group):
    """Each mutant of the group's current list and its verdict: from the
    last run, or, for one it did not test again (`--iterate` skips those
    caught or unviable before and lists them in previously_caught.txt),
    from the run before (`mutants.out.old`), else caught; and how many
    listed mutants no run tested yet (a run stopped part way, to be
    resumed with --iterate). `None` when the group never ran."""
    if read(group, "caught") is None:
        return None
    listed = read(group, "list", run=".") or []
    last = {n: k for k in KINDS for n in read(group, k) or []}
    older = {n: k for k in KINDS for n in read(group, k, run="mutants.out.old") or []}
    earlier = set(read(group, "previously_caught") or [])
    out, untested = {}, 0
    for name in listed or [*last, *(earlier - last.keys())]:
        kind = last.get(name) or (name in earlier and older.get(name, "caught")) or None
        if kind is None:
            untested += 1
        else:
            out[name] = kind
    return out, untested


def key(name):
    """A mutant's key in missed.toml: its file and what it does, without
    the line and column (they move as the code around them changes)."""
    m = NAME.match(name)
    return f"{m['file']}: {m['what']}" if m else name


def main():
    reasons = tomllib.loads(REASONS.read_text()) if REASONS.exists() else {}
    reasons = reasons.get("missed", {})
    rows, missed, unexplained, ran = [], [], [], []
    partial = {}  # group: what part of it ran
    for group in GROUPS:
        found = verdicts(group)
        if found is None:
            continue
        found, untested = found
        if untested:
            partial[group] = (f"{group} ({len(found)} of {len(found) + untested} mutants "
                              f"tested; `MUTANTS_ARGS=--iterate tests/mutation/run.sh {group}` "
                              "goes on)")
            continue
        ran.append(group)
        per_file = collections.defaultdict(collections.Counter)
        for name, kind in found.items():
            m = NAME.match(name)
            per_file[m["file"] if m else "?"][kind] += 1
        for file, c in sorted(per_file.items()):
            total = sum(c.values())
            rows.append(f"| {group} | `{file}` | {total} | {c['caught']} | "
                        f"{c['missed']} | {c['timeout']} | {c['unviable']} |")
        for name in [n for n, k in found.items() if k in ("missed", "timeout")]:
            k = key(name)
            why = reasons.get(k)
            missed.append((name, why))
            if why is None:
                unexplained.append(k)
    unmeasured = [g for g in GROUPS if g not in ran and g not in partial]
    version = subprocess.run(["cargo", "mutants", "--version"], capture_output=True,
                             text=True).stdout.strip() or "cargo-mutants"
    lines = [
        MARKER,
        "",
        f"Measured {datetime.date.today().isoformat()} on {platform.machine()} "
        f"({platform.system()}), {version}, groups: {', '.join(ran)}; "
        "reproduce with `tests/mutation/run.sh` then "
        "`python3 tests/mutation/report.py`.",
        "",
        "| group | file | mutants | caught | missed | timeout | unviable |",
        "|---|---|---|---|---|---|---|",
        *rows,
        "",
        *([f"Not measured yet: {', '.join(unmeasured)} (each group is hours on two "
           "cores; run it with `tests/mutation/run.sh <group>`).", ""] if unmeasured else []),
        *([f"Partly measured, not in the table: {'; '.join(partial.values())}.", ""]
          if partial else []),
        "A timeout counts as caught when the mutant made the tests run forever "
        "(a loop that no longer ends); it is listed below with the missed ones "
        "so that each has its reason.",
        "",
        "### Missed mutants and why",
        "",
    ]
    if not missed:
        lines.append("None.")
    for name, why in missed:
        lines.append(f"- `{name}`: {why or '**no reason given**'}")
    head = DOC.read_text().split(MARKER)[0].rstrip() if DOC.exists() else "# Testing"
    DOC.write_text(head + "\n\n" + "\n".join(lines) + "\n")
    print(f"wrote {DOC.relative_to(ROOT)}: {len(rows)} files, {len(missed)} missed or timed out")
    if unexplained:
        print("missed mutants without a reason in tests/mutation/missed.toml:", file=sys.stderr)
        for k in sorted(set(unexplained)):
            print(f'  "{k}" = ""', file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
