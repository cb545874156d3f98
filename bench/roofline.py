#!/usr/bin/env python3
"""Bytes per particle-step of each phase of the engine, against the machine's bandwidth.

usage: bench/roofline.py ENGINE_OUTPUT STREAM_OUTPUT
  ENGINE_OUTPUT: `bench_engine --data STATE --steps N --threads 1 --phases` (RESULT + PHASES)
  STREAM_OUTPUT: `bench_stream` (RESULT kernel=... lines)

The byte counts are the compulsory traffic of the data layout in core/simulation_impl.hpp: each
array element a phase touches, moved once between memory and the core per step (reads +
writes; a write-allocate is not counted, as in STREAM). Caches can only do better than
this when the working set stays resident from one phase to the next, and the scattered
accesses (partner j's data, each pair's slot read by two gathers) can do worse, since they
move whole 64-byte lines for 24-56 useful bytes; the "lines" column counts those at one
line per scattered access instead. Keep the model in step with the engine's layout.
"""
import re
import sys


def fields(line):
    return dict(re.findall(r"(\w+)=([^ ]+)", line))


def main(engine_path, stream_path):
    result = phases = None
    for line in open(engine_path):
        if line.startswith("RESULT") and "threads=1" in line:
            result = fields(line)
        if line.startswith("PHASES") and "threads=1" in line:
            phases = fields(line)
    if result is None or phases is None:
        sys.exit("no threads=1 RESULT and PHASES lines in " + engine_path)
    stream = {}
    for line in open(stream_path):
        if line.startswith("RESULT"):
            f = fields(line)
            stream[(f["kernel"], int(f["threads"]), float(f["mib"]))] = float(f["gbps"])

    n = float(result["particles"])
    pairs = float(result["candidates"])
    touching = float(result["touching"])
    steps = float(result["steps"])
    builds = float(result["neighbor_builds"])
    inner_builds = float(result.get("inner_builds", "nan"))
    fused = result.get("pair_kernel", "fused") == "fused"

    # per step, bytes (reads + writes)
    model = {
        # the previous step's closing half kick, this step's first one, the drift, wrap and
        # rebuild check, in one pass: frozen 1, dtf 2x8, v/x/w read+write 3x48, image 8+8,
        # f/t read 2x24, position_at_build 24
        "integrate": n * (1 + 16 + 144 + 16 + 48 + 24),
        # per candidate of the inner list: fused, PairRecord 24 + touching 1; batched, the
        # distance test's 3i/3j offsets 8, (r_i + r_j)^2 8 and touching 1, and PairRecord
        # 24 per touching pair (the lanes' copy); x 24, v 24, w 24, radius 8 per particle;
        # per touching pair: history read + write 48, result slot written 56 (both paths
        # write an open pair's flag and spring only where it opens: rare, not counted)
        "pairs": (pairs * 25 if fused else pairs * 17 + touching * 24) + n * 80
        + touching * (48 + 56),
        # per touching pair side its touching entry 8; slot read 56 per touching pair (once
        # if the second side hits in cache); per particle: start, count 8, stale flag 1,
        # frozen 1, radius and mass 16, x 24 (the wall test), force/torque written 48. (A
        # particle's touching entries are refilled from all its candidates only when one of
        # its contacts opened or closed, about 1 % of the particles per step, and after each
        # rebuild of the inner list: not counted.)
        "gather": touching * (2 * 8 + 56) + n * (8 + 1 + 1 + 16 + 24 + 48),
    }
    # one line per scattered access instead: partner j's x/v/w (3 lines per candidate's j
    # for x, per touching pair for v and w), each side's slot read
    lines = {
        "integrate": model["integrate"],
        "pairs": model["pairs"] + pairs * 64 + touching * 2 * 64,
        "gather": model["gather"] + touching * 2 * 64,
    }
    # Phase times are wall clock; on a shared machine the process ran only for its CPU share
    # of them, so scale by that share (bench_engine's cpu=) to estimate time on the core.
    share = float(result["cpu"].rstrip("%")) / 100.0
    seconds = {k: float(phases[k]) * share for k in ("integrate", "neighbor", "pairs", "gather")}
    total_s = sum(seconds.values())
    dram = max((v for (k, t, m), v in stream.items() if t == 1 and m >= 64), default=float("nan"))
    cache = max((v for (k, t, m), v in stream.items() if t == 1 and m < 64), default=float("nan"))

    print(f"particles {n:.0f}, candidate pairs {pairs:.0f} ({pairs / n:.2f}/particle), touching "
          f"{touching:.0f} ({touching / n:.2f}/particle), {builds:.0f} builds of the Verlet list "
          f"and {inner_builds:.0f} of the inner list in {steps:.0f} steps")
    print(f"CPU share of the run {share:.0%}: phase times scaled by it; pair kernel "
          f"{'fused' if fused else 'batched'}")
    print(f"stream, 1 thread: {dram:.1f} GB/s (arrays >= 64 MiB), {cache:.1f} GB/s (small set)")
    print()
    print("| phase | share of time | bytes / particle-step (compulsory) | with a line per scattered "
          "access | achieved GB/s (compulsory) | of stream (large) |")
    print("|---|---|---|---|---|---|")
    for k in ("integrate", "pairs", "gather"):
        bps = model[k] / n
        gbs = model[k] * steps / seconds[k] / 1e9 if seconds[k] > 0 else float("nan")
        print(f"| {k} | {seconds[k] / total_s:.0%} | {bps:.0f} | {lines[k] / n:.0f} | {gbs:.1f} | "
              f"{gbs / dram:.0%} |")
    print(f"| neighbour lists | {seconds['neighbor'] / total_s:.0%} | (amortised) | | | |")
    all_b = sum(model.values())
    all_l = sum(lines.values())
    gbs = all_b * steps / total_s / 1e9
    print(f"| **step** | 100% | {all_b / n:.0f} | {all_l / n:.0f} | {gbs:.1f} | {gbs / dram:.0%} |")
    print()
    print(f"particle-steps per CPU-second measured: {n * steps / total_s:.3g}; at the large-array stream "
          f"bandwidth the compulsory bytes would allow {dram * 1e9 / (all_b / n):.3g}, with a line "
          f"per scattered access {dram * 1e9 / (all_l / n):.3g}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
