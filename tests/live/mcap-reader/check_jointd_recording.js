// Opens a recording a real jointd wrote (`--record`) with the format authors' reader —
// @mcap/core's McapIndexedReader over @mcap/nodejs's FileHandleReadable — and checks it against
// the same run's report and telemetry CSV: every live-view channel is there with its JSON schema,
// each channel's message count in the Statistics equals the count read back, /jointd/cycles has
// one message per cycle of the report with the report's cycle_rms_deg, /jointd/joints one per
// telemetry row, each stamped with the loop's time of its sample, and log times never go back.
// The log lines are there (foxglove.Log, stamped with the loop's time at the drain that wrote them:
// never back in the file, each cycle's "done" line not before its cycle's end), and every
// /jointd/supervisor event has its log line.
//
//   node check_jointd_recording.js RUN.mcap REPORT.json TELEMETRY.csv
"use strict";
const assert = require("node:assert/strict");
const fs = require("node:fs");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { FileHandleReadable } = require("@mcap/nodejs");

const [file, reportFile, telemetryFile] = process.argv.slice(2);
const report = JSON.parse(fs.readFileSync(reportFile, "utf8"));
const telemetryRows = fs.readFileSync(telemetryFile, "utf8").trim().split("\n").length - 1;
const decoder = new TextDecoder();
// The live view's channels at least (docs/live-view.md); channels added later are checked too.
const liveTopics = [
  "/jointd/joints", "/jointd/cycles", "/jointd/log", "/jointd/health", "/jointd/supervisor",
];
const ns = (seconds) => BigInt(Math.round(seconds * 1e9));

async function main() {
  const handle = await fs.promises.open(file, "r");
  try {
    const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle) });
    assert.equal(reader.header.library, "jointd");
    const byTopic = new Map();
    for (const channel of reader.channelsById.values()) {
      assert.ok(!byTopic.has(channel.topic), `${channel.topic} twice`);
      byTopic.set(channel.topic, channel);
      const schema = reader.schemasById.get(channel.schemaId);
      assert.ok(schema, `${channel.topic}: no schema`);
      assert.equal(schema.encoding, "jsonschema");
      assert.equal(channel.messageEncoding, "json");
      assert.equal(typeof JSON.parse(decoder.decode(schema.data)), "object", `${channel.topic}`);
    }
    for (const topic of liveTopics) assert.ok(byTopic.has(topic), `no channel ${topic}`);

    const messages = new Map([...reader.channelsById.keys()].map((id) => [id, []]));
    let last = -1n;
    for await (const m of reader.readMessages({ validateCrcs: true })) {
      assert.ok(m.logTime >= last, `log time goes back at ${m.logTime}`);
      last = m.logTime;
      messages.get(m.channelId).push(m);
    }
    const stats = reader.statistics;
    assert.ok(stats, "no Statistics record");
    for (const [id, list] of messages) {
      const count = stats.channelMessageCounts.get(id) ?? 0n;
      assert.equal(count, BigInt(list.length), `${reader.channelsById.get(id).topic}: statistics`);
      list.forEach((m, i) => assert.equal(m.sequence, i));
    }

    const of = (topic) => messages.get(byTopic.get(topic).id);
    const cycles = of("/jointd/cycles");
    assert.ok(report.cycles >= 2, `the run has only ${report.cycles} cycles`);
    assert.equal(cycles.length, report.cycles, "one /jointd/cycles message per cycle");
    cycles.forEach((m, c) => {
      const cycle = JSON.parse(decoder.decode(m.data));
      assert.equal(cycle.cycle, c);
      assert.equal(m.logTime, ns(cycle.end_time_s), `cycle ${c}: log time`);
      assert.equal(cycle.end_time_s, report.cycle_summary[c].end_s);
      for (const joint of report.joints) {
        const got = cycle.joints.find((j) => j.name === joint.name);
        assert.ok(got, `cycle ${c}: no ${joint.name}`);
        assert.equal(got.rms_deg, joint.cycle_rms_deg[c], `cycle ${c} ${joint.name}: rms`);
      }
    });
    const joints = of("/jointd/joints");
    assert.equal(joints.length, telemetryRows, "one /jointd/joints message per telemetry row");
    for (const m of joints) assert.equal(m.logTime, ns(JSON.parse(decoder.decode(m.data)).time_s));
    assert.ok(of("/jointd/health").length >= 1, "no /jointd/health message");
    checkLogLines(of("/jointd/log"), cycles, of("/jointd/supervisor"));
    checkLogOrderInFile(byTopic.get("/jointd/log").id);
    console.log(`${file}: ${[...messages.values()].reduce((n, l) => n + l.length, 0)} messages, ` +
                `${report.cycles} cycles as in the report, read back by @mcap/core`);
  } finally {
    await handle.close();
  }
}

// Log lines as foxglove.Log, each cycle's "done" line recorded at or after its cycle's end, one
// "supervisor:" line per supervisor event, at or after the event.
function checkLogLines(logs, cycles, events) {
  assert.ok(logs.length > 0, "no /jointd/log message");
  const lines = logs.map((m) => ({ logTime: m.logTime, log: JSON.parse(decoder.decode(m.data)) }));
  for (const { log } of lines) {
    assert.ok(Number.isInteger(log.timestamp.sec) && Number.isInteger(log.timestamp.nsec));
    assert.ok(log.level >= 1 && log.level <= 5, `level ${log.level}`);
    assert.equal(typeof log.message, "string");
  }
  cycles.forEach((m, c) => {
    const done = lines.find(({ log }) => log.message.startsWith(`cycle ${c} done at `));
    assert.ok(done, `no log line for cycle ${c}`);
    assert.ok(done.logTime >= m.logTime, `cycle ${c}'s line recorded before the cycle ended`);
  });
  const told = lines.filter(({ log }) => log.message.startsWith("supervisor: "));
  assert.ok(events.length >= 1, "no /jointd/supervisor event (the warm-up's end at least)");
  assert.equal(told.length, events.length, "one log line per supervisor event");
  events.forEach((m, i) => {
    const event = JSON.parse(decoder.decode(m.data));
    assert.equal(m.logTime, ns(event.time_s), "a supervisor event at the loop's time");
    assert.ok(told[i].log.message.includes(` at ${event.time_s.toFixed(3)} s (cycle ${event.cycle})`),
              told[i].log.message);
    assert.ok(told[i].logTime >= m.logTime, `"${told[i].log.message}" before its event`);
  });
}

// In file order, as a reader that streams the file sees them: the log lines' log times never go
// back.
function checkLogOrderInFile(logChannel) {
  const reader = new McapStreamReader({ validateCrcs: true });
  reader.append(fs.readFileSync(file));
  let last = -1n;
  let count = 0;
  for (let record; (record = reader.nextRecord()); ) {
    if (record.type !== "Message" || record.channelId !== logChannel) continue;
    assert.ok(record.logTime >= last, `a log line's time goes back in the file at ${record.logTime}`);
    last = record.logTime;
    ++count;
  }
  assert.ok(count > 0);
}

main().catch((error) => {
  console.error(error);
  process.exit(1);
});
