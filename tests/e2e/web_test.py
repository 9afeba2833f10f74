#!/usr/bin/python3
"""The operator's web page in a real browser: headless Chromium (Debian's
chromium and chromium-driver, through python3-selenium) on the page a real
medialpartd serves.  A layer through the file input, its robots and cells,
a click on the alpha curve, a self-intersecting layer's error, a mesh, a
busy daemon, a daemon with a token; screenshots at 1280x800 and on a
390-px phone in build/.  Usage: web_test.py BIN_DIR [SHOTS_DIR].
Last line: "web: N passed, M failed"."""
import json, os, socket, struct, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "integration"))
from harness import Daemon, curl, haproxy, metric  # noqa: E402
from report import done, test  # noqa: E402
from selenium import webdriver  # noqa: E402
from selenium.webdriver.chrome.service import Service  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402

BIN = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "bin")
SHOTS = os.path.abspath(sys.argv[2] if len(sys.argv) > 2 else "build")
ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
LAYER = os.path.join(ROOT, "tests", "data", "corpus", "real_dragon_x050.json")
T = tempfile.mkdtemp()


def daemon(*args):
    d = Daemon(*args, path=os.path.join(BIN, "medialpartd"))
    return d, d.ports


def browser():
    o = webdriver.ChromeOptions()
    o.binary_location = "/usr/bin/chromium"
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu", "--window-size=1280,800"):
        o.add_argument(a)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=o)


def wait_state(b, states=("done", "error"), timeout=120):
    t0 = time.time()
    while time.time() - t0 < timeout:
        s = b.find_element(By.TAG_NAME, "body").get_attribute("data-state")
        if s in states:
            return s
        time.sleep(0.05)
    raise AssertionError("the page stayed %r: %s" % (s, b.find_element(By.ID, "status").text))


def runs(b):
    return int(b.find_element(By.TAG_NAME, "body").get_attribute("data-runs") or 0)


def click_run(b, how=None):
    """Starts a run (by the button, or how()) and waits for its end."""
    before = runs(b)
    (how or b.find_element(By.ID, "run").click)()
    t0 = time.time()
    while runs(b) == before and time.time() - t0 < 30:  # the click handled, not an earlier run's state
        time.sleep(0.02)
    return wait_state(b)


def run_file(b, input_id, path):
    b.find_element(By.ID, input_id).send_keys(path)
    return click_run(b)


