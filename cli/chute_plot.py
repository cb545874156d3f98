#!/usr/bin/python3
"""Plot a chute run's profiles the way the paper shows them.

Usage: chute_plot.py RUN_DIR_OR_H5 [-o OUTDIR]

Reads the run's HDF5 profile file (layout: storage/profiles_h5.hpp) and writes PNGs:
  phi_c.png               coarse share phi_c(z), its rolling mean over 2d(1 + alpha), and
                          phi_c(z) at the start of flow
  phi.png                 packing density phi(z), phi0 marked
  vx.png                  flow speed v_x(z) with the least-squares Bagnold profile
  shear_rate.png          dv_x/dz over the flowing layer up to 0.9 H, with Bagnold's
  velocity_variance.png   fine and coarse <dv^2>(z) over the flowing layer up to 0.8 H
  segregation_index.png   2 (COM_c - COM_f) / H vs t, and normalized by its start value
  kinetic_energy.png      kinetic energy and H vs t: the bursts, the averaging window
                          shaded, the steady-state fit drawn over it
  rdf.png                 g_cc vs r / ((1 + alpha) d), if the run stored one
  spacetime.png           space-time maps (z against t) of phi, phi_c, v_x and the granular
                          temperature (area-weighted mean of the fine and coarse <dv^2>/3),
                          H drawn over them; bursts shaded by their start and end and their
                          onset height marked (for a slice: the bursts it covers)
and prints each path. The bursts drawn are those of Chute's burst catalogue (`chute bursts`),
passed as --burst START:PEAK:END:ONSET_Z; without any, the summary's. Every number drawn that Chute computes (the time average, H, the
rolling mean of phi_c, the Bagnold fit, the steady-state test, the bursts) is read from
/summary, never recomputed here: for a run still in progress `chute plot` first writes a
copy of the file with the summary Chute computes from the samples so far. A file with no
/summary is refused. A window that is not steady says so in the title of every averaged
profile.

The base layer (below the lowest bin where phi reaches 0.35: the mobile particles between
the frozen base spheres) is left out of the derivative and variance profiles and marked
grey: there phi is small, so dv_x/dz and the variances there are noise that would set the
axis range and squash the flowing layer's profile into a line.
"""
import argparse
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display

import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

FINE = "tab:red"     # the paper's colours: mobile fines red, coarse blue
COARSE = "tab:blue"


def text(value):
    return value.decode() if isinstance(value, (bytes, np.bytes_)) else str(value)


def find_h5(arg):
    """The profile file: the argument itself, or profiles.h5 / the only .h5 in a run dir."""
    if os.path.isfile(arg):
        return arg
    if not os.path.isdir(arg):
        sys.exit(f"chute_plot: {arg}: no such file or directory")
    preferred = os.path.join(arg, "profiles.h5")
    if os.path.isfile(preferred):
        return preferred
    found = sorted(os.path.join(dp, f) for dp, _, fs in os.walk(arg) for f in fs
                   if f.endswith(".h5"))
    if len(found) == 1:
        return found[0]
    if not found:
        sys.exit(f"chute_plot: no .h5 profile file under {arg}")
    sys.exit(f"chute_plot: several .h5 files under {arg}; name one: " + ", ".join(found))




def base_top(phi, z, threshold=0.35):
    """Lower edge of the flowing layer: the lowest bin centre with phi >= 0.35."""
    dense = np.nonzero(phi >= threshold)[0]
    return float(z[dense[0]]) if len(dense) else float(z[0])




