#!/usr/bin/python3
"""A profiles file read as a physicist would, without Chute's source: xarray + h5netcdf.

Usage: check_profiles_xarray.py FILE [--parent RUN_ID]

Asserts (issue 14): xarray.open_dataset(FILE, group="profiles", engine="h5netcdf") gives
phi, phi_c and vx as (time, z) arrays and the variances as (time, z_variance), with
coordinate values and units; the series, kinetic-energy, grid and summary groups open the
same way; root strings are str in h5py; the manifest text's SHA-256 is the run id; sample
times are the nominal times k * profile_every. With --parent, the file names that parent.
Exits 0 if all hold, 1 with the failures listed otherwise.
"""
import argparse
import hashlib
import sys

import h5py
import numpy as np
import xarray as xr


class Checker:
    def __init__(self):
        self.failures = []

    def that(self, condition, message):
        if not condition:
            self.failures.append(message)
        return condition


def open_group(c, path, group):
    try:
        return xr.open_dataset(path, group=group, engine="h5netcdf")
    except Exception as e:  # noqa: BLE001 - any failure to open is the finding
        c.that(False, f"xarray cannot open group {group}: {type(e).__name__}: {e}")
        return None


def check(path, parent):
    c = Checker()
    with h5py.File(path, "r") as f:
        attrs = f.attrs
        for name in ["run_id", "manifest", "code_version", "format", "energy_unit"]:
            c.that(isinstance(attrs.get(name), str), f"root attribute {name} is not a str")
        if c.failures:
            return c.failures
        manifest = attrs["manifest"]
        c.that(hashlib.sha256(manifest.encode()).hexdigest() == attrs["run_id"],
               "SHA-256 of the manifest attribute is not the run id")
        c.that(manifest.startswith("chute canonical manifest"), "manifest is not canonical text")
        c.that("[code]" in manifest and len(attrs["code_version"]) > 0, "no code version")
        if parent:
            c.that(attrs.get("parent_run") == parent, f"parent_run is not {parent}")
            c.that("[fork]" in manifest, "a fork's manifest lacks its [fork] part")
        else:
            c.that("parent_run" not in attrs, "a run that is no fork names a parent")
        every = float(attrs["profile_every"])
        dt = float(attrs["dt"])

    p = open_group(c, path, "profiles")
    if p is None:
        return c.failures
    with p:
        for name in ["phi", "phi_c", "vx"]:
            c.that(name in p.data_vars, f"profiles has no variable {name}")
            if name in p.data_vars:
                c.that(p[name].dims == ("time", "z"), f"{name} dims {p[name].dims}")
        c.that(p["var_fine"].dims == ("time", "z_variance"), f"var_fine dims {p['var_fine'].dims}")
        for coord in ["time", "z", "z_variance"]:
            c.that(coord in p.coords, f"profiles has no coordinate {coord}")
        if c.failures:
            return c.failures
        c.that(p["phi"].attrs.get("units") == "1", "phi units")
        c.that(p["vx"].attrs.get("units") == "sqrt(g d)", "vx units")
        c.that(p["z"].attrs.get("units") == "d", "z units")
        c.that(p["time"].attrs.get("units") == "sqrt(d/g)", "time units")
        z = p["z"].values
        c.that(len(z) == p["phi"].shape[1] and np.all(np.diff(z) > 0), "z is not the bin centres")
        t = p["time"].values
        c.that(len(t) == p["phi"].shape[0] and len(t) > 1, "time is not the sample axis")
        # Nominal times: exactly k * profile_every as the manifest names them, and each
        # within half a step of its engine step's time.
        k = np.round(t / every)
        c.that(np.allclose(t, k * every, rtol=0, atol=1e-12 * max(1.0, t[-1])),
               f"times are not k * profile_every: {t}")
        steps = p["step"].values.astype(np.int64)
        c.that(np.all(np.abs((steps - steps[0]) * dt - (t - t[0])) <= dt + 1e-12),
               "a time is more than a step from its engine step")
        # Coordinates select: the profile at the last time, by label.
        last = p["phi_c"].sel(time=t[-1])
        c.that(last.dims == ("z",), "selecting one time does not leave a z profile")

    for group, variable, dims in [("series", "segregation_index", ("time",)),
                                  ("kinetic_energy", "total", ("time",)),
                                  ("grid", "z_edges", ("z_edges",)),
                                  ("summary", "phi_c", ("z",)),
                                  ("summary", "var_coarse", ("z_variance",)),
                                  ("summary/bagnold", "vx_fit", ("z",)),
                                  ("summary/bursts", "peak_energy", ("burst",))]:
        ds = open_group(c, path, group)
        if ds is None:
            continue
        with ds:
            if c.that(variable in ds.variables, f"{group} has no {variable}"):
                c.that(ds[variable].dims == dims, f"{group}/{variable} dims {ds[variable].dims}")
                c.that("units" in ds[variable].attrs, f"{group}/{variable} has no units")
            if group == "kinetic_energy":
                c.that(ds["total"].attrs.get("units") == "rho g d^4", "kinetic energy units")
            if group == "summary":
                c.that("z" in ds.coords, "summary has no z coordinate")
                c.that(ds.attrs.get("steady") in (0, 1), "summary has no steady flag")
                for name in ["steady_kinetic_energy_change", "steady_flow_height_change"]:
                    c.that(name in ds.attrs, f"summary attribute {name} missing")
    return c.failures


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file")
    parser.add_argument("--parent")
    args = parser.parse_args()
    failures = check(args.file, args.parent)
    for message in failures:
        print(f"check_profiles_xarray: {args.file}: {message}", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
