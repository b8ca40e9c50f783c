// Opens a recording of the simulated GuRoo crouching (`jointd --record` with hal.urdf
// set) with @mcap/core and checks the robot's transforms against the run itself:
//  - one pose per telemetry row; the links move: each /jointd/transforms message's r_thigh -> r_shank rotation is the knee
//    angle measured in the /jointd/joints message of the same time, and the knee bends through
//    the crouch;
//  - the base is the simulator's: world -> pelvis falls and rises with the crouch, its lowest
//    height in each cycle is the run report's min_pelvis_height_m, and the foot, the chain from
//    the world through the pelvis, hip, thigh, shank and ankle, stays on the floor meanwhile;
//  - the messages are Foxglove's well-known schemas, field by field (FOXGLOVE_SCHEMAS below), and
//    so are the schemas the file advertises for them.
//
//   node check_sim_transforms.js RUN.mcap REPORT.json TELEMETRY.csv MOTION_PERIOD_S
"use strict";
const assert = require("node:assert/strict");
const fs = require("node:fs");
const { McapIndexedReader } = require("@mcap/core");
const { FileHandleReadable } = require("@mcap/nodejs");
const { inWorld } = require("./frames");

// foxglove.FrameTransforms and foxglove.Log as Foxglove's JSON Schemas define them
// (the foxglove/foxglove-sdk repository, schemas/jsonschema/FrameTransforms.json at commit
// 21c07e89840d73992e6f3123dc6772d4f91cdb59 and Log.json at 40ea5ebec26678aeca786d5480f6316ba94de05a):
// every field listed is `required` there (but a time's sec and nsec), with this JSON type and
// range. Log's optional message_id and lineage are not sent. We also refuse fields the schemas do
// not name: Foxglove would ignore a misspelt one.
const time = { sec: "uint", nsec: "nsec" };
const vector3 = { x: "number", y: "number", z: "number" };
const quaternion = { x: "number", y: "number", z: "number", w: "number" };
const FOXGLOVE_SCHEMAS = {
  "foxglove.FrameTransforms": {
    transforms: [{
      timestamp: time, parent_frame_id: "string", child_frame_id: "string",
      translation: vector3, rotation: quaternion,
    }],
  },
  "foxglove.Log": {
    timestamp: time, level: "level", message: "string", name: "string", file: "string",
    line: "uint",
  },
};
const jsonType = {
  number: "number", uint: "integer", nsec: "integer", level: "integer", string: "string",
};

function conforms(value, shape, where) {
  if (Array.isArray(shape)) {
    assert.ok(Array.isArray(value), `${where}: not an array`);
    value.forEach((item, i) => conforms(item, shape[0], `${where}[${i}]`));
  } else if (typeof shape === "object") {
    assert.equal(typeof value, "object", `${where}: not an object`);
    assert.deepEqual(Object.keys(value).sort(), Object.keys(shape).sort(), `${where}: fields`);
    for (const key of Object.keys(shape)) conforms(value[key], shape[key], `${where}.${key}`);
  } else if (shape === "number") {
    assert.ok(Number.isFinite(value), `${where}: ${value} is not a number`);
  } else if (shape === "string") {
    assert.equal(typeof value, "string", `${where}: not a string`);
  } else {
    assert.ok(Number.isInteger(value), `${where}: ${value} is not an integer`);
    const [min, max] = { uint: [0, Infinity], nsec: [0, 999999999], level: [0, 5] }[shape];
    assert.ok(value >= min && value <= max, `${where}: ${value} outside [${min}, ${max}]`);
  }
}

// The schema the file advertises names the same fields with the same JSON types, all required
// (but a timestamp's sec and nsec, which Foxglove's schemas do not require either).
function schemaMatches(schema, shape, where) {
  if (Array.isArray(shape)) {
    assert.equal(schema.type, "array", `${where}: type`);
    schemaMatches(schema.items, shape[0], `${where}[]`);
  } else if (typeof shape === "object") {
    assert.equal(schema.type, "object", `${where}: type`);
    assert.deepEqual(Object.keys(schema.properties).sort(), Object.keys(shape).sort(), where);
    if (shape !== time) {
      assert.deepEqual([...schema.required].sort(), Object.keys(shape).sort(), `${where}: required`);
    }
    for (const key of Object.keys(shape)) {
      schemaMatches(schema.properties[key], shape[key], `${where}.${key}`);
    }
  } else {
    assert.equal(schema.type, jsonType[shape], `${where}: type`);
  }
}

const range = (values) => Math.max(...values) - Math.min(...values);
const deg = (rad) => (rad * 180) / Math.PI;

