#!/usr/bin/env python3
"""Runs the Python client of docs/api.md as written against a real radsearch-planner.

usage: api_client_test.py PLANNER_BINARY REPO_ROOT

Takes the page's bash block (stub generation) and python block, runs the first in a scratch
folder holding a copy of proto/, then the second with PYTHONPATH=gen and the planner's
address, and checks that the search reached the source.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

PLANNER, ROOT = sys.argv[1], sys.argv[2]
page = open(os.path.join(ROOT, "docs", "api.md"), encoding="utf-8").read()
bash = re.findall(r"```bash\n(.*?)```", page, re.S)
python = re.findall(r"```python\n(.*?)```", page, re.S)
assert len(bash) == 1 and len(python) == 1, "docs/api.md: one bash and one python block"

work = tempfile.mkdtemp(prefix="radsearch_api_doc_")
planner = None
try:
    shutil.copytree(os.path.join(ROOT, "proto"), os.path.join(work, "proto"))
    subprocess.run(["bash", "-euo", "pipefail", "-c", bash[0]], cwd=work, check=True)
    open(os.path.join(work, "search.py"), "w").write(python[0])
    planner = subprocess.Popen([PLANNER, "--listen", "127.0.0.1:0", "--log-level", "info"],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    port = None
    for line in planner.stdout:
        m = re.search(r"planner listening on port (\d+)", line)
        if m:
            port = m.group(1)
            break
    assert port, "the planner did not report its port"
    env = dict(os.environ, PYTHONPATH=os.path.join(work, "gen"))
    out = subprocess.run(["/usr/bin/python3", "search.py", f"127.0.0.1:{port}"], cwd=work, env=env,
                         capture_output=True, text=True, timeout=120)
    print(out.stdout, out.stderr, end="")
    assert out.returncode == 0, f"search.py exited {out.returncode}"
    m = re.search(r"^reached at \((\d+), (\d+)\) after (\d+) moves; source at \(([\d.]+), "
                  r"([\d.]+)\)", out.stdout, re.M)
    assert m, "the search did not reach the source"
    x, y = float(m.group(4)), float(m.group(5))
    assert abs(x - 6.3) < 0.5 and abs(y - 7.8) < 0.5, f"estimate ({x}, {y}) is off the source"
    print("api doc client: 1 passed, 0 failed")
finally:
    if planner is not None:
        planner.terminate()
        planner.wait(timeout=10)
    shutil.rmtree(work, ignore_errors=True)