def cli(*args):
    r = subprocess.run([os.path.join(BIN, "medialpart"), *args], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return r


D, PORTS = daemon()
URL = "http://127.0.0.1:%d/" % PORTS["http"]
B = browser()


@test
def a_layer_runs_in_the_browser():
    B.get(URL)
    assert B.find_element(By.ID, "version").text.startswith("v")
    assert run_file(B, "layer-file", LAYER) == "done", B.find_element(By.ID, "status").text
    out = os.path.join(T, "cli.json")
    cli("partition", LAYER, "-q", "-o", out, "--svg", os.path.join(T, "cli.svg"))
    want = json.load(open(out))
    n = int(B.find_element(By.ID, "robots").text)
    assert n == want["robots"], (n, want["robots"])
    cells = B.find_elements(By.CSS_SELECTOR, "svg#view .cell")
    assert len(cells) == n, (len(cells), n)
    tips = [c.find_element(By.TAG_NAME, "title").get_attribute("textContent") for c in cells]
    assert all(" mm² (" in t and " %)" in t and " s" in t for t in tips), tips[:3]
    # the legend: one row per robot with its colour, id, area and print time, as the result has them
    rows = B.find_elements(By.CSS_SELECTOR, "table#robot-table tr.robot-row")
    assert len(rows) == n, (len(rows), n)
    got = [[td.text for td in r.find_elements(By.TAG_NAME, "td")][1:] for r in rows]
    assert got == [[str(c["robot"]), "%.1f" % c["area"], "%.1f" % c["time_s"]] for c in want["cells"]], got[:3]
    assert B.find_elements(By.CSS_SELECTOR, "svg#view .mat") and B.find_elements(By.CSS_SELECTOR, "svg#view .disk")
    # the keys: a scale bar in mm, and the medial axis's radius scale
    bar = B.find_element(By.CSS_SELECTOR, "svg#view .keys .scale-bar")
    assert float(bar.get_attribute("x2")) > float(bar.get_attribute("x1"))
    keys = B.find_element(By.CSS_SELECTOR, "svg#view .keys").get_attribute("textContent")
    assert " mm" in keys and "medial axis radius 0" in keys, keys
    assert len(B.find_elements(By.CSS_SELECTOR, "svg#view .keys .radius-key")) == 12
    assert len(B.find_elements(By.CSS_SELECTOR, "svg#curve .step")) == len(want["alpha_curve"])
    state = B.execute_script("return window.medialpartState.result")
    assert state["robots"] == n and state["imbalance"] == want["imbalance"], (state["imbalance"], want["imbalance"])
    assert state["svg"] == open(os.path.join(T, "cli.svg")).read()  # the download is the CLI's picture
    for k in ("dl-json", "dl-svg", "dl-geojson"):
        assert B.find_element(By.ID, k).is_enabled(), k
    B.save_screenshot(os.path.join(SHOTS, "web-1280x800.png"))


@test
def the_mat_toggle_and_a_click_on_the_curve():
    B.find_element(By.ID, "show-mat").click()
    assert not B.find_elements(By.CSS_SELECTOR, "svg#view .mat")
    B.find_element(By.ID, "show-mat").click()
    curve = B.execute_script("return window.medialpartState.result.alpha_curve")
    pick = max(range(len(curve)), key=lambda k: curve[k]["to"] - curve[k]["from"])  # the widest step
    steps = B.find_elements(By.CSS_SELECTOR, "svg#curve .step")
    assert click_run(B, lambda: B.execute_script("arguments[0].dispatchEvent(new MouseEvent('click', {bubbles: true}))",
                                                 steps[pick])) == "done"
    n = int(B.find_element(By.ID, "robots").text)
    assert n == curve[pick]["robots"], (n, curve[pick])
    assert len(B.find_elements(By.CSS_SELECTOR, "svg#view .cell")) == n


@test
def a_bad_layer_shows_the_daemons_error():
    bad = os.path.join(T, "bowtie.json")
    json.dump({"type": "Polygon", "coordinates": [[[0, 0], [10, 10], [10, 0], [0, 10], [0, 0]]]}, open(bad, "w"))
    assert run_file(B, "layer-file", bad) == "error"
    text = B.find_element(By.ID, "status").text
    assert text.startswith("self_intersection: ring 0 self-intersects near (5, 5)"), text


def box_stl(path):
    """A 40 x 20 x 3 box as binary STL."""
    v = [(x, y, z) for z in (0, 3) for y in (0, 20) for x in (0, 40)]
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    tris = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    with open(path, "wb") as f:
        f.write(b"\0" * 80 + struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *v[i]) for i in t) + b"\0\0")


