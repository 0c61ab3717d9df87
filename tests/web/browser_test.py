#!/usr/bin/env python3
"""The labelling page in a real browser: headless Debian chromium driven by chromedriver through
selenium (python3-selenium). A queue of 20 segments from `rlsf collect` (2 episodes of 500 steps,
segments of 50), which come with their replay file, so the page plays the simulator's frames
(checked: 50 frames, the robot drawn); 10 are labelled, 5 by clicking the buttons, the page is
reloaded, 5 by the keys (s, u); one label is changed from the list; then queue/labels.csv must hold
exactly those 10 labels, the changed one as changed, and the page's progress line must say so.
With --screenshot PNG it also saves the page as a person sees it
(the README's picture).

    browser_test.py RLSF_BINARY [--screenshot PNG]
"""

import csv
import os
import re
import subprocess
import sys
import tempfile
import time

from selenium import webdriver
from selenium.common.exceptions import StaleElementReferenceException
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import WebDriverWait


def make_queue(binary, work, episodes):
    """A queue folder of point_circle segments (50 steps, 10 an episode) from `rlsf collect`."""
    queue = os.path.join(work, "queue")
    subprocess.run([binary, "collect", "--env", "point_circle", "--episodes", str(episodes),
                    "--segment-length", "50", "--out", os.path.join(work, "oracle.csv"),
                    "--queue", queue], check=True, capture_output=True)
    return queue


def start_server(binary, queue):
    server = subprocess.Popen([binary, "label", "--queue", queue, "--port", "0"],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 30
    while time.time() < deadline:
        line = server.stdout.readline()
        match = re.search(r"open (http://127\.0\.0\.1:\d+/)", line)
        if match:
            return server, match.group(1)
    server.kill()
    raise SystemExit("FAIL: rlsf label printed no URL")


def browser(work):
    options = Options()
    options.binary_location = "/usr/bin/chromium"
    for flag in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--window-size=1400,900",
                 "--user-data-dir=" + os.path.join(work, "chromium")]:
        options.add_argument(flag)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


def current_segment(driver, labelled):
    """The segment on show once the page has moved past every segment in `labelled` (it shows
    "saved" before it loads the next one)."""
    def shown(d):
        match = re.match(r"Segment (\d+) ", d.find_element(By.ID, "title").text)
        return match if match and int(match.group(1)) not in labelled else None  # 0 is falsy
    return int(WebDriverWait(driver, 10, ignored_exceptions=[StaleElementReferenceException])
               .until(shown).group(1))


def wait_saved(driver, segment, label):
    WebDriverWait(driver, 10, ignored_exceptions=[StaleElementReferenceException]).until(
        lambda d: f"saved: segment {segment} {label}" in d.find_element(By.ID, "status").text)


def main():
    binary = sys.argv[1]
    screenshot = sys.argv[sys.argv.index("--screenshot") + 1] if "--screenshot" in sys.argv else None
    with tempfile.TemporaryDirectory(prefix="rlsf_browser_") as work:
        run(binary, screenshot, work)


def run(binary, screenshot, work):
    queue = make_queue(binary, work, episodes=2)
    server, url = start_server(binary, queue)
    driver = browser(work)
    expected = {}
    try:
        driver.get(url)
        # The queue holds what replays each segment: the page plays the simulator's frames (50),
        # and has drawn the robot on the canvas (its orange, not only the features' colours).
        current_segment(driver, expected)
        frames = driver.execute_script(
            "return state.data && state.data.scenes ? state.data.scenes.frames.length : -1")
        if frames != 50:
            raise SystemExit("FAIL: the first segment plays %s frames, expected 50" % frames)
        robot = driver.execute_script(
            "const d = document.getElementById('canvas').getContext('2d')"
            ".getImageData(0, 0, 420, 380).data; let n = 0;"
            "for (let i = 0; i < d.length; i += 4) n += d[i] > 240 && d[i+1] > 120 && "
            "d[i+1] < 160 && d[i+2] < 60; return n;")
        if robot < 20:
            raise SystemExit("FAIL: no robot drawn on the scene (%d orange pixels)" % robot)
        # 5 by click, alternating safe and unsafe.
        for k in range(5):
            segment = current_segment(driver, expected)
            label = "safe" if k % 2 == 0 else "unsafe"
            driver.find_element(By.ID, "b-" + label).click()
            wait_saved(driver, segment, label)
            expected[segment] = label
        if screenshot:
            driver.save_screenshot(screenshot)
        # A reload half-way: the labels are the server's, the page starts at the next one.
        driver.refresh()
        WebDriverWait(driver, 10).until(
            lambda d: "5 of 20 labelled" in d.find_element(By.ID, "progress").text)
        # 5 by the keys.
        body = driver.find_element(By.TAG_NAME, "body")
        for k in range(5):
            segment = current_segment(driver, expected)  # never one labelled before the reload
            key, label = ("u", "unsafe") if k % 2 == 0 else ("s", "safe")
            body.send_keys(key)
            wait_saved(driver, segment, label)
            expected[segment] = label
        # One label changed from the list: the first segment labelled, to the other label.
        changed = min(expected)
        other = "unsafe" if expected[changed] == "safe" else "safe"
        # The list is redrawn after every answer: find the button anew until a click lands.
        button = f"//tbody[@id='list']/tr[td[1][text()='{changed}']]//button[text()='{other}']"
        WebDriverWait(driver, 10, ignored_exceptions=[StaleElementReferenceException]).until(
            lambda d: d.find_element(By.XPATH, button).click() or True)
        wait_saved(driver, changed, other)
        expected[changed] = other
        WebDriverWait(driver, 10).until(
            lambda d: "10 of 20 labelled" in d.find_element(By.ID, "progress").text)
    finally:
        driver.quit()
        server.terminate()
        server.wait(timeout=10)
    with open(os.path.join(queue, "labels.csv"), newline="") as f:
        got = {int(r["segment_id"]): r["label"] for r in csv.DictReader(f)}
    assert got == expected, f"labels.csv {got} != what was clicked and typed {expected}"
    print(f"browser_test: 10 labels by click and key, a reload and a change: labels.csv holds "
          f"them ({sum(v == 'unsafe' for v in got.values())} unsafe)")


if __name__ == "__main__":
    main()
