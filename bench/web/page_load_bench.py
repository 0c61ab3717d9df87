#!/usr/bin/env python3
"""How soon the labelling page plays its first segment: headless chromium opens `rlsf label`'s
page on 127.0.0.1 `--loads` times (a fresh browser profile, then reloads); each time the page
itself reports, in milliseconds since its navigation started, when the first segment's title was
up and when its animation had moved one step. Prints JSON with every load and the medians.

    /usr/bin/python3 bench/web/page_load_bench.py build/rlsf [--loads 7]
"""

import json
import os
import shutil
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "web"))
from browser_test import browser, make_queue, start_server  # noqa: E402

# Polls in the page until the first segment is shown and has advanced a step.
WAIT_FOR_PLAY = """
const done = arguments[arguments.length - 1];
let titled = null, first = null;
(function poll() {
  const title = document.getElementById("title").textContent;
  const step = document.getElementById("step").textContent;
  if (title.startsWith("Segment ")) {
    if (titled === null) { titled = performance.now(); first = step; }
    else if (step !== first) { done([titled, performance.now()]); return; }
  }
  setTimeout(poll, 2);
})();
"""


def main():
    binary = sys.argv[1]
    loads = int(sys.argv[sys.argv.index("--loads") + 1]) if "--loads" in sys.argv else 7
    work = tempfile.mkdtemp(prefix="rlsf_page_bench_")
    queue = make_queue(binary, work, episodes=4)
    server, url = start_server(binary, queue)
    driver = browser(work)
    driver.set_script_timeout(30)
    shown, playing = [], []
    try:
        for _ in range(loads):
            driver.get(url)
            t_shown, t_playing = driver.execute_async_script(WAIT_FOR_PLAY)
            shown.append(t_shown)
            playing.append(t_playing)
    finally:
        driver.quit()
        server.terminate()
        server.wait(timeout=10)
        shutil.rmtree(work, ignore_errors=True)
    json.dump({"benchmark": "label_page_first_segment", "queue_segments": 40, "loads": loads,
               "first_segment_shown_ms": shown, "first_step_played_ms": playing,
               "median_shown_ms": statistics.median(shown),
               "median_played_ms": statistics.median(playing)}, sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    main()
