#!/usr/bin/python3
"""Figures and numbers of the decisive experiments (issue 26), from the runs' profiles.h5.

Usage:
  figures.py bursts  -o DIR LABEL=PROFILES_H5 ...      kinetic energy, H and the layers' order
  figures.py bracket -o DIR LABEL=PROFILES_H5 ...      segregation index of both starts
  figures.py stiffness -o DIR --from T1 --to T2 parent=H5 stiff=H5 twin=H5

The layers' order Lambda(t) drawn here is experiments/layer_order.hpp's (Run.order), the
same numbers `chute bursts` reports. In units of phi_c: 0 for a uniform mixture, 2/pi ~ 0.64
for perfect alternating pure layers. Every number comes from the files as Chute wrote them.
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")

import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


class Run:
    def __init__(self, label, path):
        self.label = label
        with h5py.File(path, "r") as f:
            self.alpha = float(f.attrs["alpha"])
            self.z = f["grid/z"][()]
            self.t = f["profiles/time"][()]
            self.phi_c = f["profiles/phi_c"][()]
            self.phi = f["profiles/phi"][()]
            self.vx = f["profiles/vx"][()]
            self.h = f["series/flow_height"][()]
            self.s = f["series/segregation_index_normalized"][()]
            ke = f["kinetic_energy"]
            self.ke_t, self.ke = ke["time"][()], ke["total"][()]

    def order(self):
        """Lambda(t) as experiments/layer_order.hpp defines it (the same numbers as
        `chute bursts`): phi_c minus its rolling mean over one wavelength, over the bulk,
        Hann-windowed; the wavelength of the largest Fourier amplitude in 0.8-1.25
        (1 + alpha) d, its amplitude divided by the rolling mean's gain 1 - sinc."""
        lam0 = 1.0 + self.alpha
        out = []
        for pc, h in zip(self.phi_c, self.h):
            keep = (self.z > 0.15 * h) & (self.z < 0.85 * h) & np.isfinite(pc)
            if keep.sum() < 8:
                out.append(np.nan)
                continue
            defined = np.isfinite(pc)
            z = self.z[keep]
            d = np.array([pc[k] - np.mean(pc[defined & (np.abs(self.z - self.z[k]) < 0.5 * lam0)])
                          for k in np.nonzero(keep)[0]])
            n = len(d)
            w = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / (n - 1))
            lams = lam0 * np.linspace(0.8, 1.25, 19)
            raw = [2.0 * abs(np.sum(w * d * np.exp(2j * np.pi * z / lam))) / np.sum(w)
                   for lam in lams]
            j = int(np.argmax(raw))
            x = np.pi * lam0 / lams[j]
            out.append(raw[j] / (1.0 - np.sin(x) / x))
        return np.array(out)

    def window(self, t1, t2):
        return (self.t >= t1) & (self.t <= t2)


def runs_of(items):
    runs = []
    for item in items:
        label, path = item.split("=", 1)
        runs.append(Run(label, path))
    return runs


def bursts(runs, out):
    fig, axes = plt.subplots(3, len(runs), figsize=(5.5 * len(runs), 8), squeeze=False,
                             sharex="col", constrained_layout=True)
    for col, r in enumerate(runs):
        ax_ke, ax_h, ax_o = axes[0, col], axes[1, col], axes[2, col]
        ax_ke.semilogy(r.ke_t, r.ke, lw=0.8)
        ax_ke.set_title(f"{r.label} ($\\alpha$ = {r.alpha:g})")
        ax_ke.set_ylabel("kinetic energy [$\\rho g d^4$]")
        ax_h.plot(r.t, r.h, lw=0.8)
        ax_h.set_ylabel("flow height $H$ [$d$]")
        ax_o.plot(r.t, r.order(), lw=0.8)
        ax_o.set_ylabel("layer order $\\Lambda$ of $\\phi_c(z)$")
        ax_o.set_xlabel("$t$ [$\\sqrt{d/g}$]")
    fig.savefig(os.path.join(out, "bursts_series.png"), dpi=120)
    for r in runs:
        o = r.order()
        print(f"{r.label}: t = {r.t[-1]:g}, KE {r.ke[-1]:.4g}, H {r.h[-1]:.3g}, "
              f"order {o[-1]:.3f} (max {np.nanmax(o):.3f} at t = {r.t[np.nanargmax(o)]:g})")


