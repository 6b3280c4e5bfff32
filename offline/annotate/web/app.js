// mixsup annotate: the page. Plain JavaScript and Canvas 2D; it talks only to the server that
// served it (offline/annotate/README.md, "HTTP interface"). Every change is sent at once and
// the server saves it before it answers, so closing the tab loses nothing.
'use strict';

const CLASSES = ['Car', 'Pedestrian', 'Cyclist'];
const CLASS_COLOUR = { Car: '#ff5050', Pedestrian: '#50c8ff', Cyclist: '#ffd040' };
const IDLE_CAP_S = 30;  // a pause longer than this counts as this much labelling time

const st = {
  session: null, frameIndex: 0, frame: null, pts: null, nPts: 0,
  view: { x: 20, y: 0, scale: 12 },  // centre (metres) and pixels per metre
  mode: 'cluster', cls: 'Car', clicks: [], colour: 'height',
  selected: null, current: 0, fixing: null, undo: [],
  timer: { last: performance.now(), acc: 0 }, message: '',
};

const bev = document.getElementById('bev');
const side = document.getElementById('sideview');

// ---- geometry (the three-click rule of offline/labels/three_click.hpp, in the same doubles)

function parallelogram(clicks) {
  const f = Math.fround;
  const [p0, p1, p2] = clicks.map(([x, y]) => [f(x), f(y)]);
  const ox = p1[0], oy = p1[1];
  const ax = p0[0] - ox, ay = p0[1] - oy, bx = p2[0] - ox, by = p2[1] - oy;
  return { ox, oy, ax, ay, bx, by, det: ax * by - ay * bx };
}

function pointsInParallelogram(clicks, removeGround = true) {
  const g = parallelogram(clicks);
  const ids = [];
  if (Math.abs(g.det) < 1e-9) return ids;
  for (let i = 0; i < st.nPts; ++i) {
    if (removeGround && st.pts[i * 5 + 4] !== 0) continue;
    const dx = st.pts[i * 5] - g.ox, dy = st.pts[i * 5 + 1] - g.oy;
    const s = (dx * g.by - dy * g.bx) / g.det;
    const t = (g.ax * dy - g.ay * dx) / g.det;
    if (s >= 0 && s <= 1 && t >= 0 && t <= 1) ids.push(i);
  }
  return ids;
}

// Two clicks along the long side, a third for the width; z and h from the points inside.
function boxFromClicks(clicks) {
  const [a, b, c] = clicks;
  const dx = b[0] - a[0], dy = b[1] - a[1];
  const l = Math.hypot(dx, dy);
  if (l < 0.05) return null;
  const ux = dx / l, uy = dy / l;
  const w = -uy * (c[0] - a[0]) + ux * (c[1] - a[1]);  // signed distance from the side
  if (Math.abs(w) < 0.05) return null;
  const cx = (a[0] + b[0]) / 2 - uy * w / 2, cy = (a[1] + b[1]) / 2 + ux * w / 2;
  const box = [cx, cy, 0, l, Math.abs(w), 1, Math.atan2(uy, ux)];
  const [lo, hi] = heightRange(box);
  box[2] = (lo + hi) / 2;
  box[5] = Math.max(0.1, hi - lo);
  return box;
}

function inBoxBev(box, x, y, grow = 0) {
  const c = Math.cos(box[6]), s = Math.sin(box[6]);
  const dx = x - box[0], dy = y - box[1];
  const u = c * dx + s * dy, v = -s * dx + c * dy;
  return Math.abs(u) <= box[3] / 2 + grow && Math.abs(v) <= box[4] / 2 + grow;
}

// From the road under the box (its lowest point nearby) to the highest non-ground point inside.
function heightRange(box) {
  let lo = Infinity, hi = -Infinity, floor = Infinity;
  for (let i = 0; i < st.nPts; ++i) {
    const x = st.pts[i * 5], y = st.pts[i * 5 + 1], z = st.pts[i * 5 + 2];
    if (!inBoxBev(box, x, y, 1.0)) continue;
    floor = Math.min(floor, z);
    if (inBoxBev(box, x, y) && st.pts[i * 5 + 4] === 0) { lo = Math.min(lo, z); hi = Math.max(hi, z); }
  }
  if (hi === -Infinity) return [-1.7, -0.2];
  return [Math.min(lo, floor), hi];
}

// ---- view

