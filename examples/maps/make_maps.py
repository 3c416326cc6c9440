#!/usr/bin/env python3
"""Writes the example maps beside this script (stdlib only; the files are committed, this is how
they were made):

  office.pgm + office.yaml   a ROS map_server map: a 12 x 8 m office at 5 cm per pixel, origin
                             (-6, -4): four rooms above a corridor, three below, doors 0.9 m wide,
                             desks, and a patch the robot's scan never reached (grey: unknown)
  rooms-32.map + rooms-32.scen
                             a MovingAI map of 4 x 4 rooms of 7 x 7 cells with doors one cell
                             wide, and 24 agents between random free cells (seed 7); the optimal
                             lengths are the benchmark's (octile moves, no corner cutting)
"""
import heapq
import math
import os
import random

here = os.path.dirname(os.path.abspath(__file__))


def office():
    w, h = 240, 160
    img = [[254] * w for _ in range(h)]

    def block(x0, y0, x1, y1, v=0):
        for y in range(max(0, y0), min(h, y1)):
            for x in range(max(0, x0), min(w, x1)):
                img[y][x] = v

    block(0, 0, w, 3); block(0, h - 3, w, h); block(0, 0, 3, h); block(w - 3, 0, w, h)
    block(3, 65, w - 3, 68)    # corridor's upper wall (image rows grow downwards)
    block(3, 92, w - 3, 95)    # its lower wall
    for x in (60, 120, 180):   # walls between the upper rooms
        block(x, 3, x + 3, 65)
    for x in (80, 160):        # between the lower rooms
        block(x, 95, x + 3, h - 3)
    for x0 in (3, 63, 123, 183):   # doors 18 px (0.9 m) into the corridor
        block(x0 + 22, 65, x0 + 40, 68, 254)
    for x0 in (3, 83, 163):
        block(x0 + 30, 92, x0 + 48, 95, 254)
    for x0 in (3, 63, 123, 183):   # a desk in each upper room
        block(x0 + 14, 20, x0 + 44, 32)
    for x0 in (3, 83, 163):
        block(x0 + 20, 118, x0 + 56, 128)
    block(200, 130, 225, 150, 205)  # never scanned: unknown
    with open(os.path.join(here, "office.pgm"), "wb") as f:
        f.write(b"P5\n# cpsm example: an office\n%d %d\n255\n" % (w, h))
        f.write(bytes(v for row in img for v in row))
    with open(os.path.join(here, "office.yaml"), "w") as f:
        f.write("image: office.pgm\nresolution: 0.05\norigin: [-6.0, -4.0, 0.0]\nnegate: 0\n"
                "occupied_thresh: 0.65\nfree_thresh: 0.196\n")


def rooms():
    n, size = 4, 7
    side = n * (size + 1) + 1   # 33: walls around and between the rooms
    grid = [["@"] * side for _ in range(side)]
    rng = random.Random(7)
    for ry in range(n):
        for rx in range(n):
            for y in range(size):
                for x in range(size):
                    grid[1 + ry * (size + 1) + y][1 + rx * (size + 1) + x] = "."
            if rx + 1 < n:   # a door to the right
                grid[1 + ry * (size + 1) + rng.randrange(size)][(rx + 1) * (size + 1)] = "."
            if ry + 1 < n:   # and one below
                grid[(ry + 1) * (size + 1)][1 + rx * (size + 1) + rng.randrange(size)] = "."
    rows = ["".join(r) for r in grid]
    with open(os.path.join(here, "rooms-32.map"), "w") as f:
        f.write(f"type octile\nheight {side}\nwidth {side}\nmap\n" + "\n".join(rows) + "\n")
    free = [(x, y) for y in range(side) for x in range(side) if rows[y][x] == "."]

    def octile(a, b):
        dist = {a: 0.0}
        heap = [(0.0, a)]
        while heap:
            d, (x, y) = heapq.heappop(heap)
            if (x, y) == b:
                return d
            if d > dist[(x, y)]:
                continue
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    nx, ny = x + dx, y + dy
                    if (dx or dy) and rows[ny][nx] == ".":
                        if dx and dy and (rows[y][nx] != "." or rows[ny][x] != "."):
                            continue
                        nd = d + (math.sqrt(2) if dx and dy else 1.0)
                        if nd < dist.get((nx, ny), 1e18):
                            dist[(nx, ny)] = nd
                            heapq.heappush(heap, (nd, (nx, ny)))
        return -1

    cells = rng.sample(free, 48)
    with open(os.path.join(here, "rooms-32.scen"), "w") as f:
        f.write("version 1\n")
        for k in range(24):
            s, g = cells[2 * k], cells[2 * k + 1]
            f.write(f"0\trooms-32.map\t{side}\t{side}\t{s[0]}\t{s[1]}\t{g[0]}\t{g[1]}\t{octile(s, g):.8f}\n")


office()
rooms()
