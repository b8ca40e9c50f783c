// Opens a recording of the simulated GuRoo walking (`jointd --record` with daemon.foxglove.urdf set)
// with @mcap/core and checks the balance scene (/jointd/balance) against the run itself:
//  - every message is Foxglove's foxglove.SceneUpdate by the JSON Schema Foxglove publishes
//    (@foxglove/schemas/jsonschema: every required field, its type and range, no field it does not
//    name), and the schema the file advertises names only what that schema has, the same way;
//  - one scene per telemetry row; each sole's outline is the foot's load cells (the URDF's contact
//    spheres, from the recorded /robot_description) where the same row's /jointd/transforms put
//    them, chained from the world; a loaded foot's lowest cell is on the floor;
//  - the support polygon is the convex hull of the loaded feet's cells (its corners; a foot with at least
//    MIN_LOAD_N on its cells in the row's /jointd/joints), and the measured ZMP is the
//    force-weighted mean of those cells and, back in the ground frame under the pelvis, the
//    telemetry's cop_x_mm, cop_y_mm, with its margin_mm;
//  - the planned ZMP is there while walking, under the stance foot in single support, the single
//    supports going from one foot to the other; and /jointd/cycles carries each stride's steps and distance with running totals
//    that end at the run report's gait.steps and gait.distance_m.
//
//   node check_sim_balance.js RUN.mcap REPORT.json TELEMETRY.csv MIN_LOAD_N
"use strict";
const assert = require("node:assert/strict");
const fs = require("node:fs");
const { McapIndexedReader } = require("@mcap/core");
const { FileHandleReadable } = require("@mcap/nodejs");
const { SceneUpdate } = require("@foxglove/schemas/jsonschema");
const { apply, inWorld } = require("./frames");

// A value against a JSON Schema of the subset Foxglove's schemas use (type, properties, required,
// items, oneOf of consts, minimum, maximum); fields the schema does not name are refused.
function validate(value, schema, where) {
  if (schema.oneOf) {
    assert.ok(schema.oneOf.some((choice) => choice.const === value), `${where}: ${value} not one of ${schema.title}`);
    return;
  }
  switch (schema.type) {
    case "object": {
      assert.ok(value && typeof value === "object" && !Array.isArray(value), `${where}: not an object`);
      for (const key of schema.required ?? []) assert.ok(key in value, `${where}: no ${key}`);
      for (const key of Object.keys(value)) {
        assert.ok(key in schema.properties, `${where}: ${key} is not in ${schema.title}`);
        validate(value[key], schema.properties[key], `${where}.${key}`);
      }
      return;
    }
    case "array":
      assert.ok(Array.isArray(value), `${where}: not an array`);
      value.forEach((item, i) => validate(item, schema.items, `${where}[${i}]`));
      return;
    case "integer":
      assert.ok(Number.isInteger(value), `${where}: ${value} is not an integer`);
      break;
    case "number":
      assert.ok(Number.isFinite(value), `${where}: ${value} is not a number`);
      break;
    case "string":
      assert.equal(typeof value, "string", `${where}: not a string`);
      return;
    case "boolean":
      assert.equal(typeof value, "boolean", `${where}: not a boolean`);
      return;
    default:
      assert.fail(`${where}: schema type ${schema.type}`);
  }
  if ("minimum" in schema) assert.ok(value >= schema.minimum, `${where}: ${value} < ${schema.minimum}`);
  if ("maximum" in schema) assert.ok(value <= schema.maximum, `${where}: ${value} > ${schema.maximum}`);
}

// The advertised schema names only what Foxglove's has, with the same types and enumerations, and
// requires what it requires.
function schemaWithin(ours, theirs, where) {
  if (theirs.oneOf) {
    assert.deepEqual(ours.oneOf, theirs.oneOf.map(({ title, const: c }) => ({ title, const: c })), where);
    return;
  }
  assert.equal(ours.type, theirs.type, `${where}: type`);
  if (theirs.type === "object") {
    assert.deepEqual([...(ours.required ?? [])].sort(), [...(theirs.required ?? [])].sort(), `${where}: required`);
    for (const key of Object.keys(ours.properties)) {
      assert.ok(key in theirs.properties, `${where}: ${key} is not Foxglove's`);
      schemaWithin(ours.properties[key], theirs.properties[key], `${where}.${key}`);
    }
  } else if (theirs.type === "array" && ours.items) {
    schemaWithin(ours.items, theirs.items, `${where}[]`);
  }
}

