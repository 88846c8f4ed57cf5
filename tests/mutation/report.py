#!/usr/bin/env python3
"""Writes the mutation-testing results into docs/testing.md.

    python3 tests/mutation/report.py

Reads each group's mutants (tests/mutation/out/<group>/list.txt) and
their verdicts (history.tsv), both written by tests/mutation/run.sh,
and tests/mutation/missed.toml (why each missed mutant is equivalent,
or which test catches it now), and replaces everything below the results marker of docs/testing.md with a
table per group and file and the list of missed mutants with their
reasons. Exits 1, naming them, when a missed mutant has no reason.
"""

import collections
import datetime
import json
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
    """Each mutant of the group's current list (list.txt) and its newest
    verdict in the group's history.tsv (run.sh appends every run's, so a
    mutant a later run skipped keeps its own); and how many listed
    mutants no run tested yet (a run stopped part way: run.sh goes on).
    `None` when the group never ran."""
    history = OUT / group / "history.tsv"
    if not history.exists():
        return None
    newest = {}
    for line in history.read_text().splitlines():
        kind, _, name = line.partition("\t")
        if kind in KINDS and name:
            newest[name] = kind
    listed = read(group, "list", run=".") or list(newest)
    found = {n: newest[n] for n in listed if n in newest}
    return found, len(listed) - len(found)


def broken_builds(group):
    """Mutants the last run called unviable because the link failed, not
    the compiler: rustc's incremental release build can be left broken
    (undefined symbols) by a run that was killed, and every mutant after
    would count as unviable. Such a verdict says nothing of the tests."""
    path = OUT / group / "mutants.out" / "outcomes.json"
    if not path.exists():
        return []
    suspect = []
    for o in json.loads(path.read_text()).get("outcomes", []):
        if o.get("summary") != "Unviable" or not o.get("log_path"):
            continue
        log = OUT / group / "mutants.out" / o["log_path"]
        if log.exists() and "undefined symbol" in log.read_text(errors="replace"):
            suspect.append(o["scenario"]["Mutant"]["name"])
    return suspect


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
        if broken := broken_builds(group):
            raise SystemExit(
                f"{group}: {len(broken)} mutants unviable by a link error (a broken incremental "
                f"build, e.g. {broken[0]}): `cargo clean --release` in the mutants target folder "
                f"and run the group again")
        if untested:
            partial[group] = (f"{group} ({len(found)} of {len(found) + untested} mutants "
                              f"tested; `tests/mutation/run.sh {group}` "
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
