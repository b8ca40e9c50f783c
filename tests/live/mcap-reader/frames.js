// Rigid transforms as foxglove.FrameTransforms carry them (translation, quaternion rotation):
// enough to chain a recording's /jointd/transforms from the world to a link.
"use strict";

const qmul = (a, b) => ({
  w: a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
  x: a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
  y: a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
  z: a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
});
const rotate = (q, v) => {
  const r = qmul(qmul(q, { w: 0, ...v }), { w: q.w, x: -q.x, y: -q.y, z: -q.z });
  return { x: r.x, y: r.y, z: r.z };
};
// The point p of the child frame in the parent's.
const apply = (t, p) => {
  const r = rotate(t.rotation, p);
  return { x: r.x + t.translation.x, y: r.y + t.translation.y, z: r.z + t.translation.z };
};
// parent <- a <- b
const compose = (a, b) => ({ translation: apply(a, b.translation), rotation: qmul(a.rotation, b.rotation) });
// The pose of `link` in the world: its transforms (by child frame) chained up to `world`.
function inWorld(byChild, link) {
  let chain = byChild.get(link);
  for (let t = chain; t.parent_frame_id !== "world";) {
    t = byChild.get(t.parent_frame_id);
    chain = compose(t, chain);
  }
  return chain;
}

module.exports = { apply, inWorld };
