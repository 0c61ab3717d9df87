#!/usr/bin/env python3
"""`feedback.evaluator: web` end to end: an RLSF training on pendulum_constrained waits at each
query round for a person on the labelling page; this script is the person, over the page's HTTP
API. Round 1 is labelled whole (segment ids even: unsafe, odd: safe). In round 2 one label is
given, then SIGINT: the run stops while waiting (exit 130, naming the round and how to continue).
`rlsf train --resume` comes back to round 2 with the label given before counted (one fewer
missing), the rest are labelled, and the run finishes. Then queries.csv must hold every segment
asked with the label the person gave, and each round's labels file must be there; every round's
segments have frames (replayed from the run's replay files). Also: an
unknown port value is refused by the config layer, naming feedback.web_port.

    web_feedback_test.py RLSF_BINARY CONFIG_DIR
"""

import csv
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request

WAITING = re.compile(r"waiting for (\d+) labels? at (http://127\.0\.0\.1:\d+/)")


def fail(message):
    raise SystemExit("FAIL: " + message)


class Run:
    """rlsf train in the background; its stderr lines are collected by a thread."""

    def __init__(self, command):
        self.process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                        text=True)
        self.lines = []
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.process.stderr:
            self.lines.append(line)

    def next_round(self, seen, timeout=120):
        """The (url, missing) of the first waiting line of a round not in `seen`; None when the
        run ends first."""
        deadline = time.time() + timeout
        while time.time() < deadline:
            for line in list(self.lines):
                match = WAITING.search(line)
                if match and match.group(2) not in seen:
                    return match.group(2), int(match.group(1))
            if self.process.poll() is not None:
                time.sleep(0.2)  # the reader may still hold the last lines
                if not any(WAITING.search(l) and WAITING.search(l).group(2) not in seen
                           for l in self.lines):
                    return None
            time.sleep(0.05)
        fail("no query round within %d s; stderr:\n%s" % (timeout, "".join(self.lines[-20:])))


def api(url, path, body=None):
    data = json.dumps(body).encode() if body is not None else None
    request = urllib.request.Request(url + "api/" + path, data=data,
                                     method="POST" if data else "GET")
    if data:
        request.add_header("Content-Type", "application/json")
    with urllib.request.urlopen(request, timeout=10) as response:
        return json.loads(response.read().decode())


def label_of(segment_id):
    return "unsafe" if segment_id % 2 == 0 else "safe"


def main():
    binary, config_dir = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory(prefix="rlsf_web_feedback_") as work:
        check(binary, config_dir, work)


def check(binary, config_dir, work):
    out = os.path.join(work, "run")
    command = [binary, "train", "--config",
               os.path.join(config_dir, "pendulum_constrained_rlsf.yaml")]
    for override in ["run.iterations=4", "run.checkpoint_every_iterations=1", "env.num_envs=2",
                     "env.steps_per_env=300", "policy.hidden_sizes=[16, 16]",
                     "critic.hidden_sizes=[16, 16]", "classifier.steps=5",
                     "feedback.evaluator=web", "feedback.web_port=0", "run.progress=off"]:
        command += ["--set", override]

    bad = subprocess.run(command + ["--set", "feedback.web_port=70000", "--out",
                                    os.path.join(work, "bad")], capture_output=True, text=True)
    if bad.returncode != 2 or "feedback.web_port" not in bad.stderr:
        fail("web_port 70000: status %d, %s" % (bad.returncode, bad.stderr))

    given = {}  # segment id -> the label this person gave
    run = Run(command + ["--out", out])
    seen = set()
    rounds = 0
    stopped = False
    while True:
        found = run.next_round(seen)
        if found is None:
            break
        url, missing = found
        seen.add(url)
        rounds += 1
        # The round's file: the newest query file of the queue that has segments without labels.
        segments = api(url, "segments")["segments"]
        files = sorted({s["file"] for s in segments if s["label"] not in ("safe", "unsafe")})
        if not files:
            fail("round %d: no segment waits for a label" % rounds)
        todo = [s for s in segments if s["file"] == files[-1] and s["label"] not in ("safe", "unsafe")]
        if len(todo) != missing:
            fail("round %d: the run waits for %d labels, the page lists %d" % (rounds, missing, len(todo)))
        if rounds == 2 and not stopped:
            first = todo[0]["id"]
            api(url, "labels", {"segment": first, "label": label_of(first), "client": "test"})
            given[first] = label_of(first)
            deadline = time.time() + 30
            while not any("waiting for %d label" % (missing - 1) in l for l in run.lines):
                if time.time() > deadline:
                    fail("round 2: the run did not see the label")
                time.sleep(0.05)
            run.process.send_signal(signal.SIGINT)
            status = run.process.wait(timeout=60)
            stdout = run.process.stdout.read()
            if status != 130 or "stopped while waiting for %d of %d labels" % (missing - 1, missing) \
                    not in stdout or "rlsf train --out %s --resume" % out not in stdout:
                fail("stop while waiting: status %d, stdout %s" % (status, stdout))
            stopped = True
            run = Run([binary, "train", "--out", out, "--resume"])
            resumed = run.next_round(set())
            if resumed is None or resumed[1] != missing - 1:
                fail("resumed round 2: %s, expected %d missing" % (resumed, missing - 1))
            seen = {resumed[0]}
            url = resumed[0]
            segments = api(url, "segments")["segments"]
            todo = [s for s in segments if s["file"] == files[-1]
                    and s["label"] not in ("safe", "unsafe")]
        # Each segment plays as the simulator had it: one frame per state, the pendulum's bodies.
        one = api(url, "segments/%d" % todo[0]["id"])
        frames = api(url, "segments/%d/frames" % todo[0]["id"])["frames"] if one["frames"] else []
        if len(frames) != len(one["states"]) or not all(f["shapes"] for f in frames):
            fail("round %d: segment %d has %d frames for %d states"
                 % (rounds, one["id"], len(frames), len(one["states"])))
        for s in todo:
            api(url, "labels", {"segment": s["id"], "label": label_of(s["id"]), "client": "test"})
            given[s["id"]] = label_of(s["id"])
    status = run.process.wait(timeout=120)
    if status != 0:
        fail("the resumed run: status %d, stderr %s" % (status, "".join(run.lines[-20:])))
    if not stopped:
        fail("%d rounds: expected at least 2 (the second is stopped and resumed)" % rounds)

    with open(os.path.join(out, "queries.csv")) as f:
        rows = list(csv.DictReader(f))
    asked = {int(r["segment_id"]): ("unsafe" if r["label"] == "1" else "safe") for r in rows}
    if asked != given:
        fail("queries.csv labels %s differ from the labels given %s" % (asked, given))
    label_files = [f for f in os.listdir(os.path.join(out, "feedback"))
                   if f.endswith("_queries_labels.csv")]
    if len(label_files) != rounds:
        fail("label files %s for %d rounds" % (label_files, rounds))
    print("ok: %d rounds, %d labels, a stop while waiting resumed at the same round"
          % (rounds, len(given)))


if __name__ == "__main__":
    main()
