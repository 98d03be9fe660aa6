// A Foxglove WebSocket client (@foxglove/ws-protocol, the library Foxglove's own app uses) that
// connects to `saegt-gs serve`, subscribes to one CDR topic and to the derived foxglove.Grid and
// foxglove.SceneUpdate channels, decodes what arrives with the advertised schemas, and prints one
// JSON object. Exits 1 when it has not got everything within the timeout.
//
//   node foxglove_client.js URL TOPIC [--timeout S] [--samples N] [--slow-companion]
//
// Once it has what it wants it unsubscribes from TOPIC, then subscribes to the mission goal
// (transient-local: the gateway sends its latest sample at once) as a fence. The gateway handles
// a client's requests in order and sends its frames in order, so frames of TOPIC that arrive
// before the fence were queued before the unsubscribe (in_flight_after_unsubscribe, allowed);
// any that arrives after the fence, within 500 ms, is counted in after_unsubscribe (expected 0).
// A fence frame that the gateway dropped (a full queue) is asked for again every 2 s.
// --slow-companion opens a second
// connection that subscribes to every channel and never reads its socket (a stalled client):
// the gateway must drop that client's frames, not stall this one.
"use strict";
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { WebSocket } = require("ws");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");

const url = process.argv[2];
const topic = process.argv[3];
const arg = (name, d) => {
  const i = process.argv.indexOf(name);
  return i > 0 ? Number(process.argv[i + 1]) : d;
};
const timeoutS = arg("--timeout", 10);
const wanted = arg("--samples", 1);
const slowCompanion = process.argv.includes("--slow-companion");

const t0 = process.hrtime.bigint();
const ms = () => Number(process.hrtime.bigint() - t0) / 1e6;
const out = { url, topic, subprotocol: null, server: null, channels: [], samples: [],
              grid: null, scene: null, statuses: [] };
const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const subs = new Map();  // subscription id -> {kind, channel, reader}

let topicSub = null, unsubscribed = false, goalChannel = null;
let fenceSub = null, fenced = false, fenceTimer = null;
out.after_unsubscribe = 0;
out.in_flight_after_unsubscribe = 0;
out.fence_requests = 0;
function finish() {
  unsubscribed = true;
  client.unsubscribe(topicSub);
  fence();
}
function fence() {
  if (goalChannel === null) { out.error = "no saegt/mission/goal channel for the fence"; done(1); }
  if (fenceSub !== null) client.unsubscribe(fenceSub);
  fenceSub = client.subscribe(goalChannel.id);
  subs.set(fenceSub, { kind: "fence" });
  out.fence_requests += 1;
  fenceTimer = setTimeout(fence, 2000);
}
function fenceArrived() {
  if (fenced) return;
  fenced = true;
  clearTimeout(fenceTimer);
  // Listen a little longer: nothing more may arrive on the old subscription.
  setTimeout(() => done(0), 500);
}
function done(code) {
  out.elapsed_ms = ms();
  process.stdout.write(JSON.stringify(out) + "\n");
  try { client.close(); } catch (e) { /* closing anyway */ }
  process.exit(code);
}
const timer = setTimeout(() => done(1), timeoutS * 1000);

ws.on("open", () => { out.subprotocol = ws.protocol; out.connected_ms = ms(); });
client.on("error", (e) => { out.error = String(e && e.message || e); });
client.on("serverInfo", (info) => { out.server = info.name; });
client.on("status", (s) => out.statuses.push(s));
client.on("advertise", (channels) => {
  for (const c of channels) {
    out.channels.push({ topic: c.topic, encoding: c.encoding, schemaName: c.schemaName,
                        schemaEncoding: c.schemaEncoding });
    if (c.topic === "saegt/mission/goal") goalChannel = c;
    if (c.topic === topic) {
      if (c.encoding !== "cdr" || c.schemaEncoding !== "omgidl") throw new Error("not CDR");
      const reader = new MessageReader(c.schemaName, parseIDL(c.schema));
      topicSub = client.subscribe(c.id);
      subs.set(topicSub, { kind: "cdr", channel: c, reader });
    } else if (c.schemaName === "foxglove.Grid" || c.schemaName === "foxglove.SceneUpdate") {
      JSON.parse(c.schema);  // the advertised JSON schema parses
      subs.set(client.subscribe(c.id), { kind: c.schemaName, channel: c });
    }
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const s = subs.get(subscriptionId);
  if (!s) return;
  if (s.kind === "fence") { fenceArrived(); return; }  // any fence frame follows the unsubscribe
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  if (s.kind === "cdr") {
    if (unsubscribed) {
      if (fenced) out.after_unsubscribe += 1;
      else out.in_flight_after_unsubscribe += 1;
      return;
    }
    const v = s.reader.readMessage(bytes);
    // header.stamp_ns is the sender's CLOCK_MONOTONIC; Node's hrtime is CLOCK_MONOTONIC too.
    const latencyUs = Number(process.hrtime.bigint() - BigInt(v.header.stamp_ns)) / 1e3;
    out.samples.push({ at_ms: ms(), seq: Number(v.header.seq), mission_id: v.header.mission_id,
                       epoch: v.epoch, iteration: v.iteration, latency_us: latencyUs,
                       first_bytes: Array.from(bytes.subarray(0, 4)) });
  } else if (s.kind === "foxglove.Grid" && !out.grid) {
    const g = JSON.parse(new TextDecoder().decode(bytes));
    const raw = Buffer.from(g.data, "base64");
    let certified = 0;
    const cells = raw.length / g.cell_stride;
    const off = g.fields.find((f) => f.name === "certified").offset;
    for (let k = 0; k < cells; k++) if (raw.readFloatLE(k * g.cell_stride + off) === 1) certified++;
    // The first grid with a certified cell: the gateway's view may not have verified a
    // certificate yet when the first grids go out (counted, not kept).
    if (certified === 0) { out.empty_grids = (out.empty_grids || 0) + 1; return; }
    out.grid = { at_ms: ms(), column_count: g.column_count, cells,
                 fields: g.fields.map((f) => f.name), certified_cells: certified };
  } else if (s.kind === "foxglove.SceneUpdate" && !out.scene) {
    const u = JSON.parse(new TextDecoder().decode(bytes));
    const lines = u.entities.reduce((n, e) => n + e.lines.length, 0);
    // The first scene with a line (the certified polygon at least), for the same reason.
    if (lines === 0) { out.empty_scenes = (out.empty_scenes || 0) + 1; return; }
    out.scene = { at_ms: ms(), entities: u.entities.map((e) => e.id), lines };
  }
  if (!unsubscribed && out.samples.length >= wanted && out.grid && out.scene) {
    clearTimeout(timer);
    finish();
  }
});

if (slowCompanion) {
  // A client that subscribes to everything and then stops reading: its TCP window fills, the
  // gateway's buffer for it fills, and its queue overflows.
  const slowWs = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const slow = new FoxgloveClient({ ws: slowWs });
  slow.on("advertise", (channels) => {
    for (const c of channels) slow.subscribe(c.id);
    slowWs._socket.pause();
  });
}
