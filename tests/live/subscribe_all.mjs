// Foxglove's own client (@foxglove/ws-protocol over `ws`) attached to a running jointd: connects
// (retrying while the server starts), subscribes to every advertised channel and decodes what
// comes; once it has seen CYCLES /jointd/cycles messages and a message on every other channel but
// /jointd/supervisor (whose decisions may all have come before it subscribed), it stops the daemon
// with SIGTERM (the daemon is its parent process) and writes the message count per topic to
// COUNTS.json when the server closes the connection.
//
//   node subscribe_all.mjs PORT CYCLES COUNTS.json
import foxglove from "@foxglove/ws-protocol";
import fs from "node:fs";
import WebSocket from "ws";

const { FoxgloveClient } = foxglove;
const [port, cyclesWanted, countsFile] = process.argv.slice(2);
const kTimeoutMs = 90_000;
const counts = {};
let stopped = false;

setTimeout(() => {
  console.error(`subscribe_all: timed out with ${JSON.stringify(counts)}`);
  process.kill(process.ppid, "SIGTERM");
  process.exit(1);
}, kTimeoutMs).unref();

function attach() {
  const ws = new WebSocket(`ws://127.0.0.1:${port}`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const topics = new Map();
  let opened = false;
  client.on("open", () => (opened = true));
  client.on("advertise", (channels) => {
    for (const channel of channels) {
      counts[channel.topic] = 0;
      topics.set(client.subscribe(channel.id), channel.topic);
    }
  });
  client.on("message", ({ subscriptionId, data }) => {
    const topic = topics.get(subscriptionId);
    JSON.parse(new TextDecoder().decode(data));
    ++counts[topic];
    const others = Object.entries(counts).filter(([t]) => t !== "/jointd/supervisor");
    if (!stopped && counts["/jointd/cycles"] >= Number(cyclesWanted) &&
        others.every(([, n]) => n > 0)) {
      stopped = true;
      process.kill(process.ppid, "SIGTERM");
    }
  });
  client.on("error", () => {});
  client.on("close", () => {
    if (!opened) {
      setTimeout(attach, 50);  // the server is not listening yet
      return;
    }
    fs.writeFileSync(countsFile, JSON.stringify(counts));
    process.exit(stopped ? 0 : 1);
  });
}

attach();