def data_limits(values, margin=0.08):
    """x-limits spanning the finite values shown (the base layer already left out, so
    what remains is the flow's, the basal shear layer included), and 0, with a margin."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if not len(v):
        return None
    lo, hi = v.min(), v.max()
    lo, hi = min(lo, 0.0), max(hi, 0.0)
    pad = margin * (hi - lo) if hi > lo else 1.0
    return lo - pad, hi + pad






class Run:
    """Everything the figures need: the samples, and Chute's numbers from /summary."""

    def __init__(self, path, catalogue=None):
        self.path = path
        with h5py.File(path, "r") as f:
            a = f.attrs
            self.run_id = text(a["run_id"])
            self.alpha = float(a["alpha"])
            self.fc = float(a["coarse_mass_fraction"])
            self.angle = float(a["angle_deg"])
            self.phi0 = float(a["phi0"])
            self.window = float(a["average_window"])
            self.dt = float(a["dt"])
            self.z = f["grid/z"][()]
            self.edges = f["grid/z_edges"][()]
            self.zv = f["grid/zv"][()]
            self.t = f["profiles/time"][()]
            self.series = {k: f[f"series/{k}"][()] for k in
                           ["flow_height", "segregation_index", "segregation_index_normalized"]}
            # The first sample (start of flow), drawn beside the average to show the change.
            self.phi_c_start = f["profiles/phi_c"][0] if len(self.t) else None
            e = f["kinetic_energy"]
            self.ke = {k: e[k][()] for k in ["time", "translational", "rotational", "total"]}
            # Space-time maps: every sample's profile (time x z).
            self.maps = {k: f[f"profiles/{k}"][()] for k in ["phi", "phi_c", "vx", "var_fine",
                                                             "var_coarse", "weight_fine",
                                                             "weight_coarse"]}
            self.bursts = None
            self.rdf = None
            if "summary" not in f:
                sys.exit(f"chute_plot: {path} has no /summary yet; `chute plot RUN` writes "
                         "a copy with the summary Chute computes from the samples so far")
            self._from_summary(f["summary"])
        if catalogue is not None:
            self.bursts = catalogue

    def _from_summary(self, s):
        names = ["phi", "phi_c", "phi_c_window", "vx", "shear_rate", "var_fine", "var_coarse",
                 "weight_fine", "weight_coarse"]
        self.avg = {k: s[k][()] for k in names}
        self.h = float(s.attrs["flow_height"])
        self.samples = int(s.attrs["samples"])
        self.span = (float(s.attrs["window_start_time"]), float(s.attrs["window_end_time"]))
        self.rolling = float(s.attrs["rolling_width"])
        b = s["bagnold"]
        self.amplitude = float(b.attrs["amplitude"])
        self.r2 = float(b.attrs["r_squared"])
        self.vx_fit = b["vx_fit"][()]
        bu = s["bursts"]
        self.bursts = {k: bu[k][()] for k in ["start_time", "peak_time", "end_time",
                                               "peak_energy", "delta_flow_height"]}
        if "rdf" in s:
            self.rdf = {k: s[f"rdf/{k}"][()] for k in ["r", "r_normalized", "g_cc"]}
        if "steady" not in s.attrs:
            sys.exit(f"chute_plot: {self.path}: the summary lacks the steady-state test "
                     "(format_version 1); `chute plot RUN` adds the one Chute computes")
        a = s.attrs
        self.steady = {"steady": bool(a["steady"]), "span": float(a["steady_span"])}
        for series in ("kinetic_energy", "flow_height"):
            self.steady[series] = {k: float(a[f"steady_{series}_{k}"])
                                   for k in ("slope", "mean", "change")}
            self.steady[series]["tolerance"] = float(a[f"steady_{series}_tolerance"])

    def steady_text(self):
        s = self.steady
        ke, fh = s["kinetic_energy"], s["flow_height"]
        verdict = "steady" if s["steady"] else "NOT steady"
        return (f"window {verdict}: fitted change across it KE {100 * ke['change']:+.1f} % "
                f"(tolerance {100 * ke['tolerance']:g} %), H {100 * fh['change']:+.2f} % "
                f"({100 * fh['tolerance']:g} %)")

    def title(self):
        rid = self.run_id if len(self.run_id) <= 16 else self.run_id[:12] + "..."
        # A replayed window lives in runs/<id>/slices/FROM-TO.h5 (steps).
        parent, name = os.path.split(os.path.abspath(self.path))
        what = f"slice {name[:-3]} of run" if os.path.basename(parent) == "slices" else "run"
        return (f"{what} {rid}: $\\alpha$ = {self.alpha:g}, $f_c$ = {self.fc:g}, "
                f"$\\theta$ = {self.angle:g}$^\\circ$")

    def average_label(self):
        # The summary's window is start < t <= end.
        label = (f"average of {self.samples} samples, "
                 f"{self.span[0]:g} < t $\\leq$ {self.span[1]:g}")
        if not self.steady["steady"]:
            label += ": NOT steady"
        return label


