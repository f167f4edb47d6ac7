// Drives the study page in headless Chromium and checks screenshot pixels against values computed
// from the run EXRs (given by test_report as half-rounded linear RGB in expect.json): switching
// images by key and by click, exposure, zoom (nearest neighbour), the pixel readout, both error
// maps with their colour bar, the split comparison, table sorting, help, and a page with gaps.
// Usage: node e2e.mjs expect.json   (exit 0 = all checks passed)
import fs from 'node:fs';
import { PNG } from 'pngjs';
import { launch } from './browser.mjs';

const X = JSON.parse(fs.readFileSync(process.argv[2], 'utf8'));
const W = X.width, H = X.height;
let failures = 0;
const check = (ok, what) => { console.log((ok ? 'ok   ' : 'FAIL ') + what); if (!ok) failures++; };

// The page's display transforms, written independently of it: sRGB of value * 2^EV, clamped;
// error maps: log10 of the error between lo and hi onto matplotlib's viridis (10 stops, linear).
const srgb = (v) => (v <= 0.0031308 ? 12.92 * v : 1.055 * v ** (1 / 2.4) - 0.055);
const to8 = (v) => Math.round(255 * Math.min(1, Math.max(0, v)));
const STOPS = ['440154', '482878', '3e4989', '31688e', '26828e', '1f9e89', '35b779', '6ece58', 'b5de2b', 'fde725']
  .map((h) => [0, 2, 4].map((i) => parseInt(h.slice(i, i + 2), 16)));
function viridis(t) {
  const x = Math.min(1, Math.max(0, t)) * 9, i = Math.min(8, Math.floor(x)), u = x - i;
  return STOPS[i].map((c, j) => Math.round(c + (STOPS[i + 1][j] - c) * u));
}
function tone(img, ev) {
  return (i) => [0, 1, 2].map((c) => to8(srgb(img[i * 3 + c] * 2 ** ev)));
}
function errmap(img, ref, kind, lo, hi, eps) {
  return (i) => {
    let s = 0;
    for (let c = 0; c < 3; ++c) {
      const d = img[i * 3 + c] - ref[i * 3 + c];
      s += kind === 'rel' ? (d * d) / (ref[i * 3 + c] ** 2 + eps) : Math.abs(d);
    }
    s /= 3;
    return viridis(s > 0 ? (Math.log10(s) - Math.log10(lo)) / (Math.log10(hi) - Math.log10(lo)) : 0);
  };
}
const img = (k) => { if (!X.images[k]) throw new Error('no expected image ' + k); return X.images[k]; };

const { context, close } = await launch({ width: 1280, height: 800 });
const page = await context.newPage();
const errors = [];
page.on('pageerror', (e) => errors.push(e.message));
page.on('request', (r) => { if (!r.url().startsWith('file://') && !r.url().startsWith('data:')) errors.push('network request ' + r.url()); });

