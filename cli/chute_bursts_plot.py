#!/usr/bin/python3
"""Draw a run's burst catalogue (`chute bursts RUN --plot`).

Usage: chute_bursts_plot.py CATALOGUE.json -o PNG

Three panels against flow time, the bursts shaded: the kinetic energy (log scale), the flow
height H and the layers' order Lambda of phi_c(z); and, once there are three bursts or more,
a histogram of the waiting times between their starts with their mean and CV. The numbers
are Chute's (the JSON it wrote); this script only draws.
"""
import argparse
import json

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("catalogue")
    p.add_argument("-o", "--output", required=True)
    a = p.parse_args()
    with open(a.catalogue) as f:
        c = json.load(f)
    bursts, stats = c["bursts"], c["statistics"]
    histogram = stats["count"] >= 3
    fig = plt.figure(figsize=(12 if histogram else 9, 8), constrained_layout=True)
    grid = fig.add_gridspec(3, 2 if histogram else 1, width_ratios=[3, 1] if histogram else [1])
    axes = [fig.add_subplot(grid[i, 0]) for i in range(3)]
    for ax in axes[1:]:
        ax.sharex(axes[0])
    axes[0].semilogy(c["energy"]["time"], c["energy"]["total"], lw=0.7)
    axes[0].set_ylabel("kinetic energy [$\\rho g d^4$]")
    axes[1].plot(c["height"]["time"], c["height"]["H"], lw=0.7)
    axes[1].set_ylabel("flow height $H$ [$d$]")
    order = [float("nan") if v is None else v for v in c["order"]["order"]]
    axes[2].plot(c["order"]["time"], order, lw=0.7)
    axes[2].set_ylabel("layer order $\\Lambda$")
    axes[2].set_xlabel("$t$ [$\\sqrt{d/g}$]")
    for k, b in enumerate(bursts, 1):
        for ax in axes:
            ax.axvspan(b["start_time"], b["end_time"], color="tab:red", alpha=0.2, lw=0)
        axes[0].annotate(str(k), (b["peak_time"], 1.0), xycoords=("data", "axes fraction"),
                         ha="center", va="top", fontsize=8)
    axes[0].set_title(f"run {c['run'][:12]}: {len(bursts)} burst" + ("" if len(bursts) == 1 else "s"))
    if histogram:
        ax = fig.add_subplot(grid[:, 1])
        ax.hist(stats["waiting_times"], bins=max(3, len(stats["waiting_times"]) // 2))
        ax.set_xlabel("waiting time between starts")
        ax.set_ylabel("bursts")
        ax.set_title(f"mean {stats['mean_wait']:.4g}, CV {stats['cv']:.2f}")
    fig.savefig(a.output, dpi=120)
    print(a.output)


if __name__ == "__main__":
    main()
