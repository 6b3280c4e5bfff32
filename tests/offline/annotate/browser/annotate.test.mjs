// mixsup annotate in headless chromium, as a person uses it, on a frame of `mixsup sim`:
// three clicks around a true object make its cluster (>= 80 % point IoU with the true instance,
// the same points as the page's own three-click rule), a box drawn on another reaches BEV IoU
// >= 0.7, suggestions are accepted and rejected with one key, undo takes a label out of the
// file, a reload resumes, and the saved file trains with `mixsup train` and is costed by
// `mixsup stats --labels`. Run by ./run (ctest annotate.browser); exits non-zero on a failure.
import { spawn, execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import puppeteer from 'puppeteer-core';

const MIXSUP = process.env.MIXSUP;
const WORK = process.env.WORK;
const SCREENSHOT = process.env.SCREENSHOT;
let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'PASS' : 'FAIL'}: ${what}`);
  if (!ok) failures += 1;
}
function mixsup(...args) {
  return execFileSync(MIXSUP, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'inherit'] });
}

// ---- BEV geometry of the checks (independent of the page's)

function corners(b) {
  const c = Math.cos(b[6]), s = Math.sin(b[6]);
  return [[1, -1], [1, 1], [-1, 1], [-1, -1]].map(([u, v]) =>
    [b[0] + c * u * b[3] / 2 - s * v * b[4] / 2, b[1] + s * u * b[3] / 2 + c * v * b[4] / 2]);
}
function area(poly) {
  let a = 0;
  for (let i = 0; i < poly.length; ++i) {
    const [x0, y0] = poly[i], [x1, y1] = poly[(i + 1) % poly.length];
    a += x0 * y1 - x1 * y0;
  }
  return Math.abs(a) / 2;
}
// Sutherland-Hodgman: both rectangles are convex and counter-clockwise.
function clip(subject, clipper) {
  let out = subject;
  for (let i = 0; i < clipper.length && out.length; ++i) {
    const a = clipper[i], b = clipper[(i + 1) % clipper.length];
    const side = (p) => (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
    const inp = out;
    out = [];
    for (let k = 0; k < inp.length; ++k) {
      const p = inp[k], q = inp[(k + 1) % inp.length];
      const sp = side(p), sq = side(q);
      if (sp >= 0) out.push(p);
      if ((sp >= 0) !== (sq >= 0)) {
        const t = sp / (sp - sq);
        out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
      }
    }
  }
  return out;
}
function iouBev(a, b) {
  const inter = area(clip(corners(a), corners(b)));
  return inter / (a[3] * a[4] + b[3] * b[4] - inter);
}
function pushOut(b, p, m) {
  const dx = p[0] - b[0], dy = p[1] - b[1], n = Math.hypot(dx, dy);
  return [p[0] + (m * dx) / n, p[1] + (m * dy) / n];
}

// ---- data: two simulated frames, their true boxes and instances, suggestions

fs.rmSync(WORK, { recursive: true, force: true });
fs.mkdirSync(WORK, { recursive: true });
const data = path.join(WORK, 'data');
mixsup('sim', '--out', data, '--frames', '2', '--seed', '5');
mixsup('labels', '--data', data, '--out', path.join(WORK, 'truth.json'), '--mode', 'all_boxes');
mixsup('labels', '--data', data, '--out', path.join(WORK, 'suggest.json'), '--mode', 'all_clusters',
  '--noise', '0', '--seed', '3');
const truth = JSON.parse(fs.readFileSync(path.join(WORK, 'truth.json'), 'utf8'));
const pl = fs.readFileSync(path.join(data, 'point_labels', '000000.bin'));
const instance = (i) => pl.readInt32LE(i * 5);
const count = new Map();
for (let i = 0; i < pl.length / 5; ++i) count.set(instance(i), (count.get(instance(i)) || 0) + 1);
// The two Cars of frame 0 with the most points: one to cluster, one to box.
const cars = truth.frames[0].boxes.filter((b) => b.class === 'Car')
  .sort((a, b) => (count.get(b.object) || 0) - (count.get(a.object) || 0));
check(cars.length >= 2, `frame 0 has two Cars to label (${cars.length})`);
const [carA, carB] = cars;

// ---- the annotator and the browser

const out = path.join(WORK, 'labels.json');
const server = spawn(MIXSUP, ['annotate', '--data', data, '--out', out, '--suggest',
  path.join(WORK, 'suggest.json'), '--port', '0', '--box-share', '0.3'], { stdio: ['ignore', 'pipe', 'inherit'] });
const url = await new Promise((resolve, reject) => {
  let text = '';
  server.stdout.on('data', (d) => {
    text += d;
    const m = text.match(/serving (http:\/\/127\.0\.0\.1:\d+\/)/);
    if (m) resolve(m[1]);
  });
  server.on('exit', (code) => reject(new Error(`mixsup annotate exited with ${code}`)));
});
console.log(`annotator at ${url}`);

const browser = await puppeteer.launch({
  executablePath: process.env.MIXSUP_CHROMIUM,
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage', '--no-first-run'],
});
let exitCode = 1;
try {
  const page = await browser.newPage();
  const external = [];
  page.on('request', (r) => { if (!r.url().startsWith(url)) external.push(r.url()); });
  page.on('pageerror', (e) => check(false, `page error: ${e.message}`));
  await page.setViewport({ width: 1280, height: 800 });
  await page.goto(url);
  await page.waitForFunction(() => window.annot && window.annot.ready);

  const frameState = () => page.evaluate(() => window.annot.st.frame);
  const look = (b, scale) => page.evaluate((x, y, s) => {
    window.annot.st.view = { x, y, scale: s };
    window.annot.render();
  }, b[0], b[1], scale);
  const clickWorld = async (p) => {
    const [sx, sy] = await page.evaluate((x, y) => window.annot.worldToScreen(x, y), p[0], p[1]);
    await page.mouse.click(sx, sy);
  };
  const waitLabels = async (n) => {
    try {
      await page.waitForFunction((k) => window.annot.st.frame.labels.length === k, { timeout: 10000 }, n);
    } catch (e) {
      const why = await page.evaluate(() => [window.annot.st.message, window.annot.st.mode, window.annot.st.frame.labels.length, window.annot.st.clicks, window.annot.st.view, document.activeElement.tagName]);
      throw new Error(`waiting for ${n} labels: page says ${JSON.stringify(why)}`);
    }
  };
  const saved = () => JSON.parse(fs.readFileSync(out, 'utf8'));
  // The page shows a change before its save has reached the file (on a loaded host, by a
  // measurable time): checks of the file wait until it holds what they look for (10 s at most),
  // then look at what is there.
  const savedWhen = async (want) => {
    const t0 = Date.now();
    for (;;) {
      const s = saved();
      if (want(s) || Date.now() - t0 > 10000) return s;
      await new Promise((r) => setTimeout(r, 50));
    }
  };

  // Cluster: three clicks just outside three corners of car A.
  await look(carA.box, 40);
  await page.keyboard.press('c');
  await page.keyboard.press('1');
  const ca = corners(carA.box).map((p) => pushOut(carA.box, p, 0.15));
  await page.mouse.move(10, 10);
  await new Promise((r) => setTimeout(r, 300));  // some labelling time to record
  for (const p of [ca[0], ca[1], ca[2]]) await clickWorld(p);
  await waitLabels(1);
  let f = await frameState();
  const cluster = f.labels.find((l) => l.kind === 'cluster');
  const mine = new Set(cluster.points);
  let inter = 0, truthN = count.get(carA.object) || 0;
  for (const id of mine) if (instance(id) === carA.object) inter += 1;
  const iou = inter / (mine.size + truthN - inter);
  check(iou >= 0.8, `three clicks: cluster point IoU with the true instance ${iou.toFixed(3)} >= 0.8`);
  check(cluster.matched && cluster.object === carA.object, `the cluster labels object ${carA.object}`);
  const jsIds = await page.evaluate(() => window.annot.pointsInParallelogram(window.annot.st.lastClicks));
  check(JSON.stringify(jsIds) === JSON.stringify(cluster.points),
    `the page's three-click rule gives the server's points (${jsIds.length})`);
  // The same for clicks of every turning direction and shape, through the cluster endpoint.
  const trials = [[[5, 5], [12, 3], [14, 9]], [[14, 9], [12, 3], [5, 5]], [[20, -8], [30, -8], [30, 6]],
    [[8, 2], [8.000001, 2], [9, 2]]];
  let same = 0;
  for (const clicks of trials) {
    const r = await page.evaluate(async (c) => {
      const srv = await (await fetch('/api/frame/000000/cluster', { method: 'POST', body: JSON.stringify({ clicks: c }) })).json();
      return JSON.stringify(srv.points) === JSON.stringify(window.annot.pointsInParallelogram(c));
    }, clicks);
    same += r ? 1 : 0;
  }
  check(same === trials.length, `page and server agree on ${same}/${trials.length} click sets`);

  // Box: two clicks along car B's long side, one on the far side.
  await look(carB.box, 40);
  await page.keyboard.press('b');
  const cb = corners(carB.box);  // (+l/2, -w/2), (+l/2, +w/2), (-l/2, +w/2), (-l/2, -w/2)
  for (const p of [cb[3], cb[0], cb[1]]) await clickWorld(p);
  await waitLabels(2);
  f = await frameState();
  const box = f.labels.find((l) => l.kind === 'box');
  const biou = iouBev(box.box, carB.box);
  check(biou >= 0.7, `box drawn in BEV: IoU with the true box ${biou.toFixed(3)} >= 0.7`);
  check(box.matched && box.object === carB.object, `the box labels object ${carB.object}`);
  const file1 = await savedWhen((s) => s.frames[0].boxes.length + s.frames[0].clusters.length === 2);
  const secs = [...file1.frames[0].boxes, ...file1.frames[0].clusters].map((l) => l.seconds);
  check(secs.length === 2 && secs.every((s) => typeof s === 'number' && s > 0),
    `seconds recorded per label in the file (${secs.join(', ')})`);

  // Suggestions: accept one (A), reject the next (R); objects A and B are labelled already.
  const free = f.suggestions.filter((s) => s.state === 'open' && s.kind === 'cluster' &&
    !s.points.some((id) => instance(id) === carA.object || instance(id) === carB.object) &&
    s.points.filter((id) => instance(id) >= 0).length > s.points.length / 2);
  check(free.length >= 2, `two open suggestions of other objects (${free.length})`);
  await page.evaluate((k) => { window.annot.st.current = k; }, free[0].index);
  await page.keyboard.press('a');
  await waitLabels(3);
  f = await frameState();
  check(f.suggestions[free[0].index].state === 'accepted' &&
    f.labels.some((l) => l.suggestion === free[0].index && l.matched), 'A accepts the current suggestion');
  await page.evaluate((k) => { window.annot.st.current = k; }, free[1].index);
  await page.keyboard.press('r');
  await page.waitForFunction((k) => window.annot.st.frame.suggestions[k].state === 'rejected', {}, free[1].index);
  check((await savedWhen((s) => s.frames[0].clusters.length === 2)).frames[0].clusters.length === 2,
    'R rejects without adding a label');
  // Undo: the rejection is taken back, then a stray box is drawn and undone.
  await page.keyboard.press('u');
  await page.waitForFunction((k) => window.annot.st.frame.suggestions[k].state === 'open', {}, free[1].index);
  check(true, 'U undoes the rejection');
  await page.keyboard.press('r');
  await page.waitForFunction((k) => window.annot.st.frame.suggestions[k].state === 'rejected', {}, free[1].index);
  await page.keyboard.press('b');
  for (const p of [[carB.box[0] + 3, carB.box[1] + 5], [carB.box[0] + 6, carB.box[1] + 5], [carB.box[0] + 6, carB.box[1] + 6.5]]) {
    await clickWorld(p);
  }
  await waitLabels(4);
  check((await savedWhen((s) => s.frames[0].boxes.length === 2)).frames[0].boxes.length === 2,
    'a stray box is saved at once');
  // Its top dragged up by 20 pixels in the side view, then reclassed; both undone.
  const strayIn = (s) => s.frames[0].boxes.find((b) => Math.abs(b.box[0] - carB.box[0] - 4.5) < 0.5);
  const stray = () => strayIn(saved());
  const h0 = stray().box[5];
  const sv = await page.evaluate(() => {
    const r = document.getElementById('sideview').getBoundingClientRect();
    const m = window.annot.side();
    return { x: r.left + r.width / 2, y: r.top + m.topY, scale: m.scale };
  });
  await page.mouse.move(sv.x, sv.y);
  await page.mouse.down();
  await page.mouse.move(sv.x, sv.y - 20, { steps: 4 });
  await page.mouse.up();
  await page.waitForFunction((h) => window.annot.st.frame.labels.some((l) => l.kind === 'box' && l.box[5] > h + 0.1), {}, h0);
  const h1 = strayIn(await savedWhen((s) => strayIn(s).box[5] > h0 + 0.1)).box[5];
  check(Math.abs(h1 - h0 - 20 / sv.scale) < 0.05,
    `the side view sets the height (${h0.toFixed(2)} -> ${h1.toFixed(2)} m, want +${(20 / sv.scale).toFixed(2)})`);
  await page.keyboard.press('2');
  await page.waitForFunction(() => window.annot.st.frame.labels.some((l) => l.class === 'Pedestrian'));
  check(strayIn(await savedWhen((s) => strayIn(s).class === 'Pedestrian')).class === 'Pedestrian',
    'a key reclasses the selected label');
  await page.keyboard.press('u');
  await page.waitForFunction(() => !window.annot.st.frame.labels.some((l) => l.class === 'Pedestrian'));
  await page.keyboard.press('u');
  await page.waitForFunction((h) => !window.annot.st.frame.labels.some((l) => l.kind === 'box' && l.box[5] > h + 0.1), {}, h0);
  const undone = strayIn(await savedWhen((s) => strayIn(s).class === 'Car' && Math.abs(strayIn(s).box[5] - h0) < 1e-4));
  check(undone.class === 'Car' && Math.abs(undone.box[5] - h0) < 1e-4, 'U undoes the reclass and the height');
  await page.keyboard.press('u');
  await waitLabels(3);
  check((await savedWhen((s) => s.frames[0].boxes.length === 1)).frames[0].boxes.length === 1,
    'U takes the stray box out of the file');

  // Reload resumes: the next frame stays current, the labels come back.
  await page.keyboard.press('n');
  await page.waitForFunction(() => window.annot.st.frame.id === '000001');
  await page.reload();
  await page.waitForFunction(() => window.annot && window.annot.ready);
  check((await frameState()).id === '000001', 'reload resumes at the frame it left');
  await page.keyboard.press('p');
  await page.waitForFunction(() => window.annot.st.frame.id === '000000');
  f = await frameState();
  check(f.labels.length === 3 && f.suggestions[free[1].index].state === 'rejected',
    `reload resumes the labels (${f.labels.length}) and decisions`);
  check(external.length === 0, `nothing fetched from elsewhere (${external.join(' ')})`);

  if (SCREENSHOT) {
    await look([(carA.box[0] + carB.box[0]) / 2, (carA.box[1] + carB.box[1]) / 2], 14);
    await page.evaluate((uid) => { window.annot.st.selected = uid; window.annot.render(); }, box.uid);
    await page.screenshot({ path: SCREENSHOT });
    console.log(`screenshot ${SCREENSHOT}`);
  }
  exitCode = 0;
} finally {
  await browser.close();
  server.kill('SIGTERM');
  await new Promise((r) => server.on('exit', r));
}

// The saved file as the trainer and the cost report read it.
fs.writeFileSync(path.join(WORK, 'model.json'), JSON.stringify({
  grid: { x_min: 0, x_max: 25.6, y_min: -12.8, y_max: 12.8, pillar: 0.32 },
  capacity: { max_pillars: 6400 },
  backbone: { pfn_channels: 8, channels: [8, 16, 16], convs: [0, 1, 1], up_channels: 8, head_channels: 16, bn_momentum: 0.1 },
}));
const train = mixsup('train', '--data', data, '--labels', out, '--out', path.join(WORK, 'run'), '--config',
  path.join(WORK, 'model.json'), '--epochs', '2', '--batch', '1', '--replicas', '1', '--threads', '1', '--log-every', '1');
check(/trained [1-9][0-9]* steps/.test(train), 'the saved file trains with mixsup train');
const stats = mixsup('stats', '--labels', out);
console.log(stats);
check(/seconds per cluster \/ seconds per box: [0-9.]+ measured/.test(stats), 'mixsup stats --labels reports the measured ratio');

if (failures > 0 || exitCode !== 0) {
  console.log(`${failures} check(s) failed`);
  process.exit(1);
}
console.log('all browser checks passed');
