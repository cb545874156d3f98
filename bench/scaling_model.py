#!/usr/bin/env python3
"""Strong-scaling model of the paper's piles over MPI ranks (README "Running on a cluster").

A step on a rank costs its computation plus its communication, nothing overlapped (the engine
now posts the ghost update before the interior pairs, README "Running on a cluster"; the model
counts the communication unhidden, an upper bound on the step):

  compute = T(owned + beta * ghosts)
  comm    = messages * latency + bytes / bandwidth + reductions * latency * ceil(log2 P)

T(n) is one core's measured time per step for a pile of n particles, interpolated in log-log
between the measured sizes (below the smallest, the line through the two smallest: a fixed
per-step cost plus n times the in-cache cost; above the largest, that size's rate). It is not
n / const: small piles run from cache and are about twice as fast per particle as the paper's
whole pile on one core, which is why the model's speed-ups can exceed the core count. beta (what
a ghost costs beside an owned particle: its update unpacked, binned and its pairs with owned
particles evaluated on both sides of the cut) is fitted to the 2-rank timings: a rank's time
outside communication there is T(N/2 + beta * ghosts). Ghosts follow the geometry the engine uses: a particle of
radius r is a ghost of a sub-domain it is within r + r_max + skin of, along the axes that
are cut (a 1 x py grid has no ghosts in x), so a sub-domain a x b of a pile spread evenly in
x and y holds owned * ((a + 2w)(b + 2w) - ab) / ab of each species' ghosts (the counts
bench_halo measures follow this within 2 %). A ghost update is 72 bytes (position, velocity,
spin) and each rank receives as many as it has ghosts; rebuilds add a few per cent and are
left out. Messages per step: one to each distinct neighbouring sub-domain (at most 8) for the
neighbour-only exchange; 2 (P - 1) for the all-to-all of the previous version (counts, then
bytes, to every rank). One integer reduction per step (the rebuild flag).

The grid for P ranks is the one the engine picks (core/decomposition.cpp): of the px x py = P
whose sub-domains are at least the ghost width (2 r_max + skin) along each cut axis, the
squarest. A P with no such grid is refused by the engine and reported as such; beyond it, a
rank can only use more threads, modelled as cores = ranks x threads with the measured
2-thread speed-up per doubling of threads (an extrapolation, said in the table).

usage: bench/scaling_model.py [--out bench/results/scaling_model.md]
                              [--plot bench/results/scaling_model.png]
       (every measured input is an option; the defaults are this tree's measurements, named in
       the output with their files)
"""

import argparse
import math
import sys

STEPS_PER_TAU = 1 / 5e-5  # the paper's time step, 5e-5 tau
FLOW_TIME_TAU = 2e4  # the paper's runs: 2 * 10^4 tau
SKIN = 0.15  # d


class Pile:
    """One of the paper's piles: box lx x ly (d), particles of each species, mean radii."""

    def __init__(self, name, alpha, lx, ly, n_fine, n_coarse):
        self.name, self.alpha, self.lx, self.ly = name, alpha, lx, ly
        self.n_fine, self.n_coarse = n_fine, n_coarse
        self.r_fine, self.r_coarse = 0.5, alpha / 2
        self.r_max = 1.1 * alpha / 2  # +-10 % diameters
        self.ghost_width = 2 * self.r_max + SKIN

    @property
    def n(self):
        return self.n_fine + self.n_coarse


def paper_pile(alpha, f_c, lx, ly, height=100.0, packing=0.6):
    """N_f and N_c of a pile of resting height `height` at solid fraction `packing` with coarse
    mass fraction f_c (f_c = N_c alpha^3 / (N_f + N_c alpha^3), the paper's definition)."""
    fine_volumes = packing * lx * ly * height / (math.pi / 6)
    n_coarse = f_c * fine_volumes / alpha**3
    n_fine = (1 - f_c) * fine_volumes
    return Pile(f"alpha = {alpha:g}, f_c = {f_c:g} ({lx:g} d x {ly:g} d x {height:g} d)",
                alpha, lx, ly, n_fine, n_coarse)


