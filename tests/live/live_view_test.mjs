// jointd's live view against Foxglove's own client (@foxglove/ws-protocol over `ws`): a jointd on
// the mock backend in lockstep, waiting for its motion, with daemon.foxglove.listen on a free
// loopback port. A fast client checks serverInfo and the advertised channels and subscribes to
// every channel; a slow one subscribes and never reads; a third is one over max_clients. Then the
// drives are armed and the motion started over the control socket; once the fast client has seen
// cycles and the daemon counts messages dropped for the slow one, jointd is stopped and what the
// fast client decoded is compared with the run's report.
//
// With hal.urdf set, /jointd/transforms must carry every URDF link and
// /robot_description the URDF's text.
//
// Parameters (daemon.foxglove.parameters: write): the fast client reads knee.fam.alpha at its
// configured value, sees a change made over the control socket as a parameter update, sets it
// (answered once the loop applied it: the control socket's params.get has the new value, and
// the audit line names the client's address and the tick), and an out-of-range set is refused
// with a status and the value unchanged. A second jointd with the default (read) lets a client
// read but refuses its set, naming the config key.
//
//   node live_view_test.mjs JOINTD_BINARY MOCK_CONFIG WORK_DIR URDF
import foxglove from "@foxglove/ws-protocol";
import assert from "node:assert/strict";
import { spawn } from "node:child_process";
import fs from "node:fs";
import net from "node:net";
import path from "node:path";
import WebSocket from "ws";

const { FoxgloveClient } = foxglove;
const [jointd, mockConfig, workDir, urdfPath] = process.argv.slice(2);
const urdfText = fs.readFileSync(urdfPath, "utf8");
const urdfLinks = [...urdfText.matchAll(/<link\s+name="([^"]+)"/g)].map((m) => m[1]);
const kCyclesWanted = 3;
const kMaxClients = 2;
const kOverallTimeoutMs = 150_000;
const kParam = "knee.fam.alpha";  // the mock config's FAM joint and its alpha
const kConfiguredAlpha = 0.05;

let waitingFor = "the start";
setTimeout(() => {
  console.error(`FAIL: timed out waiting for ${waitingFor}`);
  process.exit(1);
}, kOverallTimeoutMs).unref();

