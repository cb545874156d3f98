#!/usr/bin/python3
"""Independent check of a chute profiles file with h5py.

Usage: check_profiles_h5.py FILE [--require-summary]

Asserts the layout documented in storage/profiles_h5.hpp: root attributes, the grids,
every profile and series dataset with consistent shapes, units on every dataset and
physically sensible values. Exits 0 if all hold, 1 with the failures listed otherwise.
"""
import argparse
import sys

import h5py
import numpy as np

ROOT_ATTRS = [
    "format", "format_version", "run_id", "alpha", "coarse_mass_fraction", "angle_deg",
    "phi0", "box_lx", "box_ly", "dt", "profile_every", "kinetic_energy_every",
    "average_window", "z_min", "z_max", "bin_width", "variance_bin_width", "include_frozen",
    "length_unit", "time_unit", "binning", "frozen_base", "manifest", "code_version",
    "mass_unit", "energy_unit",
]
FINE_GRID = ["phi", "phi_fine", "phi_coarse", "phi_c", "vx", "vy", "vz", "shear_rate"]
VARIANCE_GRID = ["weight_fine", "weight_coarse", "var_fine", "var_fine_x", "var_fine_y",
                 "var_fine_z", "var_coarse", "var_coarse_x", "var_coarse_y", "var_coarse_z"]
SERIES = ["step", "time", "flow_height", "com_fine", "com_coarse", "segregation_index",
          "segregation_index_normalized"]
ENERGY = ["step", "time", "translational", "rotational", "total"]
BURSTS = ["start_step", "peak_step", "end_step", "start_time", "peak_time", "end_time",
          "peak_energy", "baseline_energy", "flow_height_start", "flow_height_end",
          "flow_height_max", "delta_flow_height"]


def text(value):
    """Strings are variable-length UTF-8: h5py gives str (bytes would be a regression)."""
    return value if isinstance(value, str) else None


class Checker:
    def __init__(self):
        self.failures = []

    def that(self, condition, message):
        if not condition:
            self.failures.append(message)
        return condition

    def dataset(self, f, path, shape=None):
        if not self.that(path in f and isinstance(f[path], h5py.Dataset), f"missing {path}"):
            return None
        ds = f[path]
        self.that("units" in ds.attrs, f"{path} has no units attribute")
        if shape is not None:
            self.that(ds.shape == shape, f"{path} has shape {ds.shape}, expected {shape}")
        return ds[()]


