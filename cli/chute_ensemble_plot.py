#!/usr/bin/python3
"""Draw a predictability ensemble (`chute ensemble RUN@STEP --plot`).

Usage: chute_ensemble_plot.py ENSEMBLE.json -o PNG

Left: each member's RMS displacement from member 0 (log scale) against flow time, and the
relative difference of its kinetic energy; right: each member's next burst onset against
the lead time, the fork's distance before the parent's next burst (when the parent has
one after the fork). The numbers are Chute's; this script only draws.
"""
import argparse
import json
import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402


def clean(values):
    return [float("nan") if v is None else v for v in values]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("ensemble")
    p.add_argument("-o", "--output", required=True)
    a = p.parse_args()
    with open(a.ensemble) as f:
        e = json.load(f)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2), constrained_layout=True)
    for m in e["members"]:
        if m["member"] == 0:
            continue
        axes[0].semilogy(m["time"], clean(m["rms"]), lw=0.9, label=f"member {m['member']}")
        axes[1].semilogy(m["energy_time"], clean(m["energy"]), lw=0.9)
    axes[0].set_xlabel("$t$ [$\\sqrt{d/g}$]")
    axes[0].set_ylabel("RMS displacement from member 0 [$d$]")
    axes[0].legend(fontsize=7)
    axes[1].set_xlabel("$t$ [$\\sqrt{d/g}$]")
    axes[1].set_ylabel("$|KE - KE_0| / KE_0$")
    parent = e["parent_next_burst"]
    lead = parent - e["fork_time"] if parent is not None else None
    onsets = [(m["member"], m["next_burst"]) for m in e["members"] if m["next_burst"] is not None]
    ax = axes[2]
    if lead is not None and onsets:
        ax.plot([lead] * len(onsets), [t for _, t in onsets], "o")
        ax.axhline(parent, color="k", lw=0.7, ls="--", label="parent's burst")
        ax.set_xlabel("lead time (parent's burst - fork) [$\\sqrt{d/g}$]")
        ax.set_ylabel("member's next burst onset")
        ax.legend(fontsize=8)
    else:
        ax.text(0.5, 0.5, "no burst after the fork" if lead is None else "no member burst",
                ha="center", va="center", transform=ax.transAxes)
        ax.set_axis_off()
    fig.suptitle(f"ensemble of run {e['parent'][:12]} forked at t = {e['fork_time']:g}", fontsize=10)
    fig.savefig(a.output, dpi=120)
    print(a.output)


if __name__ == "__main__":
    main()
