// Opens an MCAP file jointd wrote with the format authors' readers — @mcap/core's
// McapIndexedReader over @mcap/nodejs's FileHandleReadable, and its McapStreamReader over the
// whole file — and checks them against what the writer says it wrote (EXPECTED.json from
// write_sample_mcap): every schema and channel, each channel's message count in the Statistics
// and read back, log times in order, every payload byte for byte, and all CRCs.
//
//   node check_recording.js FILE.mcap EXPECTED.json
"use strict";
const assert = require("node:assert/strict");
const fs = require("node:fs");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { FileHandleReadable } = require("@mcap/nodejs");
const { crc32 } = require("@foxglove/crc");

const [file, expectedFile] = process.argv.slice(2);
const expected = JSON.parse(fs.readFileSync(expectedFile, "utf8"));
const decoder = new TextDecoder();

function countsByChannel(messages) {
  const counts = new Map(expected.channels.map((c) => [c.id, 0]));
  for (const m of messages) counts.set(m.channel, counts.get(m.channel) + 1);
  return counts;
}
const expectedCounts = countsByChannel(expected.messages);

function checkSchemasAndChannels(schemasById, channelsById, reader) {
  assert.equal(schemasById.size, expected.schemas.length, `${reader}: schema count`);
  for (const s of expected.schemas) {
    const got = schemasById.get(s.id);
    assert.ok(got, `${reader}: schema ${s.id} missing`);
    assert.equal(got.name, s.name);
    assert.equal(got.encoding, s.encoding);
    assert.equal(decoder.decode(got.data), s.data);
  }
  assert.equal(channelsById.size, expected.channels.length, `${reader}: channel count`);
  for (const c of expected.channels) {
    const got = channelsById.get(c.id);
    assert.ok(got, `${reader}: channel ${c.id} missing`);
    assert.equal(got.topic, c.topic);
    assert.equal(got.schemaId, c.schemaId);
    assert.equal(got.messageEncoding, c.messageEncoding);
    assert.deepEqual(Object.fromEntries(got.metadata), c.metadata);
  }
}

// Messages as read, in the order read, against the written ones: log times never go back, and
// each channel's messages are the written ones in order.
function checkMessages(messages, reader) {
  assert.equal(messages.length, expected.messages.length, `${reader}: message count`);
  for (let i = 1; i < messages.length; ++i) {
    assert.ok(messages[i].logTime >= messages[i - 1].logTime, `${reader}: log time goes back at ${i}`);
  }
  const byChannel = (list, key) => {
    const map = new Map();
    for (const m of list) {
      if (!map.has(m[key])) map.set(m[key], []);
      map.get(m[key]).push(m);
    }
    return map;
  };
  const written = byChannel(expected.messages, "channel");
  const read = byChannel(messages, "channelId");
  for (const [channel, list] of written) {
    const got = read.get(channel) ?? [];
    assert.equal(got.length, list.length, `${reader}: messages on channel ${channel}`);
    list.forEach((w, i) => {
      assert.equal(got[i].sequence, w.sequence, `${reader}: channel ${channel} message ${i}`);
      assert.equal(got[i].logTime, BigInt(w.logTime));
      assert.equal(got[i].publishTime, BigInt(w.logTime));
      assert.equal(decoder.decode(got[i].data), w.data);
    });
  }
}

async function checkIndexed() {
  const handle = await fs.promises.open(file, "r");
  try {
    const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle) });
    assert.equal(reader.header.library, "jointd");
    assert.equal(reader.header.profile, "");
    checkSchemasAndChannels(reader.schemasById, reader.channelsById, "indexed");
    const stats = reader.statistics;
    assert.ok(stats, "no Statistics record");
    assert.equal(stats.messageCount, BigInt(expected.messages.length));
    assert.equal(stats.schemaCount, expected.schemas.length);
    assert.equal(stats.channelCount, expected.channels.length);
    assert.equal(stats.chunkCount, reader.chunkIndexes.length);
    assert.ok(reader.chunkIndexes.length >= 5, `only ${reader.chunkIndexes.length} chunks`);
    for (const [channel, count] of expectedCounts) {
      assert.equal(stats.channelMessageCounts.get(channel), BigInt(count), `count of ${channel}`);
    }
    const times = expected.messages.map((m) => BigInt(m.logTime));
    assert.equal(stats.messageStartTime, times.reduce((a, b) => (b < a ? b : a)));
    assert.equal(stats.messageEndTime, times.reduce((a, b) => (b > a ? b : a)));
    for (const opcode of [0x03, 0x04, 0x0b, 0x08]) {
      assert.ok(reader.summaryOffsetsByOpcode.has(opcode), `no Summary Offset for op ${opcode}`);
    }
    // The Data End's CRC: of every byte before it (the reader reads it but leaves it to us).
    const bytes = fs.readFileSync(file);
    assert.equal(reader.dataSectionCrc, crc32(bytes.subarray(0, Number(reader.dataEndOffset))));

    const messages = [];
    for await (const m of reader.readMessages({ validateCrcs: true })) messages.push(m);
    checkMessages(messages, "indexed");
    for (const c of expected.channels) {  // the per-channel index, one topic at a time
      let n = 0;
      for await (const m of reader.readMessages({ topics: [c.topic] })) {
        assert.equal(m.channelId, c.id);
        ++n;
      }
      assert.equal(n, expectedCounts.get(c.id), `indexed read of ${c.topic}`);
    }
  } finally {
    await handle.close();
  }
}

function checkStream() {
  const reader = new McapStreamReader({ validateCrcs: true });
  reader.append(fs.readFileSync(file));
  const schemas = new Map();
  const channels = new Map();
  const messages = [];
  const seen = new Set();
  for (let record; (record = reader.nextRecord()); ) {
    seen.add(record.type);
    if (record.type === "Schema") schemas.set(record.id, record);
    if (record.type === "Channel") channels.set(record.id, record);
    if (record.type === "Message") messages.push(record);
  }
  assert.ok(reader.done(), "stream reader did not reach the closing magic");
  for (const type of ["Header", "DataEnd", "Statistics", "ChunkIndex", "SummaryOffset", "Footer"]) {
    assert.ok(seen.has(type), `stream: no ${type} record`);
  }
  checkSchemasAndChannels(schemas, channels, "stream");
  checkMessages(messages, "stream");
}

checkIndexed()
  .then(checkStream)
  .then(() => console.log(`${file}: ${expected.messages.length} messages on ` +
                          `${expected.channels.length} channels read back by @mcap/core`))
  .catch((error) => {
    console.error(error);
    process.exit(1);
  });
