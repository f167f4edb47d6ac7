// Opens a study page N times in headless Chromium (a fresh profile each time, so nothing is cached)
// and prints the times from navigation to the first drawn image (body[data-ready]) and to the load
// event, plus the bytes the page loaded to get there.
// Usage: node open.mjs STUDY_DIR/index.html [N]
import path from 'node:path';
import { launch } from '../../tests/report/browser.mjs';

const [, , index, runsArg] = process.argv;
const runs = Number(runsArg || 5);
const median = (a) => [...a].sort((x, y) => x - y)[Math.floor(a.length / 2)];
const ready = [], loaded = [];
let bytes = 0, files = 0;
for (let i = 0; i < runs; ++i) {
  const { context, close } = await launch({ width: 1280, height: 800 });
  const page = await context.newPage();
  const fetched = [];
  page.on('requestfinished', async (r) => { const s = await r.sizes().catch(() => null); fetched.push(s ? s.responseBodySize : 0); });
  const t0 = performance.now();
  await page.goto('file://' + path.resolve(index), { waitUntil: 'load' });
  loaded.push(performance.now() - t0);
  await page.waitForSelector('body[data-ready="1"]', { timeout: 30000 });
  ready.push(performance.now() - t0);
  bytes = fetched.reduce((a, b) => a + b, 0);
  files = fetched.length;
  await close();
}
console.log(`page open: first image drawn after median ${median(ready).toFixed(0)} ms (runs: ${ready.map((t) => t.toFixed(0)).join(', ')} ms); load event median ${median(loaded).toFixed(0)} ms`);
console.log(`files loaded to show the first image: ${files}, ${(bytes / 1e6).toFixed(2)} MB`);
console.log(`ratio to the 2 s target: ${(median(ready) / 2000).toFixed(3)}`);
