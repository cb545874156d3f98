#!/usr/bin/python3
"""Draw a parameter sweep of `chute sweep`: how segregation depends on alpha and f_c.

Usage: chute_sweep_plot.py -o PNG ALPHA:FC:PROFILES_H5 [ALPHA:FC:PROFILES_H5 ...]

Left: the segregation index 2 (COM_c - COM_f) / H of every point against time, coloured by
f_c, one line style per alpha (the paper's Fig. 3 shows these series). Right: its last
value against f_c, one line per alpha; below zero the coarse sit lower than the fines,
i.e. reverse segregation. Each point's series is read from its run's HDF5 profiles
(storage/profiles_h5.hpp); this script only draws.
"""
import argparse

import matplotlib

matplotlib.use("Agg")  # files only, no display

import h5py  # noqa: E402
import matplotlib.lines as mlines  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

STYLES = ["-", "--", ":", "-."]


def read_point(text):
    alpha, fc, path = text.split(":", 2)
    with h5py.File(path, "r") as f:
        t = f["profiles/time"][()]
        s = f["series/segregation_index"][()]
    return float(alpha), float(fc), t, s


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("points", nargs="+", help="ALPHA:FC:PROFILES_H5")
    parser.add_argument("-o", "--output", required=True, help="PNG to write")
    args = parser.parse_args()
    points = [read_point(p) for p in args.points]
    alphas = sorted({p[0] for p in points})
    fcs = sorted({p[1] for p in points})
    cmap = plt.get_cmap("viridis")

    def colour(fc):
        return cmap(fcs.index(fc) / max(1, len(fcs) - 1))

    def style(alpha):
        return STYLES[alphas.index(alpha) % len(STYLES)]

    fig, (series, final) = plt.subplots(1, 2, figsize=(11.0, 4.5), constrained_layout=True)
    for alpha, fc, t, s in points:
        series.plot(t, s, color=colour(fc), ls=style(alpha), lw=1.0)
    series.axhline(0.0, color="gray", lw=0.5)
    series.set_xlabel("$t$ [$\\sqrt{d/g}$]")
    series.set_ylabel("segregation index $2(COM_c - COM_f)/H$")
    series.set_ylim(-1.1, 1.1)
    series.grid(alpha=0.3)
    handles = [mlines.Line2D([], [], color=colour(fc), label=f"$f_c$ = {fc:g}") for fc in fcs]
    handles += [mlines.Line2D([], [], color="k", ls=style(a), label=f"$\\alpha$ = {a:g}")
                for a in alphas]
    series.legend(handles=handles, fontsize=7, ncol=2)

    for alpha in alphas:
        rows = sorted((fc, s[-1]) for a, fc, t, s in points if a == alpha and len(s))
        final.plot([r[0] for r in rows], [r[1] for r in rows], color="k", ls=style(alpha),
                   marker="o", ms=4, label=f"$\\alpha$ = {alpha:g}")
    final.axhline(0.0, color="gray", lw=0.5)
    final.set_xlabel("coarse mass fraction $f_c$")
    final.set_ylabel("segregation index, last sample")
    final.set_xlim(0.0, 1.0)
    final.set_ylim(-1.1, 1.1)
    final.grid(alpha=0.3)
    final.legend(fontsize=8)
    fig.suptitle(f"sweep of {len(points)} runs: above 0 usual segregation (coarse on top), "
                 "below 0 reverse", fontsize=9)
    fig.savefig(args.output, dpi=130)
    plt.close(fig)
    print(args.output)


if __name__ == "__main__":
    main()