def profile_axes(run, xlabel, z_max_fraction=1.05):
    fig, ax = plt.subplots(figsize=(5.0, 6.0), constrained_layout=True)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("$z / H$")
    ax.set_ylim(0.0, z_max_fraction)
    ax.set_title(run.title() + "\n" + run.average_label(), fontsize=9)
    ax.grid(alpha=0.3)
    return fig, ax


def save(fig, outdir, name, written):
    path = os.path.join(outdir, name)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    written.append(path)


def plot_phi_c(run, outdir, written):
    fig, ax = profile_axes(run, "$\\phi_c$")
    zh = run.z / run.h
    if run.phi_c_start is not None:
        h0 = run.series["flow_height"][0]
        ax.plot(run.phi_c_start, run.z / h0, color="gray", ls="--", lw=0.8,
                label=f"$\\phi_c(z)$ at $t$ = {run.t[0]:g} "
                      f"({'start of flow' if run.t[0] == 0 else 'first sample'})")
    ax.plot(run.avg["phi_c"], zh, color=COARSE, lw=0.8, label="$\\phi_c(z)$, averaged")
    ax.plot(run.avg["phi_c_window"], zh, color="k", lw=1.6,
            label=f"rolling mean, width $2d(1+\\alpha)$ = {run.rolling:g}$d$")
    ax.set_xlim(-0.02, 1.02)
    ax.legend(loc="lower right", fontsize=8)
    save(fig, outdir, "phi_c.png", written)


def plot_phi(run, outdir, written):
    fig, ax = profile_axes(run, "$\\phi$")
    ax.plot(run.avg["phi"], run.z / run.h, color="k", lw=0.8, label="$\\phi(z)$")
    ax.axvline(run.phi0, color="gray", ls=":", lw=1.5, label=f"$\\phi_0$ = {run.phi0:g}")
    ax.axvline(0.35, color="gray", ls="--", lw=0.8, label="0.35 (defines $H$)")
    ax.set_xlim(0.0, 1.0)
    ax.legend(loc="lower left", fontsize=8)
    save(fig, outdir, "phi.png", written)


def plot_vx(run, outdir, written):
    fig, ax = profile_axes(run, "$v_x$ [$\\sqrt{gd}$]")
    zh = run.z / run.h
    ax.plot(run.avg["vx"], zh, color="k", lw=1.0, label="$v_x(z)$")
    ax.plot(run.vx_fit, zh, color="tab:green", ls="--", lw=1.5,
            label=f"Bagnold, $A_{{Bag}}$ = {run.amplitude:.4g} $d^{{-1}}$, $R^2$ = {run.r2:.4f}")
    # The x range of what is drawn (z <= 1.05 H): the few fast particles in the dilute
    # bins above it would otherwise stretch the axis.
    limits = data_limits(run.avg["vx"][zh <= 1.05], margin=0.04)
    if limits:
        ax.set_xlim(*limits)
    ax.legend(loc="upper left", fontsize=8)
    save(fig, outdir, "vx.png", written)


def mark_base(ax, run, base):
    """Grey band over the base layer left out of a profile."""
    if base > run.z[0]:
        ax.axhspan(0.0, base / run.h, color="0.85", zorder=0,
                   label=f"base layer, $\\phi$ < 0.35 (z < {base:.2f}$d$): not shown")