def grid_for(pile, ranks):
    """The engine's choice of px x py for `ranks`, or None where it refuses."""
    best, choice = -1.0, None
    for px in range(1, ranks + 1):
        if ranks % px:
            continue
        py = ranks // px
        wx, wy = pile.lx / px, pile.ly / py
        if (px > 1 and wx < pile.ghost_width) or (py > 1 and wy < pile.ghost_width):
            continue
        shape = min(wx, wy) / max(wx, wy)
        if shape > best:
            best, choice = shape, (px, py)
    return choice


def largest_allowed(pile, most):
    return max(p for p in range(1, most + 1) if grid_for(pile, p))


def neighbours(px, py):
    """Distinct sub-domains sharing a face, edge or corner, periodically."""
    def distinct(k):
        return min(k, 3) - 1 if k > 1 else 0  # 2 parts: 1 other, 3+: 2 others
    nx, ny = distinct(px), distinct(py)
    return (nx + 1) * (ny + 1) - 1


def ghosts_per_rank(pile, px, py):
    a, b = pile.lx / px, pile.ly / py
    total = 0.0
    for n_species, r in ((pile.n_fine, pile.r_fine), (pile.n_coarse, pile.r_coarse)):
        w = r + pile.r_max + SKIN
        wx = w if px > 1 else 0.0
        wy = w if py > 1 else 0.0
        # the halo cannot hold more than the other sub-domains' particles
        wx = min(wx, (pile.lx - a) / 2) if px > 1 else 0.0
        wy = min(wy, (pile.ly - b) / 2) if py > 1 else 0.0
        owned = n_species / (px * py)
        total += owned * ((a + 2 * wx) * (b + 2 * wy) - a * b) / (a * b)
    return total


class Machine:
    """One core's time per step against particles (measured points) and the ghost weight."""

    def __init__(self, one_core, beta, thread_speedup):
        self.points = sorted(one_core)
        self.beta, self.thread_speedup = beta, thread_speedup

    def time(self, n):
        pts = self.points
        if n <= pts[0][0]:
            (n0, t0), (n1, t1) = pts[0], pts[1]
            slope = (t1 - t0) / (n1 - n0)
            return max(t0 + (n - n0) * slope, 0.0)
        if n >= pts[-1][0]:
            return pts[-1][1] * n / pts[-1][0]
        for (n0, t0), (n1, t1) in zip(pts, pts[1:]):
            if n0 <= n <= n1:
                f = math.log(n / n0) / math.log(n1 / n0)
                return math.exp(math.log(t0) + f * math.log(t1 / t0))
        raise AssertionError("unreachable")


def fit_beta(one_core, two_ranks):
    """The ghost weight that makes T(N/2 + beta * ghosts) the measured 2-rank time outside
    communication, averaged over the measured piles (each solved by bisection)."""
    machine = Machine(one_core, 0.0, 1.0)
    betas = []
    for n, wall, comm, ghosts in two_ranks:
        target = wall - comm
        lo, hi = -1.0, 5.0
        for _ in range(60):
            mid = (lo + hi) / 2
            if machine.time(n / 2 + mid * ghosts) < target:
                lo = mid
            else:
                hi = mid
        betas.append((lo + hi) / 2)
    return sum(betas) / len(betas), betas


def fit_wait(cases, network):
    """What the 2-rank runs spent in communication beyond the model's messages and bytes,
    as w0 + w1 * compute (least squares over all measured piles): waiting for the slower
    rank and packing, which the message model leaves out. Returns (w0, w1, residuals)."""
    xs, ys = [], []
    for machine, two_ranks in cases:
        for n, wall, comm, ghosts in two_ranks:
            xs.append(machine.time(n / 2 + machine.beta * ghosts))
            ys.append(comm - (2 * network.latency + 72 * ghosts / network.bandwidth))
    k = len(xs)
    mx, my = sum(xs) / k, sum(ys) / k
    sxx = sum((x - mx) ** 2 for x in xs)
    w1 = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    w0 = my - w1 * mx
    return w0, w1, [y - (w0 + w1 * x) for x, y in zip(xs, ys)]