function worldToScreen(x, y) {
  return [bev.width / 2 - (y - st.view.y) * st.view.scale, bev.height / 2 - (x - st.view.x) * st.view.scale];
}
function screenToWorld(sx, sy) {
  return [st.view.x - (sy - bev.height / 2) / st.view.scale, st.view.y - (sx - bev.width / 2) / st.view.scale];
}

function colourOf(i) {
  if (st.colour === 'intensity') {
    const v = Math.min(1, Math.max(0, st.pts[i * 5 + 3]));
    return [40 + 215 * v, 40 + 215 * v, 60 + 195 * v];
  }
  const t = Math.min(1, Math.max(0, (st.pts[i * 5 + 2] + 2.0) / 3.0));  // -2 m .. 1 m
  return [255 * t, 80 + 140 * (1 - Math.abs(t - 0.5) * 2), 255 * (1 - t)];
}

function hexRgb(h) { return [1, 3, 5].map((k) => parseInt(h.substr(k, 2), 16)); }

function drawBev() {
  const ctx = bev.getContext('2d');
  const W = bev.width, H = bev.height;
  const img = ctx.createImageData(W, H);
  const paint = new Map();
  if (st.frame) {
    for (const s of st.frame.suggestions) {
      if (s.kind === 'cluster' && s.state === 'open') for (const id of s.points) paint.set(id, [150, 150, 150]);
    }
    for (const l of st.frame.labels) {
      if (l.kind === 'cluster') { const c = hexRgb(CLASS_COLOUR[l.class]); for (const id of l.points) paint.set(id, c); }
    }
  }
  for (let i = 0; i < st.nPts; ++i) {
    const [sx, sy] = worldToScreen(st.pts[i * 5], st.pts[i * 5 + 1]);
    const px = Math.round(sx), py = Math.round(sy);
    if (px < 0 || py < 0 || px >= W || py >= H) continue;
    let c = paint.get(i) || colourOf(i);
    if (!paint.has(i) && st.pts[i * 5 + 4] !== 0) c = c.map((v) => v * 0.35);
    const o = (py * W + px) * 4;
    img.data[o] = c[0]; img.data[o + 1] = c[1]; img.data[o + 2] = c[2]; img.data[o + 3] = 255;
  }
  ctx.putImageData(img, 0, 0);
  if (!st.frame) return;
  const poly = (box, colour, dash, width) => {
    const c = Math.cos(box[6]), s = Math.sin(box[6]);
    const pts = [[1, 1], [1, -1], [-1, -1], [-1, 1]].map(([a, b]) =>
      worldToScreen(box[0] + c * a * box[3] / 2 - s * b * box[4] / 2, box[1] + s * a * box[3] / 2 + c * b * box[4] / 2));
    ctx.setLineDash(dash); ctx.strokeStyle = colour; ctx.lineWidth = width;
    ctx.beginPath(); pts.forEach(([x, y], k) => (k ? ctx.lineTo(x, y) : ctx.moveTo(x, y))); ctx.closePath(); ctx.stroke();
    const f = worldToScreen(box[0] + c * box[3] / 2, box[1] + s * box[3] / 2);
    const m = worldToScreen(box[0], box[1]);
    ctx.beginPath(); ctx.moveTo(m[0], m[1]); ctx.lineTo(f[0], f[1]); ctx.stroke();
    ctx.setLineDash([]);
  };
  st.frame.suggestions.forEach((s, k) => {
    if (s.state !== 'open') return;
    const cur = k === currentSuggestion();
    if (s.kind === 'box') poly(s.box, cur ? '#fff' : '#999', [6, 4], cur ? 2 : 1);
    else if (cur) { const b = clusterBox(s.points); if (b) poly(b, '#fff', [6, 4], 2); }
  });
  for (const l of st.frame.labels) {
    const sel = st.selected === l.uid;
    if (l.kind === 'box') poly(l.box, l.matched ? CLASS_COLOUR[l.class] : '#f0f', [], sel ? 3 : 1.5);
    else if (sel || !l.matched) { const b = clusterBox(l.points); if (b) poly(b, l.matched ? '#fff' : '#f0f', [2, 2], 1); }
  }
  for (const h of st.frame.box_objects) {
    if (h.boxed) continue;
    const [x, y] = worldToScreen(h.x, h.y);
    ctx.strokeStyle = '#0f0'; ctx.lineWidth = 1.5; ctx.beginPath(); ctx.arc(x, y, 14, 0, 2 * Math.PI); ctx.stroke();
    ctx.fillStyle = '#0f0'; ctx.fillText('box', x + 16, y);
  }
  ctx.fillStyle = '#fff';
  for (const [x, y] of st.clicks) { const [sx, sy] = worldToScreen(x, y); ctx.fillRect(sx - 3, sy - 3, 6, 6); }
  if (st.mode === 'cluster' && st.clicks.length === 2) {
    // The third click closes the parallelogram; show the first edge meanwhile.
    const a = worldToScreen(...st.clicks[0]), b = worldToScreen(...st.clicks[1]);
    ctx.strokeStyle = '#fff'; ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
  }
}

