#!/usr/bin/python3
"""Draw a campaign of `chute campaign report`: the figures that correspond to the paper's.

Usage: chute_campaign_plot.py -o FOLDER ALPHA:FC:STATE:PROFILES_H5 [...]

Writes into FOLDER:
  segregation_index.png  the paper's Fig. 3: the segregation index 2 (COM_c - COM_f) / H,
                         normalized to +1 at the start of flow as the paper does, against
                         time, one panel per alpha, one line per f_c; the last panel has
                         the last value of every point against f_c (the paper's inset).
  phi_c_window.png       the paper's Fig. 4: the time-averaged coarse concentration phi_c(z)
                         after a rolling mean over 2 d (1 + alpha), per alpha, for each f_c.
  phi.png                the time-averaged packing density phi(z) with the monodisperse
                         phi0, per alpha: the coarse-rich layers of alpha >= 4.
  phi_c_layers.png       the time-averaged phi_c(z) itself (no rolling mean): the layering.
  kinetic_energy.png     the kinetic energy per alpha and f_c against time: bursts.
Every number comes from the runs' HDF5 files as Chute wrote them (the summary group for the
averages, which only a finished run has; the series for the time lines); this script only
draws. Unfinished points appear in the time series only, drawn dashed.
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")  # files only, no display

import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PHI0 = 0.581  # the monodisperse packing density the paper quotes


class Point:
    def __init__(self, text):
        alpha, fc, state, path = text.split(":", 3)
        self.alpha, self.fc, self.state = float(alpha), float(fc), state
        with h5py.File(path, "r") as f:
            self.t = f["profiles/time"][()]
            self.s = f["series/segregation_index_normalized"][()]
            self.h = f["series/flow_height"][()]
            ke = f["kinetic_energy"]
            self.ke_t, self.ke = ke["time"][()], ke["total"][()]
            self.summary = None
            if "summary" in f:
                s = f["summary"]
                self.summary = {k: s[k][()] for k in ["z", "phi", "phi_c", "phi_c_window"]}
                self.summary["H"] = float(s.attrs["flow_height"])
                self.summary["window"] = (float(s.attrs["window_start_time"]),
                                          float(s.attrs["window_end_time"]))

    @property
    def finished(self):
        return self.state == "finished"


def panels(alphas, extra=0):
    n = len(alphas) + extra
    cols = min(n, 3 if n > 4 else 2 if n > 1 else 1)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.6 * rows), squeeze=False,
                             constrained_layout=True)
    axes = axes.ravel()
    for ax in axes[n:]:
        ax.set_visible(False)
    return fig, axes


def colours(fcs):
    cmap = plt.get_cmap("viridis")
    return {fc: cmap(i / max(1, len(fcs) - 1)) for i, fc in enumerate(fcs)}


def segregation_figure(points, alphas, colour, out):
    fig, axes = panels(alphas, extra=1)
    for ax, alpha in zip(axes, alphas):
        for p in sorted((p for p in points if p.alpha == alpha), key=lambda p: p.fc):
            ax.plot(p.t, p.s, color=colour[p.fc], lw=1.0, ls="-" if p.finished else "--",
                    label=f"$f_c$ = {p.fc:g}" + ("" if p.finished else " (unfinished)"))
        ax.axhline(0.0, color="gray", lw=0.5)
        ax.set_title(f"$\\alpha$ = {alpha:g}", fontsize=10)
        ax.set_xlabel("$t$ [$\\sqrt{d/g}$]")
        ax.set_ylabel("segregation index (normalized)")
        ax.set_ylim(-1.2, 1.2)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    final = axes[len(alphas)]
    for alpha in alphas:
        rows = sorted((p.fc, p.s[-1], p.finished) for p in points
                      if p.alpha == alpha and len(p.s))
        final.plot([r[0] for r in rows], [r[1] for r in rows], marker="o", ms=4,
                   label=f"$\\alpha$ = {alpha:g}")
        for fc, s, done in rows:
            if not done:
                final.plot([fc], [s], marker="o", ms=8, mfc="none", mec="gray")
    final.axhline(0.0, color="gray", lw=0.5)
    final.set_xlabel("coarse mass fraction $f_c$")
    final.set_ylabel("segregation index, last sample")
    final.set_title("last values (open circle: unfinished)", fontsize=10)
    final.set_xlim(0.0, 1.0)
    final.set_ylim(-1.2, 1.2)
    final.grid(alpha=0.3)
    final.legend(fontsize=7)
    fig.suptitle("segregation index against time (the paper's Fig. 3): +1 coarse on top, "
                 "-1 coarse at the base", fontsize=10)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def profile_figure(points, alphas, colour, out, key, xlabel, title, phi0=False):
    fig, axes = panels(alphas)
    for ax, alpha in zip(axes, alphas):
        done = [p for p in points if p.alpha == alpha and p.summary is not None]
        for p in sorted(done, key=lambda p: p.fc):
            z, v = p.summary["z"], p.summary[key]
            keep = np.isfinite(v) & (z <= 1.05 * p.summary["H"])
            ax.plot(v[keep], z[keep], color=colour[p.fc], lw=1.0, label=f"$f_c$ = {p.fc:g}")
        if phi0:
            ax.axvline(PHI0, color="k", lw=0.8, ls=":", label=f"$\\phi_0$ = {PHI0}")
        ax.set_title(f"$\\alpha$ = {alpha:g}" + ("" if done else " (no finished point)"),
                     fontsize=10)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("$z$ [$d$]")
        ax.grid(alpha=0.3)
        if done or phi0:
            ax.legend(fontsize=6)
    fig.suptitle(title, fontsize=10)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def energy_figure(points, alphas, colour, out):
    fig, axes = panels(alphas)
    for ax, alpha in zip(axes, alphas):
        for p in sorted((p for p in points if p.alpha == alpha), key=lambda p: p.fc):
            ax.semilogy(p.ke_t, np.maximum(p.ke, 1e-12), color=colour[p.fc], lw=0.7,
                        ls="-" if p.finished else "--", label=f"$f_c$ = {p.fc:g}")
        ax.set_title(f"$\\alpha$ = {alpha:g}", fontsize=10)
        ax.set_xlabel("$t$ [$\\sqrt{d/g}$]")
        ax.set_ylabel("kinetic energy [$\\rho g d^4$]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    fig.suptitle("kinetic energy of the mobile particles (bursts: sudden excursions)",
                 fontsize=10)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("points", nargs="+", help="ALPHA:FC:STATE:PROFILES_H5")
    parser.add_argument("-o", "--output", required=True, help="folder for the PNGs")
    args = parser.parse_args()
    points = [Point(p) for p in args.points]
    alphas = sorted({p.alpha for p in points})
    colour = colours(sorted({p.fc for p in points}))
    os.makedirs(args.output, exist_ok=True)
    out = lambda name: os.path.join(args.output, name)  # noqa: E731
    segregation_figure(points, alphas, colour, out("segregation_index.png"))
    profile_figure(points, alphas, colour, out("phi_c_window.png"), "phi_c_window",
                   "$\\phi_c$, rolling mean over $2d(1+\\alpha)$",
                   "window-averaged coarse concentration (the paper's Fig. 4)")
    profile_figure(points, alphas, colour, out("phi_c_layers.png"), "phi_c",
                   "$\\phi_c$ (time average, no rolling mean)",
                   "coarse concentration: layers of width ~ (1 + alpha) d at alpha >= 4")
    profile_figure(points, alphas, colour, out("phi.png"), "phi", "packing density $\\phi$",
                   "time-averaged packing density with the monodisperse $\\phi_0$", phi0=True)
    energy_figure(points, alphas, colour, out("kinetic_energy.png"))
    for name in ["segregation_index", "phi_c_window", "phi_c_layers", "phi", "kinetic_energy"]:
        print(out(name + ".png"))


if __name__ == "__main__":
    main()
