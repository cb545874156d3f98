"""The measured inputs of bench/scaling_model.py, with where each comes from.

All on the project's 2-core AMD EPYC machine, the campaigns paused (SIGSTOP) while timing,
the engine of this tree, `bench_engine --data STATE --steps N --threads 1` pinned to CPU 0
(best of 3), on flowing chutes at 22 degrees prepared by `bench_engine --prepare-only`
(f_c = 0.5, resting height 22 d, the paper's contacts). Particle counts include the frozen
base. 2-rank lines: `mpirun -np 2 bench_engine ...`, whose COMM line gives the time a rank
spent in communication calls (waiting for the other rank included) and its ghosts.
"""

MEASURED = {
    # One core: (particles, seconds per step). Small piles run from cache, the paper's sizes
    # from memory (the rate falls by half between 2.4e4 and 1.5e5 particles at alpha = 2).
    "one_core_2": [(2170, 59.0e-6), (8680, 223e-6), (24224, 606e-6), (151280, 151280 / 18.82e6)],
    "one_core_8": [(5469, 177e-6), (21876, 638e-6), (87504, 87504 / 20.25e6)],
    # Two ranks, 2 x 1 grid: (particles, seconds per step, communication seconds per step
    # and rank, ghosts per rank). beta is fitted to these (scaling_model.fit_beta).
    "two_ranks_2": [(24224, 405e-6, 42e-6, 2196), (8680, 181e-6, 33e-6, 1306),
                    (2170, 68e-6, 19e-6, 655)],
    "two_ranks_8": [(21876, 528e-6, 73e-6, 5466), (5469, 196e-6, 50e-6, 2706)],
    # 2 threads over 1 on the same pile (medians, bench/results/ranks_neighbour_40x40.md:
    # 1.71 at alpha = 2, 1.81 at alpha = 8).
    "thread_speedup": 1.76,
    # bench_pingpong on 2 ranks of this machine (shared memory): 8-byte one-way time and the
    # 2 MiB bandwidth.
    "here_latency": 0.401e-6,
    "here_bandwidth": 9.72e9,
    "sources": [
        "one-core times: alpha = 2 at 2 170, 8 680 and 24 224 particles and alpha = 8 at 5 469, "
        "21 876 and 87 504 (`bench/results/scaling_inputs.md`), alpha = 2 at 151 280 "
        "(`bench/results/ranks_neighbour_paper_scale.md`, Chute 1 thread, the median of 17.2, 18.8 and 21.8 M particle-steps/s)",
        "two-rank times and their communication share: `bench/results/scaling_inputs.md` "
        "(COMM lines)",
        "2-thread speed-up: `bench/results/ranks_neighbour_40x40.md` (medians at alpha = 2 and 8)",
        "loopback latency and bandwidth: `bench_pingpong` (`bench/results/scaling_inputs.md`)",
    ],
}