async function view() {
  return page.evaluate(() => {
    const c = document.getElementById('view'), b = c.getBoundingClientRect();
    // Labels drawn over the image: their boxes are left out of the comparison.
    const covers = ['tag-left', 'tag-right', 'message'].map((id) => document.getElementById(id)).filter((e) => !e.hidden && e.textContent)
      .map((e) => e.getBoundingClientRect()).map((r) => ({ l: r.left - 1, t: r.top - 1, r: r.right + 1, b: r.bottom + 1 }));
    return { left: b.left, top: b.top, w: b.width, h: b.height, z: +c.dataset.z, x: +c.dataset.x, y: +c.dataset.y, split: c.dataset.split === '' ? null : +c.dataset.split, covers };
  });
}
async function shot() {
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const p = PNG.sync.read(await page.screenshot());
  return (sx, sy) => { const o = (Math.floor(sy) * p.width + Math.floor(sx)) * 4; return [p.data[o], p.data[o + 1], p.data[o + 2]]; };
}
// Every image pixel whose centre is on screen (left or right of the split) must show expect(i).
async function pixelsMatch(expect, what, { side = 'all', tol = 2, offsets = [[0.5, 0.5]] } = {}) {
  const v = await view(), at = await shot();
  let n = 0, bad = 0, worst = '';
  for (let py = 0; py < H; ++py)
    for (let px = 0; px < W; ++px)
      for (const [ox, oy] of offsets) {
        const cx = v.x + (px + ox) * v.z, cy = v.y + (py + oy) * v.z;
        if (cx < 1 || cy < 1 || cx > v.w - 1 || cy > v.h - 1) continue;
        if (v.covers.some((r) => v.left + cx >= r.l && v.left + cx <= r.r && v.top + cy >= r.t && v.top + cy <= r.b)) continue;
        if (v.split != null && side === 'left' && cx > v.split - 3) continue;
        if (v.split != null && side === 'right' && cx < v.split + 3) continue;
        const got = at(v.left + cx, v.top + cy), want = expect(py * W + px);
        n++;
        if (got.some((g, c) => Math.abs(g - want[c]) > tol)) { if (!bad) worst = `(${px},${py}) got ${got} want ${want}`; bad++; }
      }
  check(n > 50 && bad === 0, `${what}: ${n - bad}/${n} screen samples match${bad ? '; first mismatch ' + worst : ''}`);
}
const state = () => page.evaluate(() => window.sphReport.state());
const clickItem = (row, text) => page.locator('#rows .row').nth(row).locator('button', { hasText: new RegExp(`^(\\d )?${text.replace(/[.*+?^${}()|[\]\\]/g, '\\$&')}$`) }).first().click();
const meta = await (async () => {
  await page.goto('file://' + X.page);
  await page.waitForSelector('body[data-ready="1"]', { timeout: 10000 });
  return page.evaluate(() => window.sphReport.manifest);
})();
const sc = meta.scenes[0];
const [m0, m1] = sc.methods, [g0] = sc.rngs, sppHi = sc.spps.at(-1), sppLo = sc.spps[0], [k0, k1] = sc.seeds;
const key = (m, g, s, k, scene = sc.label) => `${scene}|${m}|${g}|${s}|${k}`;

// Meaningful only if the images the steps switch between differ.
const differs = (a, b) => a.some((v, i) => Math.abs(v - b[i]) > 0.02);
check(differs(img(key(m0, g0, sppHi, k0)), img(key(m1, g0, sppHi, k0))) && differs(img(key(m1, g0, sppHi, k0)), img(key(m1, g0, sppLo, k0))) &&
  differs(img(key(m1, g0, sppLo, k0)), img(key(m1, g0, sppLo, k1))), 'the images the test switches between differ');

await pixelsMatch(tone(img(key(m0, g0, sppHi, k0)), 0), `initial image ${key(m0, g0, sppHi, k0)}`);
await page.keyboard.press('3');  // sampler row is active: 1 reference, 2 first sampler, 3 second
await pixelsMatch(tone(img(key(m1, g0, sppHi, k0)), 0), `key 3 -> ${key(m1, g0, sppHi, k0)}`);
await clickItem(3, String(sppLo));
await pixelsMatch(tone(img(key(m1, g0, sppLo, k0)), 0), `click spp ${sppLo} -> ${key(m1, g0, sppLo, k0)}`);
await page.keyboard.press('ArrowDown');  // the click made the spp row active; now the seed row
await page.keyboard.press('ArrowRight');
await pixelsMatch(tone(img(key(m1, g0, sppLo, k1)), 0), `ArrowDown, ArrowRight -> seed ${k1}`);
const cur = img(key(m1, g0, sppLo, k1));

await page.keyboard.press('E');
await page.keyboard.press('E');
await pixelsMatch(tone(cur, 1), 'E E -> exposure +1 EV');
await page.keyboard.press('e');
await pixelsMatch(tone(cur, 0.5), 'e -> exposure +0.5 EV');

// Zoom at a point: a non-integer scale, every image pixel a block of one colour.
const v0 = await view();
await page.mouse.move(v0.left + v0.x + 7.5 * v0.z, v0.top + v0.y + 6.5 * v0.z);
for (let i = 0; i < 4; ++i) await page.mouse.wheel(0, -100);
const v1 = await view();
check(Math.abs(v1.z / v0.z - 1.25 ** 4) < 1e-6, `wheel x4 zooms by 1.25^4 (z ${v0.z} -> ${v1.z})`);
await pixelsMatch(tone(cur, 0.5), 'zoomed, nearest-neighbour blocks', { offsets: [[0.5, 0.5], [0.12, 0.12], [0.88, 0.88], [0.12, 0.88]] });
await page.keyboard.press('ArrowLeft');  // another image keeps the zoom, pan and exposure
check((await view()).z === v1.z, 'zoom is kept when the image changes');
await pixelsMatch(tone(img(key(m1, g0, sppLo, k0)), 0.5), 'zoomed view of seed ' + k0, { offsets: [[0.5, 0.5], [0.12, 0.88]] });
await page.keyboard.press('ArrowRight');

