"""A small store with one run of every kind, built through the real chute binary, for the
JSON and report tests: a finished run, a fork of it (with a hostile note), a failed run, a
stopped run (SIGTERM during its flow), an unfinished run (--steps) and a one-point campaign.
The tiny pile: each run takes a second or two on one core."""
import os
import pathlib
import signal
import subprocess
import time

HOSTILE_NOTE = ("</script><script>document.title='pwned'</script>"
                "<img src=x onerror=\"document.title='pwned'\"> & \"quotes\"")

MANIFEST = """# a manifest comment with </script><script>alert(1)</script> in it
preset = "tiny"

[particles]
seed = {seed}

[run]
duration = {duration}
settle_max_time = 1.0
checkpoint_every = 0.1

[output]
profile_every = 0.1
kinetic_energy_every = 0.05
average_window = 0.3
"""

CAMPAIGN = """name = "tiny-report"
results = "results"
[grid]
alpha = [2.0]
coarse_mass_fraction = [0.4]
[manifest]
preset = "tiny"
[manifest.run]
duration = 0.3
settle_max_time = 0.5
checkpoint_every = 0.15
[manifest.output]
profile_every = 0.15
average_window = 0.3
kinetic_energy_every = 0.05
"""


class Store:
    def __init__(self, chute, root):
        self.chute = chute
        self.root = pathlib.Path(root)
        self.path = str(self.root / "store")
        self.runs = {}  # kind -> full run id

    def run(self, *args, env=None, check=True):
        r = subprocess.run([self.chute, *args], capture_output=True, text=True,
                           env=env, timeout=600)
        if check and r.returncode != 0:
            raise AssertionError(f"chute {' '.join(args)} exited {r.returncode}:\n"
                                 f"{r.stdout}\n{r.stderr}")
        return r

    def manifest(self, name, seed, duration):
        path = self.root / f"{name}.toml"
        path.write_text(MANIFEST.format(seed=seed, duration=duration))
        return str(path)

    def new_run(self, before):
        after = set(os.listdir(pathlib.Path(self.path) / "runs"))
        (new,) = after - before
        return new

    def runs_now(self):
        d = pathlib.Path(self.path) / "runs"
        return set(os.listdir(d)) if d.is_dir() else set()


def build(chute, root):
    s = Store(chute, root)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    before = s.runs_now()
    s.run("run", s.manifest("finished", 7, 0.6), "--store", s.path, "--threads", "1")
    s.runs["finished"] = s.new_run(before)
    # The fork, at the last checkpoint of the finished run.
    log = s.run("log", s.runs["finished"], "--store", s.path).stdout
    step = max(int(l.split("step ")[1].split()[0]) for l in log.splitlines()
               if "  checkpointed  " in l)
    before = s.runs_now()
    s.run("fork", f"{s.runs['finished']}@{step}", "--set", "run.duration=0.8",
          "--note", HOSTILE_NOTE, "--store", s.path, "--threads", "1")
    s.runs["fork"] = s.new_run(before)
    # A failed run: a rank failure injected in its flow.
    before = s.runs_now()
    r = s.run("run", s.manifest("failed", 8, 0.6), "--store", s.path, "--threads", "1",
              env=dict(env, CHUTE_TEST_RANK_FAILURE="0:8000"), check=False)
    assert r.returncode != 0, "the injected failure did not fail the run"
    s.runs["failed"] = s.new_run(before)
    # An unfinished run: a fixed number of steps.
    before = s.runs_now()
    s.run("run", s.manifest("unfinished", 9, 0.6), "--store", s.path, "--threads", "1",
          "--steps", "3000")
    s.runs["unfinished"] = s.new_run(before)
    s.runs["stopped"] = stopped_run(s, env)
    campaign = s.root / "campaigns" / "tiny-report.toml"
    campaign.parent.mkdir(parents=True, exist_ok=True)
    campaign.write_text(CAMPAIGN)
    before = s.runs_now()
    s.run("campaign", "run", str(campaign), "--store", s.path, "--threads", "1")
    s.runs["campaign"] = s.new_run(before)
    s.campaign = str(campaign)
    return s


def stopped_run(s, env):
    """A long run stopped by SIGTERM once its flow has written a checkpoint."""
    before = s.runs_now()
    p = subprocess.Popen([s.chute, "run", s.manifest("stopped", 10, 20.0), "--store", s.path,
                          "--threads", "1"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         env=env)
    deadline = time.time() + 300
    while time.time() < deadline:
        runs = s.runs_now() - before
        if runs:
            (rid,) = runs
            log = s.run("log", rid, "--store", s.path, check=False).stdout
            if log.count("  checkpointed  ") >= 2:
                break
        time.sleep(0.2)
    p.send_signal(signal.SIGTERM)
    p.communicate(timeout=120)
    return s.new_run(before)