@test
def a_whole_part_with_a_z_slider():
    stl = os.path.join(T, "box.stl")
    box_stl(stl)
    B.get(URL)
    B.find_element(By.ID, "layer-height").clear()
    B.find_element(By.ID, "layer-height").send_keys("1")
    assert run_file(B, "mesh-file", stl) == "done", B.find_element(By.ID, "status").text
    assert B.find_element(By.ID, "part").is_displayed()
    slider = B.find_element(By.ID, "z-slider")
    assert slider.get_attribute("max") == "2", slider.get_attribute("max")  # z = 0.5, 1.5, 2.5
    assert B.find_elements(By.CSS_SELECTOR, "svg#part-plot polyline")
    B.execute_script("arguments[0].value = 2; arguments[0].dispatchEvent(new Event('input'))", slider)
    assert B.find_element(By.ID, "z-label").text.startswith("z = 2.5 mm:"), B.find_element(By.ID, "z-label").text  # (to the layers' precision)
    assert len(B.find_elements(By.CSS_SELECTOR, "svg#view .cell")) >= 1
    # the team: the rule's recommendation, the makespan curve, one row per robot of the part
    summary = B.execute_script("return window.medialpartState.rows")
    line = B.find_element(By.ID, "team-line").text
    assert "the rule recommends" in line and "makespan" in line, line
    assert B.find_elements(By.CSS_SELECTOR, "svg#makespan polyline.makespan")
    results = B.execute_script("return window.medialpartState.results")
    ids = sorted({c["robot"] for r in results if r for c in r["cells"]})
    prow = B.find_elements(By.CSS_SELECTOR, "table#part-robots tr.part-robot-row")
    assert [int(r.find_elements(By.TAG_NAME, "td")[1].text) for r in prow] == ids, (ids, len(prow))
    assert all(r.get("time_s", 0) > 0 for r in summary if r.get("robots")), summary
    assert all(r.get("svg", "").startswith("<?xml") for r in results if r), "a mesh layer's picture.svg is empty"
    assert B.find_element(By.ID, "dl-summary").is_enabled()  # the part's summary downloads too
    # robots with bodies: the part's bases (and their reach) on the layer view, the layer's schedule as a Gantt chart
    state = B.execute_script("return window.medialpartState.summary")
    assert len(B.find_elements(By.CSS_SELECTOR, "svg#view rect.base")) == len(state["bases"]) == state["team"]["size"]
    tasks = B.find_elements(By.CSS_SELECTOR, "svg#gantt rect.task")
    assert tasks and len(tasks) == len(results[2]["schedule"]["tasks"]), (len(tasks), results[2]["schedule"])
    B.save_screenshot(os.path.join(SHOTS, "web-part.png"))


@test
def the_programs_on_the_page():
    """With "programs" ticked, the page asks for the G-code: every robot's
    file as the CLI writes it, byte for byte, and each robot's toolpaths
    drawn on the layer view."""
    stl = os.path.join(T, "box_gcode.stl")
    box_stl(stl)
    d = os.path.join(T, "box_gcode")
    cli("part", stl, "-q", "-o", os.path.join(T, "box_gcode_out"), "--layer-height", "0.3", "--gcode", d)
    want = {int(f[6:-6]): open(os.path.join(d, f)).read() for f in os.listdir(d)}
    B.get(URL)
    B.find_element(By.ID, "with-gcode").click()  # the 1 mm default is no bead: ticking the box makes it 0.2
    assert B.find_element(By.ID, "layer-height").get_attribute("value") == "0.2"
    B.find_element(By.ID, "layer-height").clear()
    B.find_element(By.ID, "layer-height").send_keys("0.3")
    assert run_file(B, "mesh-file", stl) == "done", B.find_element(By.ID, "status").text
    got = {int(k): v for k, v in B.execute_script("return window.medialpartState.programs").items()}
    assert got == want, (sorted(got), sorted(want), [len(v) for v in got.values()], [len(v) for v in want.values()])
    assert B.find_element(By.ID, "dl-gcode").is_enabled()
    res = B.execute_script("return window.medialpartState.results[Number(document.getElementById('z-slider').value)]")
    paths = B.find_elements(By.CSS_SELECTOR, "svg#view path.toolpath")
    assert len(paths) == len(res["cells"]) >= 1, (len(paths), len(res["cells"]))
    assert sorted(int(p.get_attribute("data-robot")) for p in paths) == sorted(c["robot"] for c in res["cells"])
    assert all(len(p.get_attribute("d")) > 100 for p in paths), [len(p.get_attribute("d")) for p in paths]
    B.save_screenshot(os.path.join(SHOTS, "web-gcode.png"))
    B.find_element(By.ID, "show-paths").click()  # off: the view without them
    assert not B.find_elements(By.CSS_SELECTOR, "svg#view path.toolpath")


def plan_of(summary):
    """A summary as every front end must give it: all but timings, paths and
    the source's name (a file here, the mesh's format in a daemon's)."""
    s = {k: v for k, v in summary.items() if k not in ("timing_ms", "source", "triangles")}
    s["layers"] = [{k: v for k, v in row.items() if k != "file"} for row in s["layers"]]
    # (numbers as numbers: a page's JavaScript has no 1.0 apart from 1)
    return json.dumps(json.loads(json.dumps(s), parse_int=float), sort_keys=True)


