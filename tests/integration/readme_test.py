#!/usr/bin/python3
"""README.md's commands, run as written (from a scratch folder holding the
repository's bin/, examples/ and clients/, so nothing lands in the clone;
the daemon on free ports, substituted for 7878/7879), and its usage blocks
and package list against the tools.  --update rewrites the usage blocks
from --help.  Usage: readme_test.py BIN_DIR [--update].
Last line: "readme: N passed, M failed"."""
import json, os, re, shutil, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from harness import Daemon  # noqa: E402
from report import done, test  # noqa: E402

BIN = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "bin")
ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
README = os.path.join(ROOT, "README.md")


def text():
    return open(README).read()


def block_after(doc, marker):
    """The fenced block that follows marker: (start, end, body)."""
    at = doc.index(marker)
    start = doc.index("```", at)
    body_start = doc.index("\n", start) + 1
    end = doc.index("```", body_start)
    return body_start, end, doc[body_start:end]


def run(*cmd):
    return subprocess.run([os.path.join(BIN, cmd[0])] + list(cmd[1:]), capture_output=True, text=True).stdout


# (file, the marker its block follows, the command that prints the block)
DOCS = os.path.join(ROOT, "docs")
BLOCKS = ((os.path.join(DOCS, "cli.md"), "## Options", ("medialpart", "--help")),
          (os.path.join(DOCS, "daemon.md"), "Options (`--help`", ("medialpartd", "--help")),
          (os.path.join(DOCS, "reference.md"), "## Parameters", ("medialpart", "--parameters")),
          (os.path.join(DOCS, "reference.md"), "prints this from the two error tables", ("medialpart", "--errors")))

if "--update" in sys.argv:
    for path, marker, cmd in BLOCKS:
        doc = open(path).read()
        a, b, _ = block_after(doc, marker)
        open(path, "w").write(doc[:a] + run(*cmd) + doc[b:])
    print("docs/cli.md, docs/daemon.md, docs/reference.md: blocks regenerated from --help and --parameters")
    sys.exit(0)


@test
def usage_blocks_are_the_tools_help():
    for path, marker, cmd in BLOCKS:
        out = run(*cmd)
        assert out.count("\n") > 10, (cmd, out)
        assert block_after(open(path).read(), marker)[2] == out, "%s: the block after %r differs from %s " \
            "(tests/integration/readme_test.py bin --update regenerates it)" % (path, marker, " ".join(cmd))


@test
def links_in_the_readme_and_docs_resolve():
    def anchors(path):
        heads = re.findall(r"^#+ (.*)$", open(path).read(), re.M)
        return {re.sub(r"[^a-z0-9 _-]", "", h.lower()).replace(" ", "-") for h in heads}
    pages = [README] + sorted(os.path.join(DOCS, f) for f in os.listdir(DOCS) if f.endswith(".md"))
    n = 0
    for page in pages:
        for target in re.findall(r"\]\(([^)\s]+)\)", open(page).read()):
            if re.match(r"[a-z]+:", target):
                continue
            path, _, anchor = target.partition("#")
            full = os.path.normpath(os.path.join(os.path.dirname(page), path)) if path else page
            assert os.path.exists(full), (page, target)
            if anchor:
                assert anchor in anchors(full), (page, target, sorted(anchors(full)))
            n += 1
    assert n > 20, n


@test
def the_package_list_is_make_deps():
    mk = open(os.path.join(ROOT, "Makefile")).read()
    want = re.search(r"DEB_PACKAGES := (.*?)\n\n", mk, re.S).group(1).replace("\\\n", " ").split()
    got = re.search(r"`make deps` \([^)]*\) installs what is missing with `apt-get`: `([^`]*)`",
                    text()).group(1).split()
    assert got == want, (got, want)


