#!/usr/bin/env python3
"""Count what a viewer screenshot shows (Pillow, shipped with rerun-sdk).

    python3 viz/scripts/shot_check.py shot.png

Prints one JSON object: the image size, its most common colour (the
background) and, for the whole image and for each of the blueprint's
three columns (world | plots | graph and events, shares 3:2:2), how many
pixels differ from that background by more than 48 (sum over R, G, B),
and how many distinct colours there are in the world column.
"""
import json
import sys

from PIL import Image


def main() -> int:
    img = Image.open(sys.argv[1]).convert("RGB")
    w, h = img.size
    px = img.load()
    counts = img.getcolors(maxcolors=w * h)
    background = max(counts)[1]
    edges = [0, w * 3 // 7, w * 5 // 7, w]
    columns = [0, 0, 0]
    world_colors = set()
    total = 0
    for x in range(w):
        col = next(i for i in range(3) if edges[i] <= x < edges[i + 1])
        for y in range(h):
            p = px[x, y]
            if sum(abs(a - b) for a, b in zip(p, background)) > 48:
                total += 1
                columns[col] += 1
                if col == 0:
                    world_colors.add(p)
    json.dump(
        {
            "width": w,
            "height": h,
            "background": background,
            "non_background": total,
            "columns": columns,
            "world_colors": len(world_colors),
        },
        sys.stdout,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