def differs(a, b):
    """The members where summaries a and b differ (for the message)."""
    return [(k, str(a.get(k))[:200], str(b.get(k))[:200]) for k in sorted(set(a) | set(b))
            if k not in ("timing_ms", "source", "triangles", "layers") and a.get(k) != b.get(k)] or "the layers' rows"


def four_plans(mesh, scale, farm_port):
    """The summaries of mesh (scaled, 2 mm layers) planned in-process, by
    part --server to farm_port, by POST /v1/parts and through the page."""
    args = ["part", mesh, "-q", "--layer-height", "2", "--scale", str(scale)]
    name = os.path.basename(mesh)
    cli(*args, "-o", os.path.join(T, name + ".local"))
    cli(*args, "-o", os.path.join(T, name + ".farm"), "--server", "127.0.0.1:%d" % farm_port)
    code, body = curl("http://127.0.0.1:%d/v1/parts?layer_height=2&scale=%s" % (PORTS["http"], scale), "--data-binary",
                      "@" + mesh, "-H", "Content-Type: application/octet-stream")
    assert code == 200, body[:300]
    B.get(URL)
    for field, value in (("layer-height", "2"), ("scale", str(scale))):
        B.find_element(By.ID, field).clear()
        B.find_element(By.ID, field).send_keys(value)
    assert run_file(B, "mesh-file", mesh) == "done", B.find_element(By.ID, "status").text
    local, farm = (json.load(open(os.path.join(T, name + k, "summary.json"))) for k in (".local", ".farm"))
    return local, farm, json.loads(body)["summary"], B.execute_script("return window.medialpartState.summary")


@test
def one_plan_on_every_front_end():
    """Real meshes (libcgal-demo's bull at 75 mm and couplingdown at 100 mm,
    2 mm layers) planned in-process, by part --server through HAProxy to
    two daemons, by POST /v1/parts and through the page: the four
    summaries agree (issue 29)."""
    import tarfile
    meshes = []
    with tarfile.open("/usr/share/doc/libcgal-dev/data.tar.gz") as tar:
        for name, scale in (("bull", 75), ("couplingdown", 100)):
            path = os.path.join(T, name + ".off")
            open(path, "wb").write(tar.extractfile("data/meshes/%s.off" % name).read())
            meshes.append((path, scale))
    a, b = (Daemon("--proxy-from", "127.0.0.1", path=os.path.join(BIN, "medialpartd")) for _ in range(2))
    hp, tcp, _ = haproxy([a, b])
    try:
        for mesh, scale in meshes:
            local, farm, http, page = four_plans(mesh, scale, tcp)
            assert local["planned_layers"] >= 15 and local["failed_layers"] == 0 and local["plan"] == "complete"
            for what, got in (("part --server", farm), ("POST /v1/parts", http), ("the page", page)):
                assert plan_of(got) == plan_of(local), ("%s: %s's plan differs from in-process" % (mesh, what),
                                                        differs(got, local))
            line = B.find_element(By.ID, "team-line").text
            assert line == local["team"]["line"] and line.startswith("team: %d robot" % local["team"]["size"]), line
            assert "proto/" not in line and ".h" not in line, line  # no source paths in operator text
        # the farm spreads: every layer alone (one batch of them all) on 4 connections, through leastconn to
        # HAProxy's three servers (a, b, a): both daemons partition, and the plan is still the in-process one
        mesh, scale = meshes[0]
        args = ["part", mesh, "-q", "--layer-height", "2", "--scale", str(scale), "--no-coherent", "--jobs", "4"]
        cli(*args, "-o", os.path.join(T, "alone.local"))
        before = [metric(d.http, 'medialpart_jobs_total{outcome="ok"}') or 0 for d in (a, b)]
        cli(*args, "-o", os.path.join(T, "alone.farm"), "--server", "127.0.0.1:%d" % tcp)
        served = [(metric(d.http, 'medialpart_jobs_total{outcome="ok"}') or 0) - n for d, n in zip((a, b), before)]
        assert all(n > 0 for n in served), served
        alone = [json.load(open(os.path.join(T, k, "summary.json"))) for k in ("alone.local", "alone.farm")]
        assert plan_of(alone[1]) == plan_of(alone[0]), differs(alone[1], alone[0])
    finally:
        hp.terminate()
        a.stop(), b.stop()