def plot_shear_rate(run, outdir, written):
    fig, ax = profile_axes(run, "$\\dot\\gamma = dv_x/dz$ [$\\sqrt{g/d}$]", 0.9)
    zh = run.z / run.h
    base = base_top(run.avg["phi"], run.z)
    # The paper omits the top 10 % to show the bulk; the base layer is noise (see above).
    bulk = (zh <= 0.9) & (run.z >= base)
    ax.plot(run.avg["shear_rate"][bulk], zh[bulk], color="k", lw=0.6, label="$dv_x/dz$")
    scale = run.amplitude * math.sqrt(run.phi0 * run.h * math.sin(math.radians(run.angle)))
    model = scale * np.sqrt(np.clip(1.0 - zh[bulk], 0.0, 1.0))
    ax.plot(model, zh[bulk], color="tab:green",
            ls=":", lw=1.8, label="Bagnold $A\\sqrt{\\phi_0 g H \\sin\\theta}(1-z/H)^{1/2}$")
    mark_base(ax, run, base)
    limits = data_limits(np.concatenate([run.avg["shear_rate"][bulk], model]))
    if limits:
        ax.set_xlim(*limits)
    ax.legend(loc="best", fontsize=8)
    save(fig, outdir, "shear_rate.png", written)


def plot_variance(run, outdir, written):
    fig, ax = profile_axes(run, "$\\langle \\delta v^2 \\rangle$ [$gd$], x + y + z", 0.8)
    zh = run.zv / run.h
    base = base_top(run.avg["phi"], run.z)
    low = (zh <= 0.8) & (run.zv >= base)  # the paper's Fig. 11 range, away from the surface
    shown = []
    for species, colour in (("fine", FINE), ("coarse", COARSE)):
        w = run.avg[f"weight_{species}"]
        # A bin where the species holds under 5 % of its largest share is a handful of
        # particle slices: its variance is not a property of the flow.
        present = low & (w >= 0.05 * np.nanmax(w)) if np.nanmax(w) > 0 else low & False
        v = np.where(present, run.avg[f"var_{species}"], np.nan)
        ax.plot(v[low], zh[low], color=colour, marker=".", lw=1.0, label=species)
        shown.append(v[low])
    mark_base(ax, run, base)
    values = np.concatenate(shown)
    values = values[np.isfinite(values) & (values > 0)]
    # Linear where the data allow (the paper's Fig. 11), log only over a wide range.
    if len(values) and values.max() / values.min() > 30:
        ax.set_xscale("log")
    elif len(values):
        ax.set_xlim(0.0, 1.08 * values.max())
    ax.legend(loc="best", fontsize=8)
    save(fig, outdir, "velocity_variance.png", written)


def plot_segregation(run, outdir, written):
    fig, ax = plt.subplots(figsize=(7.0, 4.0), constrained_layout=True)
    raw = run.series["segregation_index"]
    ax.plot(run.t, raw, color="k", marker="o", ms=3, label="$2(COM_c - COM_f)/H$")
    # The paper normalizes by the value at the start of flow, which its stacked piles make
    # close to +1; from a mixed start (index near 0) that ratio only magnifies noise.
    if len(raw) and abs(raw[0]) >= 0.2:
        ax.plot(run.t, run.series["segregation_index_normalized"], color="gray", ls="--",
                lw=1.0, label=f"normalized to its $t$ = 0 value ({raw[0]:.3f})")
    elif len(raw):
        ax.plot([], [], " ", label=f"not normalized: its $t$ = 0 value is {raw[0]:.3f}")
    ax.axhline(0.0, color="gray", lw=0.5)
    ax.set_xlabel("$t$ [$\\sqrt{d/g}$]")
    ax.set_ylabel("segregation index")
    ax.set_ylim(-1.1, 1.1)
    ax.set_title(run.title(), fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, outdir, "segregation_index.png", written)


