#!/usr/bin/env python3
"""The live web view in a real browser (ctest label `browser`).

Starts a paced lockstep fleet with the view on (fleet_launch --http --pace 20
--hold), loads the page in headless Chromium driven over the DevTools protocol on
a pipe (no port is opened for it), and checks from the rendered DOM that every
agent of the scenario is drawn and moves between two reads. Then it sends a goal
from the page (window.fleetView.sendGoal, a fetch with the token), checks that the
daemon accepted it and that the agent reached it, and saves a screenshot. It zooms
with the mouse wheel (the point under the cursor stays put) and pans by dragging
(which sends no goal). With --https the fleet's PKI script issues the view's
certificate, the daemon serves HTTPS, and Chromium trusts that certificate only
(its public key pinned), so every check runs over TLS.
Exit 0 when every check holds; each failed check is printed.
"""
import argparse
import base64
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time


class Browser:
    """Headless Chromium over --remote-debugging-pipe: fd 3 in, fd 4 out, NUL-framed JSON."""

    def __init__(self, chromium, profile_dir, extra_flags=()):
        to_chrome_r, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_w = os.pipe()

        def wire_fds():
            os.dup2(to_chrome_r, 3)
            os.dup2(from_chrome_w, 4)

        self.proc = subprocess.Popen(
            [chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--remote-debugging-pipe", "--user-data-dir=" + profile_dir, "--window-size=1280,800",
             *extra_flags, "about:blank"],
            preexec_fn=wire_fds, close_fds=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._next_id = 0
        self._buffer = b""
        self.session = None

    def _read_message(self, deadline):
        while b"\0" not in self._buffer:
            if time.time() > deadline:
                raise TimeoutError("the browser did not answer")
            chunk = os.read(self._from_chrome, 1 << 16)
            if not chunk:
                raise RuntimeError("the browser closed its pipe")
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method, params=None, session=True, timeout=30.0):
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params or {}}
        if session and self.session:
            message["sessionId"] = self.session
        os.write(self._to_chrome, json.dumps(message).encode() + b"\0")
        deadline = time.time() + timeout
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})

    def open(self, url):
        target = self.call("Target.createTarget", {"url": "about:blank"}, session=False)["targetId"]
        self.session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True},
                                 session=False)["sessionId"]
        self.call("Page.navigate", {"url": url})

    def evaluate(self, expression, timeout=30.0):
        result = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                                "awaitPromise": True}, timeout=timeout)
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def screenshot(self, path):
        data = self.call("Page.captureScreenshot", {"format": "png"})["data"]
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))

    def close(self):
        try:
            self.call("Browser.close", session=False, timeout=5.0)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()


DRAWN_AGENTS = """JSON.stringify(Array.from(document.querySelectorAll('#map g.agent')).map(g => ({
  id: g.dataset.id, x: parseFloat(g.dataset.x), y: parseFloat(g.dataset.y), mode: g.dataset.mode})))"""


def wait_for(predicate, timeout, step=0.2):
    deadline = time.time() + timeout
    while time.time() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(step)
    return predicate()


def check_zoom_and_pan(browser, check):
    """The wheel zooms about the cursor; a drag pans by as much as the mouse moved and sends no goal."""
    rect = browser.evaluate("(() => { const r = document.getElementById('map').getBoundingClientRect(); "
                            "return [r.left, r.top, r.width, r.height]; })()")
    # whole pixels: a MouseEvent's clientX and clientY are integers
    cx, cy = round(rect[0] + 0.3 * rect[2]), round(rect[1] + 0.6 * rect[3])
    box0 = browser.evaluate("window.fleetView.viewBox()")
    anchor = browser.evaluate(f"window.fleetView.worldAt({cx}, {cy})")
    browser.call("Input.dispatchMouseEvent", {"type": "mouseWheel", "x": cx, "y": cy, "deltaX": 0, "deltaY": -300})
    box1 = wait_for(lambda: (lambda b: b if b[2] < box0[2] * 0.9 else None)(browser.evaluate("window.fleetView.viewBox()")), 5)
    check(bool(box1) and abs(box1[2] / box0[2] - 0.6376) < 0.01,
          f"the wheel zooms in (viewBox width {box0[2]:.3f} -> {box1[2] if box1 else None}, expected x 0.638)")
    if not box1:
        return
    under = browser.evaluate(f"window.fleetView.worldAt({cx}, {cy})")
    check(abs(under[0] - anchor[0]) < 1e-5 and abs(under[1] - anchor[1]) < 1e-5,
          f"the point under the cursor stays put when zooming ({anchor} -> {under})")
    px_per_m = browser.evaluate("document.getElementById('map').getScreenCTM().a")
    shown = browser.evaluate("document.getElementById('goal-result').textContent")
    goals_before = browser.evaluate("document.querySelectorAll('#layer-overlay .click-mark').length")
    browser.call("Input.dispatchMouseEvent", {"type": "mousePressed", "x": cx, "y": cy, "button": "left",
                                              "buttons": 1, "clickCount": 1})
    for k in range(1, 7):
        browser.call("Input.dispatchMouseEvent", {"type": "mouseMoved", "x": cx + 20 * k, "y": cy + 10 * k,
                                                  "button": "left", "buttons": 1})
    browser.call("Input.dispatchMouseEvent", {"type": "mouseReleased", "x": cx + 120, "y": cy + 60, "button": "left",
                                              "buttons": 0, "clickCount": 1})
    box2 = browser.evaluate("window.fleetView.viewBox()")
    check(abs(box2[0] - (box1[0] - 120 / px_per_m)) < 1e-6 and abs(box2[1] - (box1[1] - 60 / px_per_m)) < 1e-6
          and abs(box2[2] - box1[2]) < 1e-9,
          f"a drag of (120, 60) px pans the map by as much ({box1[:2]} -> {box2[:2]}, {px_per_m:.2f} px/m)")
    time.sleep(0.3)
    marks = browser.evaluate("document.querySelectorAll('#layer-overlay .click-mark').length")
    check(marks == goals_before and browser.evaluate("document.getElementById('goal-result').textContent") == shown,
          "the drag sent no goal")
    browser.evaluate("document.getElementById('zoom-fit').click()")
    check(browser.evaluate("window.fleetView.viewBox()") == box0, "'fit' shows the whole world again")


