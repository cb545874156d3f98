#!/usr/bin/python3
"""Where a mixed start's segregation index comes from: the placement against the settled pile.

Usage:
  start_check.py --alpha A [--spread S] [-o DIR] PLACED_DATA SETTLED_DATA

PLACED_DATA is the unsettled pile (`chute export-lammps` of the run's manifest with
run.settle_max_time = 0), SETTLED_DATA the state at the flow's start (`chute export-lammps
RUN@FLOW_START_STEP`). Both are the LAMMPS data files Chute writes (ids = Chute id + 1,
types 1/2 mobile fine/coarse, 3/4 frozen). The mixed layout places the pile on a loose
cubic lattice of sites alpha (1 + S) 1.05 d wide, each holding one coarse sphere or a cube
of fines (experiments/chute_pile.cpp). This script follows every particle from its site
layer to its settled height, so it tells apart the three ways a start can begin segregated:
which sites the coarse spheres were drawn on, fines passing down between coarse spheres
while the pile settles (they would leave their layer), and the layers compacting around
coarse spheres that cannot compact with them.
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_atoms(path):
    """id -> (type, diameter, z) of a Chute LAMMPS data file, as arrays sorted by id."""
    with open(path) as f:
        text = f.read()
    body = text.split("Atoms # sphere", 1)[1].strip().splitlines()
    rows = []
    for line in body:
        w = line.split()
        if len(w) < 7:
            break
        rows.append((int(w[0]), int(w[1]), float(w[2]), float(w[4]), float(w[5]), float(w[6])))
    rows.sort()
    a = np.array(rows)
    return a[:, 0].astype(int), a[:, 1].astype(int), a[:, 2], a[:, 3:6]


def box_of(path):
    """(lx, ly) of the data file's periodic box."""
    lx = ly = None
    with open(path) as f:
        for line in f:
            if line.endswith("xlo xhi\n"):
                lo, hi = map(float, line.split()[:2])
                lx = hi - lo
            elif line.endswith("ylo yhi\n"):
                lo, hi = map(float, line.split()[:2])
                ly = hi - lo
            elif line.startswith("Atoms"):
                break
    return lx, ly


