// The replay page in a real browser (Debian's Chromium, driven by playwright-core): it loads from
// the file system without a console error; a screenshot at a chosen time shows the arm -- pixels
// of the arm's colour where the run's data puts its links, and none there once the capsules are
// hidden; clicking the time slider moves the arm; the run toggle switches runs; play advances.
//
// Usage: node replay_page_test.mjs NODE_DIR CHROMIUM PAGE.html RUN0.replay.json RUN1.replay.json OUT_DIR
//   NODE_DIR  the folder whose node_modules hold playwright-core (scripts/replay's install)
// Exit status: 0 every check held, 1 one did not (each failure printed).
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';
import { pathToFileURL } from 'node:url';

const [nodeDir, chromiumPath, pagePath, run0Path, run1Path, outDir] = process.argv.slice(2);
if (!outDir) {
  console.error('usage: node replay_page_test.mjs NODE_DIR CHROMIUM PAGE.html RUN0.json RUN1.json OUT_DIR');
  process.exit(2);
}
const require = createRequire(path.join(path.resolve(nodeDir), 'package.json'));
const { chromium } = require('playwright-core');
const runs = [run0Path, run1Path].map((p) => JSON.parse(fs.readFileSync(p, 'utf8')));

let failures = 0;
function check(ok, what, detail = '') {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}${detail ? ': ' + detail : ''}`);
  if (!ok) failures += 1;
}

// ---- PNG (8-bit RGB or RGBA, not interlaced: what Chromium's screenshots are) ----
function decodePng(buffer) {
  let offset = 8;
  let width = 0, height = 0, colourType = 0;
  const idat = [];
  while (offset < buffer.length) {
    const length = buffer.readUInt32BE(offset);
    const type = buffer.toString('ascii', offset + 4, offset + 8);
    const body = buffer.subarray(offset + 8, offset + 8 + length);
    if (type === 'IHDR') {
      width = body.readUInt32BE(0);
      height = body.readUInt32BE(4);
      if (body[8] !== 8 || body[12] !== 0) throw new Error('PNG: only 8-bit, non-interlaced images');
      colourType = body[9];
    } else if (type === 'IDAT') {
      idat.push(body);
    }
    offset += 12 + length;
  }
  const channels = colourType === 6 ? 4 : colourType === 2 ? 3 : 0;
  if (!channels) throw new Error(`PNG: colour type ${colourType} not handled`);
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  const pixels = Buffer.alloc(width * height * 3);
  const line = Buffer.alloc(stride), previous = Buffer.alloc(stride);
  for (let y = 0; y < height; ++y) {
    const filter = raw[y * (stride + 1)];
    const src = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let i = 0; i < stride; ++i) {
      const a = i >= channels ? line[i - channels] : 0, b = previous[i], c = i >= channels ? previous[i - channels] : 0;
      let v = src[i];
      if (filter === 1) v += a;
      else if (filter === 2) v += b;
      else if (filter === 3) v += (a + b) >> 1;
      else if (filter === 4) {
        const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
        v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      line[i] = v & 0xff;
    }
    for (let x = 0; x < width; ++x)
      for (let k = 0; k < 3; ++k) pixels[3 * (y * width + x) + k] = line[x * channels + k];
    line.copy(previous);
  }
  return { width, height, pixels };
}

// The arm's colour (viewer.js colours.arm, #2f6fdc) under any lighting: its hue, saturated.
function isArm(r, g, b) {
  const max = Math.max(r, g, b), min = Math.min(r, g, b);
  if (max < 60 || (max - min) / max < 0.45) return false;
  let hue;
  if (max === b) hue = 60 * ((r - g) / (max - min)) + 240;
  else if (max === g) hue = 60 * ((b - r) / (max - min)) + 120;
  else return false;
  return hue >= 200 && hue <= 235;
}
// A covering sphere's colour by its clearance (m), as viewer.js colours it: red at or below 0,
// yellow at 2.5 cm, green from 5 cm.
function clearanceColour(c) {
  const red = [0xe0, 0x31, 0x31], yellow = [0xf2, 0xc1, 0x2e], green = [0x2f, 0xb3, 0x44];
  const mix = (a, b, f) => a.map((v, i) => v + f * (b[i] - v));
  if (!(c > 0)) return red;
  if (c < 0.025) return mix(red, yellow, c / 0.025);
  if (c < 0.05) return mix(yellow, green, (c - 0.025) / 0.025);
  return green;
}
const armColour = [0x2f, 0x6f, 0xdc];
function pixel(png, x, y) {
  const i = 3 * (Math.round(y) * png.width + Math.round(x));
  return [png.pixels[i], png.pixels[i + 1], png.pixels[i + 2]];
}
// The clearance of the covering sphere nearest a frame's origin, at the sample nearest `t`.
function clearanceNear(run, frame, t) {
  const s = run.samples;
  let best = 0;
  s.t.forEach((tt, i) => { if (Math.abs(tt - t) < Math.abs(s.t[best] - t)) best = i; });
  const f = run.frames.indexOf(frame);
  let k = -1;
  run.spheres.forEach((sp, i) => {
    if (sp.frame === f && (k < 0 || Math.hypot(...sp.center) < Math.hypot(...run.spheres[k].center))) k = i;
  });
  return s.clearance[best][k];
}

function armMask(png, rect) {
  const mask = new Uint8Array(png.width * png.height);
  let count = 0, sx = 0, sy = 0;
  for (let y = Math.max(0, Math.floor(rect.y)); y < Math.min(png.height, rect.y + rect.height); ++y)
    for (let x = Math.max(0, Math.floor(rect.x)); x < Math.min(png.width, rect.x + rect.width); ++x) {
      const i = 3 * (y * png.width + x);
      if (isArm(png.pixels[i], png.pixels[i + 1], png.pixels[i + 2])) {
        mask[y * png.width + x] = 1;
        count += 1; sx += x; sy += y;
      }
    }
  return { mask, count, cx: count ? sx / count : NaN, cy: count ? sy / count : NaN, width: png.width };
}
// Share of arm pixels within `radius` px of (x, y).
function armShareNear(m, x, y, radius) {
  let n = 0, arm = 0;
  for (let dy = -radius; dy <= radius; ++dy)
    for (let dx = -radius; dx <= radius; ++dx) {
      if (dx * dx + dy * dy > radius * radius) continue;
      const px = Math.round(x + dx), py = Math.round(y + dy);
      if (px < 0 || py < 0 || px >= m.width) continue;
      n += 1;
      arm += m.mask[py * m.width + px] || 0;
    }
  return n ? arm / n : 0;
}

// A frame's origin at the sample nearest `t` (the run's own data, not the page's).
function frameAt(run, frame, t) {
  const s = run.samples;
  let best = 0;
  s.t.forEach((tt, i) => { if (Math.abs(tt - t) < Math.abs(s.t[best] - t)) best = i; });
  const f = run.frames.indexOf(frame);
  return s.pose[best].slice(7 * f, 7 * f + 3);
}
// Frames whose origin lies inside one of their capsules (sim/scene panda_capsules), so the arm's
// colour must be there unless something is in front.
const probeFrames = ['link4', 'link6', 'link7'];

const browser = await chromium.launch({
  executablePath: chromiumPath,
  headless: true,
  // As root Chromium needs --no-sandbox; the others keep it off a network that is closed here.
  args: ['--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--disable-quic'],
});
const errors = [];
try {
  const context = await browser.newContext({ viewport: { width: 1200, height: 800 }, deviceScaleFactor: 1 });
  const page = await context.newPage();
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => errors.push(`page error: ${e.message}`));
  const url = pathToFileURL(path.resolve(pagePath)).href;
  const open = async (query) => {
    await page.goto(url + query, { waitUntil: 'load' });
    await page.waitForFunction(() => window.loomReplay && window.loomReplay.ready, null, { timeout: 60000 });
  };
  const shot = async (name) => {
    const buffer = await page.screenshot({ path: path.join(outDir, name) });
    return decodePng(buffer);
  };

  // 1. It loads, with both runs and three.js.
  await open('');
  const info = await page.evaluate(() => ({
    runs: window.loomReplay.runCount, three: window.loomReplay.three, duration: window.loomReplay.duration(),
    webgl: !!document.querySelector('#canvas-box canvas').getContext('webgl2'),
    errorShown: !document.getElementById('error').hidden,
  }));
  check(info.runs === 2, 'the page holds both runs', `${info.runs}`);
  check(info.three === '187', 'three.js r187 is inlined', info.three);
  const duration0 = runs[0].samples.t[runs[0].samples.count - 1];
  check(Math.abs(info.duration - duration0) < 1e-6, 'the slider spans the first run', `${info.duration} s`);
  check(!info.errorShown, 'no error box on the page');

  // 2. A screenshot at a chosen time shows the arm where the run's data puts it.
  const chosen = Math.round(0.4 * duration0 * 1000) / 1000;
  await open(`?t=${chosen}&spheres=0&walls=0`);
  const rect = await page.evaluate(() => window.loomReplay.canvasRect());
  const project = (p) => page.evaluate((q) => window.loomReplay.project(q), p);
  let png = await shot('at-chosen-time.png');
  let m = armMask(png, rect);
  check(m.count > 2000, `arm-coloured pixels in the 3D view at t = ${chosen} s`, `${m.count}`);
  const shares = [];
  for (const frame of probeFrames) {
    const p = await project(frameAt(runs[0], frame, chosen));
    shares.push(armShareNear(m, p.x, p.y, 5));
  }
  check(shares.every((s) => s > 0.5), `the arm's colour covers ${probeFrames.join(', ')} where the data puts them`,
    shares.map((s) => s.toFixed(2)).join(' '));
  await page.click('#show-capsules');
  png = await shot('capsules-hidden.png');
  const hidden = armMask(png, rect);
  check(hidden.count < 0.02 * m.count, 'hiding the capsules removes those pixels (they are the arm)',
    `${hidden.count} left of ${m.count}`);
  await page.click('#show-capsules');
  const bare = await shot('capsules-shown-again.png');
  await page.click('#show-spheres');
  png = await shot('with-spheres.png');
  // Over the arm, a sphere turns the arm's colour toward its clearance colour.
  const toward = [];
  for (const frame of probeFrames) {
    const p = await project(frameAt(runs[0], frame, chosen));
    const before = pixel(bare, p.x, p.y), after = pixel(png, p.x, p.y);
    const expected = clearanceColour(clearanceNear(runs[0], frame, chosen));
    const shift = after.map((v, i) => v - before[i]), wanted = expected.map((v, i) => v - armColour[i]);
    const dot = shift.reduce((a, v, i) => a + v * wanted[i], 0);
    toward.push(dot / (Math.hypot(...shift) * Math.hypot(...wanted) || 1));
  }
  check(toward.every((c) => c > 0.8), "the covering spheres tint the arm toward their clearance's colour",
    `cosines ${toward.map((c) => c.toFixed(2)).join(' ')}`);
  await page.click('#show-spheres');

  // 3. The slider moves the arm: two clicks on it, two times, two arm positions.
  const slider = await page.locator('#time').boundingBox();
  const at = async (fraction, name) => {
    await page.mouse.click(slider.x + fraction * slider.width, slider.y + slider.height / 2);
    const t = await page.evaluate(() => window.loomReplay.time());
    const mask = armMask(await shot(name), rect);
    const p = await project(frameAt(runs[0], 'link7', t));
    return { t, mask, share: armShareNear(mask, p.x, p.y, 5), wrist: p };
  };
  const early = await at(0.15, 'slider-early.png');
  const late = await at(0.6, 'slider-late.png');
  check(late.t > early.t + 0.3 * duration0, 'clicking the slider sets the time',
    `${early.t.toFixed(3)} s, then ${late.t.toFixed(3)} s`);
  check(early.share > 0.5 && late.share > 0.5, 'the wrist is drawn where the data has it at both times',
    `${early.share.toFixed(2)} ${late.share.toFixed(2)}`);
  const moved = Math.hypot(late.wrist.x - early.wrist.x, late.wrist.y - early.wrist.y);
  let changed = 0;
  for (let i = 0; i < early.mask.mask.length; ++i) changed += early.mask.mask[i] !== late.mask.mask[i] ? 1 : 0;
  check(moved > 20 && changed > 0.2 * Math.min(early.mask.count, late.mask.count),
    'the arm moved on the screen', `wrist ${moved.toFixed(0)} px, ${changed} pixels changed`);

  // 4. The toggle switches to the other run.
  await page.click('#runs label:nth-child(2)');
  const second = await page.evaluate(() => ({ run: window.loomReplay.run(), duration: window.loomReplay.duration() }));
  const duration1 = runs[1].samples.t[runs[1].samples.count - 1];
  check(second.run === 1 && Math.abs(second.duration - duration1) < 1e-6, 'the toggle shows the second run',
    `run ${second.run}, ${second.duration} s`);

  // 5. Play advances the time; pause holds it.
  await page.evaluate(() => window.loomReplay.setTime(0));
  await page.click('#play');
  let advanced = false;
  for (let k = 0; k < 50 && !advanced; ++k) {
    await page.waitForTimeout(100);
    advanced = (await page.evaluate(() => window.loomReplay.time())) > 0;
  }
  check(advanced, 'play advances the time');
  await page.click('#play');
  const held = await page.evaluate(() => window.loomReplay.time());
  await page.waitForTimeout(300);
  check((await page.evaluate(() => window.loomReplay.time())) === held, 'pause holds it');
} finally {
  await browser.close();
}
check(errors.length === 0, 'no console error', errors.join(' | '));
console.log(failures === 0 ? 'all checks held' : `${failures} check(s) failed`);
process.exit(failures === 0 ? 0 : 1);
