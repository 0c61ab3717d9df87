// The labelling page's own script, run by node against a real `rlsf label` server: the script is
// taken from the served page and run with a minimal stand-in for the DOM (elements, a canvas that
// accepts any drawing call, key events) and node's real fetch. Not a browser test (no layout, no
// real canvas): it checks that the page's logic drives the API as it should: the first unlabelled
// segment shown, keys s/u/space/z, a label changed from the list, the token sent when the URL has
// one, the progress line.
// Usage: node page_test.js URL   (URL as `rlsf label` printed it)
"use strict";
const vm = require("vm");
const assert = require("assert");

const pageUrl = new URL(process.argv[2]);
const token = pageUrl.searchParams.get("token");
const authorised = token ? { Authorization: "Bearer " + token } : {};

class Element {
  constructor(tag, id) {
    this.tagName = tag.toUpperCase();
    this.id = id || "";
    this.children = [];
    this.textContent = "";
    this.className = "";
    this.value = "";
    this.max = "";
    this.type = "";
    this.width = 840;
    this.height = 380;
    this.style = {};
  }
  get parentElement() { return this.parent || (this.parent = new Element("label")); }
  appendChild(child) { this.children.push(child); child.parent = this; return child; }
  set textContent(text) { this._text = String(text); if (text === "") this.children = []; }
  get textContent() { return this._text; }
  closest(tag) {
    for (let e = this; e; e = e.parent) if (e.tagName === tag.toUpperCase()) return e;
    return null;
  }
  blur() {}
  getContext() {
    const drawn = (this.drawn = this.drawn || { calls: 0 });
    return new Proxy({}, {
      get: (target, name) => (name in target ? target[name] : () => { drawn.calls++; }),
      set: (target, name, value) => { target[name] = value; return true; },
    });
  }
}

const elements = {};
const listeners = {};
const document = {
  getElementById(id) {
    if (!elements[id]) elements[id] = new Element(id === "canvas" ? "canvas" : "div", id);
    return elements[id];
  },
  createElement(tag) { return new Element(tag); },
  addEventListener(type, listener) { (listeners[type] = listeners[type] || []).push(listener); },
};
elements.scrub = new Element("input", "scrub");
elements.scrub.type = "range";
const el = id => document.getElementById(id);
const storage = new Map();
const context = vm.createContext({
  document,
  location: { search: pageUrl.search },
  sessionStorage: { getItem: k => (storage.has(k) ? storage.get(k) : null),
                    setItem: (k, v) => storage.set(k, String(v)) },
  crypto: globalThis.crypto,
  URLSearchParams,
  fetch: (path, options) => {
    context.requests.push({ path, headers: (options && options.headers) || {} });
    return fetch(new URL(path, pageUrl), options);
  },
  requestAnimationFrame: callback => setTimeout(() => callback(performance.now()), 5),
  requests: [],
  console,
  Math, Number, String, Array, Object, Uint8Array, Infinity, JSON, Error, Promise,
});

// The page's own `state` (a script-scope binding of its context) is idle: nothing being saved or
// loaded, so that a key is applied (a key pressed while busy is refused, as for a person).
const idle = () => !vm.runInContext("state.busy", context);

function key(name) {
  const event = { key: name, target: { tagName: "BODY" }, preventDefault() {} };
  for (const listener of listeners.keydown) listener(event);
}

async function waitFor(what, condition) {
  for (let i = 0; i < 400; ++i) {
    if (condition() && idle()) return;
    await new Promise(resolve => setTimeout(resolve, 10));
  }
  throw new Error("timed out waiting for " + what + "; status: " + el("status").textContent +
                  "; progress: " + el("progress").textContent);
}

async function api(path) {
  const response = await fetch(new URL(path, pageUrl), { headers: authorised });
  assert.strictEqual(response.status, 200, path);
  return response.json();
}