def com(z, m, sel):
    return float((m[sel] * z[sel]).sum() / m[sel].sum())


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("placed")
    p.add_argument("settled")
    p.add_argument("--alpha", type=float, required=True)
    p.add_argument("--spread", type=float, default=0.10, help="particles.size_spread")
    p.add_argument("-o", "--output", default=None, help="folder for start_check.png")
    a = p.parse_args()

    id0, type0, d0, x0 = read_atoms(a.placed)
    id1, type1, d1, x1 = read_atoms(a.settled)
    if not (np.array_equal(id0, id1) and np.array_equal(type0, type1)):
        raise SystemExit(f"{a.placed} and {a.settled} do not hold the same particles")
    lx, ly = box_of(a.settled)
    z0, z1 = x0[:, 2], x1[:, 2]
    mass = d0 ** 3  # the index's mass weighting (one density)
    fine, coarse = type0 == 1, type0 == 2
    mobile = fine | coarse

    fine_spacing = (1.0 + a.spread) * 1.05
    spacing = max(1.0, a.alpha) * fine_spacing
    floor = z0[fine].min() - 0.5 * fine_spacing
    layer = np.floor((z0 - floor) / spacing).astype(int)
    layers = layer[mobile].max() + 1
    top0 = float((z0 + 0.5 * d0)[mobile].max())

    print(f"{coarse.sum()} coarse, {fine.sum()} fine mobile particles; {layers} site layers "
          f"{spacing:.2f}d apart above z = {floor:.2f}d")
    placed = com(z0, mass, coarse) - com(z0, mass, fine)
    settled = com(z1, mass, coarse) - com(z1, mass, fine)
    print(f"placed:  COM_c - COM_f = {placed:6.3f}d over a pile {top0 - floor:.1f}d high "
          f"(2 x its ratio: {2 * placed / (top0 - floor):.3f})")
    print(f"settled: COM_c - COM_f = {settled:6.3f}d")

    mean_f = np.array([z1[fine & (layer == k)].mean() for k in range(layers)])
    sd_f = np.array([z1[fine & (layer == k)].std() for k in range(layers)])
    # Had every coarse sphere settled to its layer's fines' mean height, the difference
    # would be the draw of the coarse sites alone; the rest is coarse held above their layer.
    zc_as_layer = z1.copy()
    zc_as_layer[coarse] = mean_f[layer[coarse]]
    drawn = com(zc_as_layer, mass, coarse) - com(z1, mass, fine)
    print(f"  of it, the draw of the coarse sites (each coarse sphere at its layer's fines' "
          f"height): {drawn:6.3f}d;\n  coarse spheres settled above their layer's fines: "
          f"{settled - drawn:6.3f}d")

    # which coarse spheres rest on another coarse sphere (centres within 1.05 (r_i + r_j),
    # the other lower): a column of coarse sites cannot compact as the fines around it do
    ic = np.flatnonzero(coarse | (type0 == 4))
    on_coarse = np.zeros(len(z1), dtype=bool)
    for i in np.flatnonzero(coarse):
        dx = x1[ic] - x1[i]
        dx[:, 0] -= lx * np.round(dx[:, 0] / lx)
        dx[:, 1] -= ly * np.round(dx[:, 1] / ly)
        dist = np.linalg.norm(dx, axis=1)
        touching = (dist < 1.05 * 0.5 * (d1[ic] + d1[i])) & (dx[:, 2] < -0.25 * d1[i])
        on_coarse[i] = touching.any()
    held = coarse & on_coarse
    print(f"  coarse spheres resting on a coarse sphere: {held.sum()} of {coarse.sum()}, "
          f"{np.mean(z1[held] - mean_f[layer[held]]) if held.any() else np.nan:.2f}d above "
          f"their layer's fines on average (the others "
          f"{np.mean(z1[coarse & ~held] - mean_f[layer[coarse & ~held]]):.2f}d)")

    print("\nlayer  coarse  placed z   settled z: coarse (mean)   fines (mean, sd)")
    for k in range(layers):
        c = coarse & (layer == k)
        zc = f"{z1[c].mean():8.2f}" if c.any() else "       -"
        print(f"{k:5d}  {c.sum():6d}  {(k + 0.5) * spacing + floor:8.2f}   {zc}"
              f"                {mean_f[k]:8.2f} {sd_f[k]:5.2f}")

    # a fine that passed down between coarse spheres leaves the band its layer's fines fill
    off = np.abs(z1[fine] - mean_f[layer[fine]]) > 3.0 * sd_f[layer[fine]]
    below = (z1[fine] - mean_f[layer[fine]]) < -3.0 * sd_f[layer[fine]]
    print(f"\nfines settled more than 3 sd from their layer's fines: {off.sum()} of "
          f"{fine.sum()} ({100.0 * off.mean():.2f} %; below it: {below.sum()})")

    if a.output:
        os.makedirs(a.output, exist_ok=True)
        fig, ax = plt.subplots(figsize=(6.2, 4.2))
        ax.errorbar(np.arange(layers), mean_f, yerr=sd_f, fmt="o", color="tab:blue",
                    label="fines of the layer (mean, sd)")
        for sel, mk, lab in ((coarse & ~held, "s", "coarse sphere"),
                             (held, "^", "coarse sphere resting on a coarse one")):
            ax.plot(layer[sel] + 0.15, z1[sel], mk, color="tab:red", ms=4, ls="none", label=lab)
        ax.set_xlabel("site layer of the placement")
        ax.set_ylabel("settled height z [d]")
        ax.set_title(f"mixed start: COM_c - COM_f {placed:.2f}d placed, {settled:.2f}d settled")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(a.output, "start_check.png"), dpi=110)


if __name__ == "__main__":
    main()