class Network:
    def __init__(self, name, latency, bandwidth):
        self.name, self.latency, self.bandwidth = name, latency, bandwidth
        self.wait = (0.0, 0.0)  # w0, w1 of fit_wait, applied where P > 1


def step_time(pile, ranks, threads, machine, network, exchange):
    px, py = grid_for(pile, ranks)
    owned = pile.n / ranks
    ghosts = ghosts_per_rank(pile, px, py)
    speed = machine.thread_speedup ** math.log2(threads) if threads > 1 else 1.0
    compute = machine.time(owned + machine.beta * ghosts) / speed
    if ranks == 1:
        return compute, 0.0, (px, py), ghosts, 0
    messages = neighbours(px, py) if exchange == "neighbour" else 2 * (ranks - 1)
    comm = (messages * network.latency + 72 * ghosts / network.bandwidth
            + network.latency * math.ceil(math.log2(ranks))
            + network.wait[0] + network.wait[1] * compute)
    return compute, comm, (px, py), ghosts, messages


def row(pile, cores, machine, network):
    """Cells of one table row for `cores` cores: neighbour-only and all-to-all."""
    # Where the engine refuses P = cores, the cores beyond are threads: the fewest
    # (a power of two) that leave an accepted rank count.
    threads = 1
    while grid_for(pile, cores // threads) is None:
        threads *= 2
    ranks = cores // threads
    one = step_time(pile, 1, 1, machine, network, "neighbour")[0]
    cells = []
    for exchange in ("neighbour", "all-to-all"):
        compute, comm, grid, ghosts, messages = step_time(pile, ranks, threads, machine,
                                                          network, exchange)
        t = compute + comm
        speedup = one / t
        efficiency = speedup / (ranks * threads)
        days = t * FLOW_TIME_TAU * STEPS_PER_TAU / 86400
        cells.append((t, speedup, efficiency, days, grid, ghosts, messages, comm))
    layout = f"{ranks}" if threads == 1 else f"{ranks} x {threads} threads"
    return layout, cells


def table(pile, machine, network, cores_list):
    one = step_time(pile, 1, 1, machine, network, "neighbour")[0]
    lines = [
        f"**{pile.name}**: N = {pile.n:,.0f} ({pile.n_coarse:,.0f} coarse), ghost width "
        f"{pile.ghost_width:.2f} d, at most {largest_allowed(pile, 4096)} ranks "
        f"(px <= {int(pile.lx // pile.ghost_width)}, py <= {int(pile.ly // pile.ghost_width)}); "
        f"network: {network.name}. One core: {one * 1e3:.2f} ms per step, "
        f"{one * FLOW_TIME_TAU * STEPS_PER_TAU / 86400:.0f} days for 2·10⁴ τ.",
        "",
        "| cores | ranks | grid | owned / rank | ghosts / rank | messages / step (neighbour, all-to-all) "
        "| step, neighbour-only | comm share | efficiency | 2·10⁴ τ | step, all-to-all | efficiency | 2·10⁴ τ |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for cores in cores_list:
        layout, (nb, a2a) = row(pile, cores, machine, network)
        t, _, eff, days, grid, ghosts, msgs, comm = nb
        ranks = int(layout.split()[0])
        lines.append(
            f"| {cores} | {layout} | {grid[0]} × {grid[1]} | {pile.n / ranks:,.0f} | {ghosts:,.0f} "
            f"| {msgs}, {a2a[6]} | {t * 1e6:,.0f} µs | {comm / t:.0%} | {eff:.0%} | {fmt_days(days)} "
            f"| {a2a[0] * 1e6:,.0f} µs | {a2a[2]:.0%} | {fmt_days(a2a[3])} |")
    return lines


# LAMMPS's own granular strong-scaling record: its `bench/in.chute` (32 000 monodisperse
# spheres, gran/hooke/history, 1.1 d cutoff, frozen base, 26 degrees) as logged in the LAMMPS
# distribution, files bench/log.15Jul25.chute.fixed.g++.1 and .4 (LAMMPS 12 Jun 2025,
# development; one machine): loop times for 100 steps and the ghosts per rank it printed.
LAMMPS_CHUTE = {"particles": 32000, "one": 0.155391, "four": 0.0451259, "ghosts_four": 2439}


def lammps_note(pile, machine, network):
    """LAMMPS's record beside the model's alpha = 2 pile at 16 and 32 ranks."""
    effs, ratios = [], []
    for ranks in (16, 32):
        _, (nb, _) = row(pile, ranks, machine, network)
        effs.append(nb[2])
        ratios.append(nb[5] / (pile.n / ranks))
    c = LAMMPS_CHUTE
    speedup = c["one"] / c["four"]
    per_rank = c["particles"] / 4
    return [
        "**Beside LAMMPS's published strong scaling.** LAMMPS ships one granular scaling "
        "record, its chute benchmark (`bench/in.chute`: 32 000 monodisperse spheres, "
        "`gran/hooke/history`, 1.1 d cutoff; logs `bench/log.15Jul25.chute.fixed.g++.1` and "
        "`.4` in the LAMMPS source): 100 steps take "
        f"{c['one']:.4f} s on 1 process and {c['four']:.4f} s on 4 (a 2 × 1 × 2 grid), "
        f"{speedup:.2f}× or {speedup / 4:.0%} efficiency at {per_rank:,.0f} particles per rank "
        f"with {c['ghosts_four'] / per_rank:.2f} ghosts per owned particle, on one machine. "
        "Its benchmark page (lammps.org/bench.html) gives older fixed-size curves of the same "
        "problem on clusters of the 2000s. The model above predicts Chute at 5 000–10 000 "
        f"owned particles per rank (α = 2, 32 and 16 ranks, {network.name.split(',')[0]}) at "
        f"{effs[1]:.0%} and {effs[0]:.0%} efficiency: similar, with about twice LAMMPS's ghosts "
        f"per owned particle ({ratios[0]:.2f}–{ratios[1]:.2f}: "
        "Chute cuts only x and y, so the 100 d deep pile's sub-domains are tall columns, and "
        "its ghost reach is r + r_max + skin, 1.75–2.25 d at α = 2, against LAMMPS's 1.1 d for "
        "monodisperse spheres), helped by the in-cache speed of small sub-domains. LAMMPS "
        "cuts z as well, which Chute does not; at α = 8 this is what caps Chute at 55 ranks.",
        "",
    ]


def check_two_ranks(n, measured_comm, ghosts, network):
    modelled = network.latency * 2 + 72 * ghosts / network.bandwidth
    return f"{modelled * 1e6:.0f} µs modelled, {measured_comm * 1e6:.0f} µs measured at {n:,}"


def fmt_days(days):
    return f"{days * 24:.0f} h" if days < 2 else f"{days:.1f} d"


def plot(piles, networks, path):
    """Step time and wall time for 2e4 tau against cores: both piles, both exchanges, the
    stated network solid and the loopback dashed."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    cores = [1, 2, 4, 8, 16, 32, 64, 128, 256]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    colours = {2: "tab:blue", 8: "tab:red"}
    for pile, machine, _, _ in piles:
        for network, style in zip(networks, ("-", "--")):
            for exchange, marker in (("neighbour", "o"), ("all-to-all", "x")):
                effs, days = [], []
                for c in cores:
                    _, cells = row(pile, c, machine, network)
                    cell = cells[0 if exchange == "neighbour" else 1]
                    effs.append(cell[2])
                    days.append(cell[3])
                label = (f"α = {pile.alpha:g}, {exchange}, "
                         + ("stated network" if style == "-" else "loopback here"))
                kw = dict(color=colours[int(pile.alpha)], linestyle=style, marker=marker,
                          markersize=4, alpha=1.0 if exchange == "neighbour" else 0.55)
                axes[0].plot(cores, effs, label=label, **kw)
                axes[1].plot(cores, [d * 24 for d in days], **kw)
    axes[0].set_ylabel("efficiency (speed-up / cores)")
    axes[1].set_ylabel("wall time for 2·10⁴ τ (hours)")
    axes[1].set_yscale("log")
    for ax in axes:
        ax.set_xscale("log", base=2)
        ax.set_xticks(cores)
        ax.set_xticklabels([str(c) for c in cores])
        ax.set_xlabel("cores (α = 8 beyond 32: 32 ranks × threads)")
        ax.grid(True, which="both", alpha=0.3)
    axes[1].axhline(24, color="grey", linewidth=0.8)
    axes[1].text(1.1, 26, "1 day", color="grey", fontsize=8)
    axes[0].legend(fontsize=6.5, loc="upper right")
    fig.suptitle("The paper's piles on P ranks: the model of bench/scaling_model.py "
                 "(measured compute, stated network)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ib-latency", type=float, default=1.5e-6,
                    help="the stated cluster network's MPI latency (s)")
    ap.add_argument("--ib-bandwidth", type=float, default=12e9,
                    help="the stated cluster network's bandwidth (bytes/s)")
    ap.add_argument("--out", default=None, help="also write the tables to this file")
    ap.add_argument("--plot", default=None, help="also draw the predictions into this PNG")
    a = ap.parse_args(argv)
    from scaling_inputs import MEASURED  # bench/scaling_inputs.py: this tree's measurements
    m = MEASURED
    beta2, betas2 = fit_beta(m["one_core_2"], m["two_ranks_2"])
    beta8, betas8 = fit_beta(m["one_core_8"], m["two_ranks_8"])
    piles = [
        (paper_pile(2, 0.5, 50, 50), Machine(m["one_core_2"], beta2, m["thread_speedup"]), betas2,
         m["two_ranks_2"]),
        (paper_pile(8, 0.7, 100, 50), Machine(m["one_core_8"], beta8, m["thread_speedup"]), betas8,
         m["two_ranks_8"]),
    ]
    networks = [Network(f"InfiniBand-class, {a.ib_latency * 1e6:.1f} µs and {a.ib_bandwidth / 1e9:.0f} GB/s "
                        "per message at the MPI level (stated, not measured)", a.ib_latency, a.ib_bandwidth),
                Network(f"this machine's loopback, {m['here_latency'] * 1e6:.2f} µs and "
                        f"{m['here_bandwidth'] / 1e9:.1f} GB/s (bench_pingpong, measured)",
                        m["here_latency"], m["here_bandwidth"])]
    cores_list = [1, 2, 8, 16, 32, 64, 128, 256]
    out = ["# Strong scaling of the paper's piles: the model's predictions", "",
           "Made by `bench/scaling_model.py` from the measured inputs in `bench/scaling_inputs.py`:",
           ""]
    out += [f"- {line}" for line in m["sources"]]
    out.append("")
    here = networks[1]
    w0, w1, residuals = fit_wait([(machine, two) for _, machine, _, two in piles], here)
    for network in networks:
        network.wait = (w0, w1)
    for pile, machine, betas, two in piles:
        out.append(f"α = {pile.alpha:g}: β = {machine.beta:.2f} (fits "
                   + ", ".join(f"{b:.2f}" for b in betas) + " at "
                   + ", ".join(f"{n:,}" for n, *_ in two) + " particles). The model's "
                   "communication on 2 ranks of this machine against the measured: "
                   + "; ".join(check_two_ranks(n, comm, ghosts, here) for n, _, comm, ghosts in two)
                   + ".")
    out.append(f"Beyond the modelled messages and bytes the 2-rank runs spent {w0 * 1e6:.1f} µs + "
               f"{w1:.1%} of the computation per step in communication (waiting for the slower "
               "rank, packing; least squares, residuals "
               + ", ".join(f"{r * 1e6:+.1f}" for r in residuals) + " µs); the tables add it to "
               "every step over more than one rank, on both networks.")
    out.append("")
    for network in networks:
        for pile, machine, _, _ in piles:
            out += table(pile, machine, network, cores_list)
            out.append("")
    out += lammps_note(piles[0][0], piles[0][1], networks[0])
    if a.plot:
        plot(piles, networks, a.plot)
    text = "\n".join(out)
    print(text)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, __import__("os").path.dirname(__import__("os").path.abspath(__file__)))
    sys.exit(main(sys.argv[1:]))
