#!/usr/bin/python3
"""Figures of the fork study: the alpha = 6, f_c = 0.7 point at 24 degrees and its fork at
the paper's 22 degrees from t = 100 (the commands are in ../README.md).

Usage: figures.py PARENT_H5 FORK_H5 [DUMP ...] -o FOLDER

  energy_height.png  kinetic energy and flow height H against time, parent and fork
  phi_c_profiles.png phi_c(z) of single samples (not time-averaged) at the fork's start,
                     and at later times in parent and fork
  snapshot.png       a cut at mid-span (x-z) through a replayed snapshot per DUMP (LAMMPS
                     dump files chute replay --snapshots wrote): fines red, coarse blue
Every number is read from Chute's files; this script only draws.
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")

import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
import numpy as np  # noqa: E402


def series(path):
    with h5py.File(path, "r") as f:
        return {
            "ke_t": f["kinetic_energy/time"][()], "ke": f["kinetic_energy/total"][()],
            "t": f["profiles/time"][()], "H": f["series/flow_height"][()],
            "z": f["profiles/z"][()], "phi_c": f["profiles/phi_c"][()],
            "angle": float(f.attrs["angle_deg"]),
        }


def read_dump(path):
    with open(path) as f:
        lines = f.read().splitlines()
    i = lines.index(next(line for line in lines if line.startswith("ITEM: ATOMS")))
    cols = lines[i].split()[2:]
    data = np.array([[float(x) for x in line.split()] for line in lines[i + 1:] if line.strip()])
    box = [[float(x) for x in lines[j].split()[:2]] for j in range(i - 3, i)]
    time = None
    if "ITEM: TIME" in lines:
        time = float(lines[lines.index("ITEM: TIME") + 1])
    return {c: data[:, k] for k, c in enumerate(cols)}, box, time


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("parent")
    ap.add_argument("fork")
    ap.add_argument("dumps", nargs="*")
    ap.add_argument("-o", "--output", required=True)
    a = ap.parse_args()
    os.makedirs(a.output, exist_ok=True)
    p, k = series(a.parent), series(a.fork)

    fig, (e, h) = plt.subplots(2, 1, figsize=(7.5, 6), sharex=True, constrained_layout=True)
    for s, style, name in [(p, "-", "parent"), (k, "--", "fork")]:
        lab = f"{name}, {s['angle']:g}°"
        e.plot(s["ke_t"], s["ke"], style, lw=1, label=lab)
        h.plot(s["t"], s["H"], style, lw=1, marker=".", ms=3, label=lab)
    e.set_ylabel("kinetic energy [$\\rho g d^4$]")
    e.set_yscale("log")
    h.set_ylabel("flow height $H$ [$d$]")
    h.set_xlabel("$t$ [$\\sqrt{d/g}$]")
    for ax in (e, h):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("$\\alpha$ = 6, $f_c$ = 0.7: the flow at 24° and forked to 22° at t = 100",
                 fontsize=10)
    fig.savefig(os.path.join(a.output, "energy_height.png"), dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 5), constrained_layout=True)
    start = np.argmin(np.abs(k["t"] - k["t"][0]))
    ax.plot(k["phi_c"][start], k["z"], "k", lw=1.2, label=f"t = {k['t'][start]:g} (fork start)")
    for s, style, name in [(p, "-", "24°"), (k, "--", "22°")]:
        for t in (200.0, 300.0):
            j = np.argmin(np.abs(s["t"] - t))
            if abs(s["t"][j] - t) < 1e-6:
                ax.plot(s["phi_c"][j], s["z"], style, lw=1, label=f"{name}, t = {t:g}")
    ax.set_xlabel("$\\phi_c$ (one sample)")
    ax.set_ylabel("$z$ [$d$]")
    ax.set_ylim(0, 35)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(os.path.join(a.output, "phi_c_profiles.png"), dpi=120)
    plt.close(fig)

    if a.dumps:
        fig, axes = plt.subplots(1, len(a.dumps), figsize=(3.6 * len(a.dumps), 6.2),
                                 squeeze=False, constrained_layout=True)
        for ax, path, name in zip(axes.ravel(), a.dumps, ["parent, 24°", "fork, 22°", "", ""]):
            atoms, box, time = read_dump(path)
            # A cut through the pile at mid-span: each sphere the plane y = L_y / 2 meets,
            # drawn as its circle of intersection (periodic in y).
            ly = box[1][1] - box[1][0]
            dy = atoms["y"] - (box[1][0] + 0.5 * ly)
            dy -= ly * np.round(dy / ly)
            r = atoms["radius"]
            cut = np.abs(dy) < r
            section = np.sqrt(np.maximum(r**2 - dy**2, 0.0))
            big = atoms["species"] > 0.5
            frozen = atoms["frozen"] > 0.5
            for mask, colour in [(~big & ~frozen, "tab:red"), (big & ~frozen, "tab:blue"),
                                 (frozen, "0.55")]:
                sel = cut & mask
                circles = [plt.Circle((x, z), rr) for x, z, rr in
                           zip(atoms["x"][sel], atoms["z"][sel], section[sel])]
                ax.add_collection(PatchCollection(circles, facecolor=colour, edgecolor="none"))
            ax.set_xlim(*box[0])
            ax.set_ylim(box[2][0], 32)
            ax.set_aspect("equal")
            ax.set_xlabel("$x$ [$d$] (flow)")
            ax.set_ylabel("$z$ [$d$]")
            ax.set_title(f"{name}, t = {time:g}" if time is not None else name, fontsize=9)
        fig.suptitle("cut at mid-span: fines red, coarse blue, frozen base grey", fontsize=9)
        fig.savefig(os.path.join(a.output, "snapshot.png"), dpi=120)
        plt.close(fig)


if __name__ == "__main__":
    main()