// An axis-aligned outline of a cluster's points, to show which one is meant.
function clusterBox(ids) {
  if (!ids.length || !st.pts) return null;
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (const i of ids) {
    if (i >= st.nPts) continue;
    x0 = Math.min(x0, st.pts[i * 5]); x1 = Math.max(x1, st.pts[i * 5]);
    y0 = Math.min(y0, st.pts[i * 5 + 1]); y1 = Math.max(y1, st.pts[i * 5 + 1]);
  }
  if (x0 === Infinity) return null;
  return [(x0 + x1) / 2, (y0 + y1) / 2, 0, x1 - x0 + 0.2, y1 - y0 + 0.2, 1, 0];
}

// ---- side view: the selection seen from its side (along the box's long axis)

let sideMap = null;
let sideDrag = null;
function drawSide() {
  const ctx = side.getContext('2d');
  ctx.fillStyle = '#000'; ctx.fillRect(0, 0, side.width, side.height);
  sideMap = null;
  const l = st.frame && st.frame.labels.find((x) => x.uid === st.selected);
  if (!l) { ctx.fillStyle = '#777'; ctx.fillText('select a label to see its side', 10, 20); return; }
  const box = l.kind === 'box' ? l.box : clusterBox(l.points);
  if (!box) return;
  const c = Math.cos(box[6]), s = Math.sin(box[6]);
  const half = Math.max(box[3], box[4]) / 2 + 1.0;
  // While an edge is dragged the view holds still, so the edge follows the pointer.
  const held = sideDrag && sideDrag.uid === l.uid;
  const scale = held ? sideDrag.scale : Math.min(side.width / (2 * half), side.height / 4);
  const z0 = held ? sideDrag.z0 : box[2];
  const toS = (u, z) => [side.width / 2 + u * scale, side.height / 2 - (z - z0) * scale];
  const members = l.kind === 'cluster' ? new Set(l.points) : null;
  for (let i = 0; i < st.nPts; ++i) {
    const x = st.pts[i * 5], y = st.pts[i * 5 + 1];
    if (!inBoxBev(box, x, y, 1.0)) continue;
    const u = c * (x - box[0]) + s * (y - box[1]);
    const [px, py] = toS(u, st.pts[i * 5 + 2]);
    const inside = members ? members.has(i) : inBoxBev(box, x, y);
    ctx.fillStyle = inside ? CLASS_COLOUR[l.class] : st.pts[i * 5 + 4] ? '#444' : '#999';
    ctx.fillRect(px, py, 2, 2);
  }
  if (l.kind === 'box') {
    const top = toS(-box[3] / 2, box[2] + box[5] / 2), bot = toS(box[3] / 2, box[2] - box[5] / 2);
    ctx.strokeStyle = CLASS_COLOUR[l.class]; ctx.strokeRect(top[0], top[1], bot[0] - top[0], bot[1] - top[1]);
    sideMap = { l, scale, z0, topY: top[1], botY: bot[1] };
  }
}

side.addEventListener('mousedown', (e) => {
  activity();
  if (!sideMap) return;
  const y = e.offsetY;
  const edge = Math.abs(y - sideMap.topY) < Math.abs(y - sideMap.botY) ? 'top' : 'bottom';
  sideDrag = { edge, box: sideMap.l.box.slice(), uid: sideMap.l.uid, z0: sideMap.z0, scale: sideMap.scale };
});
side.addEventListener('mousemove', (e) => {
  if (!sideDrag || !sideMap) return;
  const z = sideDrag.z0 - (e.offsetY - side.height / 2) / sideDrag.scale;
  const b = sideDrag.box;
  let top = b[2] + b[5] / 2, bot = b[2] - b[5] / 2;
  if (sideDrag.edge === 'top') top = Math.max(z, bot + 0.1); else bot = Math.min(z, top - 0.1);
  const l = st.frame.labels.find((x) => x.uid === sideDrag.uid);
  if (l) { l.box = [b[0], b[1], (top + bot) / 2, b[3], b[4], top - bot, b[6]]; drawSide(); drawBev(); }
});
window.addEventListener('mouseup', async () => {
  if (!sideDrag) return;
  const d = sideDrag; sideDrag = null;
  const l = st.frame.labels.find((x) => x.uid === d.uid);
  if (l) await updateLabel(l.uid, { box: l.box }, { box: d.box });
});