// The readout names the linear values of the pixel under the cursor.
const [qx, qy] = [9, 8];
await page.mouse.move(v1.left + v1.x + (qx + 0.5) * v1.z, v1.top + v1.y + (qy + 0.5) * v1.z);
const readout = await page.textContent('#pixel');
const nums = (readout.split('RGB')[1] || '').trim().split(/\s+/).slice(0, 3).map(Number);
const want = [0, 1, 2].map((c) => cur[(qy * W + qx) * 3 + c]);
check(readout.startsWith(`(${qx}, ${qy})`) && nums.length === 3 && nums.every((u, c) => Math.abs(u - want[c]) <= 1e-3 * Math.abs(want[c]) + 1e-6),
  `pixel readout "${readout.slice(0, 70)}" = ${want.map((u) => u.toPrecision(4)).join(' ')}`);

await page.keyboard.press('r');
const v2 = await view();
check(v2.z === v0.z && v2.x === v0.x, 'r resets the zoom');
await pixelsMatch(tone(cur, 0), 'r resets the exposure');

// Error maps against the reference, with the page's colour range (from the manifest).
const ref = img(sc.label + '|reference');
await clickItem(5, 'absolute error');
await pixelsMatch(errmap(cur, ref, 'abs', sc.absHi / 1e3, sc.absHi, meta.relEps), 'absolute error map', { tol: 3 });
check(await page.$eval('#scale', (e) => getComputedStyle(e).visibility === 'visible') && (await page.textContent('#ticks')).includes('|I−R|'), 'colour bar with its scale is shown');
await page.keyboard.press('ArrowLeft');
await pixelsMatch(errmap(cur, ref, 'rel', sc.relHi / 1e4, sc.relHi, meta.relEps), 'relative squared error map', { tol: 3 });
await page.keyboard.press('E');  // on an error map E moves the colour scale
await pixelsMatch(errmap(cur, ref, 'rel', sc.relHi / 1e4 / 2 ** 0.5, sc.relHi / 2 ** 0.5, meta.relEps), 'E on the error map', { tol: 3 });
await page.keyboard.press('ArrowLeft');
check(await page.$eval('#scale', (e) => getComputedStyle(e).visibility === 'hidden'), 'image view hides the colour bar');

// Shift+1 in the sampler row: the reference on the right of a split view.
for (let i = 0; i < 4; ++i) await page.keyboard.press('ArrowUp');
await page.keyboard.press('Shift+Digit1');
const vs = await view();
check(vs.split != null, 'Shift+1 opens a split comparison');
await pixelsMatch(tone(cur, 0), 'split: current image on the left', { side: 'left' });
await pixelsMatch(tone(ref, 0), 'split: reference on the right', { side: 'right' });
await page.keyboard.press('Shift+Digit1');
check((await view()).split == null, 'Shift+1 again ends the comparison');

// Help, and the table sorted by a header click.
await page.keyboard.press('?');
check(await page.isVisible('#help'), '? shows the help');
await page.keyboard.press('?');
check(!(await page.isVisible('#help')), '? hides the help');
await page.selectOption('#table select', 'all');
const col = async (i) => page.$$eval(`#table tbody tr td:nth-child(${i})`, (tds) => tds.map((t) => Number(t.textContent)));
const sorted = (a, dir) => a.every((v, i) => i === 0 || dir * (v - a[i - 1]) >= 0);
const rmseCol = 7;
const first = await col(rmseCol);
check(sorted(first, 1) && first.length === sc.table.length, `table starts sorted by RMSE, ascending, all ${sc.table.length} rows (${first.join(' ')})`);
await page.click(`#table th:nth-child(${rmseCol})`);
check(sorted(await col(rmseCol), -1), 'click on RMSE sorts descending');
await page.click('#table th:nth-child(3)');
check(sorted(await col(3), 1), 'click on spp sorts ascending');

// A table row selects its image.
const firstRow = await page.$$eval('#table tbody tr:first-child td', (tds) => tds.map((t) => t.textContent));
await page.click('#table tbody tr:first-child');
await pixelsMatch(tone(img(key(firstRow[0], firstRow[1], Number(firstRow[2]), k1)), 0), `table row click -> ${firstRow.slice(0, 3).join(' ')}`);

