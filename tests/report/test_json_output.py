"""`--json` of every listing verb, parsed with Python's json and checked against the text
output of the same store: the same rows, the same values (issue 31).
Usage: test_json_output.py CHUTE_BINARY"""
import json
import sys
import tempfile

import store_fixture


def text_rows(out, skip=1):
    return [l.split() for l in out.splitlines()[skip:] if l.strip()]


def check_ls(s):
    text = text_rows(s.run("ls", "--store", s.path).stdout)
    data = json.loads(s.run("ls", "--json", "--store", s.path).stdout)
    assert len(data) == len(text) == len(s.runs), (len(data), len(text))
    for row, obj in zip(text, data):
        assert obj["run_id"].startswith(row[0]) and len(obj["run_id"]) == 64
        assert obj["status"] == row[1], (obj["status"], row)
        assert obj["last_step"] == int(row[2])
        assert float(row[6]) == obj["alpha"] and float(row[7]) == obj["coarse_mass_fraction"]
        assert float(row[8]) == obj["angle_deg"]
        steady = {"yes": True, "no": False, "-": None}[row[9]]
        if obj["status"] == "finished":
            assert obj["steady"] is steady
        lineage = " ".join(row[10:])
        if obj["parent_run_id"] is None:
            assert lineage == "-"
        else:
            assert lineage == f"fork of {obj['parent_run_id'][:12]}@{obj['parent_step']}"
        if row[3] != "-":
            assert abs(float(row[3]) - obj["flow_time_tau"]) <= 1e-5 * max(1, obj["flow_time_tau"])
            assert float(row[5]) == obj["duration_tau"]
    by_id = {o["run_id"]: o for o in data}
    assert by_id[s.runs["failed"]]["failure"], "the failed run's reason is missing"
    assert by_id[s.runs["stopped"]]["stop"] == "SIGTERM"
    assert by_id[s.runs["fork"]]["note"] == store_fixture.HOSTILE_NOTE
    assert isinstance(by_id[s.runs["finished"]]["index_final"], float)
    print("ls --json: ok")


def check_log(s):
    for kind, rid in s.runs.items():
        text = s.run("log", rid, "--store", s.path).stdout.splitlines()
        lines = s.run("log", rid, "--json", "--store", s.path).stdout.splitlines()
        events = [json.loads(l) for l in lines]
        assert text[0] == f"run {rid}"
        assert len(events) == len(text) - 1, kind
        for e, t in zip(events, text[1:]):
            seq, utc, name = t.split()[:3]
            assert seq == f"#{e['sequence']}" and utc == e["time_utc"] and name == e["kind"]
            assert e["run_id"] == rid
            for field in ("digest", "object", "step"):
                if field in e and field != "step":
                    assert e[field] in t, (field, t)
            if "step" in e:
                assert f"step {e['step']}" in t, t
    print("log --json: ok")


def check_digest(s):
    rid = s.runs["finished"]
    text = s.run("digest", rid, "--store", s.path).stdout.split()
    obj = json.loads(s.run("digest", rid, "--json", "--store", s.path).stdout)
    assert text == ["step", str(obj["step"]), "digest", obj["digest"]]
    assert obj["run_id"] == rid and len(obj["object"]) == 64
    print("digest --json: ok")


def check_keys(s):
    text = s.run("keys").stdout
    keys = json.loads(s.run("keys", "--json").stdout)
    table = [l for l in text.splitlines() if l.split() and "." in l.split()[0]
             and not l.startswith(" ")]
    names = [l.split()[0] for l in table]
    assert names == [k["key"] for k in keys], "the key lists differ"
    for line, k in zip(table, keys):
        assert k["fork"] in line and k["expected"] in line, (k, line)
        assert set(k["presets"]) == {"demo", "paper", "tiny"}
    dt = next(k for k in keys if k["key"] == "run.dt")
    assert isinstance(dt["default"], float) and dt["kind"] == "float"
    print("keys --json: ok")


def check_diff(s):
    a, b = s.runs["finished"], s.runs["fork"]
    text = s.run("diff", a, b, "--no-plot", "--store", s.path).stdout.splitlines()
    obj = json.loads(s.run("diff", a, b, "--json", "--store", s.path).stdout)
    assert [r["run_id"] for r in obj["runs"]] == [a, b]
    for line, r in zip(text[1:3], obj["runs"]):
        cols = line.split()
        assert cols[1] == r["run_id"][:12] and int(cols[2]) == r["samples"]
        assert float(cols[3]) == float(f"{r['flow_height_d']:.6g}")
    fields = [l.split() for l in text[5:] if l.strip()]
    assert [f[0] for f in fields] == [f["field"] for f in obj["fields"]]
    for cols, f in zip(fields, obj["fields"]):
        assert float(cols[1]) == float(f"{f['l2_z']:.6g}") and int(cols[3]) == f["points_z"]
    print("diff --json: ok")


def check_campaign(s):
    text = text_rows(s.run("campaign", "status", s.campaign, "--store", s.path).stdout)
    rows = json.loads(s.run("campaign", "status", s.campaign, "--json", "--store", s.path).stdout)
    assert len(rows) == len(text) == 1
    assert rows[0]["point"] == text[0][0] and rows[0]["run_id"].startswith(text[0][1])
    assert rows[0]["state"] == text[0][2] == "finished"
    assert float(text[0][6]) == float(f"{rows[0]['index_final']:.3g}")
    budget = json.loads(s.run("campaign", "status", s.campaign, "--budget", "--json").stdout)
    btext = text_rows(s.run("campaign", "status", s.campaign, "--budget").stdout)
    assert budget["points"][0]["particles"] == int(btext[0][1])
    assert budget["points"][0]["steps"] == int(btext[0][3])
    print("campaign status --json: ok")


def check_sweep_status(s):
    manifest = s.manifest("finished", 7, 0.6)
    args = ("sweep", manifest, "--alpha", "2", "--fc", "0.5", "--status", "--store", s.path)
    text = s.run(*args).stdout.splitlines()
    batches = json.loads(s.run(*args, "--json").stdout)
    assert len(batches) == 1 and batches[0]["batch"] in text[0]
    point = batches[0]["points"][0]
    assert point["state"] == "finished" and point["run_id"] == s.runs["finished"]
    assert point["run_id"][:12] in text[2] and "finished" in text[2]
    print("sweep --status --json: ok")


def check_bursts(s):
    rid = s.runs["finished"]
    obj = json.loads(s.run("bursts", rid, "--json", "--store", s.path).stdout)
    csv = s.run("bursts", rid, "--csv", "--store", s.path).stdout.splitlines()
    assert len(obj["bursts"]) == len(csv) - 1
    print("bursts --json: ok")


def main():
    with tempfile.TemporaryDirectory(prefix="chute-json-") as tmp:
        s = store_fixture.build(sys.argv[1], tmp)
        for check in (check_ls, check_log, check_digest, check_keys, check_diff, check_campaign,
                      check_sweep_status, check_bursts):
            check(s)


if __name__ == "__main__":
    main()