// ---- timing: active seconds since the last label event of this frame

function activity() {
  const now = performance.now();
  st.timer.acc += Math.min((now - st.timer.last) / 1000, IDLE_CAP_S);
  st.timer.last = now;
}
function takeSeconds() { activity(); const s = st.timer.acc; st.timer.acc = 0; return Math.round(s * 1000) / 1000; }
function resetTimer() { st.timer.last = performance.now(); st.timer.acc = 0; }

// ---- server

async function api(method, path, body) {
  const r = await fetch(path, {
    method, headers: body ? { 'Content-Type': 'application/json' } : {},
    body: body ? JSON.stringify(body) : undefined,
  });
  const text = await r.text();
  if (!r.ok) {
    let msg = text;
    try { msg = JSON.parse(text).error; } catch (e) { /* not JSON */ }
    throw new Error(msg || r.statusText);
  }
  return text ? JSON.parse(text) : null;
}

function frameUrl() { return '/api/frame/' + encodeURIComponent(st.frame.id); }

async function apply(promise, okMessage) {
  try {
    const f = await promise;
    if (f && f.labels) st.frame = f;
    say(okMessage + ' (saved)');
    return f;
  } catch (e) {
    say('error: ' + e.message, true);
    return null;
  } finally {
    render();
  }
}

async function addLabel(label, undoable = true) {
  const f = await apply(api('POST', frameUrl() + '/labels', label), 'added ' + label.kind);
  if (f && undoable) st.undo.push({ frame: st.frame.id, op: 'add', uid: f.uid });
  if (f) st.selected = f.uid;
  render();
  return f;
}
async function deleteLabel(uid, undoable = true) {
  const l = st.frame.labels.find((x) => x.uid === uid);
  const f = await apply(api('DELETE', frameUrl() + '/labels/' + uid), 'deleted');
  if (f && undoable && l) st.undo.push({ frame: st.frame.id, op: 'delete', label: l });
  if (f) st.selected = null;
  render();
}
async function updateLabel(uid, change, before) {
  const f = await apply(api('PATCH', frameUrl() + '/labels/' + uid, change), 'changed');
  if (f) st.undo.push({ frame: st.frame.id, op: 'update', uid, before });
}
async function setSuggestion(index, state, undoable = true) {
  const f = await apply(api('POST', frameUrl() + '/suggestions/' + index, { state }), state);
  if (f && undoable) st.undo.push({ frame: st.frame.id, op: 'suggestion', index });
}

function wireLabel(l) {
  const w = { kind: l.kind, class: l.class };
  if (l.kind === 'box') w.box = l.box; else w.points = l.points;
  if (l.seconds !== null && l.seconds !== undefined) w.seconds = l.seconds;
  if (l.suggestion !== null && l.suggestion !== undefined) w.suggestion = l.suggestion;
  return w;
}

async function undo() {
  const u = st.undo.pop();
  if (!u) { say('nothing to undo'); return; }
  if (u.frame !== st.frame.id) await gotoFrame(st.session.frames.findIndex((f) => f.id === u.frame));
  if (u.op === 'add') await deleteLabel(u.uid, false);
  else if (u.op === 'delete') await addLabel(wireLabel(u.label), false);
  else if (u.op === 'update') await apply(api('PATCH', frameUrl() + '/labels/' + u.uid, u.before), 'undone');
  else if (u.op === 'suggestion') await setSuggestion(u.index, 'open', false);
  resetTimer();
  say('undone');
}

// ---- frames

async function gotoFrame(i) {
  if (i < 0 || i >= st.session.frames.length) return;
  st.frameIndex = i;
  const id = st.session.frames[i].id;
  localStorage.setItem('mixsup-annotate-frame:' + st.session.out, id);
  const [frame, buf] = await Promise.all([
    api('GET', '/api/frame/' + encodeURIComponent(id)),
    fetch('/api/frame/' + encodeURIComponent(id) + '/points').then((r) => r.arrayBuffer()),
  ]);
  st.frame = frame;
  st.pts = new Float32Array(buf);
  st.nPts = st.pts.length / 5;
  st.clicks = []; st.selected = null; st.fixing = null; st.current = 0;
  resetTimer();
  render();
}