def plot_energy(run, outdir, written):
    fig, (ax, axh) = plt.subplots(2, 1, figsize=(8.0, 6.0), sharex=True,
                                  constrained_layout=True, height_ratios=[2, 1])
    ke = run.ke
    ax.plot(ke["time"], ke["total"], color="k", lw=0.7, label="total")
    ax.plot(ke["time"], ke["rotational"], color="tab:purple", lw=0.6, label="rotational")
    n = 0 if run.bursts is None else len(run.bursts["start_time"])
    t0, t1 = (ke["time"][0], ke["time"][-1]) if len(ke["time"]) else (0.0, 0.0)
    for i in range(n):
        b = run.bursts
        if b["end_time"][i] < t0 or b["start_time"][i] > t1:
            continue  # a slice shows the bursts it covers
        for a in (ax, axh):
            a.axvspan(b["start_time"][i], b["end_time"][i], color="tab:orange", alpha=0.3,
                      label="burst" if (i == 0 and a is ax) else None)
        if "peak_energy" in b:  # the summary's bursts carry their peak and swelling
            ax.plot(b["peak_time"][i], b["peak_energy"][i], "v", color="tab:orange")
            ax.annotate(f"$\\Delta H$ = {b['delta_flow_height'][i]:+.2f}",
                        (b["peak_time"][i], b["peak_energy"][i]), textcoords="offset points",
                        xytext=(4, 4), fontsize=7)
    # The averaging window and the steady-state fits over it: what "time-averaged" means.
    lo, hi = run.span
    st = run.steady
    for a, series in ((ax, "kinetic_energy"), (axh, "flow_height")):
        a.axvspan(lo, hi, color="tab:green", alpha=0.12,
                  label="averaging window" if a is ax else None)
        f = st[series]
        if math.isfinite(f["slope"]):
            centre = 0.5 * (lo + hi)
            tt = np.array([lo, hi])
            a.plot(tt, f["mean"] + f["slope"] * (tt - centre), color="tab:green", lw=2.0,
                   label=(f"fit over the window: {100 * f['change']:+.1f} % across it"
                          if a is ax else None))
    ax.set_ylabel("kinetic energy [$\\rho g d^4$]")
    # Linear, so a drift of a few per cent (an accelerating flow) shows; the start of flow
    # from rest is cut at 1.3 x the largest value.
    finite = ke["total"][np.isfinite(ke["total"])]
    if len(finite):
        ax.set_ylim(0.0, 1.3 * finite.max())
    bursts = f": {n} bursts" if run.bursts is not None else ": bursts not yet detected"
    ax.set_title(run.title() + bursts + "\n" + run.steady_text(), fontsize=9,
                 color="k" if st["steady"] else "tab:red")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    axh.plot(run.t, run.series["flow_height"], color="k", marker=".", lw=1.0)
    axh.set_xlabel("$t$ [$\\sqrt{d/g}$]")
    axh.set_ylabel("$H$ [$d$]")
    axh.grid(alpha=0.3)
    save(fig, outdir, "kinetic_energy.png", written)