// Convex hull (Andrew's monotone chain) of 2-D points, counter-clockwise.
function hull(points) {
  const p = [...points].sort((a, b) => a.x - b.x || a.y - b.y);
  const cross = (o, a, b) => (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  const half = (list) => {
    const out = [];
    for (const q of list) {
      while (out.length >= 2 && cross(out[out.length - 2], out[out.length - 1], q) <= 0) out.pop();
      out.push(q);
    }
    out.pop();
    return out;
  };
  return [...half(p), ...half([...p].reverse())];
}
// A convex polygon without the vertices that lie on the line of their neighbours (to 0.1 µm):
// rounding decides whether a hull keeps such a one.
function corners(polygon) {
  return polygon.filter((v, i) => {
    const a = polygon[(i + polygon.length - 1) % polygon.length];
    const b = polygon[(i + 1) % polygon.length];
    const cross = (b.x - a.x) * (v.y - a.y) - (b.y - a.y) * (v.x - a.x);
    return Math.abs(cross) / Math.hypot(b.x - a.x, b.y - a.y) > 1e-7;
  });
}
const inside = (polygon, q) => polygon.every((a, i) => {
  const b = polygon[(i + 1) % polygon.length];
  return (b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x) >= 0;
});
// Two lists of points are the same set, to `tolerance` m.
function samePoints(actual, expected, tolerance, where) {
  assert.equal(actual.length, expected.length, `${where}: ${actual.length} points, expected ${expected.length}`);
  for (const e of expected) {
    assert.ok(actual.some((a) => Math.hypot(a.x - e.x, a.y - e.y) < tolerance),
              `${where}: no point at (${e.x}, ${e.y}) in ${JSON.stringify(actual)}`);
  }
}

// The feet's load cells as the simulator places them: each contact sphere's lowest point, in
// its link's frame (the URDF's collision spheres, in their order).
function cellsOf(urdf) {
  const cells = new Map();
  for (const [, name, body] of urdf.matchAll(/<link name="([^"]+)"[^>]*>([\s\S]*?)<\/link>/g)) {
    const spheres = [...body.matchAll(
      /<collision><origin xyz="([^"]+)"\/><geometry><sphere radius="([^"]+)"\/><\/geometry><\/collision>/g)];
    if (spheres.length === 0) continue;
    cells.set(name, spheres.map(([, xyz, radius]) => {
      const [x, y, z] = xyz.split(" ").map(Number);
      return { x, y, z: z - Number(radius) };
    }));
  }
  return cells;
}

const [file, reportFile, telemetryFile, minLoadArg] = process.argv.slice(2);
const minLoad = Number(minLoadArg);
const report = JSON.parse(fs.readFileSync(reportFile, "utf8"));
const [header, ...lines] = fs.readFileSync(telemetryFile, "utf8").trim().split("\n");
const column = header.split(",");
const telemetry = lines.map((line) => {
  const values = line.split(",").map((v) => (v === "" ? NaN : Number(v)));
  return Object.fromEntries(column.map((name, i) => [name, values[i]]));
});
const decoder = new TextDecoder();