function currentSuggestion() {
  if (!st.frame) return -1;
  const open = st.frame.suggestions.filter((s) => s.state === 'open').map((s) => s.index);
  if (!open.length) return -1;
  return open.includes(st.current) ? st.current : open[0];
}

// ---- input

bev.addEventListener('contextmenu', (e) => e.preventDefault());
let pan = null;
bev.addEventListener('mousedown', (e) => {
  activity();
  if (e.button === 2 || e.button === 1 || (e.button === 0 && st.mode === 'select' && e.shiftKey)) {
    pan = { x: e.offsetX, y: e.offsetY, vx: st.view.x, vy: st.view.y };
    return;
  }
  if (e.button !== 0) return;
  const w = screenToWorld(e.offsetX, e.offsetY);
  if (st.mode === 'select') { select(w); return; }
  st.clicks.push(w);
  if (st.clicks.length === 3) { const c = st.clicks; st.clicks = []; finish(c); }
  render();
});
bev.addEventListener('mousemove', (e) => {
  if (!pan) return;
  st.view.x = pan.vx + (e.offsetY - pan.y) / st.view.scale;
  st.view.y = pan.vy + (e.offsetX - pan.x) / st.view.scale;
  render();
});
window.addEventListener('mouseup', () => { pan = null; });
bev.addEventListener('wheel', (e) => {
  e.preventDefault();
  activity();
  const before = screenToWorld(e.offsetX, e.offsetY);
  st.view.scale = Math.min(200, Math.max(1, st.view.scale * Math.exp(-e.deltaY * 0.001)));
  const after = screenToWorld(e.offsetX, e.offsetY);
  st.view.x += before[0] - after[0]; st.view.y += before[1] - after[1];
  render();
}, { passive: false });

function select(w) {
  let best = null, bestD = 1.0;
  for (const l of st.frame.labels) {
    if (l.kind === 'box') { if (inBoxBev(l.box, w[0], w[1])) { best = l; bestD = 0; } continue; }
    for (const i of l.points) {
      const d = Math.hypot(st.pts[i * 5] - w[0], st.pts[i * 5 + 1] - w[1]);
      if (d < bestD) { bestD = d; best = l; }
    }
  }
  st.selected = best ? best.uid : null;
  render();
}

async function finish(clicks) {
  st.lastClicks = clicks;
  const label = { kind: st.mode, class: st.cls };
  if (st.mode === 'cluster') {
    label.clicks = clicks;
    if (!pointsInParallelogram(clicks).length) { say('no point (ground removed) inside the clicks', true); return; }
  } else {
    const box = boxFromClicks(clicks);
    if (!box) { say('box too thin: click two corners of a long side, then the far side', true); return; }
    label.box = box;
  }
  if (st.fixing !== null) { label.suggestion = st.fixing; st.fixing = null; }
  label.seconds = takeSeconds();
  await addLabel(label);
}

async function acceptSuggestion(fix) {
  const k = currentSuggestion();
  if (k < 0) { say('no open suggestion in this frame'); return; }
  const s = st.frame.suggestions[k];
  if (fix) {
    // Draw it anew; the new label replaces the suggestion.
    st.fixing = k; st.mode = s.kind; st.cls = s.class; st.clicks = [];
    say('fix: draw the ' + s.kind + ' again (' + (s.kind === 'box' ? '2 clicks long side, 1 width' : '3 clicks') + ')');
    render();
    return;
  }
  const label = { kind: s.kind, class: s.class, suggestion: k, seconds: takeSeconds() };
  if (s.kind === 'box') label.box = s.box; else label.points = s.points;
  await addLabel(label);
}