const [file, reportFile, telemetryFile, motionPeriod] = process.argv.slice(2);
const report = JSON.parse(fs.readFileSync(reportFile, "utf8"));
const telemetryRows = fs.readFileSync(telemetryFile, "utf8").trim().split("\n").length - 1;
const decoder = new TextDecoder();

async function main() {
  const handle = await fs.promises.open(file, "r");
  try {
    const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle) });
    const byTopic = new Map([...reader.channelsById.values()].map((c) => [c.topic, c]));
    for (const [topic, name] of [["/jointd/transforms", "foxglove.FrameTransforms"],
                                 ["/jointd/log", "foxglove.Log"]]) {
      const schema = reader.schemasById.get(byTopic.get(topic).schemaId);
      assert.equal(schema.name, name);
      schemaMatches(JSON.parse(decoder.decode(schema.data)), FOXGLOVE_SCHEMAS[name], name);
    }
    const topicOf = new Map([...reader.channelsById.values()].map((c) => [c.id, c.topic]));
    const byTime = new Map();  // log time -> {joints, transforms}
    const logs = [];
    for await (const m of reader.readMessages({
      topics: ["/jointd/joints", "/jointd/transforms", "/jointd/log"],
    })) {
      const message = JSON.parse(decoder.decode(m.data));
      const topic = topicOf.get(m.channelId);
      if (topic === "/jointd/log") {
        conforms(message, FOXGLOVE_SCHEMAS["foxglove.Log"], "/jointd/log");
        logs.push(message);
        continue;
      }
      const sample = byTime.get(m.logTime) ?? {};
      sample[topic === "/jointd/joints" ? "joints" : "transforms"] = message;
      byTime.set(m.logTime, sample);
    }
    assert.ok(logs.length > 0, "no log line recorded");

    const samples = [...byTime.values()];
    assert.equal(samples.length, telemetryRows, "one pose per telemetry row");
    const knee = [];
    const pelvis = [];  // [time, height]
    const foot = [];
    for (const { joints, transforms } of samples) {
      assert.ok(joints && transforms, "a joints and a transforms message for every row");
      conforms(transforms, FOXGLOVE_SCHEMAS["foxglove.FrameTransforms"], "/jointd/transforms");
      const byChild = new Map(transforms.transforms.map((t) => [t.child_frame_id, t]));
      const q = joints.joints.find((j) => j.name === "r_knee_pitch").measured;
      const shank = byChild.get("r_shank");
      assert.equal(shank.parent_frame_id, "r_thigh");
      const angle = 2 * Math.atan2(shank.rotation.y, shank.rotation.w);  // about +y, the axis
      assert.ok(Math.abs(angle - q) < 1e-9, `r_shank turned ${angle} rad, the knee is at ${q}`);
      knee.push(q);
      const base = transforms.transforms[0];
      assert.deepEqual([base.parent_frame_id, base.child_frame_id], ["world", "pelvis"]);
      pelvis.push([joints.time_s, base.translation.z]);
      foot.push(inWorld(byChild, "r_foot").translation.z);
    }
    assert.ok(deg(range(knee)) > 25, `the knee bent only ${deg(range(knee))} deg`);
    const heights = pelvis.map(([, z]) => z);
    assert.ok(range(heights) > 0.05, `the pelvis moved only ${range(heights)} m`);
    assert.ok(range(foot) < 0.2 * range(heights),
              `the foot moved ${range(foot)} m while the pelvis moved ${range(heights)} m`);

    // A cycle's samples are its trajectory ticks from the one that began it to the one before
    // the next began (min_pelvis_height_m covers the same ticks).
    const period = 0.02;
    assert.ok(report.cycle_summary.length >= 1, "no cycle finished");
    report.cycle_summary.forEach((cycle, c) => {
      const begin = c === 0 ? cycle.end_s - Number(motionPeriod) :
                              report.cycle_summary[c - 1].end_s;
      const inCycle = pelvis.filter(([t]) => t > begin - period / 2 && t < cycle.end_s - period / 2);
      assert.ok(inCycle.length > 0);
      const lowest = Math.min(...inCycle.map(([, z]) => z));
      assert.ok(Math.abs(lowest - cycle.min_pelvis_height_m) < 1e-12,
                `cycle ${c}: pelvis lowest at ${lowest} m, the report says ${cycle.min_pelvis_height_m}`);
    });
    console.log(`${file}: ${samples.length} poses; knee through ${deg(range(knee)).toFixed(1)} deg, ` +
                `pelvis through ${(range(heights) * 100).toFixed(1)} cm, foot within ` +
                `${(range(foot) * 1000).toFixed(1)} mm; ${logs.length} log lines; ` +
                `Foxglove's FrameTransforms and Log schemas hold`);
  } finally {
    await handle.close();
  }
}

main().catch((error) => {
  console.error(error);
  process.exit(1);
});
