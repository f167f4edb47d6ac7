// Study page: image viewer with error maps, plots and a sortable table. Plain JS, no network:
// image data comes from index_data/*.js files that call SPH.chunk(file, count, kind, base64), since a
// file:// page may load scripts but not fetch() files.
'use strict';
(() => {
  const M = JSON.parse(document.getElementById('study').textContent);
  const $ = (id) => document.getElementById(id);
  const el = (tag, props = {}, ...kids) => {
    const e = Object.assign(document.createElement(tag), props);
    for (const k of kids) e.append(k);
    return e;
  };
  const fmt = (v, p = 4) => (v == null || !isFinite(v) ? '—' : Math.abs(v) >= 1e4 || (v !== 0 && Math.abs(v) < 1e-3) ? v.toExponential(p - 1) : (+v.toPrecision(p)).toString());

  // ---------------------------------------------------------------- data
  // Half floats ('h') or 32-bit floats ('f') as byte planes, low bytes first, zlib-deflated, base64.
  const HALF = new Float32Array(65536);
  for (let h = 0; h < 65536; ++h) {
    const e = (h >> 10) & 31, m = h & 1023, s = h & 0x8000 ? -1 : 1;
    HALF[h] = s * (e === 0 ? m * 2 ** -24 : e === 31 ? (m ? NaN : Infinity) : (1 + m / 1024) * 2 ** (e - 15));
  }
  async function decode(kind, b64, count) {
    const bin = atob(b64), z = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) z[i] = bin.charCodeAt(i);
    const inflated = new Blob([z]).stream().pipeThrough(new DecompressionStream('deflate'));
    const raw = new Uint8Array(await new Response(inflated).arrayBuffer());
    const width = kind === 'f' ? 4 : 2, n = raw.length / width, all = new Float32Array(n);
    if (width === 2) for (let i = 0; i < n; ++i) all[i] = HALF[raw[i] | (raw[n + i] << 8)];
    else {
      const bytes = new Uint8Array(all.buffer);  // little-endian, as every browser platform is
      for (let i = 0; i < n; ++i) for (let k = 0; k < 4; ++k) bytes[i * 4 + k] = raw[k * n + i];
    }
    const per = n / count;
    return Array.from({ length: count }, (_, i) => all.subarray(i * per, (i + 1) * per));
  }
  const chunks = new Map(), waiting = new Map();
  window.SPH = {
    chunk(file, count, kind, b64) {
      const w = waiting.get(file);
      if (w) { waiting.delete(file); decode(kind, b64, count).then(w.resolve, w.reject); }
    },
  };
  function load(file) {
    if (!chunks.has(file)) {
      chunks.set(file, new Promise((resolve, reject) => {
        waiting.set(file, { resolve, reject });
        const s = el('script', { src: file });
        s.onerror = () => { waiting.delete(file); reject(new Error(file + ' could not be loaded')); };
        document.head.append(s);
      }));
    }
    return chunks.get(file);
  }

  // ---------------------------------------------------------------- state
  const VIEWS = ['image', 'relative squared error', 'absolute error'];
  const S = { scene: 0, row: 1, sel: null, cmp: null, ev: 0, errEv: 0, tf: null, moved: false, split: 0.5, mouse: null };
  const scene = () => M.scenes[S.scene];
  const runIndex = M.scenes.map((sc) => new Map(sc.runs.map((r) => [`${r.m}|${r.g}|${r.s}|${r.k}`, r])));
  function rows() {
    const sc = scene();
    if (!sc) return [];
    return [
      { key: 'scene', title: 'scene', items: M.scenes.map((s) => s.label) },
      { key: 'm', title: 'sampler', items: ['reference', ...sc.methods] },
      { key: 'g', title: 'generator', items: sc.rngs },
      { key: 's', title: 'spp', items: sc.spps.map(String) },
      { key: 'k', title: 'seed', items: sc.seeds.map(String) },
      { key: 'v', title: 'view', items: VIEWS },
    ];
  }
  function defaultSel() {
    const sc = scene();
    return { scene: S.scene, m: 1, g: 0, s: sc.spps.length - 1, k: 0, v: 0 };
  }
  function clampSel(sel) {
    const sc = M.scenes[sel.scene];
    return { ...sel, m: Math.min(sel.m, sc.methods.length), g: Math.min(sel.g, sc.rngs.length - 1), s: Math.min(sel.s, sc.spps.length - 1), k: Math.min(sel.k, sc.seeds.length - 1) };
  }
  // What a selection shows: the reference or a run (null: not in runs.csv).
  function imageOf(sel) {
    const sc = M.scenes[sel.scene];
    if (sel.m === 0) return sc.reference ? { ref: true, label: 'reference', ...sc.reference } : { missing: 'no reference image (see the gaps above)', label: 'reference' };
    const r = runIndex[sel.scene].get(`${sel.m - 1}|${sel.g}|${sel.s}|${sel.k}`);
    const label = `${sc.methods[sel.m - 1]} × ${sc.rngs[sel.g]} · ${sc.spps[sel.s]} spp · seed ${sc.seeds[sel.k]}`;
    if (!r) return { missing: 'this run is not in runs.csv', label };
    return { ...r, label };
  }
  // Linear RGB of an image: preview resolution, or full resolution once loaded.
  const full = new Map();
  async function pixels(img, wantFull) {
    const sc = scene();
    if (img.missing) return null;
    if (wantFull && img.full) {
      if (!full.has(img.full)) full.set(img.full, load(img.full).then((a) => a[0]));
      return { data: await full.get(img.full), w: sc.width, h: sc.height, f: 1 };
    }
    const arr = img.ref ? (await load(img.chunk))[0] : (await load(sc.chunks[img.chunk]))[img.slot];
    return { data: arr, w: sc.pw, h: sc.ph, f: sc.factor };
  }

  // ---------------------------------------------------------------- colour
  const srgb = (v) => (v <= 0.0031308 ? 12.92 * v : 1.055 * Math.pow(v, 1 / 2.4) - 0.055);
  const to8 = (v) => Math.round(255 * Math.min(1, Math.max(0, v)));
  // matplotlib's viridis at 10 evenly spaced stops, interpolated linearly in sRGB.
  const VIRIDIS = ['440154', '482878', '3e4989', '31688e', '26828e', '1f9e89', '35b779', '6ece58', 'b5de2b', 'fde725'].map((h) => [0, 2, 4].map((i) => parseInt(h.substr(i, 2), 16)));
  function viridis(t) {
    const x = Math.min(1, Math.max(0, t)) * (VIRIDIS.length - 1), i = Math.min(VIRIDIS.length - 2, Math.floor(x)), u = x - i;
    return VIRIDIS[i].map((c, j) => Math.round(c + (VIRIDIS[i + 1][j] - c) * u));
  }
  // Colour scale of an error view: log10 from lo to hi (decades below hi), moved by e/E.
  function errRange(view) {
    const sc = scene(), rel = view === 1;
    const hi = (rel ? sc.relHi : sc.absHi) * 2 ** -S.errEv;
    return { lo: hi / (rel ? 1e4 : 1e3), hi };
  }
  function errorOf(a, r, i, view) {
    let s = 0;
    for (let c = 0; c < 3; ++c) {
      const d = a[i * 3 + c] - r[i * 3 + c];
      s += view === 1 ? (d * d) / (r[i * 3 + c] * r[i * 3 + c] + M.relEps) : Math.abs(d);
    }
    return s / 3;
  }
  // Tone-mapped image or false-colour error map into an offscreen canvas.
  function paint(px, refPx, view) {
    const c = el('canvas', { width: px.w, height: px.h }), ctx = c.getContext('2d');
    const out = ctx.createImageData(px.w, px.h), o = out.data, a = px.data;
    const gain = 2 ** S.ev, { lo, hi } = errRange(view), llo = Math.log10(lo), span = Math.log10(hi) - llo;
    for (let i = 0; i < px.w * px.h; ++i) {
      if (view === 0) {
        for (let ch = 0; ch < 3; ++ch) o[i * 4 + ch] = to8(srgb(a[i * 3 + ch] * gain));
      } else {
        const e = errorOf(a, refPx.data, i, view);
        const rgb = viridis(e > 0 ? (Math.log10(e) - llo) / span : 0);
        o[i * 4] = rgb[0]; o[i * 4 + 1] = rgb[1]; o[i * 4 + 2] = rgb[2];
      }
      o[i * 4 + 3] = 255;
    }
    ctx.putImageData(out, 0, 0);
    return c;
  }

  // ---------------------------------------------------------------- drawing
  const canvas = $('view'), stage = $('stage');
  let drawn = { token: 0, layers: [] };
  function fit() {
    const sc = scene(), w = stage.clientWidth, h = stage.clientHeight;
    let z = Math.min(w / sc.width, h / sc.height);
    if (z >= 1) z = Math.floor(z);
    S.tf = { z, x: Math.round((w - sc.width * z) / 2), y: Math.round((h - sc.height * z) / 2) };
  }
  async function layer(sel) {
    const img = imageOf(sel);
    if (img.missing) return { img };
    const sc = scene(), wantFull = sc.factor > 1 && S.tf.z * sc.factor > 2;
    const px = await pixels(img, wantFull);
    let refPx = null;
    if (sel.v > 0) {
      if (!sc.reference) return { img: { ...img, missing: 'no reference image: no error map' } };
      refPx = await pixels(imageOf({ ...sel, m: 0 }), px.f === 1 && wantFull);
      if (refPx.w !== px.w) refPx = await pixels(imageOf({ ...sel, m: 0 }), false);
    }
    return { img, px, refPx, view: sel.v, canvas: paint(px, refPx, sel.v) };
  }
  async function draw() {
    const token = ++drawn.token;
    if (!S.tf) fit();
    let layers;
    try {
      layers = await Promise.all([layer(S.sel), ...(S.cmp ? [layer(S.cmp)] : [])]);
    } catch (err) {
      layers = [{ img: { missing: String(err.message || err), label: imageOf(S.sel).label } }];
    }
    if (token !== drawn.token) return;
    drawn = { token, layers };
    render();
    document.body.dataset.ready = '1';
  }
  function render() {
    const dpr = window.devicePixelRatio || 1, w = stage.clientWidth, h = stage.clientHeight;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
      canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr);
    }
    const ctx = canvas.getContext('2d'), sc = scene(), { z, x, y } = S.tf;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, w, h);
    const splitX = drawn.layers.length > 1 ? Math.round(w * S.split) : w;
    const msgs = [];
    drawn.layers.forEach((L, i) => {
      const left = i === 0 ? 0 : splitX, right = i === 0 ? splitX : w;
      if (!L.canvas) { msgs.push(L.img.label + ': ' + L.img.missing); return; }
      ctx.save();
      ctx.beginPath();
      ctx.rect(Math.max(left, x), y, Math.min(right, x + sc.width * z) - Math.max(left, x), sc.height * z);
      ctx.clip();
      ctx.imageSmoothingEnabled = z * L.px.f < 1;
      ctx.drawImage(L.canvas, x, y, L.px.w * L.px.f * z, L.px.h * L.px.f * z);
      ctx.restore();
    });
    if (drawn.layers.length > 1) {
      ctx.fillStyle = '#fff';
      ctx.fillRect(splitX - 1, 0, 2, h);
    }
    Object.assign(canvas.dataset, { z, x, y, split: drawn.layers.length > 1 ? splitX : '' });
    $('message').hidden = !msgs.length;
    $('message').textContent = msgs.join('\n');
    const L0 = drawn.layers[0], L1 = drawn.layers[1];
    $('tag-left').textContent = L0.img.label + (S.sel.v ? ' · ' + VIEWS[S.sel.v] : '');
    $('tag-right').hidden = !L1;
    if (L1) $('tag-right').textContent = L1.img.label + (S.cmp.v ? ' · ' + VIEWS[S.cmp.v] : '');
    status();
  }
  function status() {
    const L0 = drawn.layers[0], img = L0.img, cost = M.cost === 'wall' ? 'wall' : 'CPU';
    const res = L0.px && L0.px.f > 1 ? ` · preview (${L0.px.f}×${L0.px.f} box average; zoom in for full resolution)` : '';
    $('info').textContent = img.missing ? img.label + ' — ' + img.missing
      : img.ref ? `reference · ${scene().width}×${scene().height} · ${img.exr || ''}${res}`
      : `${img.label} · RMSE ${fmt(img.rmse)} · rel. MSE ${fmt(img.rel)} · ${fmt(M.cost === 'wall' ? img.wall : img.cpu, 3)} s ${cost} · ${img.exr}${res}`;
    $('info').title = img.exr || '';
    const ev = S.sel.v ? null : `exposure ${S.ev >= 0 ? '+' : ''}${S.ev} EV`;
    $('info').textContent += ev ? ' · ' + ev : '';
    const view = S.sel.v;
    $('scale').classList.toggle('off', !view);
    if (view) colorbar(view);
    pixelInfo();
  }
  function colorbar(view) {
    const cb = $('colorbar'), ctx = cb.getContext('2d'), d = ctx.createImageData(256, 1);
    for (let i = 0; i < 256; ++i) { const c = viridis(i / 255); d.data.set([c[0], c[1], c[2], 255], i * 4); }
    ctx.putImageData(d, 0, 0);
    const { lo, hi } = errRange(view), ticks = $('ticks');
    ticks.replaceChildren();
    const a = Math.log10(lo), b = Math.log10(hi);
    for (let p = Math.ceil(a); p <= Math.floor(b); ++p)
      ticks.append(el('span', { textContent: '1e' + p, style: `left:${(100 * (p - a)) / (b - a)}%` }));
    ticks.append(el('span', { className: 'what', textContent: (view === 1 ? '(I−R)² / (R² + ' + M.relEps + ')' : '|I−R|') + ', mean of R, G, B; log scale ' + fmt(lo, 2) + ' … ' + fmt(hi, 2) }));
  }
  function pixelInfo() {
    const m = S.mouse, L0 = drawn.layers[0], out = $('pixel');
    if (!m || !S.tf || !L0 || !L0.px) return;
    const sc = scene(), { z, x, y } = S.tf;
    const ix = Math.floor((m.x - x) / z), iy = Math.floor((m.y - y) / z);
    if (ix < 0 || iy < 0 || ix >= sc.width || iy >= sc.height) { out.textContent = 'outside the image'; return; }
    const L = drawn.layers.length > 1 && m.x >= Number(canvas.dataset.split) ? drawn.layers[1] : L0;
    if (!L.px) { out.textContent = `(${ix}, ${iy})`; return; }
    const f = L.px.f, i = Math.floor(iy / f) * L.px.w + Math.floor(ix / f);
    const v = L.px.data.subarray(i * 3, i * 3 + 3);
    let t = `(${ix}, ${iy})${f > 1 ? ` preview pixel (${Math.floor(ix / f)}, ${Math.floor(iy / f)})` : ''} · ${L.img.ref ? 'reference' : 'image'} RGB ${[...v].map((u) => fmt(u, 4)).join(' ')}`;
    if (L.refPx) {
      const r = L.refPx.data.subarray(i * 3, i * 3 + 3);
      t += ` · reference ${[...r].map((u) => fmt(u, 4)).join(' ')} · ${VIEWS[L.view]} ${fmt(errorOf(L.px.data, L.refPx.data, i, L.view), 3)}`;
    }
    out.textContent = t;
  }

  // ---------------------------------------------------------------- navigation
  function select(rowIndex, item, compare) {
    const r = rows()[rowIndex];
    if (!r || item < 0 || item >= r.items.length) return;
    S.row = rowIndex;
    if (r.key === 'scene') {
      if (item === S.scene) return;
      S.scene = item; S.cmp = null; S.sel = clampSel({ ...S.sel, scene: item }); S.tf = null; S.moved = false;
      table(); plots();
    } else if (compare) {
      const c = { ...S.sel, [r.key]: item };
      S.cmp = S.cmp && JSON.stringify(S.cmp) === JSON.stringify(c) ? null : c;
    } else {
      S.sel = { ...S.sel, [r.key]: item };
      if (S.cmp) S.cmp = { ...S.cmp, ...Object.fromEntries(Object.entries(S.sel).filter(([k]) => k !== r.key)) };
      if (S.cmp && JSON.stringify(S.cmp) === JSON.stringify(S.sel)) S.cmp = null;
    }
    nav(); draw();
  }
  function nav() {
    const box = $('rows');
    box.replaceChildren();
    rows().forEach((r, ri) => {
      const cur = ri === 0 ? S.scene : S.sel[r.key];
      const cmp = S.cmp && ri > 0 ? S.cmp[r.key] : -1;
      const idle = ri >= 2 && ri <= 4 && S.sel.m === 0;  // the reference has no generator/spp/seed
      const line = el('div', { className: 'row' + (ri === S.row ? ' active' : '') + (idle ? ' idle' : '') }, el('span', { className: 'rowtitle', textContent: r.title }));
      r.items.forEach((t, i) => {
        const b = el('button', { textContent: t, className: (i === cur ? 'on' : '') + (i === cmp && cmp !== cur ? ' cmp' : '') });
        if (i < 10) b.dataset.key = String((i + 1) % 10);
        b.onclick = (ev) => select(ri, i, ev.shiftKey && ri > 0);
        line.append(b);
      });
      box.append(line);
    });
  }
  document.addEventListener('keydown', (ev) => {
    if (ev.ctrlKey || ev.metaKey || ev.altKey || /INPUT|SELECT|TEXTAREA/.test(ev.target.tagName)) return;
    const digit = /^Digit(\d)$/.exec(ev.code);
    const row = rows()[S.row];
    let done = true;
    if (digit) select(S.row, (Number(digit[1]) + 9) % 10, ev.shiftKey && S.row > 0);
    else if (ev.key === 'ArrowLeft' || ev.key === 'ArrowRight') {
      const cur = S.row === 0 ? S.scene : S.sel[row.key], n = row.items.length;
      select(S.row, (cur + (ev.key === 'ArrowLeft' ? n - 1 : 1)) % n, false);
    } else if (ev.key === 'ArrowUp' || ev.key === 'ArrowDown') {
      S.row = Math.max(0, Math.min(rows().length - 1, S.row + (ev.key === 'ArrowUp' ? -1 : 1)));
      nav();
    } else if (ev.key === 'e' || ev.key === 'E') {
      const d = ev.key === 'e' ? -0.5 : 0.5;
      if (S.sel.v) S.errEv += d; else S.ev += d;
      draw();
    } else if (ev.key === 'r') {
      Object.assign(S, { ev: 0, errEv: 0, tf: null, moved: false, cmp: null, split: 0.5 });
      nav(); draw();
    } else if (ev.key === 'f') {
      if (document.fullscreenElement) document.exitFullscreen(); else $('viewer').requestFullscreen?.();
    } else if (ev.key === '?') $('help').hidden = !$('help').hidden;
    else if (ev.key === 'Escape') { $('help').hidden = true; if (S.cmp) { S.cmp = null; nav(); draw(); } }
    else done = false;
    if (done) ev.preventDefault();
  });

  // Zoom at the cursor, pan by dragging, drag the split line; the transform is shared by every image.
  const local = (ev) => { const b = canvas.getBoundingClientRect(); return { x: ev.clientX - b.left, y: ev.clientY - b.top }; };
  canvas.addEventListener('wheel', (ev) => {
    ev.preventDefault();
    const p = local(ev), t = S.tf, k = Math.pow(1.25, -Math.sign(ev.deltaY));
    const z = Math.min(256, Math.max(0.05, t.z * k)), s = z / t.z;
    S.tf = { z, x: p.x - (p.x - t.x) * s, y: p.y - (p.y - t.y) * s };
    S.moved = true;
    const sc = scene();
    if (sc.factor > 1) draw(); else render();
  }, { passive: false });
  let drag = null;
  canvas.addEventListener('pointerdown', (ev) => {
    const p = local(ev), onSplit = S.cmp && Math.abs(p.x - Number(canvas.dataset.split)) < 8;
    drag = { p, tf: { ...S.tf }, split: onSplit };
    canvas.setPointerCapture(ev.pointerId);
  });
  canvas.addEventListener('pointermove', (ev) => {
    const p = local(ev);
    S.mouse = p;
    if (drag) {
      if (drag.split) S.split = Math.min(0.95, Math.max(0.05, p.x / stage.clientWidth));
      else { S.tf = { ...drag.tf, x: drag.tf.x + p.x - drag.p.x, y: drag.tf.y + p.y - drag.p.y }; S.moved = true; }
      render();
    } else pixelInfo();
  });
  canvas.addEventListener('pointerup', () => { drag = null; });
  canvas.addEventListener('pointerleave', () => { S.mouse = null; });
  // Until the user zooms or pans, the image stays fitted to the stage.
  new ResizeObserver(() => { if (!S.moved) fit(); if (drawn.layers.length) render(); }).observe(stage);

  // ---------------------------------------------------------------- page around the viewer
  function head() {
    const h = $('head');
    h.append(el('h1', { textContent: M.title }));
    const links = el('p', { className: 'links' });
    for (const [name, href] of Object.entries(M.links)) links.append(el('a', { href, textContent: name }));
    links.append(el('span', { textContent: `page written ${M.generated} · press ? for the keys` }));
    h.append(links);
    if (M.invocations.length || M.notes.length) {
      const d = el('details', {}, el('summary', { textContent: 'how the study ran' }));
      for (const l of [...M.invocations, ...M.notes]) d.append(el('code', { textContent: l }));
      h.append(d);
    }
    if (M.gaps.length) {
      const g = $('gaps');
      g.hidden = false;
      g.append(el('h2', { textContent: `This page has gaps (${M.gaps.length})` }));
      const ul = el('ul');
      for (const t of M.gaps) ul.append(el('li', { textContent: t }));
      g.append(ul);
    }
  }
  function plots() {
    const box = $('plots'), sc = scene();
    box.replaceChildren(el('h2', { textContent: `Convergence plots · ${sc.label}` }));
    if (sc.plots.png || sc.plots.svg) {
      const a = el('a', { href: sc.plots.svg || sc.plots.png }, el('img', { src: sc.plots.png || sc.plots.svg, alt: `convergence plots of ${sc.label}` }));
      box.append(a, el('p', { className: 'note', textContent: '(a) RMSE vs spp, (b) RMSE vs seconds of one run, (c) efficiency 1/(MSE·s), (d) RMSE vs D(N′). Click for the SVG.' }));
    } else box.append(el('p', { textContent: 'no plot for this scene (see the gaps above)' }));
  }
  const COLS = [
    ['sampler', 's'], ['rng', 's'], ['spp', 'n'], ['seeds', 'n'], ['D(N′)', 'n'], ['N′', 'n'], ['RMSE', 'n'], ['RMSE min', 'n'], ['RMSE max', 'n'],
    ['rel. MSE', 'n'], ['time s', 'n'], ['1/(MSE·s)', 'n'], ['slope', 'n'], ['bias σ', 'n'], ['bias > 4σ', 'b'],
  ];
  const T = { sort: 6, dir: 1, spp: null };
  function table() {
    const box = $('table'), sc = scene();
    if (T.spp !== 'all' && !sc.spps.includes(T.spp)) T.spp = sc.spps[sc.spps.length - 1] ?? 'all';
    const pick = el('select', { ariaLabel: 'spp shown' });
    for (const v of ['all', ...sc.spps]) pick.append(el('option', { value: v, textContent: v === 'all' ? 'all spp' : v + ' spp', selected: String(v) === String(T.spp) }));
    pick.onchange = () => { T.spp = pick.value === 'all' ? 'all' : Number(pick.value); table(); };
    const cost = M.cost === 'wall' ? 'wall' : 'CPU';
    box.replaceChildren(el('h2', { textContent: `Table · ${sc.label} · ` }, pick),
      el('p', { className: 'note', textContent: `Means over seeds. time: ${cost} seconds of one run; 1/(MSE·s): efficiency with that time; slope: fitted d log RMSE / d log spp; bias σ: the study's bias test (flag above 4σ). Click a header to sort, a row to view its image.` }));
    const rowsT = sc.table.filter((r) => T.spp === 'all' || r[2] === T.spp);
    rowsT.sort((a, b) => {
      const u = a[T.sort], v = b[T.sort];
      if (u == null || v == null) return (u == null) - (v == null);
      return (COLS[T.sort][1] === 's' ? String(u).localeCompare(String(v)) : u - v) * T.dir;
    });
    const thead = el('tr');
    COLS.forEach(([name, type], i) => {
      const th = el('th', { textContent: name, className: type === 's' ? 'txt' : '' });
      th.setAttribute('aria-sort', i === T.sort ? (T.dir > 0 ? 'ascending' : 'descending') : 'none');
      th.onclick = () => { T.dir = T.sort === i ? -T.dir : 1; T.sort = i; table(); };
      thead.append(th);
    });
    const body = el('tbody');
    for (const r of rowsT) {
      const tr = el('tr');
      if (r[14]) tr.className = 'flag';
      r.forEach((v, i) => tr.append(el('td', { className: COLS[i][1] === 's' ? 'txt' : '', textContent: i === 14 ? (v == null ? '—' : v ? 'yes' : 'no') : typeof v === 'number' && i > 3 && i !== 5 ? fmt(v, i === 12 ? 3 : 4) : v ?? '—' })));
      tr.onclick = () => {
        S.sel = { ...S.sel, m: sc.methods.indexOf(r[0]) + 1, g: sc.rngs.indexOf(r[1]), s: sc.spps.indexOf(r[2]) };
        nav(); draw();
        $('viewer').scrollIntoView({ block: 'start' });
      };
      body.append(tr);
    }
    box.append(el('div', { className: 'scroll' }, el('table', {}, el('thead', {}, thead), body)));
  }

  head();
  if (!M.scenes.length) {
    $('viewer').hidden = true;
    document.body.dataset.ready = '1';
    return;
  }
  S.sel = defaultSel();
  nav(); table(); plots();
  draw();
  window.sphReport = { manifest: M, state: () => JSON.parse(JSON.stringify({ ...S, mouse: null })) };
})();