function freePort() {
  return new Promise((resolve, reject) => {
    const server = net.createServer();
    server.once("error", reject);
    server.listen(0, "127.0.0.1", () => {
      const { port } = server.address();
      server.close(() => resolve(port));
    });
  });
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

async function until(what, condition) {
  waitingFor = what;
  while (!(await condition())) {
    if (exited) throw new Error(`jointd exited while waiting for ${what}`);
    await sleep(50);
  }
}

// One JSON-RPC request over the control socket, its answer's result.
function rpc(socketPath, method, params = {}) {
  return new Promise((resolve, reject) => {
    const socket = net.createConnection(socketPath);
    let text = "";
    socket.on("error", reject);
    socket.on("connect", () =>
      socket.write(JSON.stringify({ jsonrpc: "2.0", id: 1, method, params }) + "\n"),
    );
    socket.on("data", (chunk) => {
      text += chunk;
      const newline = text.indexOf("\n");
      if (newline < 0) return;
      socket.destroy();
      const answer = JSON.parse(text.slice(0, newline));
      if (answer.error) reject(new Error(`${method}: ${JSON.stringify(answer.error)}`));
      else resolve(answer.result);
    });
  });
}

function connect(url) {
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const state = {
    ws, client, serverInfo: null, channels: [], closed: null, statuses: [], parameterValues: [],
  };
  client.on("serverInfo", (info) => (state.serverInfo = info));
  client.on("advertise", (channels) => state.channels.push(...channels));
  client.on("close", (event) => (state.closed = event));
  client.on("status", (status) => state.statuses.push(status));
  client.on("parameterValues", (message) => state.parameterValues.push(message));
  client.on("error", () => {});
  return state;
}

// The parameterValues answering request `id`: its parameters by name.
async function parameterValues(state, id) {
  let answer;
  await until(`parameterValues ${id}`, () => {
    answer = state.parameterValues.find((m) => m.id === id);
    return answer !== undefined;
  });
  return Object.fromEntries(answer.parameters.map((p) => [p.name, p]));
}

async function socketValue(socketPath, name) {
  const [joints, ...param] = name.split(".");
  const got = await rpc(socketPath, "params.get", { joints, param: param.join(".") });
  return got.params[0].value;
}

// In `dir`: a config of the mock joints waiting for their motion, with the control socket and
// `foxglove` (YAML flow mappings' content) as daemon.foxglove; its path and the socket's.
function writeConfig(dir, name, foxglove, daemonExtra = "", rest = "") {
  fs.mkdirSync(dir, { recursive: true });
  const socket = path.join(dir, "control.sock");
  const config = path.join(dir, name);
  fs.rmSync(socket, { force: true });
  fs.writeFileSync(
    config,
    `include: ${path.resolve(mockConfig)}
daemon:
  lock_memory: false${daemonExtra}
  control: {socket: ${socket}}
  foxglove: {${foxglove}}
motion: {start: on_request}
${rest}`,
  );
  return { config, socket };
}

// A jointd with the default daemon.foxglove.parameters (read): a client reads, its set is
// refused with a status naming the config key, and the value stays.
async function readOnlyParameters() {
  const port = await freePort();
  const { config, socket } = writeConfig(path.join(workDir, "read"), "read.yaml",
                                         `listen: 127.0.0.1:${port}`);
  const reader = spawn(jointd, ["--lockstep", "-c", config], { stdio: ["ignore", "inherit", "inherit"] });
  const readerExit = new Promise((resolve) => reader.on("exit", (code) => resolve(code)));
  try {
    await until("the read-only jointd's control socket", () => fs.existsSync(socket));
    const client = connect(`ws://127.0.0.1:${port}`);
    await until("the read-only jointd's serverInfo", () => client.serverInfo);
    assert.deepEqual(client.serverInfo.capabilities, ["parameters", "parametersSubscribe"]);
    client.client.getParameters([kParam], "get");
    assert.equal((await parameterValues(client, "get"))[kParam].value, kConfiguredAlpha);
    client.client.setParameters([{ name: kParam, value: 0.2 }], "set");
    const unchanged = await parameterValues(client, "set");
    assert.equal(unchanged[kParam].value, kConfiguredAlpha);
    const refusal = client.statuses.find((s) => s.level === 2);
    assert.ok(refusal, "a status refusing the set");
    assert.match(refusal.message, /daemon\.foxglove\.parameters is "read"; "write" allows it/);
    assert.equal(await socketValue(socket, kParam), kConfiguredAlpha);
    client.client.close();
  } finally {
    reader.kill("SIGTERM");
  }
  assert.equal(await readerExit, 0, "the read-only jointd's exit code");
}

const port = await freePort();
const reportPath = path.join(workDir, "report.json");
const { config: configPath, socket: socketPath } = writeConfig(
  workDir,
  "live.yaml",
  `listen: 127.0.0.1:${port}, max_clients: ${kMaxClients}, queue_messages: 64,
             parameters: write`,
  "\n  telemetry_rate_hz: 50",
  `hal: {urdf: ${path.resolve(urdfPath)}}\n`,
);

const daemon = spawn(jointd, ["--lockstep", "-c", configPath, "--report", reportPath], {
  stdio: ["ignore", "pipe", "pipe"],
});
// The daemon's log, passed on and kept: the audit lines are checked in it (a client's
// /jointd/log may lose lines to a full queue).
let daemonLog = "";
for (const stream of [daemon.stdout, daemon.stderr]) {
  stream.on("data", (chunk) => {
    daemonLog += chunk;
    process.stderr.write(chunk);
  });
}
let exited = null;
const exit = new Promise((resolve) =>
  daemon.on("exit", (code, signal) => {
    exited = { code, signal };
    resolve(exited);
  }),
);

try {
  await until("the control socket", () => fs.existsSync(socketPath));
  const url = `ws://127.0.0.1:${port}`;

  // The fast client: serverInfo, the channels, every channel subscribed and decoded.
  const fast = connect(url);
  await until("the fast client's advertise", () => fast.serverInfo && fast.channels.length > 0);
  assert.equal(fast.serverInfo.name, "jointd");
  assert.deepEqual(fast.serverInfo.capabilities, ["parameters", "parametersSubscribe"]);
  assert.deepEqual(fast.serverInfo.supportedEncodings, ["json"]);
  const byTopic = Object.fromEntries(fast.channels.map((c) => [c.topic, c]));
  assert.deepEqual(Object.keys(byTopic).sort(), [
    "/jointd/cycles",
    "/jointd/health",
    "/jointd/joints",
    "/jointd/log",
    "/jointd/supervisor",
    "/jointd/transforms",
    "/robot_description",
  ]);
  for (const channel of fast.channels) {
    assert.equal(channel.encoding, "json");
    assert.equal(channel.schemaEncoding, "jsonschema");
    assert.equal(JSON.parse(channel.schema).type, "object", channel.topic);
  }
  assert.equal(byTopic["/jointd/log"].schemaName, "foxglove.Log");
  assert.equal(byTopic["/jointd/transforms"].schemaName, "foxglove.FrameTransforms");
  const received = Object.fromEntries(fast.channels.map((c) => [c.topic, []]));
  const topicOf = new Map();
  for (const channel of fast.channels) topicOf.set(fast.client.subscribe(channel.id), channel.topic);
  const decoder = new TextDecoder();
  fast.client.on("message", ({ subscriptionId, timestamp, data }) => {
    assert.equal(typeof timestamp, "bigint");
    received[topicOf.get(subscriptionId)].push(JSON.parse(decoder.decode(data)));
  });

  // The slow client: subscribes to the joints, then never reads again.
  const slow = connect(url);
  await until("the slow client's advertise", () => slow.channels.length > 0);
  slow.client.subscribe(slow.channels.find((c) => c.topic === "/jointd/joints").id);
  await sleep(100);  // the subscription on its way before the socket stops reading
  slow.ws._socket.pause();

  // One over max_clients: closed with a reason.
  const extra = connect(url);
  await until("the extra client's close", () => extra.closed);
  assert.equal(extra.closed.code, 1013, `close code ${extra.closed.code}`);
  assert.match(extra.closed.reason, /at most 2/);

  await rpc(socketPath, "drives.arm");
  await rpc(socketPath, "motion.start");

  // Parameters: every one read, knee.fam.alpha at its configured value.
  fast.client.getParameters([], "all");
  const all = await parameterValues(fast, "all");
  assert.deepEqual(all[kParam], { name: kParam, value: kConfiguredAlpha, type: "float64" });
  assert.ok(Object.keys(all).includes("hip.pi.kp"), "hip's PI gains");
  assert.equal(typeof all["knee.fam.learning"].value, "boolean");
  assert.equal(all["knee.fam.update_rule"].value, "weighted");
  // A change over the control socket reaches the subscriber.
  fast.client.subscribeParameterUpdates([kParam]);
  await sleep(100);  // the subscription on its way before the change
  await rpc(socketPath, "params.set", { joints: "knee", param: "fam.alpha", value: 0.07 });
  await until("the socket's change as a parameter update", () =>
    fast.parameterValues.some((m) => m.id === undefined && m.parameters.some((p) => p.value === 0.07)),
  );
  // A set from Foxglove, answered once the loop applied it.
  fast.client.setParameters([{ name: kParam, value: 0.1 }], "set");
  assert.equal((await parameterValues(fast, "set"))[kParam].value, 0.1);
  assert.equal(await socketValue(socketPath, kParam), 0.1);
  // Out of its range [0, 10]: refused with a status, the value unchanged.
  fast.client.setParameters([{ name: kParam, value: 50 }], "too big");
  assert.equal((await parameterValues(fast, "too big"))[kParam].value, 0.1);
  const refusal = fast.statuses.find((s) => s.level === 2 && s.message.startsWith(kParam));
  assert.ok(refusal, `a status refusing ${kParam} = 50`);
  assert.match(refusal.message, /not set: joint knee: fam\.alpha: 50 is outside \[0, 10\]/);
  assert.equal(await socketValue(socketPath, kParam), 0.1);
  await readOnlyParameters();  // meanwhile
  let stats = null;
  // Health comes once a second of wall time: the first may predate the arm.
  const armedHealth = () => received["/jointd/health"].find((h) => h.drives === "armed");
  await until("cycles on the fast client, drops for the slow one, armed health", async () => {
    stats = await rpc(socketPath, "stats");
    return (
      received["/jointd/cycles"].length >= kCyclesWanted &&
      armedHealth() !== undefined &&
      stats.foxglove.messages_dropped > 0
    );
  });
  const jointsBeforeStop = received["/jointd/joints"].length;
  assert.equal(stats.foxglove.clients, kMaxClients);
  assert.equal(stats.foxglove.clients_refused, 1);
  daemon.kill("SIGTERM");
  const { code } = await exit;
  assert.equal(code, 0, "jointd's exit code");
  fast.client.close();
  slow.ws.terminate();

  const report = JSON.parse(fs.readFileSync(reportPath, "utf8"));
  assert.equal(report.overruns, 0);
  assert.equal(report.missed_periods, 0);
  assert.ok(report.foxglove.messages_dropped > 0, "messages dropped for the slow client");
  assert.equal(report.foxglove.clients_refused, 1);

  // Every cycle the fast client saw is the report's cycle ending at the same time, with its RMS.
  for (const cycle of received["/jointd/cycles"]) {
    const index = report.cycle_summary.findIndex((c) => c.end_s === cycle.end_time_s);
    assert.ok(index >= 0, `cycle ending at ${cycle.end_time_s} in the report`);
    for (const joint of cycle.joints) {
      const reported = report.joints.find((j) => j.name === joint.name);
      assert.ok(
        Math.abs(reported.cycle_rms_deg[index] - joint.rms_deg) <= 1e-9,
        `${joint.name} cycle ${index}: ${joint.rms_deg} live, ${reported.cycle_rms_deg[index]} in the report`,
      );
    }
  }

  // The joints' state: every joint by name, error = desired - measured, commanded the loop's
  // q_cmd (desired + correction inside the joint's range, no fault here to blend back from).
  assert.ok(jointsBeforeStop > 0, "joint states on the fast client");
  const names = report.joints.map((j) => j.name).sort();
  for (const row of received["/jointd/joints"]) {
    assert.deepEqual(row.joints.map((j) => j.name).sort(), names);
    for (const j of row.joints) {
      assert.ok(Math.abs(j.error - (j.desired - j.measured)) <= 1e-12);
      assert.ok(Math.abs(j.commanded - (j.desired + j.correction)) <= 1e-9);
    }
  }
  const moving = received["/jointd/joints"].some((row) => row.joints.some((j) => j.desired !== 0));
  assert.ok(moving, "the motion's set-points move");

  // Log lines as foxglove.Log: the daemon's own "cycle N done" at level INFO (2).
  const cycleLine = received["/jointd/log"].find((l) => /^cycle \d+ done/.test(l.message));
  assert.ok(cycleLine, "a cycle's log line");
  assert.equal(cycleLine.level, 2);
  assert.equal(cycleLine.name, "jointd");
  assert.ok(Number.isInteger(cycleLine.timestamp.sec) && cycleLine.timestamp.sec > 0);

  // /robot_description: once, on subscribing, the URDF file's text.
  assert.equal(received["/robot_description"].length, 1);
  assert.equal(received["/robot_description"][0].data, urdfText);

  // /jointd/transforms: world -> pelvis first, then every other URDF link as a child frame, each
  // rotation a unit quaternion, stamped. (The mock's joints are not GuRoo's, so the poses stay at
  // zero angles here; tests/kinematics and live_sim_transforms_read_by_mcap_core check the angles'
  // effect.) The mock measures no base: the pelvis is level, above the world's origin.
  const transforms = received["/jointd/transforms"];
  assert.ok(transforms.length > 0, "transforms on the fast client");
  for (const message of transforms) {
    const first = message.transforms[0];
    assert.equal(first.parent_frame_id, "world");
    assert.equal(first.child_frame_id, "pelvis");
    assert.deepEqual(first.rotation, { x: 0, y: 0, z: 0, w: 1 });
    assert.ok(first.translation.x === 0 && first.translation.y === 0 && first.translation.z > 0.3);
    const children = message.transforms.map((t) => t.child_frame_id);
    assert.deepEqual([...children].sort(), urdfLinks.filter((l) => l !== "world").sort());
    for (const t of message.transforms) {
      const { x, y, z, w } = t.rotation;
      assert.ok(Math.abs(Math.hypot(x, y, z, w) - 1) <= 1e-9, `${t.child_frame_id} rotation`);
      assert.ok(Number.isInteger(t.timestamp.sec) && t.timestamp.sec > 0);
    }
  }

  // The control log's audit lines: the client by its address, the tick the change took effect,
  // and the refusal.
  const logged = daemonLog.split("\n");
  const clientName = /control: foxglove client 127\.0\.0\.1:\d+ params\.set/;
  assert.ok(
    logged.some((m) => clientName.test(m) && /: knee fam\.alpha 0\.07 -> 0\.1 from tick \d+/.test(m)),
    "the set's audit line",
  );
  assert.ok(
    logged.some((m) => clientName.test(m) && /not done \(-32602\): .*50 is outside/.test(m)),
    "the refused set's audit line",
  );
  // Each change reached the subscriber once the loop applied it.
  const updates = fast.parameterValues.filter((m) => m.id === undefined).flatMap((m) => m.parameters);
  assert.deepEqual(updates.map((p) => p.value), [0.07, 0.1]);

  // Health: the drives armed, the loop's counters.
  const health = armedHealth();  // the stop disarms: the last ones may say so
  assert.ok(health.ticks > 0);
  assert.equal(health.overruns, 0);
  // ... and where the ticks' time went, as stats has it: each stage by name, each controller.
  const stages = Object.fromEntries(health.stage_timing.stages.map((s) => [s.name, s]));
  for (const name of ["read", "trajectory", "motion", "supervisor", "velocity", "write", "tick"]) {
    assert.ok(stages[name].samples > 0, `stage ${name} timed`);
    assert.ok(stages[name].p50_us <= stages[name].max_us, `stage ${name}`);
  }
  assert.ok(stages.tick.max_us >= stages.read.max_us);
  assert.deepEqual(health.stage_timing.controllers.map((c) => c.name), ["fam", "pi"]);
  // ... and each controller's instances, joint by joint.
  for (const c of health.stage_timing.controllers) {
    assert.equal(c.joints.length, c.instances, `${c.name}: one figure an instance`);
    for (const instance of c.joints) {
      assert.ok(instance.samples > 0 && instance.max_us <= c.max_us, `${c.name} on ${instance.joint}`);
    }
  }

  console.log(
    `PASS: ${received["/jointd/cycles"].length} cycles, ${received["/jointd/joints"].length} joint ` +
      `states, ${received["/jointd/log"].length} log lines, ${received["/jointd/health"].length} ` +
      `health, ${transforms.length} transforms; ${report.foxglove.messages_dropped} messages dropped for the slow client`,
  );
  process.exit(0);
} catch (error) {
  console.error("FAIL:", error);
  daemon.kill("SIGKILL");
  process.exit(1);
}
