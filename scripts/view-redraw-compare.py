#!/usr/bin/env python3
"""The redraw time of two `brdfkit view` builds side by side in one headless Chromium, alternating.

    .venv/bin/python scripts/view-redraw-compare.py OLD_BRDFKIT NEW_BRDFKIT [ROUNDS]

Each round loads each build's page (`brdfkit view 'ggx alpha=0.3' 'lambert kd=0.5'`) and moves
the first `alpha_x` slider 10 times (arrow keys), reading the page's own figure (slider input to
every view redrawn, `window.brdfkitView.lastRedrawMs()`); the builds alternate, old first in
odd rounds and new first in even ones. Prints the medians, their ratio and the load average.
Uses the driver options of tests/python/test_view.py (WebGL2 on SwiftShader).
"""
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
import test_view  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.common.keys import Keys  # noqa: E402


def serve(binary, cwd):
    proc = subprocess.Popen([binary, "view", "ggx alpha=0.3", "lambert kd=0.5"], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return proc, proc.stdout.readline().strip()


def inputs(driver, url, count=10):
    driver.get(url)
    n = test_view.settled(driver)
    slider = driver.find_element(By.CSS_SELECTOR, '#brdfs > li:first-child input[data-param="alpha_x"]')
    times = []
    for k in range(count):
        slider.send_keys(Keys.ARROW_LEFT if k % 2 else Keys.ARROW_RIGHT)
        n = test_view.settled(driver, n)
        times.append(driver.execute_script("return window.brdfkitView.lastRedrawMs();"))
    return times


STATE = """const v = window.brdfkitView;
return v && {ready: v.ready, idle: v.idle(), redraws: v.redraws(), running: v.state.running,
             dirty: v.state.dirty, status: document.getElementById("status").textContent};"""


def page_state(driver):
    return {"state": driver.execute_script(STATE), "console": driver.get_log("browser")}


def main():
    old, new = sys.argv[1], sys.argv[2]
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 4
    cwd = tempfile.mkdtemp(prefix="brdfkit-view-compare-")
    servers = {}
    browser = None
    times = {"old": [], "new": []}
    loads = []
    try:
        for which, binary in (("old", old), ("new", new)):
            servers[which] = serve(binary, cwd)
        browser = test_view.browser.__wrapped__()
        driver = next(browser)
        for r in range(rounds):
            for which in (("old", "new") if r % 2 == 0 else ("new", "old")):
                try:
                    times[which] += inputs(driver, servers[which][1])
                except Exception:
                    print(f"round {r}: the {which} page did not settle: {page_state(driver)}")
                    raise
            loads.append(Path("/proc/loadavg").read_text().split()[0])
    finally:
        for proc, _ in servers.values():
            proc.send_signal(2)
            proc.wait(timeout=20)
        if browser is not None:
            next(browser, None)
    med = {k: statistics.median(v) for k, v in times.items()}
    for k in ("old", "new"):
        print(f"{k}: median {med[k]:.1f} ms, max {max(times[k]):.1f} ms over {len(times[k])} inputs")
    print(f"new / old (medians): {med['new'] / med['old']:.2f}; load average (1 min) after each round: {' '.join(loads)}")


if __name__ == "__main__":
    main()
