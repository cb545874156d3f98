#!/usr/bin/python3
"""Overlay two runs' time-averaged profiles, as computed by `chute diff`.

Usage: chute_diff_plot.py DIFF_JSON -o PNG

DIFF_JSON is what provenance/run/diff.cpp writes (write_diff_json): per field the two runs'
values aligned on z/H and on z. One row per field: left against z/H, right against z,
height upwards as in the paper's profile figures; the titles give the L2 (root mean
square) and maximum differences. This script only draws: every number comes from chute.
"""
import argparse
import json
import math

import matplotlib

matplotlib.use("Agg")  # files only, no display

import matplotlib.pyplot as plt  # noqa: E402

A_COLOUR = "tab:red"
B_COLOUR = "tab:blue"


def values(seq):
    return [math.nan if v is None else v for v in seq]


def fmt(v):
    return "n/a" if v is None else f"{v:.3g}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("diff_json")
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()
    with open(args.diff_json, encoding="utf-8") as f:
        report = json.load(f)
    a, b, fields = report["a"], report["b"], report["fields"]
    label_a = f"A {a['id'][:12]} (H {fmt(a['flow_height'])})"
    label_b = f"B {b['id'][:12]} (H {fmt(b['flow_height'])})"

    fig, axes = plt.subplots(len(fields), 2, figsize=(9, 3.2 * len(fields)), squeeze=False)
    for row, field in enumerate(fields):
        for col, (key, ylabel, l2, mx) in enumerate(
                [("on_scaled", "z / H", field["l2_scaled"], field["max_scaled"]),
                 ("on_z", "z / d", field["l2_z"], field["max_z"])]):
            ax = axes[row][col]
            curves = field[key]
            ax.plot(values(curves["a"]), values(curves["x"]), color=A_COLOUR, label=label_a)
            ax.plot(values(curves["b"]), values(curves["x"]), color=B_COLOUR, ls="--",
                    label=label_b)
            ax.set_xlabel(field["name"])
            ax.set_ylabel(ylabel)
            ax.set_title(f"{field['name']} vs {ylabel}: L2 {fmt(l2)}, max {fmt(mx)}",
                         fontsize=9)
            if row == 0 and col == 0:
                ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.output, dpi=120)
    print(args.output)


if __name__ == "__main__":
    main()