window.addEventListener('keydown', async (e) => {
  activity();
  const k = e.key;
  if ((e.ctrlKey || e.metaKey) && (k === 'z' || k === 'Z')) { e.preventDefault(); await undo(); return; }
  if (e.ctrlKey || e.metaKey || e.altKey) return;
  if (k === 'c' || k === 'C') { st.mode = 'cluster'; st.clicks = []; }
  else if (k === 'b' || k === 'B') { st.mode = 'box'; st.clicks = []; }
  else if (k === 'v' || k === 'V') { st.mode = 'select'; st.clicks = []; }
  else if (k === 'Escape') { st.clicks = []; st.fixing = null; st.selected = null; }
  else if (k === '1' || k === '2' || k === '3') {
    st.cls = CLASSES[Number(k) - 1];
    const l = st.frame && st.frame.labels.find((x) => x.uid === st.selected);
    if (l && l.class !== st.cls) await updateLabel(l.uid, { class: st.cls }, { class: l.class });
  } else if (k === 'Delete' || k === 'Backspace') { if (st.selected !== null) await deleteLabel(st.selected); }
  else if (k === 'u' || k === 'U') await undo();
  else if (k === 'n' || k === 'N' || k === 'ArrowRight') await gotoFrame(st.frameIndex + 1);
  else if (k === 'p' || k === 'P' || k === 'ArrowLeft') await gotoFrame(st.frameIndex - 1);
  else if (k === 'h' || k === 'H') st.colour = st.colour === 'height' ? 'intensity' : 'height';
  else if (k === 'a' || k === 'A') await acceptSuggestion(false);
  else if (k === 'f' || k === 'F') await acceptSuggestion(true);
  else if (k === 'r' || k === 'R') {
    const s = currentSuggestion();
    if (s >= 0) { takeSeconds(); await setSuggestion(s, 'rejected'); }
  } else if (k === 'Tab') {
    e.preventDefault();
    const open = st.frame.suggestions.filter((s) => s.state === 'open').map((s) => s.index);
    if (open.length) st.current = open[(open.indexOf(currentSuggestion()) + 1) % open.length];
  } else return;
  render();
});

// ---- panel

function say(text, warn) { st.message = text; st.warn = !!warn; }

function render() {
  drawBev();
  drawSide();
  if (!st.frame) return;
  const f = st.frame;
  const boxes = f.labels.filter((l) => l.kind === 'box').length;
  document.getElementById('status').textContent =
    `frame ${f.id} (${st.frameIndex + 1}/${st.session.frames.length})  mode ${st.mode}` +
    (st.fixing !== null ? ' (fixing a suggestion)' : '') + `  class ${st.cls}  ` +
    `labels ${f.labels.length} (${boxes} boxes)  colour ${st.colour}  clicks ${st.clicks.length}/3`;
  const m = document.getElementById('message');
  m.textContent = st.message; m.className = st.warn ? 'warn' : '';
  const b = document.getElementById('budget');
  const todo = f.box_objects.filter((h) => !h.boxed).length;
  b.textContent = f.box_frame
    ? `Budget: box every object of this frame (box share ${st.session.box_share}).`
    : f.box_objects.length
      ? `Budget: box the ${f.box_objects.length} circled object(s), ${todo} to go; cluster the others.`
      : 'Budget: cluster every object of this frame.';
  const t = document.getElementById('labels');
  t.innerHTML = '';
  for (const l of f.labels) {
    const tr = document.createElement('tr');
    if (l.uid === st.selected) tr.className = 'sel';
    const cells = [l.kind, l.class, l.kind === 'box' ? '' : l.points.length + ' pts',
      l.seconds === null ? '' : l.seconds.toFixed(1) + ' s', l.matched ? '' : 'matches no true object'];
    for (const c of cells) { const td = document.createElement('td'); td.textContent = c; tr.appendChild(td); }
    if (!l.matched) tr.className += ' warn';
    tr.addEventListener('click', () => { st.selected = l.uid; render(); });
    t.appendChild(tr);
  }
  const s = document.getElementById('suggestions');
  const open = f.suggestions.filter((x) => x.state === 'open').length;
  s.textContent = f.suggestions.length
    ? `${open} open, ${f.suggestions.filter((x) => x.state === 'accepted').length} accepted, ` +
      `${f.suggestions.filter((x) => x.state === 'rejected').length} rejected`
    : 'none';
}

function resize() {
  bev.width = bev.clientWidth; bev.height = bev.clientHeight;
  render();
}
window.addEventListener('resize', resize);

async function main() {
  st.session = await api('GET', '/api/session');
  const saved = localStorage.getItem('mixsup-annotate-frame:' + st.session.out);
  let i = st.session.frames.findIndex((f) => f.id === saved);
  if (i < 0) i = Math.max(0, st.session.frames.findIndex((f) => f.labels === 0));
  bev.width = bev.clientWidth; bev.height = bev.clientHeight;
  await gotoFrame(i);
  window.annot.ready = true;
}

// For the browser tests and for scripting the page from the console.
window.annot = { st, worldToScreen, screenToWorld, pointsInParallelogram, boxFromClicks, gotoFrame, render,
  side: () => sideMap, ready: false };
main().catch((e) => { say('error: ' + e.message, true); render(); });
