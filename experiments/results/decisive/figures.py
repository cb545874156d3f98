#!/usr/bin/python3
"""Figures and numbers of the decisive experiments (issue 26), from the runs' profiles.h5.

Usage:
  figures.py bursts  -o DIR LABEL=PROFILES_H5 ...      kinetic energy, H and the layers' order
  figures.py bracket -o DIR [--window W] STACKED=H5 MIXED=H5
                                                       raw segregation index of both starts,
                                                       and whether they have met
  figures.py stiffness -o DIR --from T1 --to T2 parent=H5 stiff=H5 twin=H5
  figures.py fluctuations -o DIR --from T1 --to T2 [--lag L] LABEL=PROFILES_H5 ...
                                                       how far the flow strays from calm
  figures.py profiles -o DIR --windows T1:T2,T3:T4,... LABEL=PROFILES_H5
                                                       window-mean phi, phi_c and v_x against z
  figures.py bands -o DIR --from T1 [--to T2] LABEL=PROFILES_H5
                                                       the fine-rich bands against time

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
            self.s_raw = f["series/segregation_index"][()]
            self.com_c = f["series/com_coarse"][()]
            self.com_f = f["series/com_fine"][()]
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


def bracket(runs, out, window=200.0):
    """The raw index 2 (COM_c - COM_f) / H of every start: the mixed start begins near 0,
    so the paper's normalization by the start value would divide by noise there."""
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    for r in runs:
        ax.plot(r.t, r.s_raw, lw=1.0, label=r.label)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("$t$ [$\\sqrt{d/g}$]")
    ax.set_ylabel("segregation index $2(COM_c - COM_f)/H$ (raw)")
    ax.legend()
    fig.savefig(os.path.join(out, "bracket_index.png"), dpi=120)
    for r in runs:
        print(f"{r.label}: t = {r.t[-1]:g}, raw index {r.s_raw[-1]:.3f} (start "
              f"{r.s_raw[0]:.3f}), normalized {r.s[-1]:.3f}")
    for r in runs:
        trend(r, window)
    if len(runs) == 2:
        meeting(runs, window)


def trend(r, window):
    """How fast a start's raw index moves over its last `window` tau, and over each half of
    it (a slope that changes between the halves says the line is not the whole story); where
    the index is above zero and falling, the time a straight line would take it to zero.
    That time is an extrapolation, printed to plan the budget, not a measurement."""
    t2 = r.t[-1]
    t1 = max(0.0, t2 - window)
    tm = 0.5 * (t1 + t2)
    whole, first, second = (100.0 * slope(r.t[r.window(a, b)], r.s_raw[r.window(a, b)])
                            for a, b in ((t1, t2), (t1, tm), (tm, t2)))
    line = (f"{r.label}: slope over {t1:g} <= t <= {t2:g} {whole:+.4f} per 100 tau "
            f"(halves {first:+.4f}, {second:+.4f})")
    if r.s_raw[-1] > 0.0 and whole < 0.0:
        line += f"; a straight line reaches 0 at t ~ {t2 + r.s_raw[-1] / (-whole / 100.0):.0f}"
    w = r.window(t1, t2)
    print(line + f"\n  over it COM_c {100.0 * slope(r.t[w], r.com_c[w]):+.3f} d and COM_f "
          f"{100.0 * slope(r.t[w], r.com_f[w]):+.3f} d per 100 tau (now {r.com_c[-1]:.2f}d, "
          f"{r.com_f[-1]:.2f}d)")