@test
def a_failed_part_clears_the_last_plan():
    B.get(URL)
    B.find_element(By.ID, "layer-height").clear()
    B.find_element(By.ID, "layer-height").send_keys("1")
    stl = os.path.join(T, "box2.stl")
    box_stl(stl)
    assert run_file(B, "mesh-file", stl) == "done", B.find_element(By.ID, "status").text
    assert B.find_element(By.ID, "team-line").text.startswith("team: ")
    B.find_element(By.ID, "layer-height").clear()
    B.find_element(By.ID, "layer-height").send_keys("50")  # over the 3 mm box: no layer at all
    assert click_run(B) == "error"
    assert "no layer" in B.find_element(By.ID, "status").text, B.find_element(By.ID, "status").text
    assert B.find_element(By.ID, "team-line").text == "", B.find_element(By.ID, "team-line").text
    assert not B.find_elements(By.CSS_SELECTOR, "svg#makespan polyline"), "the old part's curve is still shown"
    assert not B.find_elements(By.CSS_SELECTOR, "table#part-robots tr.part-robot-row"), "the old part's robots are still shown"


@test
def a_phone_screen():
    B.get(URL)
    B.set_window_size(390, 844)
    assert run_file(B, "layer-file", LAYER) == "done"
    width = B.execute_script("return document.documentElement.scrollWidth")
    assert width <= 390, width  # nothing wider than the screen
    view = B.find_element(By.ID, "view").size
    assert view["width"] > 300, view
    B.execute_script("document.getElementById('view').scrollIntoView()")
    B.save_screenshot(os.path.join(SHOTS, "web-390-phone.png"))
    B.set_window_size(1280, 800)


@test
def a_busy_daemon_says_so():
    d, ports = daemon("--workers", "1", "--queue", "1", "--max-work", "1000000000000000", "--drain-timeout-ms", "100")
    try:
        s = socket.create_connection(("127.0.0.1", ports["tcp"]))
        f = s.makefile("rb")
        slow = {"generations": 100000, "stall": 100000}
        send = lambda k: s.sendall((json.dumps({"id": k, "layer": json.load(open(LAYER)), "params": slow}) + "\n").encode())
        send(0)  # one running ...
        while json.loads(f.readline()).get("event") != "progress":
            pass
        send(1)  # ... and one queued: the queue (1) is full
        while True:
            e = json.loads(f.readline())
            if e.get("id") == 1:
                assert e["event"] == "accepted", e
                break
        B.get("http://127.0.0.1:%d/" % ports["http"])
        assert run_file(B, "layer-file", LAYER) == "error"
        text = B.find_element(By.ID, "status").text
        assert text.startswith("busy: ") and text.endswith("(retry after 1 s)"), text
        s.close()
    finally:
        d.stop()


@test
def a_daemon_with_a_token():
    d, ports = daemon("--auth-token", "s3cret")
    try:
        B.get("http://127.0.0.1:%d/" % ports["http"])
        B.execute_script("sessionStorage.clear()")
        B.get("http://127.0.0.1:%d/" % ports["http"])
        assert run_file(B, "layer-file", LAYER) == "error"
        assert B.find_element(By.ID, "status").text.startswith("unauthorized: ")
        assert B.find_element(By.ID, "auth").is_displayed()
        B.find_element(By.ID, "token").send_keys("s3cret")
        B.find_element(By.ID, "save-token").click()
        assert click_run(B) == "done", B.find_element(By.ID, "status").text
        assert int(B.find_element(By.ID, "robots").text) == len(B.find_elements(By.CSS_SELECTOR, "svg#view .cell"))
    finally:
        d.stop()


B.quit()
D.stop()
done("web", " (screenshots in %s)" % SHOTS)