# A scratch folder that looks like the clone for the commands.
W = tempfile.mkdtemp()
for name in ("examples", "clients"):
    shutil.copytree(os.path.join(ROOT, name), os.path.join(W, name),
                    ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
os.mkdir(os.path.join(W, "bin"))
for name in ("medialpart", "medialpartd"):  # the build under test (build/san/ with SANITIZE=1)
    os.symlink(os.path.join(BIN, name), os.path.join(W, "bin", name))
daemon = Daemon(path=os.path.join(BIN, "medialpartd"))
PORT = {k: str(v) for k, v in daemon.ports.items()}


def ported(cmd):
    return cmd.replace("7878", PORT["tcp"]).replace("7879", PORT["http"])


# Debian's python3 first, as on the Debian 12 machine the README is for
ENV = dict(os.environ, PATH="/usr/bin:/bin:" + os.environ.get("PATH", ""))


def sh(cmd, shell="sh", timeout=120):
    return subprocess.run([shell, "-c", ported(cmd)], cwd=W, capture_output=True, text=True, timeout=timeout, env=ENV)


def quick_start():
    _, _, body = block_after(text(), "## Quick start")
    return [l.split("  #")[0].strip() for l in body.splitlines() if l.strip()]


@test
def quick_start_cli_and_curl():
    cmds = quick_start()
    assert cmds[0] == "make run" and cmds[1] == "make test", cmds  # (these two are what CI and this suite run)
    cli = [c for c in cmds if c.startswith("./bin/medialpart")]
    assert len(cli) == 1
    r = sh(cli[0])
    assert r.returncode == 0, r.stderr
    assert json.load(open(os.path.join(W, "out.json")))["robots"] >= 1 and os.path.getsize(os.path.join(W, "out.svg"))
    r = json.load(open(os.path.join(W, "out.json")))  # what "A first layer" says of it
    doc = text()[text().index("## A first layer"):text().index("## A first part")]
    assert "12 here" in doc and r["robots"] == 12 and len(r["selection"]) == 4, (r["robots"], len(r["selection"]))
    assert "(0.05, 0.21]" in doc and [s for s in r["alpha_curve"] if s["robots"] == 12][0]["to"] < 0.215, r["alpha_curve"]
    assert r["imbalance"]["max_over_min"] < 1.0001 and r["time_s"] == r["schedule"]["makespan_s"], (r["imbalance"], r["time_s"])
    assert "its schedule's makespan" in doc and r["time_s"] >= max(c["time_s"] for c in r["cells"])  # (the heads kept apart)
    curl = [c for c in cmds if c.startswith("curl")]
    assert len(curl) == 1
    r = sh(curl[0])
    assert r.returncode == 0 and json.loads(r.stdout)["robots"] >= 1, (r.returncode, r.stdout[:300])


@test
def the_daemon_session_prints_what_it_shows():
    _, _, body = block_after(text(), "`bin/medialpartd` serves the same pipeline")
    lines = body.splitlines()
    cmds = [l[2:].split("  #")[0].strip() for l in lines if l.startswith("$ ")]
    tcp = [c for c in cmds if c.startswith("exec 3<>") or c.startswith("echo ")]
    assert len(tcp) == 2, tcp
    r = sh("; ".join(tcp), shell="bash", timeout=60)
    assert r.returncode == 0, r.stderr
    got = [json.loads(l) for l in r.stdout.splitlines()]
    shown = [l for l in lines[lines.index(next(l for l in lines if l.startswith("$ echo"))) + 1:] if l.startswith("{")]
    kinds = [re.search(r'"event":"(\w+)"', l).group(1) for l in shown]
    assert [e["event"] for e in got] == kinds, ([e["event"] for e in got], kinds)
    for e, l in zip(got, shown):  # the numbers the README prints are the daemon's
        for key in ("robots", "generation", "generations", "queue_position", "best"):
            m = re.search(r'"%s":([0-9.]+)' % key, l)
            if m and key in e:
                assert abs(e[key] - float(m.group(1))) < 1e-6, (key, e[key], l)
    assert got[-1]["result"]["robots"] == got[1]["robots"]
    for c in cmds:
        if c.startswith("curl"):
            r = sh(c)
            assert r.returncode == 0 and r.stdout, (c, r.stderr)
            if "ndjson" in c:
                assert [json.loads(l)["event"] for l in r.stdout.splitlines()][-1] == "result"


@test
def the_first_part_prints_what_the_readme_shows():
    _, _, cmd = block_after(text(), "## A first part")
    r = sh(cmd.strip())
    assert r.returncode == 0, r.stderr[-2000:]
    _, _, shown = block_after(text()[text().index("## A first part"):], "It prints the plan")
    rows = [l for l in shown.splitlines() if l.startswith("|")]
    team = [l for l in shown.splitlines() if l.startswith("team: ")]
    assert len(rows) >= 4 and len(team) == 1, shown
    for row in rows:  # each row shown is one the command printed
        assert row in r.stdout.splitlines(), (row, r.stdout[:2000])
    assert team[0] in r.stderr.splitlines() and team[0] in r.stdout.splitlines(), (team, r.stderr[-1000:])
    s = json.load(open(os.path.join(W, "part", "summary.json")))
    n = int(team[0].split()[1])
    assert s["team"]["recommended"] == n and max(l["robots"] for l in s["layers"]) <= n, s["team"]
    curve = {c["robots"]: c["makespan_s"] for c in s["team"]["curve"]}
    for a, want in ((1, 2503), (2, 2129), (3, 2253)):  # the curve figures the README quotes
        assert abs(curve[a] - want) < 1, (a, curve[a])


@test
def the_python_client_installs_and_its_example_runs():
    doc = open(os.path.join(DOCS, "clients.md")).read()
    _, _, install = block_after(doc, "**Python (integrators).**")
    r = sh(install.split("  #")[0].strip(), timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    at = doc.index("**Python (integrators).**")
    _, _, example = block_after(doc[doc.index("```python", at) - 1:], "\n")
    open(os.path.join(W, "example.py"), "w").write(ported(example))
    r = subprocess.run([os.path.join(W, "venv", "bin", "python"), "example.py"], cwd=W, capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    out = r.stdout.splitlines()
    assert out[0].endswith(" robots") and out[1] == "accepted" and out[-2] == "result", out
    assert all(n >= 1 for n in json.loads(out[-1])), out
    line = re.search(r"`(python3 clients/python/partition_folder.py [^`]*)`", doc).group(1)
    r = sh(line)
    assert r.returncode == 0 and "robots" in r.stdout.lower(), (r.stdout, r.stderr)


daemon.stop()
shutil.rmtree(W, ignore_errors=True)
done("readme")