def batch_mean(t, y, t1, t2, batches=5):
    """Mean of the finite y with t1 < t <= t2 and its standard error by batch means, as
    experiments/batch_error.hpp (and so `chute campaign status`) computes it: the samples in
    order, cut into `batches` consecutive runs (the first n % batches one longer), the
    scatter of the runs' means over sqrt(batches). The index is correlated over many
    samples: the batches' scatter, not the samples', is the honest error."""
    keep = (t > t1) & (t <= t2) & np.isfinite(y)
    v = y[keep]
    if len(v) < batches:
        return (np.mean(v) if len(v) else np.nan), np.nan
    sizes = [len(v) // batches + (1 if b < len(v) % batches else 0) for b in range(batches)]
    means = np.array([c.mean() for c in np.split(v, np.cumsum(sizes)[:-1])])
    return v.mean(), means.std(ddof=1) / np.sqrt(batches)


def meeting(runs, window, batches=5):
    """Whether the two starts' raw indices have met: their means over the last `window` tau
    both runs reached, each with its batch-means standard error; they meet when the
    difference is within twice the combined error. The steady index is then the two
    starts' mean, its uncertainty the larger of the combined error and half their gap."""
    t2 = min(r.t[-1] for r in runs)
    t1 = max(0.0, t2 - window)
    (m0, e0), (m1, e1) = (batch_mean(r.t, r.s_raw, t1, t2, batches) for r in runs)
    gap, err = m0 - m1, np.hypot(e0, e1)
    print(f"over {t1:g} <= t <= {t2:g} ({batches} batches): {runs[0].label} {m0:.3f} +- {e0:.3f}, "
          f"{runs[1].label} {m1:.3f} +- {e1:.3f}; gap {gap:.3f} +- {err:.3f}: "
          + ("met" if abs(gap) <= 2.0 * err else "not met"))
    if abs(gap) <= 2.0 * err:
        print(f"steady index {(m0 + m1) / 2:.3f} +- {max(err, abs(gap) / 2):.3f}")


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

def running_median(t, y, window):
    """Median of y within +- window/2 of each sample's time: `chute bursts`' baseline
    (experiments/bursts.hpp), so "x its baseline" here is what its thresholds compare."""
    lo = np.searchsorted(t, t - 0.5 * window, side="left")
    hi = np.searchsorted(t, t + 0.5 * window, side="right")
    return np.array([np.median(y[a:b]) for a, b in zip(lo, hi)])


def rise(y, k):
    """Largest increase of y over k consecutive samples (y[i + k] - y[i], any i)."""
    return np.nanmax(y[k:] - y[:-k]) if len(y) > k else np.nan


def fluctuations(runs, out, t1, t2, lag, baseline=500.0):
    """The evidence for "no burst": how far the kinetic energy, H and the layers' order
    stray within [t1, t2] — a burst swells the pile and lifts the kinetic energy within a
    few tau, so the largest rises over `lag` tau are what a burst would set."""
    print(f"window {t1:g} <= t <= {t2:g}, rises over {lag:g} tau; KE against its running "
          f"median over {baseline:g} tau (`chute bursts`' baseline, whose threshold is 3x)")
    print(f"{'run':10s} {'KE median':>10s} {'max/base':>8s} {'min/base':>8s} {'CV':>6s} "
          f"{'KE rise':>8s} {'trend %/tau':>11s} {'H mean':>7s} {'H std':>6s} {'H rise':>7s} "
          f"{'order':>6s} {'min':>6s} {'<0.1':>5s}")
    fig, axes = plt.subplots(1, 3, figsize=(15, 4), constrained_layout=True)
    for r in runs:
        kw = (r.ke_t >= t1) & (r.ke_t <= t2)
        t, e = r.ke_t[kw], r.ke[kw]
        if kw.sum() < 3 or r.window(t1, t2).sum() < 3:
            print(f"{r.label:10s} fewer than 3 samples in the window (its run ends at "
                  f"t = {r.t[-1]:g})")
            continue
        med = np.median(e)
        base = running_median(r.ke_t, r.ke, baseline)[kw]
        ke_lag = max(1, int(round(lag / np.median(np.diff(t)))))
        e_rise = np.nanmax(e[ke_lag:] / e[:-ke_lag])
        trend = 100.0 * slope(t, e) / np.mean(e)
        w = r.window(t1, t2)
        h = r.h[w]
        h_lag = max(1, int(round(lag / np.median(np.diff(r.t[w])))))
        o = r.order()[w]
        print(f"{r.label:10s} {med:10.4g} {np.max(e / base):8.3f} {np.min(e / base):8.3f} "
              f"{np.std(e / base):6.3f} {e_rise:8.3f} {trend:11.4f} {np.nanmean(h):7.2f} "
              f"{np.nanstd(h):6.2f} {rise(h, h_lag):7.2f} {np.nanmean(o):6.3f} "
              f"{np.nanmin(o):6.3f} {np.mean(o < 0.1):5.3f}")
        axes[0].hist(e / base, bins=60, histtype="step", density=True, label=r.label)
        dz = r.z[1] - r.z[0]  # H comes in steps of the bin width
        dh = h - np.nanmean(h)
        edges = np.arange(np.nanmin(dh) - dz / 2, np.nanmax(dh) + dz, dz)
        axes[1].hist(dh, bins=edges, histtype="step", density=True, label=r.label)
        axes[2].hist(o[np.isfinite(o)], bins=40, histtype="step", density=True, label=r.label)
    axes[0].set_xlabel(f"kinetic energy / its running median over {baseline:g} $\\tau$")
    axes[0].set_yscale("log")
    axes[0].axvline(3.0, color="k", lw=0.6, ls="--")  # `chute bursts`' default threshold
    axes[1].set_xlabel("$H$ minus its mean [$d$]")
    axes[2].set_xlabel("layer order $\\Lambda$")
    for ax in axes:
        ax.set_ylabel("probability density")
    axes[0].legend()
    fig.suptitle(f"fluctuations over {t1:g} $\\leq t \\leq$ {t2:g}")
    fig.savefig(os.path.join(out, "fluctuations.png"), dpi=110)


def profiles(runs, out, windows):
    """The window means of phi(z), phi_c(z) and v_x(z) of one run, one curve per window:
    where in the pile a change of the flow sits (which layers densified, where the shear
    went). Also prints, per window, the mean kinetic energy and layer order."""
    (r,) = runs
    order = r.order()
    fig, axes = plt.subplots(1, 3, figsize=(12, 5.5), sharey=True, constrained_layout=True)
    for t1, t2 in windows:
        w = r.window(t1, t2)
        kw = (r.ke_t >= t1) & (r.ke_t <= t2)
        label = f"{t1:g}-{t2:g}"
        for ax, field in zip(axes, (r.phi, r.phi_c, r.vx)):
            ax.plot(np.nanmean(field[w], axis=0), r.z, lw=1.0, label=label)
        h = np.nanmean(r.h[w])
        print(f"{r.label} {label}: {w.sum()} samples, kinetic energy {np.mean(r.ke[kw]):.4g}, "
              f"order {np.nanmean(order[w]):.3f}, H {h:.3g}, "
              f"v_x at H {np.interp(h, r.z, np.nanmean(r.vx[w], axis=0)):.3g}")
        bands(r, w, h)
    for ax, name in zip(axes, ("$\\phi$", "$\\phi_c$", "$v_x$ [$\\sqrt{gd}$]")):
        ax.set_xlabel(name)
    axes[0].set_ylabel("$z$ [$d$]")
    axes[0].set_ylim(0.0, 1.3 * np.nanmax(r.h))  # above it only ballistic fines
    axes[0].legend(title="$t$ window")
    fig.suptitle(f"{r.label} ($\\alpha$ = {r.alpha:g}): window means")
    fig.savefig(os.path.join(out, f"profiles_{r.label}.png"), dpi=110)


def band_numbers(r, w, h, fine_below=0.55):
    """Where the shear sits in the layered bulk (3d < z < 0.6 H, above the base's fines and
    below the pure-coarse top) over the samples w: the window-mean v_x's rise across the
    fine-rich bands (phi_c < fine_below) and across the whole bulk, the bands' and the bulk's
    thickness, the bands' mean phi and phi_c (coarse entering them loosens the layers'
    order), and the mean shear rate dv_x/dz in each kind of layer."""
    pc, ph, vx = (np.nanmean(f[w], axis=0) for f in (r.phi_c, r.phi, r.vx))
    dz = r.z[1] - r.z[0]
    shear = np.gradient(vx, dz)
    bulk = (r.z > 3.0) & (r.z < 0.6 * h) & np.isfinite(pc)
    fine = bulk & (pc < fine_below)
    coarse = bulk & ~fine
    dv_fine, dv_bulk = shear[fine].sum() * dz, shear[bulk].sum() * dz
    return dict(top=0.6 * h, dv_bulk=dv_bulk, dv_fine=dv_fine, share=dv_fine / dv_bulk,
                fine_d=fine.sum() * dz, bulk_d=bulk.sum() * dz, phi=ph[fine].mean(),
                phi_c=pc[fine].mean(), shear_fine=dv_fine / (fine.sum() * dz),
                shear_coarse=(dv_bulk - dv_fine) / (coarse.sum() * dz))


def bands(r, w, h):
    b = band_numbers(r, w, h)
    print(f"  bulk 3d-{b['top']:.1f}d: v_x rises by {b['dv_bulk']:.2f}, {b['dv_fine']:.2f} of it "
          f"({100 * b['share']:.0f} %) across the fine-rich bands ({b['fine_d']:.1f}d "
          f"of {b['bulk_d']:.1f}d; phi {b['phi']:.3f}, phi_c {b['phi_c']:.3f}); "
          f"shear rate {b['shear_fine']:.3f} there, {b['shear_coarse']:.3f} in the coarse-rich layers")


def band_series(runs, out, t1, t2, step=50.0):
    """The fine-rich bands against time, in windows of `step` tau from t1: the kinetic
    energy and the layers' order beside the bands' phi and phi_c and the share of the bulk's
    shear they carry (band_numbers). Shows what changes first when a layered flow speeds up
    or slows down. Prints one line per window."""
    (r,) = runs
    order = r.order()
    t2 = min(t2, r.t[-1])
    rows = []
    for a in np.arange(t1, t2 - step + 1e-9, step):
        w = r.window(a, a + step)
        kw = (r.ke_t >= a) & (r.ke_t <= a + step)
        h = np.nanmean(r.h[w])
        b = band_numbers(r, w, h)
        rows.append((a + step / 2, np.mean(r.ke[kw]), np.nanmean(order[w]), b["phi"],
                     b["phi_c"], b["share"], b["shear_fine"]))
        print(f"{a:g}-{a + step:g}: kinetic energy {rows[-1][1]:.4g}, order {rows[-1][2]:.3f}, "
              f"bands phi {b['phi']:.3f} phi_c {b['phi_c']:.3f}, {100 * b['share']:.0f} % of the "
              f"bulk's shear at {b['shear_fine']:.3f} (coarse-rich layers {b['shear_coarse']:.3f})")
    c = np.array(rows).T
    fig, axes = plt.subplots(4, 1, figsize=(7, 9), sharex=True, constrained_layout=True)
    axes[0].plot(c[0], c[1], "o-", ms=3)
    axes[0].set_ylabel("kinetic energy [$\\rho g d^4$]")
    axes[1].plot(c[0], c[2], "o-", ms=3)
    axes[1].set_ylabel("layer order $\\Lambda$")
    axes[2].plot(c[0], c[3], "o-", ms=3, label="$\\phi$")
    axes[2].plot(c[0], c[4], "s-", ms=3, label="$\\phi_c$")
    axes[2].set_ylabel("fine-rich bands")
    axes[2].legend()
    axes[3].plot(c[0], 100 * c[5], "o-", ms=3)
    axes[3].set_ylabel("their share of the\nbulk's $v_x$ rise [%]")
    axes[3].set_xlabel(f"$t$ [$\\sqrt{{d/g}}$], {step:g} $\\tau$ windows")
    fig.suptitle(f"{r.label} ($\\alpha$ = {r.alpha:g}): the fine-rich bands ($\\phi_c$ < 0.55, "
                 "3d < z < 0.6 H)")
    fig.savefig(os.path.join(out, f"bands_{r.label}.png"), dpi=110)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("what", choices=["bursts", "bracket", "stiffness", "fluctuations", "profiles",
                                    "bands"])
    p.add_argument("runs", nargs="+", help="LABEL=PROFILES_H5")
    p.add_argument("-o", "--output", default=os.path.dirname(os.path.abspath(__file__)))
    p.add_argument("--from", dest="t1", type=float, default=0.0)
    p.add_argument("--to", dest="t2", type=float, default=np.inf)
    p.add_argument("--lag", type=float, default=10.0, help="tau over which rises are taken")
    p.add_argument("--window", type=float, default=200.0,
                   help="bracket: the last tau both starts reached, over which they are compared")
    p.add_argument("--windows", default="",
                   help="profiles: comma-separated T1:T2 windows, e.g. 1400:1450,1750:1800")
    a = p.parse_args()
    os.makedirs(a.output, exist_ok=True)
    runs = runs_of(a.runs)
    {"bursts": lambda: bursts(runs, a.output),
     "bracket": lambda: bracket(runs, a.output, a.window),
     "stiffness": lambda: stiffness(runs, a.output, a.t1, a.t2),
     "fluctuations": lambda: fluctuations(runs, a.output, a.t1, a.t2, a.lag),
     "bands": lambda: band_series(runs, a.output, a.t1, a.t2),
     "profiles": lambda: profiles(runs, a.output, [tuple(float(x) for x in w.split(":"))
                                                   for w in a.windows.split(",") if w])}[a.what]()


if __name__ == "__main__":
    main()
