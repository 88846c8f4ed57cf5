#!/usr/bin/env python3
"""Dump what a Baton recording holds, as JSON, with Rerun's own reader
(`rerun-sdk==0.36.3`, `rerun.experimental.RrdReader`): no Baton code, so a
test that checks this output checks the file, not the code that wrote it.

    python3 viz/scripts/rrd_dump.py FILE.rrd > dump.json

Output:
    {"entities": [every entity path, sorted],
     "static": [entity paths logged static],
     "ticks": {"<tick>": {"robots": [[x, y], ...], "labels": ["1", ...],
                          "available": [[[x, y], [x, y]], ...],
                          "missing": [...],
                          "voronoi": [ring, ...], "voronoi_labels": ["6", ...]}},
     "transitions": [[tick, text], ...],   # events/transitions, sorted
     "detections": [[tick, text], ...]}
Layers the script does not know are listed in "entities" only.
"""
import json
import sys

from rerun.experimental import RrdReader

PER_TICK = {
    "/swarm/robots": {"Points2D:positions": "robots", "Points2D:labels": "labels"},
    "/swarm/links/available": {"LineStrips2D:strips": "available"},
    "/swarm/links/required_missing": {"LineStrips2D:strips": "missing"},
    "/swarm/voronoi": {"LineStrips2D:strips": "voronoi", "LineStrips2D:labels": "voronoi_labels"},
}
TEXT = {"/events/transitions": "transitions", "/events/detections": "detections"}


def column(batch, name):
    if name not in batch.schema.names:
        return None
    return batch.column(name).to_pylist()


def main() -> int:
    path = sys.argv[1]
    entities, static = set(), set()
    ticks = {}
    texts = {v: [] for v in TEXT.values()}
    for chunk in RrdReader(path).stream():
        entity = chunk.entity_path
        if entity.startswith("/__"):
            continue
        entities.add(entity)
        if chunk.is_static:
            static.add(entity)
            continue
        batch = chunk.to_record_batch()
        tick = column(batch, "tick")
        if tick is None:
            # Events before the first world tick have sim_time only.
            tick = [None] * batch.num_rows
        if entity in PER_TICK and any(t is not None for t in tick):
            for comp, key in PER_TICK[entity].items():
                values = column(batch, comp)
                if values is None:
                    continue
                for t, v in zip(tick, values):
                    if t is not None and v is not None:
                        ticks.setdefault(str(t), {})[key] = v
        if entity in TEXT:
            for t, v in zip(tick, column(batch, "TextLog:text") or []):
                for line in v or []:
                    texts[TEXT[entity]].append([t, line])
    out = {
        "entities": sorted(entities),
        "static": sorted(static),
        "ticks": ticks,
    }
    for key, rows in texts.items():
        out[key] = sorted(rows, key=lambda r: (-1 if r[0] is None else r[0], r[1]))
    json.dump(out, sys.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
