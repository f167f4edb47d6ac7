// Screenshot of a study page in headless Chromium, after pressing the given keys.
// Usage: node screenshot.mjs STUDY_DIR/index.html OUT.png WIDTH HEIGHT [key,key,...] [full]
import path from 'node:path';
import { launch } from './browser.mjs';

const [, , index, out, w, h, keys = '', full = ''] = process.argv;
const { context, close } = await launch({ width: Number(w), height: Number(h) });
const page = await context.newPage();
await page.goto('file://' + path.resolve(index));
await page.waitForSelector('body[data-ready="1"]', { timeout: 30000 });
for (const k of keys.split(',').filter(Boolean)) await page.keyboard.press(k);
await page.waitForTimeout(300);
const box = await page.locator('#view').boundingBox();
await page.mouse.move(box.x + box.width / 2 - 20, box.y + box.height / 2 + 10);
await page.screenshot({ path: out, fullPage: full === 'full' });
await close();
