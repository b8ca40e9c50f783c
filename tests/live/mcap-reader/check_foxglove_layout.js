// Checks the committed Foxglove layout (docs/foxglove-layout.json) against a recording of the
// simulated GuRoo, whose channels are the ones jointd advertises with a URDF (the recorder and the
// server take the same list, daemon/live/channels.hpp): the layout is Foxglove's exported form
// (configById, globalVariables, userNodes, playbackConfig, and a layout tree of "Type!id" panels,
// each configured exactly once); the panels are a 3D panel in the `world` frame drawing
// /robot_description with /jointd/transforms and the balance scene (/jointd/balance), plots of the
// six pitch joints' errors, a Parameters and a Log panel; every topic the layout names is a channel
// of the recording, and every joint a plot picks by name is in the recorded /jointd/joints
// messages.
//
//   node check_foxglove_layout.js LAYOUT.json RUN.mcap
"use strict";
const assert = require("node:assert/strict");
const fs = require("node:fs");
const { McapIndexedReader } = require("@mcap/core");
const { FileHandleReadable } = require("@mcap/nodejs");

const [layoutFile, recording] = process.argv.slice(2);
const layout = JSON.parse(fs.readFileSync(layoutFile, "utf8"));

function panelsOf(node) {
  if (typeof node === "string") return [node];
  assert.ok(["row", "column"].includes(node.direction), `split direction ${node.direction}`);
  assert.ok(node.splitPercentage > 0 && node.splitPercentage < 100);
  return [...panelsOf(node.first), ...panelsOf(node.second)];
}

async function main() {
  assert.deepEqual(Object.keys(layout).sort(),
                   ["configById", "globalVariables", "layout", "playbackConfig", "userNodes"]);
  const panels = panelsOf(layout.layout);
  assert.deepEqual([...panels].sort(), Object.keys(layout.configById).sort(),
                   "every panel in the tree is configured, once");
  const ofType = (type) => panels.filter((id) => id.split("!")[0] === type)
                                 .map((id) => layout.configById[id]);
  for (const id of panels) assert.match(id, /^[A-Za-z0-9]+![a-z0-9]+$/, id);

  const topics = [];
  const [threeD] = ofType("3D");
  assert.ok(threeD, "no 3D panel");
  assert.equal(threeD.followTf, "world", "the 3D panel's display frame");
  const urdf = Object.values(threeD.layers).find((l) => l.layerId === "foxglove.Urdf");
  assert.ok(urdf && urdf.visible, "no visible URDF layer");
  assert.equal(urdf.sourceType, "topic");
  assert.equal(urdf.topic, "/robot_description");
  topics.push(urdf.topic, ...Object.keys(threeD.topics));
  assert.ok(threeD.topics["/jointd/transforms"]?.visible, "the transforms are not shown");
  assert.ok(threeD.topics["/jointd/balance"]?.visible, "the balance scene is not shown");

  const plotted = [];
  for (const plot of ofType("Plot")) {
    for (const { value, enabled } of plot.paths) {
      assert.ok(enabled);
      const match = value.match(/^(\/[^.]+)\.joints\[:\]\{name=="([a-z_]+)"\}\.error$/);
      assert.ok(match, `plot path ${value}`);
      topics.push(match[1]);
      plotted.push(match[2]);
    }
  }
  const pitchJoints = ["hip", "knee", "ankle"].flatMap((j) => [`l_${j}_pitch`, `r_${j}_pitch`]);
  assert.deepEqual([...plotted].sort(), pitchJoints.sort(), "the pitch joints' errors");
  assert.equal(ofType("Parameters").length, 1, "no Parameters panel");
  const [log] = ofType("RosOut");
  assert.ok(log, "no Log panel");
  topics.push(log.topicToRender);

  const handle = await fs.promises.open(recording, "r");
  try {
    const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle) });
    const channels = new Set([...reader.channelsById.values()].map((c) => c.topic));
    for (const topic of topics) assert.ok(channels.has(topic), `${topic} is not advertised`);
    const decoder = new TextDecoder();
    for await (const m of reader.readMessages({ topics: ["/jointd/joints"] })) {
      const names = JSON.parse(decoder.decode(m.data)).joints.map((j) => j.name);
      for (const joint of plotted) assert.ok(names.includes(joint), `no joint ${joint}`);
      break;
    }
  } finally {
    await handle.close();
  }
  console.log(`${layoutFile}: ${panels.length} panels, topics ${[...new Set(topics)].join(" ")}`);
}

main().catch((error) => {
  console.error(error);
  process.exit(1);
});