def pinned_certificate(scratch, bin_dir):
    """The view's certificate from the fleet's PKI script; returns (cert, key, SPKI SHA-256 in base64)."""
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../deploy/security/make-fleet-pki.sh")
    pki = os.path.join(scratch, "pki")
    subprocess.run([script, pki, "--web", ""], check=True, stdout=subprocess.DEVNULL)
    cert, key = os.path.join(pki, "web/cert.pem"), os.path.join(pki, "web/key.pem")
    pub = subprocess.run(["openssl", "x509", "-in", cert, "-noout", "-pubkey"], check=True, capture_output=True).stdout
    der = subprocess.run(["openssl", "pkey", "-pubin", "-outform", "der"], input=pub, check=True,
                         capture_output=True).stdout
    import hashlib
    return cert, key, base64.b64encode(hashlib.sha256(der).digest()).decode()


def check_replay(browser, url, name, csv_path, check):
    """The page replays a recorded run: at a tick, every agent where the CSV has it (dt 0.05 s)."""
    tick = 100
    with open(csv_path) as f:
        rows = [line.rstrip("\n").split(",") for line in f][1:]
    want = {r[1]: (float(r[2]), float(r[3])) for r in rows if abs(float(r[0]) - tick * 0.05) < 1e-9}
    browser.call("Page.navigate", {"url": url.split("#")[0] + "?replay=" + name})
    ticks = wait_for(lambda: browser.evaluate("window.fleetView && window.fleetView.replayTicks && "
                                              "window.fleetView.replayTicks()"), 20)
    check(bool(ticks) and ticks > tick, f"the page opened the recorded run '{name}' ({ticks} ticks)")
    if not ticks:
        return
    browser.evaluate(f"window.fleetView.seek({tick})")
    drawn = {a["id"]: (a["x"], a["y"]) for a in json.loads(browser.evaluate(DRAWN_AGENTS))}
    close = all(i in drawn and abs(drawn[i][0] - p[0]) < 1e-3 and abs(drawn[i][1] - p[1]) < 1e-3
                for i, p in want.items())
    check(bool(want) and close, f"at tick {tick} of the replay every agent is where the CSV has it "
                                f"(drawn {drawn}, recorded {want})")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True, help="directory of fleet_launch")
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--chromium", default="chromium")
    ap.add_argument("--domain", type=int, default=116)
    ap.add_argument("--port", type=int, default=18116)
    ap.add_argument("--screenshot", required=True, help="where to save the page's screenshot")
    ap.add_argument("--goal", default="a,3.0,2.0", help="ID,X,Y of the goal sent from the page")
    ap.add_argument("--https", action="store_true", help="serve and check the view over HTTPS")
    args = ap.parse_args()
    offset = int(os.environ.get("FLEET_TEST_DOMAIN_OFFSET", "0"))
    domain, port = args.domain + offset, args.port + offset
    goal_id, gx, gy = args.goal.split(",")
    gx, gy = float(gx), float(gy)
    failures = []

    def check(ok, what):
        print(("ok     " if ok else "FAILED ") + what, flush=True)
        if not ok:
            failures.append(what)

    scratch = tempfile.mkdtemp(prefix="fleet_browser_")
    out_dir = os.path.join(scratch, "out")
    # A recorded run for the page to replay (the daemon serves --out-dir's runs).
    subprocess.run([os.path.join(args.bin, "fleet_sim"), "run", args.scenario, "--out-dir", out_dir],
                   check=True, stdout=subprocess.DEVNULL)
    recorded = sorted(f[:-4] for f in os.listdir(out_dir) if f.endswith(".csv"))[0]
    tls_args, browser_flags = [], []
    if args.https:
        cert, key, spki = pinned_certificate(scratch, args.bin)
        tls_args = ["--http-cert", cert, "--http-key", key]
        browser_flags = ["--ignore-certificate-errors-spki-list=" + spki]
    env = dict(os.environ)
    env.setdefault("FASTRTPS_DEFAULT_PROFILES_FILE",
                   os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../deploy/fastdds/local_host.xml"))
    fleet = subprocess.Popen(
        [os.path.join(args.bin, "fleet_launch"), args.scenario, "--domain", str(domain), "--pace", "20",
         "--http", f"127.0.0.1:{port}", "--hold", "--out-dir", out_dir, *tls_args],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, start_new_session=True)
    browser = None
    try:
        url = None
        deadline = time.time() + 60
        while url is None and time.time() < deadline:
            line = fleet.stdout.readline()
            if not line:
                break
            print("fleet_launch: " + line.rstrip(), flush=True)
            m = re.search(r"live web view at (\S+)", line)
            if m:
                url = m.group(1)
        if url is None:
            check(False, "fleet_launch printed the web view's URL")
            return 1
        scheme = "https://" if args.https else "http://"
        check(url.startswith(scheme), f"the view is served over {scheme[:-3]} ({url})")
        expected = set(subprocess.run([os.path.join(args.bin, "fleet_scenario"), "ids", args.scenario],
                                      check=True, capture_output=True, text=True).stdout.split())
        if not shutil.which(args.chromium):
            check(False, f"'{args.chromium}' is installed (deploy/install-deps.sh installs Debian's chromium)")
            return 1
        browser = Browser(args.chromium, os.path.join(scratch, "profile"), browser_flags)
        # The daemon may still be binding its port when the launcher prints the URL.
        browser.open(url)

        def drawn():
            try:
                agents = json.loads(browser.evaluate(DRAWN_AGENTS))
            except Exception:
                return None
            return agents if {a["id"] for a in agents} >= expected and agents else None

        first = wait_for(drawn, 30)
        if not first:
            browser.call("Page.reload")
            first = wait_for(drawn, 30)
        check(bool(first), f"every agent of the scenario ({', '.join(sorted(expected))}) is drawn on the map")
        if not first:
            return 1
        time.sleep(1.0)
        second = drawn() or []
        moved = {a["id"] for a in first for b in second
                 if a["id"] == b["id"] and (abs(a["x"] - b["x"]) > 1e-3 or abs(a["y"] - b["y"]) > 1e-3)}
        check(moved >= expected, f"every agent moved between two reads 1 s apart (moved: {sorted(moved)})")
        rows = browser.evaluate("document.querySelectorAll('#agents tr[data-id]').length")
        check(rows == len(expected), f"the side panel lists {len(expected)} agents (found {rows})")
        live = browser.evaluate("document.getElementById('connection').textContent")
        check("live" in (live or ""), f"the page says it is live (it says '{live}')")

        # Mid-run, with an agent selected (its planned path drawn): the screenshot.
        browser.evaluate(f"document.querySelector('#agents tr[data-id={json.dumps(goal_id)}]').click()")
        selected = browser.evaluate("!!document.getElementById('selected-path')")
        check(selected, f"clicking '{goal_id}' in the panel draws its planned path")
        browser.screenshot(args.screenshot)
        check(os.path.getsize(args.screenshot) > 10000, f"a screenshot was saved to {args.screenshot}")
        reply = browser.evaluate(f"window.fleetView.sendGoal({json.dumps(goal_id)}, {gx}, {gy})")
        check(bool(reply) and reply.get("accepted") is True,
              f"the goal ({gx}, {gy}) for '{goal_id}' sent from the page is accepted: {reply}")
        shown = browser.evaluate("document.getElementById('goal-result').textContent")
        check("accepted" in (shown or ""), f"the page shows the daemon's reason ('{shown}')")
        refused = browser.evaluate(f"window.fleetView.sendGoal({json.dumps(goal_id)}, 0.0, 2.0)")
        check(bool(refused) and refused.get("accepted") is False and "wall" in refused.get("reason", ""),
              f"a goal inside a wall is refused with its reason: {refused}")

        def reached():
            for a in drawn() or []:
                if a["id"] == goal_id and abs(a["x"] - gx) < 0.15 and abs(a["y"] - gy) < 0.15 \
                        and a["mode"] == "arrived":
                    return a
            return None

        at = wait_for(reached, 60, step=0.5)
        check(bool(at), f"'{goal_id}' reached ({gx}, {gy}) and is drawn there, arrived ({at})")
        if args.https:
            check(browser.evaluate("location.protocol") == "https:" and
                  browser.evaluate("window.isSecureContext") is True, "the page is a secure context over HTTPS")
        check_zoom_and_pan(browser, check)
        check_replay(browser, url, recorded, os.path.join(out_dir, recorded + ".csv"), check)
    finally:
        if browser:
            browser.close()
        if fleet.poll() is None:
            os.killpg(fleet.pid, signal.SIGINT)
            try:
                fleet.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(fleet.pid, signal.SIGKILL)
                fleet.wait()
        shutil.rmtree(scratch, ignore_errors=True)
    print(f"{len(failures)} of the checks failed" if failures else "every check passed", flush=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