def plot_spacetime(run, outdir, written):
    if len(run.t) < 2:
        return
    m = run.maps
    wf, wc = m["weight_fine"], m["weight_coarse"]
    with np.errstate(invalid="ignore", divide="ignore"):
        temperature = (np.nan_to_num(m["var_fine"]) * wf + np.nan_to_num(m["var_coarse"]) * wc) \
            / (3.0 * (wf + wc))
    panels = [("phi", m["phi"], run.edges, "packing density $\\phi$", "viridis"),
              ("phi_c", m["phi_c"], run.edges, "coarse share $\\phi_c$", "coolwarm"),
              ("vx", m["vx"], run.edges, "$v_x$ [$\\sqrt{gd}$]", "magma"),
              ("T", temperature, None, "granular temperature $\\langle\\delta v^2\\rangle/3$ [$gd$]",
               "inferno")]
    fig, axes = plt.subplots(len(panels), 1, figsize=(10.0, 11.0), sharex=True,
                             constrained_layout=True)
    t = run.t
    t_edges = np.concatenate([[t[0] - 0.5 * (t[1] - t[0])], 0.5 * (t[1:] + t[:-1]),
                              [t[-1] + 0.5 * (t[-1] - t[-2])]])
    top = 1.3 * np.nanmax(run.series["flow_height"])
    for ax, (name, values, edges, label, cmap) in zip(axes, panels):
        if edges is None:  # the variance grid: edges from its centres
            zv = run.zv
            step = zv[1] - zv[0] if len(zv) > 1 else 1.0
            edges = np.concatenate([zv - 0.5 * step, [zv[-1] + 0.5 * step]])
        mesh = ax.pcolormesh(t_edges, edges, np.ma.masked_invalid(values.T), cmap=cmap,
                             shading="flat", rasterized=True)
        fig.colorbar(mesh, ax=ax, label=label, pad=0.01)
        ax.plot(t, run.series["flow_height"], color="w", lw=0.8, label="$H$")
        ax.set_ylim(0.0, top)
        ax.set_ylabel("$z$ [$d$]")
        n = 0 if run.bursts is None else len(run.bursts["start_time"])
        for i in range(n):
            b = run.bursts
            if b["end_time"][i] < t[0] or b["start_time"][i] > t[-1]:
                continue
            for x in (b["start_time"][i], b["end_time"][i]):
                ax.axvline(x, color="w", lw=0.8, ls="--")
            onset = b.get("onset_height")
            if onset is not None and math.isfinite(onset[i]):
                ax.plot(b["start_time"][i], onset[i], "*", color="cyan", ms=10,
                        label="onset height" if i == 0 else None)
    axes[0].set_title(run.title() + ": space-time maps", fontsize=9)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("$t$ [$\\sqrt{d/g}$]")
    save(fig, outdir, "spacetime.png", written)


def catalogue_bursts(texts):
    """--burst START:PEAK:END:ONSET_Z (ONSET_Z may be 'nan') as the bursts' columns."""
    if not texts:
        return None
    cols = {"start_time": [], "peak_time": [], "end_time": [], "onset_height": []}
    for text in texts:
        start, peak, end, onset = (float(x) for x in text.split(":"))
        for k, v in zip(cols, (start, peak, end, onset)):
            cols[k].append(v)
    return {k: np.array(v) for k, v in cols.items()}


def plot_rdf(run, outdir, written):
    if run.rdf is None:
        return
    fig, ax = plt.subplots(figsize=(6.0, 4.0), constrained_layout=True)
    ax.plot(run.rdf["r_normalized"], run.rdf["g_cc"], color=COARSE, lw=1.0)
    for k in (1.0, (2.0 + run.alpha) / (1.0 + run.alpha)):
        ax.axvline(k, color="gray", ls=":", lw=0.8)
    ax.axhline(1.0, color="gray", lw=0.5)
    ax.set_xlabel("$r / ((1 + \\alpha) d)$")
    ax.set_ylabel("$g_{cc}(r)$")
    ax.set_title(run.title() + "\ncoarse-coarse RDF (dotted: $(1+\\alpha)d$, $(2+\\alpha)d$)",
                 fontsize=9)
    ax.grid(alpha=0.3)
    save(fig, outdir, "rdf.png", written)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="run directory or its HDF5 profile file")
    parser.add_argument("-o", "--outdir", help="where to write the PNGs "
                        "(default: plots/ next to the profile file)")
    parser.add_argument("--burst", action="append", default=[],
                        help="a catalogued burst START:PEAK:END:ONSET_Z (repeatable)")
    args = parser.parse_args()
    path = find_h5(args.run)
    outdir = args.outdir or os.path.join(os.path.dirname(os.path.abspath(path)), "plots")
    os.makedirs(outdir, exist_ok=True)
    run = Run(path, catalogue_bursts(args.burst))
    if not (run.h > 0):
        sys.exit(f"chute_plot: {path}: no bin reaches phi >= 0.35, no flow height")
    written = []
    for plot in (plot_phi_c, plot_phi, plot_vx, plot_shear_rate, plot_variance,
                 plot_segregation, plot_energy, plot_spacetime, plot_rdf):
        plot(run, outdir, written)
    for p in written:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
