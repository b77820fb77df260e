#!/usr/bin/env python3
"""Grain by grain difference of two talus checkpoints of the same scene.

    bench/agreement/compare_states.py A/checkpoint.bin B/checkpoint.bin [--length L]

Two backends (or two builds) that run the same scene for the same steps
start from bitwise the same packing; their trajectories then part at
round-off and the difference grows with time in a collapse. This prints, for
position, velocity and angular velocity, the largest and the root mean square
difference over the grains, and the largest relative to the largest value of
the run A (and, with --length L, the position difference in units of L, e.g.
the cell size). Exit status 2 if the checkpoints are not comparable (other
scene size or step). With --bitwise it compares every engine block (the
whole carried state) bit for bit instead: two builds that must step alike.

The format is io/checkpoint.cpp's (magic TALUSCKP, version 2, named blocks,
FNV-1a checksum); the checksum is checked.
"""
import argparse
import array
import math
import struct
import sys

MAGIC = b"TALUSCKP"
DOUBLES, INTEGERS, TEXT = 1, 2, 3


def fnv1a(data):
    # io/checkpoint.cpp's offset basis is 1469598103934665603, not FNV's
    # standard 14695981039346656037: the same here, so that the sums agree.
    h = 1469598103934665603
    for b in data:
        h ^= b
        h = (h * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def read_checkpoint(path, check=True):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != MAGIC:
        sys.exit(f"compare_states.py: {path} is not a talus checkpoint")
    (stored,) = struct.unpack_from("<Q", data, len(data) - 8)
    if check and stored != fnv1a(data[:-8]):
        sys.exit(f"compare_states.py: {path} is damaged (checksum mismatch)")
    version, count = struct.unpack_from("<II", data, 8)
    if version != 2:
        sys.exit(f"compare_states.py: {path} is checkpoint version {version}; this script reads 2")
    at = 16
    blocks = {}
    for _ in range(count):
        (name_size,) = struct.unpack_from("<I", data, at)
        at += 4
        name = data[at:at + name_size].decode()
        at += name_size
        kind, elements = struct.unpack_from("<BQ", data, at)
        at += 9
        size = {DOUBLES: 8, INTEGERS: 8, TEXT: 1}[kind] * elements
        raw = data[at:at + size]
        at += size
        if kind == DOUBLES:
            blocks[name] = array.array("d", raw)
        elif kind == INTEGERS:
            blocks[name] = array.array("q", raw)
        else:
            blocks[name] = raw.decode(errors="replace")
    return blocks


def vector_difference(a, b):
    """Largest and rms |a_i - b_i| over 3-vectors, and the largest |a_i|."""
    worst = total = largest = 0.0
    n = len(a) // 3
    for i in range(n):
        d = math.sqrt(sum((a[3 * i + k] - b[3 * i + k]) ** 2 for k in range(3)))
        worst = max(worst, d)
        total += d * d
        largest = max(largest, math.sqrt(sum(a[3 * i + k] ** 2 for k in range(3))))
    return worst, math.sqrt(total / max(n, 1)), largest


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--length", type=float, help="a length to express position differences in (m), e.g. the cell size")
    p.add_argument("--no-checksum", action="store_true", help="skip the checksum test (faster on large files)")
    p.add_argument("--bitwise", action="store_true",
                   help="compare every engine block (grain state, contact history, dissipation) bit for bit "
                        "instead; exit 1 if any differs")
    args = p.parse_args()
    A = read_checkpoint(args.a, not args.no_checksum)
    B = read_checkpoint(args.b, not args.no_checksum)
    if args.bitwise:
        names = sorted(n for n in set(A) | set(B) if n.startswith("engine.") or n in ("step", "dt"))
        differ = [n for n in names if A.get(n) != B.get(n)]
        print(f"{len(names)} engine blocks, {len(differ)} differ" + (": " + ", ".join(differ) if differ else ""))
        return 1 if differ else 0
    step_a, step_b = A.get("step"), B.get("step")
    if step_a is not None and step_b is not None and list(step_a) != list(step_b):
        print(f"steps differ: {list(step_a)} and {list(step_b)}")
        return 2
    print(f"step {list(step_a)[0] if step_a else '?'}, backends: "
          f"{A.get('backend', '?')} / {B.get('backend', '?')}")
    status = 0
    for field in ("position", "velocity", "angular_velocity_body"):
        name = f"engine.grain.{field}"
        if name not in A or name not in B:
            continue
        if len(A[name]) != len(B[name]):
            print(f"{field}: {len(A[name]) // 3} and {len(B[name]) // 3} grains: not the same scene")
            return 2
        worst, rms, largest = vector_difference(A[name], B[name])
        line = f"{field:22s} grains {len(A[name]) // 3:6d}  max |diff| {worst:.3e}  rms {rms:.3e}"
        line += f"  max |diff| / max |A| {worst / largest if largest else 0:.3e}"
        if field == "position" and args.length:
            line += f"  max |diff| / L {worst / args.length:.3e}"
        print(line)
    return status


if __name__ == "__main__":
    sys.exit(main())