def check(path, require_summary):
    c = Checker()
    with h5py.File(path, "r") as f:
        for name in ROOT_ATTRS:
            c.that(name in f.attrs, f"root attribute {name} missing")
        if c.failures:
            return c.failures
        c.that(text(f.attrs["format"]) == "chute-profiles", "format is not chute-profiles")
        c.that(text(f.attrs["run_id"]) and len(f.attrs["run_id"]) > 0, "run_id not a str")
        width = float(f.attrs["bin_width"])
        z = c.dataset(f, "grid/z")
        edges = c.dataset(f, "grid/z_edges")
        zv = c.dataset(f, "grid/zv")
        if z is None or edges is None or zv is None:
            return c.failures
        n, nv = len(z), len(zv)
        c.that(len(edges) == n + 1, "z_edges is not one longer than z")
        c.that(np.allclose(np.diff(edges), width), "z_edges not spaced by bin_width")
        c.that(np.allclose(z, 0.5 * (edges[1:] + edges[:-1])), "z not the bin centres")
        c.that(edges[-1] >= float(f.attrs["z_max"]) - 1e-9, "grid does not reach z_max")

        steps = c.dataset(f, "profiles/step")
        t = len(steps)
        time = c.dataset(f, "profiles/time", (t,))
        c.that(np.all(np.diff(steps.astype(np.int64)) > 0), "profile steps not increasing")
        # time is the nominal flow time (since the tilt), step the engine's nearest step
        # (settling included): they agree to half a step where the file records the offset.
        dt = float(f.attrs["dt"])
        c.that(t == 0 or time[0] >= -1e-9, "negative sample time")
        start = int(f.attrs.get("flow_start_step", 0))
        if start > 0 and t > 0:
            c.that(np.all(np.abs(time - (steps.astype(np.int64) - start) * dt) <= 0.5 * dt + 1e-12),
                   "time is more than half a step from (step - flow_start_step) * dt")
        for name in FINE_GRID:
            c.dataset(f, f"profiles/{name}", (t, n))
        for name in VARIANCE_GRID:
            c.dataset(f, f"profiles/{name}", (t, nv))
        phi = f["profiles/phi"][()]
        c.that(np.all((phi >= 0) & (phi <= 1)), "phi outside [0, 1]")
        phi_c = f["profiles/phi_c"][()]
        c.that(np.all(np.isnan(phi_c) == (phi == 0)), "phi_c is NaN exactly where phi == 0")
        ok = ~np.isnan(phi_c)
        c.that(np.all((phi_c[ok] >= -1e-12) & (phi_c[ok] <= 1 + 1e-12)), "phi_c outside [0, 1]")
        parts = f["profiles/phi_fine"][()] + f["profiles/phi_coarse"][()]
        c.that(np.allclose(parts, phi, rtol=1e-12, atol=1e-15), "phi != phi_fine + phi_coarse")
        var = f["profiles/var_fine"][()]
        xyz = sum(f[f"profiles/var_fine_{a}"][()] for a in "xyz")
        c.that(np.allclose(var[~np.isnan(var)], xyz[~np.isnan(var)]), "var_fine != sum of parts")

        for name in SERIES:
            c.dataset(f, f"series/{name}", (t,))
        if t > 0:
            si = f["series/segregation_index"][()]
            sin = f["series/segregation_index_normalized"][()]
            c.that(np.allclose(sin, si / si[0]), "normalized index != index / index[0]")
            height = f["series/flow_height"][()]
            c.that(np.all((height > 0) & (height <= edges[-1])), "flow height outside the grid")
            c.that(np.all(np.abs(si) <= 1.5), "segregation index far outside [-1, 1]")

        k = len(f["kinetic_energy/step"])
        for name in ENERGY:
            c.dataset(f, f"kinetic_energy/{name}", (k,))
        if k > 0:
            e = f["kinetic_energy"]
            c.that(np.allclose(e["total"][()], e["translational"][()] + e["rotational"][()]),
                   "kinetic energy total != translational + rotational")

        if "summary" in f:
            s = f["summary"]
            for name in FINE_GRID + ["phi_c_window"]:
                c.dataset(f, f"summary/{name}", (n,))
            for name in VARIANCE_GRID:
                c.dataset(f, f"summary/{name}", (nv,))
            for name in ["window_start_time", "window_end_time", "samples", "flow_height"]:
                c.that(name in s.attrs, f"summary attribute {name} missing")
            b = s["bagnold"]
            for name in ["amplitude", "flow_height", "phi0", "angle_deg", "residual_rms",
                         "r_squared", "points"]:
                c.that(name in b.attrs, f"bagnold attribute {name} missing")
            c.dataset(f, "summary/bagnold/vx_fit", (n,))
            nb = len(s["bursts/start_step"])
            for name in BURSTS:
                c.dataset(f, f"summary/bursts/{name}", (nb,))
            if "rdf" in s:
                nr = len(s["rdf/r"])
                for name in ["r", "r_normalized", "g_cc", "pair_count", "ideal_count"]:
                    c.dataset(f, f"summary/rdf/{name}", (nr,))
                alpha = float(f.attrs["alpha"])
                c.that(np.allclose(s["rdf/r_normalized"][()], s["rdf/r"][()] / (1 + alpha)),
                       "rdf r_normalized != r / (1 + alpha)")
        else:
            c.that(not require_summary, "no /summary group")
    return c.failures


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file")
    parser.add_argument("--require-summary", action="store_true")
    args = parser.parse_args()
    failures = check(args.file, args.require_summary)
    for message in failures:
        print(f"check_profiles_h5: {args.file}: {message}", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
