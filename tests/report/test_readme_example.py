"""The README's worked Python example (the block after its `worked-example` marker) runs
as printed, in a scratch folder that sees the repository's experiments/, and draws its
figure. Usage: test_readme_example.py REPOSITORY_ROOT"""
import os
import pathlib
import re
import subprocess
import sys
import tempfile


def main():
    root = pathlib.Path(sys.argv[1])
    text = (root / "README.md").read_text()
    match = re.search(r"<!-- worked-example[^>]*-->\s*```python\n(.*?)```", text, re.S)
    assert match, "README.md has no worked-example block"
    with tempfile.TemporaryDirectory(prefix="chute-readme-") as tmp:
        os.symlink(root / "experiments", pathlib.Path(tmp) / "experiments")
        r = subprocess.run(["/usr/bin/python3", "-c", match.group(1)], cwd=tmp,
                           capture_output=True, text=True, timeout=300,
                           env=dict(os.environ, MPLBACKEND="Agg"))
        assert r.returncode == 0, r.stderr
        png = pathlib.Path(tmp) / "segregation.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10000
    print("the README's worked example runs and draws segregation.png")


if __name__ == "__main__":
    main()