async function main() {
  const handle = await fs.promises.open(file, "r");
  try {
    const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle) });
    const byTopic = new Map([...reader.channelsById.values()].map((c) => [c.topic, c]));
    const advertised = reader.schemasById.get(byTopic.get("/jointd/balance").schemaId);
    assert.equal(advertised.name, "foxglove.SceneUpdate");
    schemaWithin(JSON.parse(decoder.decode(advertised.data)), SceneUpdate, "advertised SceneUpdate");

    const topicOf = new Map([...reader.channelsById.values()].map((c) => [c.id, c.topic]));
    const byTime = new Map();  // log time -> {joints, transforms, balance}
    const cycles = [];
    let cells;
    for await (const m of reader.readMessages({
      topics: ["/jointd/joints", "/jointd/transforms", "/jointd/balance", "/jointd/cycles",
               "/robot_description"],
    })) {
      const message = JSON.parse(decoder.decode(m.data));
      const topic = topicOf.get(m.channelId);
      if (topic === "/robot_description") {
        cells = cellsOf(message.data);
        continue;
      }
      if (topic === "/jointd/cycles") {
        cycles.push(message);
        continue;
      }
      const sample = byTime.get(m.logTime) ?? {};
      sample[topic.slice("/jointd/".length)] = message;
      byTime.set(m.logTime, sample);
    }
    assert.ok(cells && cells.size === 2, "the URDF has no two feet");
    const samples = [...byTime.values()];
    assert.equal(samples.length, telemetry.length, "one sample per telemetry row");

    let worst = { foot: 0, floor: 0, polygon: 0, zmp: 0, cop: 0 };
    let walking = 0, singleSupport = 0, plannedUnderFoot = 0, alternations = 0;
    let lastSingle, previous;  // the last single support's foot, the last row's support
    const planSteps = new Set();  // the plan's steps drawn
    samples.forEach(({ joints, transforms, balance }, row) => {
      assert.ok(joints && transforms && balance, `row ${row}: joints, transforms and balance`);
      validate(balance, SceneUpdate, "/jointd/balance");
      assert.deepEqual(balance.deletions.map((d) => d.type), [1], "every entity deleted first");
      const entity = new Map(balance.entities.map((e) => [e.id, e]));
      for (const e of entity.values()) assert.equal(e.frame_id, "world");
      const byChild = new Map(transforms.transforms.map((t) => [t.child_frame_id, t]));
      const csv = telemetry[row];
      assert.ok(Math.abs(csv.time_s - joints.time_s) < 6e-4, `row ${row}: times`);  // %.3f

      // The soles where the transforms put the cells; the loaded feet's cells.
      const loadedCells = [];
      let weighted = { x: 0, y: 0 }, load = 0;
      joints.feet.forEach((foot, f) => {
        const link = cells.get(foot.name);
        assert.ok(link, `${foot.name} is not a URDF link with contact spheres`);
        const pose = inWorld(byChild, foot.name);
        const world = link.map((c) => apply(pose, c));
        const outline = entity.get("feet").lines[f].points;
        samePoints(outline, hull(world), 1e-9, `row ${row} ${foot.name}'s sole`);
        for (const p of outline) {
          const nearest = Math.min(...world.map((w) => Math.hypot(w.x - p.x, w.y - p.y, w.z - p.z)));
          worst.foot = Math.max(worst.foot, nearest);
        }
        const footLoad = foot.forces_n.reduce((a, b) => a + b, 0);
        if (!foot.valid || footLoad < minLoad) return;
        // It may roll onto an edge, but its lowest cell is on the floor.
        worst.floor = Math.max(worst.floor, Math.abs(Math.min(...outline.map((p) => p.z))));
        loadedCells.push(...world);
        world.forEach((w, c) => {
          weighted.x += foot.forces_n[c] * w.x;
          weighted.y += foot.forces_n[c] * w.y;
        });
        load += footLoad;
      });

      if (!entity.has("support_polygon")) {
        assert.ok(!Number.isFinite(csv.cop_x_mm), `row ${row}: the balance measured, no polygon drawn`);
      } else {
        const polygon = entity.get("support_polygon").lines[0].points;
        samePoints(corners(polygon), corners(hull(loadedCells)), 1e-6, `row ${row} support polygon`);
        const zmp = entity.get("measured_zmp").spheres[0].pose.position;
        const expected = { x: weighted.x / load, y: weighted.y / load };
        worst.zmp = Math.max(worst.zmp, Math.hypot(zmp.x - expected.x, zmp.y - expected.y));
        // Back into the ground frame under the pelvis, heading x: the telemetry's centre of pressure.
        const base = transforms.transforms[0];
        const { x, y, z, w } = base.rotation;
        const yaw = Math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));  // R = Rz Ry Rx
        const q = { x: zmp.x - base.translation.x, y: zmp.y - base.translation.y };
        const ground = { x: Math.cos(yaw) * q.x + Math.sin(yaw) * q.y, y: -Math.sin(yaw) * q.x + Math.cos(yaw) * q.y };
        worst.cop = Math.max(worst.cop, Math.hypot(ground.x * 1e3 - csv.cop_x_mm, ground.y * 1e3 - csv.cop_y_mm));
        const margin = entity.get("measured_zmp").metadata.find((kv) => kv.key === "margin_mm");
        assert.ok(Math.abs(Number(margin.value) - csv.margin_mm) < 0.006, `row ${row}: margin ${margin.value} mm, telemetry ${csv.margin_mm}`);
      }

      if (entity.has("planned_zmp")) {
        ++walking;
        const meta = Object.fromEntries(entity.get("planned_zmp").metadata.map((kv) => [kv.key, kv.value]));
        planSteps.add(meta.plan_step);
        if (meta.support !== "double" && previous === "double") {  // a single support begins
          assert.ok(meta.support !== lastSingle, `row ${row}: ${meta.support} foot again`);
          if (lastSingle !== undefined) ++alternations;
          lastSingle = meta.support;
        }
        previous = meta.support;
        if (meta.support !== "double") {
          ++singleSupport;
          const stance = meta.support === "left" ? "l_foot" : "r_foot";
          const f = joints.feet.findIndex((foot) => foot.name === stance);
          const planned = entity.get("planned_zmp").spheres[0].pose.position;
          if (inside(hull(entity.get("feet").lines[f].points), planned)) ++plannedUnderFoot;
        }
      }
    });
    assert.ok(worst.foot < 1e-9, `a sole's outline is ${worst.foot} m off its cells`);
    assert.ok(worst.floor < 0.005, `a loaded sole's lowest cell is ${worst.floor} m off the floor`);
    assert.ok(worst.zmp < 1e-6, `the measured ZMP is ${worst.zmp} m off the cells' weighted mean`);
    assert.ok(worst.cop < 0.008, `the measured ZMP is ${worst.cop} mm off the telemetry's`);  // %.2f mm
    assert.ok(walking > samples.length / 2, `the plan was drawn in ${walking} of ${samples.length} rows`);
    assert.ok(planSteps.size >= 4 && alternations >= 4,
              `the plan drew ${planSteps.size} steps, its single supports changed feet ${alternations} times`);
    assert.ok(singleSupport > 0 && plannedUnderFoot >= 0.9 * singleSupport,
              `the planned ZMP was under the stance foot in ${plannedUnderFoot} of ${singleSupport} single-support rows`);

    // The cycles: each stride's walk, and running totals that end at the report's.
    assert.equal(cycles.length, report.cycle_summary.length, "a cycles message per cycle");
    let steps = 0, distance = 0;
    for (const cycle of cycles) {
      assert.ok(cycle.gait, `cycle ${cycle.cycle} has no gait`);
      steps += cycle.gait.steps;
      distance += cycle.gait.distance_m;
      assert.equal(cycle.gait.steps_total, steps);
      assert.ok(Math.abs(cycle.gait.distance_total_m - distance) < 1e-12);
      assert.ok(cycle.balance && cycle.balance.measured_s > 0, `cycle ${cycle.cycle} has no balance`);
    }
    assert.ok(cycles.length > 0 && steps === report.gait.steps, `${steps} steps, the report ${report.gait.steps}`);
    assert.ok(Math.abs(distance - report.gait.distance_m) < 1e-9, `${distance} m, the report ${report.gait.distance_m}`);
    console.log(`${file}: ${samples.length} scenes of Foxglove's SceneUpdate; soles within ` +
                `${worst.foot.toExponential(1)} m of their cells, loaded ones' lowest within ` +
                `${(worst.floor * 1000).toFixed(1)} mm of the floor; measured ZMP within ` +
                `${worst.cop.toFixed(3)} mm of the telemetry; planned ZMP under the stance foot in ` +
                `${plannedUnderFoot} of ${singleSupport} single-support rows, ${alternations} changes of foot; ` +
                `${cycles.length} cycles, ${steps} steps, ${distance.toFixed(3)} m`);
  } finally {
    await handle.close();
  }
}

main().catch((error) => {
  console.error(error);
  process.exit(1);
});