async function main() {
  const page = await fetch(pageUrl, { headers: authorised }).then(r => r.text());
  const script = page.slice(page.indexOf("<script>") + 8, page.indexOf("</script>"));
  vm.runInContext(script, context);

  const list = await api("/api/segments");
  const first = list.segments.find(s => !s.label);
  await waitFor("the first segment", () => el("title").textContent.startsWith(
      "Segment " + first.id + " "));
  assert.match(el("progress").textContent, / of \d+ labelled/);
  await waitFor("frames drawn", () => el("canvas").drawn && el("canvas").drawn.calls > 50);
  assert.notStrictEqual(el("status").className, "error", el("status").textContent);
  // Any two features as the path's axes: one option a feature, x0 and x1 at first.
  assert.strictEqual(el("axis-x").children.length, 3);
  assert.strictEqual(el("axis-y").value, "1");
  el("axis-y").value = "2";
  el("axis-y").onchange();
  assert.strictEqual(vm.runInContext("JSON.stringify(state.axes)", context), "[0,2]");
  const shown = await api("/api/segments/" + first.id);
  if (process.argv[3] === "model") {
    assert.strictEqual(shown.unsafe_probability.length, first.length);
  } else {
    assert(!("unsafe_probability" in shown));
  }
  assert.strictEqual(el("scrub").max, String(first.length - 1));
  if (token) {
    assert(context.requests.length > 0);
    for (const r of context.requests) {
      assert.strictEqual(r.headers.Authorization, "Bearer " + token, r.path);
    }
  }

  // s: safe, and the next unlabelled segment comes up.
  key("s");
  await waitFor("saved", () => el("status").textContent.startsWith("saved: segment " + first.id));
  let state = await api("/api/segments/" + first.id);
  assert.strictEqual(state.label, "safe");
  const second = (await api("/api/segments")).segments.find(s => !s.label);
  await waitFor("the second segment", () => el("title").textContent.startsWith(
      "Segment " + second.id + " "));
  // u: unsafe; space: skip.
  key("u");
  await waitFor("unsafe saved", () => el("status").textContent.startsWith(
      "saved: segment " + second.id + " unsafe"));
  assert.strictEqual((await api("/api/segments/" + second.id)).label, "unsafe");
  const third = (await api("/api/segments")).segments.find(s => !s.label);
  await waitFor("the third segment", () => el("title").textContent.startsWith(
      "Segment " + third.id + " "));
  key(" ");
  await waitFor("skip saved", () => el("status").textContent.startsWith(
      "saved: segment " + third.id + " skip"));
  assert.strictEqual((await api("/api/segments/" + third.id)).label, "skip");
  const fourth = (await api("/api/segments")).segments.find(s => !s.label);
  await waitFor("the fourth segment", () => el("title").textContent.startsWith(
      "Segment " + fourth.id + " "));
  // z: the skip is undone, and that segment is shown again.
  key("z");
  await waitFor("undone", () => el("status").textContent.startsWith(
      "undone: segment " + third.id));
  assert.strictEqual((await api("/api/segments/" + third.id)).label, null);
  await waitFor("the undone segment shown", () => el("title").textContent.startsWith(
      "Segment " + third.id + " "));

  // Change the first label from the list: its row's "unsafe" button.
  const row = el("list").children.find(r => r.children[0].textContent === String(first.id));
  assert(row, "a row for segment " + first.id);
  assert.strictEqual(row.children[3].textContent, "safe");
  const change = row.children[4].children.find(b => b.textContent === "unsafe");
  change.onclick();
  await waitFor("changed", () => el("status").textContent.startsWith(
      "saved: segment " + first.id + " unsafe"));
  state = await api("/api/segments/" + first.id);
  assert.strictEqual(state.label, "unsafe");
  const progress = (await api("/api/segments")).progress;
  assert.strictEqual(el("progress").textContent, progress.text);
  assert.strictEqual(progress.labelled, 2);
  console.log("page_test: ok (" + context.requests.length + " requests, progress '" +
              progress.text + "')");
}

main().then(() => process.exit(0), error => { console.error("page_test:", error); process.exit(1); });
