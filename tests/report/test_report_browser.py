"""`chute report` of a store with finished, stopped, failed, unfinished and forked runs and
a campaign (issue 31): every run has a page, every link and figure resolves to a file in
the folder, nothing is written into the store, a second report writes nothing; then in
headless Chromium (Debian's `chromium`): the index's rows and the lineage graph's nodes
in the rendered DOM, sorting, filtering and picking runs through scripted clicks
(click_harness.html), the compare page's script, and a hostile fork note that runs no
script. Screenshots of the index and a run page go to ARTIFACTS.
Usage: test_report_browser.py CHUTE_BINARY ARTIFACTS
Without chromium it exits 77 (skipped), except under CI=true, where it fails (the tests'
one policy for missing tools, tests/support/missing_tool.hpp)."""
import html.parser
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

import store_fixture

HERE = pathlib.Path(__file__).resolve().parent


class Links(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.links = []

    def handle_starttag(self, tag, attrs):
        for name, value in attrs:
            if name in ("href", "src") and value is not None:
                self.links.append((tag, value))


def snapshot(root):
    out = {}
    for p in sorted(pathlib.Path(root).rglob("*")):
        st = p.lstat()
        out[str(p.relative_to(root))] = (st.st_size, st.st_mtime_ns, p.is_dir())
    return out


def check_links(report):
    pages = list(report.rglob("*.html"))
    images = 0
    for page in pages:
        parser = Links()
        parser.feed(page.read_text())
        for tag, link in parser.links:
            assert not re.match(r"^[a-z]+:", link), f"{page}: a link leaves the folder: {link}"
            target = link.split("#")[0]
            if not target:
                continue
            path = (page.parent / target).resolve()
            assert path.is_file(), f"{page.relative_to(report)}: {link} does not resolve"
            images += tag == "img"
    return len(pages), images


def chromium():
    for name in ("chromium", "chromium-browser"):
        if shutil.which(name):
            return shutil.which(name)
    return None


def browse(browser, profile, url, *extra):
    r = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu",
                        f"--user-data-dir={profile}", "--virtual-time-budget=8000", *extra, url],
                       capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, f"chromium exited {r.returncode}: {r.stderr[-2000:]}"
    return r.stdout


def dom(browser, profile, page, *extra):
    return browse(browser, profile, page.as_uri(), "--dump-dom", *extra)