// The scene row: key 2 shows the second scene with the same sampler, generator, spp and seed.
for (let i = 0; i < 6; ++i) await page.keyboard.press('ArrowUp');
await page.keyboard.press('2');
const sc2 = meta.scenes[1];
await pixelsMatch(tone(img(key(firstRow[0], firstRow[1], Number(firstRow[2]), k1, sc2.label)), 0), `key 2 in the scene row -> ${sc2.label}`);
check((await page.textContent('#table h2')).includes(sc2.label), 'the table follows the scene');

// f: fullscreen of the viewer, f again leaves it.
await page.keyboard.press('f');
await page.waitForTimeout(200);
const fsOn = await page.evaluate(() => document.fullscreenElement && document.fullscreenElement.id);
await page.keyboard.press('f');
await page.waitForTimeout(200);
check(fsOn === 'viewer' && !(await page.evaluate(() => document.fullscreenElement)), 'f enters and leaves fullscreen');

// Large images: a 3x3 box-averaged preview, full resolution loaded when the view magnifies it.
await page.goto('file://' + X.previewPage);
await page.waitForSelector('body[data-ready="1"]', { timeout: 10000 });
const pm = (await page.evaluate(() => window.sphReport.manifest)).scenes[0];
check(pm.factor === 3 && pm.pw === 8 && pm.ph === 6, `preview factor ${pm.factor}, ${pm.pw}x${pm.ph}`);
await page.waitForFunction(() => !document.getElementById('info').textContent.includes('preview'));
const hi = img(key(m0, g0, sppHi, k0));
await pixelsMatch(tone(hi, 0), 'fitted view shows the full-resolution image');
const vp = await view();
await page.mouse.move(vp.left + vp.x + 10 * vp.z, vp.top + vp.y + 7 * vp.z);
for (let i = 0; i < 18; ++i) await page.mouse.wheel(0, 100);
await page.waitForFunction(() => document.getElementById('info').textContent.includes('preview (3×3 box average'));
const vq = await view();
await page.mouse.move(vq.left + vq.x + 4.5 * vq.z, vq.top + vq.y + 4.5 * vq.z);  // image pixel (4, 4): preview pixel (1, 1)
const pr = await page.textContent('#pixel');
const avg = [0, 1, 2].map((c) => { let s = 0; for (let y = 3; y < 6; ++y) for (let x = 3; x < 6; ++x) s += hi[(y * W + x) * 3 + c]; return s / 9; });
const pn = (pr.split('RGB')[1] || '').trim().split(/\s+/).slice(0, 3).map(Number);
check(pr.includes('preview pixel (1, 1)') && pn.length === 3 && pn.every((u, c) => Math.abs(u - avg[c]) <= 2e-3 * Math.abs(avg[c]) + 1e-5),
  `zoomed out: preview readout "${pr.slice(0, 80)}" = box average ${avg.map((u) => u.toPrecision(4)).join(' ')}`);

// A value beyond half's range (1e6 in the green channel of pixel (5, 5)) is shown as it is.
await page.goto('file://' + X.brightPage);
await page.waitForSelector('body[data-ready="1"]', { timeout: 10000 });
const vb = await view();
await page.mouse.move(vb.left + vb.x + 5.5 * vb.z, vb.top + vb.y + 5.5 * vb.z);
const br = await page.textContent('#pixel');
check(Number((br.split('RGB')[1] || '').trim().split(/\s+/)[1]) === 1e6, `32-bit floats for a chunk beyond half's range: "${br.slice(0, 60)}"`);

// A study with a deleted image and a truncated runs.csv: the page names both.
await page.goto('file://' + X.gapsPage);
await page.waitForSelector('body[data-ready="1"]', { timeout: 10000 });
const gaps = (await page.textContent('#gaps')) || '';
check(await page.isVisible('#gaps') && X.gapsMustMention.every((s) => gaps.includes(s)), `gap list names ${X.gapsMustMention.join(', ')}`);
check(errors.length === 0, 'no page errors and no network requests' + (errors.length ? ': ' + errors.join('; ') : ''));
await close();
console.log(failures ? `${failures} check(s) failed` : 'all checks passed');
process.exit(failures ? 1 : 0);