def bracket(runs, out):
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    for r in runs:
        ax.plot(r.t, r.s, lw=1.0, label=r.label)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("$t$ [$\\sqrt{d/g}$]")
    ax.set_ylabel("segregation index (normalized)")
    ax.legend()
    fig.savefig(os.path.join(out, "bracket_index.png"), dpi=120)
    for r in runs:
        print(f"{r.label}: t = {r.t[-1]:g}, index {r.s[-1]:.3f}")


def slope(t, y):
    keep = np.isfinite(y)
    return np.polyfit(t[keep], y[keep], 1)[0] if keep.sum() > 2 else np.nan


def stiffness(runs, out, t1, t2):
    by = {r.label: r for r in runs}
    rows = []
    for r in runs:
        w = r.window(t1, t2)
        kw = (r.ke_t >= t1) & (r.ke_t <= t2)
        rows.append((r.label, w.sum(), np.nanmean(r.h[w]), np.nanmean(r.s[w]),
                     100.0 * slope(r.t[w], r.s[w]), np.mean(r.ke[kw]), np.nanmean(r.order()[w])))
    print(f"window {t1:g} <= t <= {t2:g}")
    print(f"{'run':8s} {'samples':>7s} {'H':>7s} {'S mean':>8s} {'dS/100tau':>10s} "
          f"{'KE mean':>10s} {'order':>7s}")
    for row in rows:
        print(f"{row[0]:8s} {row[1]:7d} {row[2]:7.3f} {row[3]:8.4f} {row[4]:10.4f} "
              f"{row[5]:10.4g} {row[6]:7.3f}")

    def profile(r, field):
        w = r.window(t1, t2)
        return np.nanmean(getattr(r, field)[w], axis=0)

    print("profile differences (window means, bins with both defined, z < max H):")
    pairs = [("stiff", "parent"), ("twin", "parent"), ("stiff", "twin")]
    for field in ("phi_c", "phi", "vx"):
        for a, b in pairs:
            if a not in by or b not in by:
                continue
            pa, pb = profile(by[a], field), profile(by[b], field)
            top = max(np.nanmax(by[a].h), np.nanmax(by[b].h))
            keep = np.isfinite(pa) & np.isfinite(pb) & (by[a].z < top)
            d = pa[keep] - pb[keep]
            print(f"  {field:6s} {a:>6s} - {b:<6s}: RMS {np.sqrt(np.mean(d * d)):.4f}  "
                  f"max |d| {np.max(np.abs(d)):.4f}  ({keep.sum()} bins)")

    fig, axes = plt.subplots(1, 5, figsize=(20, 4.2), constrained_layout=True)
    for r in runs:
        for ax, field, name in zip(axes[:3], ("phi_c", "phi", "vx"),
                                   ("$\\phi_c$", "$\\phi$", "$v_x$ [$\\sqrt{gd}$]")):
            ax.plot(profile(r, field), r.z, lw=1.0, label=r.label)
            ax.set_xlabel(name + f", mean over {t1:g}-{t2:g}")
            ax.set_ylabel("$z$ [$d$]")
            ax.set_ylim(0, 1.15 * np.nanmax(r.h))
        kw = (r.ke_t >= t1) & (r.ke_t <= t2)
        axes[3].plot(r.ke_t[kw], r.ke[kw], lw=0.8, label=r.label)
        w = r.window(t1, t2)
        axes[4].plot(r.t[w], r.s[w], lw=1.0, label=r.label)
    axes[3].set_xlabel("$t$")
    axes[3].set_ylabel("kinetic energy")
    axes[4].set_xlabel("$t$")
    axes[4].set_ylabel("segregation index")
    axes[0].legend()
    fig.savefig(os.path.join(out, "stiffness_check.png"), dpi=110)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("what", choices=["bursts", "bracket", "stiffness"])
    p.add_argument("runs", nargs="+", help="LABEL=PROFILES_H5")
    p.add_argument("-o", "--output", default=os.path.dirname(os.path.abspath(__file__)))
    p.add_argument("--from", dest="t1", type=float, default=0.0)
    p.add_argument("--to", dest="t2", type=float, default=np.inf)
    a = p.parse_args()
    os.makedirs(a.output, exist_ok=True)
    runs = runs_of(a.runs)
    {"bursts": lambda: bursts(runs, a.output), "bracket": lambda: bracket(runs, a.output),
     "stiffness": lambda: stiffness(runs, a.output, a.t1, a.t2)}[a.what]()


if __name__ == "__main__":
    main()