def check_in_browser(browser, s, report, tmp, artifacts):
    profile = tmp / "chromium-profile"
    index = dom(browser, profile, report / "index.html")
    rows = re.findall(r'<tr class="(\w+)"><td><input type="checkbox" class="pick" value="(\w+)"',
                      index)
    assert sorted(r[1] for r in rows) == sorted(s.runs.values()), rows
    assert {r[0] for r in rows} >= {"finished", "failed", "stopped", "unfinished"}, rows
    n = len(s.runs)
    assert f"{n} of {n} runs" in index, "the page's script did not run"
    lineage = dom(browser, profile, report / "lineage.html")
    nodes = set(re.findall(r'<a class="node" data-run="(\w+)"', lineage))
    assert nodes == {s.runs["finished"], s.runs["fork"], s.runs["fork2"]}, nodes
    assert "run.duration = 0.8" in lineage
    # Sorting, filtering and picking, clicked by a script in a frame.
    harness = tmp / "click_harness.html"
    shutil.copy(HERE / "click_harness.html", harness)
    out = browse(browser, profile, harness.as_uri() + "#" + (report / "index.html").as_uri(),
                 "--allow-file-access-from-files", "--dump-dom")
    result = json.loads(html.unescape(re.search(r'<pre id="result">(.*?)</pre>', out).group(1)))
    assert "error" not in result, result
    numbers = [float(v) for v in result["ascending"] if v]
    assert numbers == sorted(numbers) and len(numbers) == n, result
    assert [float(v) for v in result["descending"] if v] == sorted(numbers, reverse=True)
    assert result["sort_state_1"] == "ascending" and result["sort_state_2"] == "descending"
    assert result["visible_after_filter"] == ["failed"], result
    assert result["count_text"] == f"1 of {n} runs", result
    assert result["compare_href"] == "compare.html#" + ",".join(result["picked"]), result
    # The compare page's script: the keys that differ between the fork and its parent.
    pair = f"{s.runs['finished']},{s.runs['fork']}"
    compare = browse(browser, profile, (report / "compare.html").as_uri() + "#" + pair,
                     "--dump-dom")
    assert "<td>run.duration</td><td>0.6</td><td>0.8</td>" in compare, compare[-3000:]
    assert "keys differ" in compare
    # The hostile note: shown as text, no script of it runs, no element of it is made.
    fork_page = dom(browser, profile, report / "runs" / f"{s.runs['fork']}.html")
    assert "<title>run " + s.runs["fork"][:12] + "</title>" in fork_page, "the title changed"
    assert "pwned" not in re.search(r"<title>(.*?)</title>", fork_page).group(1)
    assert not re.search(r"<img[^>]*onerror", fork_page), "an element of the note was made"
    assert fork_page.count("<script") == 1, "a script element came from the store"
    assert "&lt;/script&gt;&lt;script&gt;document.title=" in fork_page
    artifacts.mkdir(parents=True, exist_ok=True)
    for name, page in (("report-index.png", report / "index.html"),
                       ("report-run.png", report / "runs" / f"{s.runs['finished']}.html")):
        browse(browser, profile, page.as_uri(), f"--screenshot={artifacts / name}",
               "--window-size=1300,900")
        assert (artifacts / name).stat().st_size > 10000, name
    print("in Chromium: rows, lineage nodes, sort, filter, pick, compare, escaping: ok")


def main():
    chute, artifacts = sys.argv[1], pathlib.Path(sys.argv[2])
    browser = chromium()
    if browser is None and os.environ.get("CI") != "true":
        print("SKIPPED: chromium is not installed (apt-get install chromium)")
        sys.exit(77)
    assert browser, "CI=true but chromium is not installed (apt-get install chromium)"
    with tempfile.TemporaryDirectory(prefix="chute-report-test-") as t:
        tmp = pathlib.Path(t)
        s = store_fixture.build(chute, tmp)
        s.run("plot", s.runs["finished"], "--store", s.path)
        report = tmp / "report"
        before = snapshot(s.path)
        args = ("report", "--store", s.path, "-o", str(report), "--campaign", s.campaign,
                "--compare", f"{s.runs['finished']},{s.runs['fork']}")
        inside = s.run("report", "--store", s.path, "-o", str(pathlib.Path(s.path) / "report"),
                       check=False)
        assert inside.returncode != 0 and "-o" in inside.stderr, inside
        assert snapshot(s.path) == before, "a report refused inside the store wrote there"
        first = s.run(*args).stdout
        assert snapshot(s.path) == before, "the report wrote into the store"
        for rid in s.runs.values():
            assert (report / "runs" / f"{rid}.html").is_file(), rid
        assert (report / "campaigns" / "tiny-report.html").is_file()
        pages, images = check_links(report)
        assert images >= 2, "the finished run's figures and the diff figure are missing"
        second = s.run(*args).stdout
        assert " 0 files written" in second, (first, second)
        print(f"report: {pages} pages, {images} figures, every link resolves; "
              f"rerun: {second.strip()}")
        # A new fork changes its parent's page, the index and lineage, nothing else.
        before_fork = s.runs_now()
        s.run("fork", f"{s.runs['fork']}@{12000}", "--set", "run.duration=0.9", "--store",
              s.path, "--threads", "1")
        s.runs["fork2"] = s.new_run(before_fork)
        third = s.run(*args).stdout
        assert re.search(r" [4-9] files written", third), third
        check_in_browser(browser, s, report, tmp, artifacts)


if __name__ == "__main__":
    main()
