// Fleet view: the live web view of the coordination daemon, and replay of recorded runs.
// Plain ES2018, no build step, no external resources. World frame in metres with y up;
// the SVG user space is (x, -y) so that text is not mirrored.
//
// Everything that comes from the network (agent ids, reasons, run names, CSV cells) is put
// into the page with textContent / setAttribute only, never as markup.
(function () {
  'use strict';

  const SVGNS = 'http://www.w3.org/2000/svg';
  const MODES = ['idle', 'navigating', 'perturbing', 'arrived', 'braking', 'stale', 'rejected'];
  const ARROW_SECONDS = 1.0;        // velocity arrow: where the agent would be in this many seconds
  const DEFAULT_RADIUS = 0.2;
  const LABEL_PX = 12;              // label font size in screen pixels
  const CROWDED_AGENTS = 60;        // above this many agents, only the selected one is labelled (unless zoomed in)
  const LEGIBLE_RADIUS_PX = 10;     // a disc this big on screen keeps its label however many agents there are
  const ZOOM_IN_MAX = 200;          // at most 200x closer than the whole world ...
  const ZOOM_OUT_MAX = 4;           // ... and 4x farther
  const DRAG_PX = 4;                // a press that moves farther is a pan, not a click
  const STALE_STREAM_MS = 5000;     // live: no snapshot for this long counts as disconnected
  const GOAL_TIMEOUT_MS = 15000;
  const MAX_ERRORS_SHOWN = 8;
  const TOKEN_KEY = 'fleetView.token';
  const ALL_ROWS_UP_TO = 100;       // up to this many agents every table row is written on every update
  const ROWS_PER_UPDATE = 50;       // above it: the visible rows plus this many others per update

  const $ = (id) => document.getElementById(id);
  const el = {};
  const collator = new Intl.Collator(undefined, { numeric: true, sensitivity: 'base' });
  let rowObserver = null;           // IntersectionObserver: which table rows are in the scrolled view

  const state = {
    view: 'loading',          // 'live' | 'replay'
    world: null,              // parsed world (see parseWorld)
    viewBounds: null,         // {minx, miny, maxx, maxy}: the world's extent
    fitBox: null,             // [x, y, w, h]: the viewBox that shows the whole world
    box: null,                // [x, y, w, h]: the viewBox shown (zoomed and panned), null: fitBox
    drag: null,               // a press on the map: {x, y, box, moved}
    panned: false,            // the last press was a pan: its click is not a goal
    scale: 1,                 // screen pixels per metre
    minRadius: DEFAULT_RADIUS,  // smallest agent radius (sizes the goal markers)
    markerHalf: 0,
    selected: null,           // selected agent id
    views: new Map(),         // agent id -> view record (SVG group, row, markers, last data)
    es: null,                 // EventSource (live)
    sawSnapshot: false,
    lastSnapshotAt: 0,
    lastTick: null,
    connection: '',
    replay: null,             // replay data (see buildReplay)
    errors: [],               // [{msg, count}]
  };

  let resolveReady;
  const ready = new Promise((r) => { resolveReady = r; });
  function markReady() {
    if (document.body.dataset.ready === 'true') return;
    document.body.dataset.ready = 'true';
    resolveReady(state.view);
  }

  // ---------------------------------------------------------------- helpers

  function svg(tag, attrs) {
    const e = document.createElementNS(SVGNS, tag);
    if (attrs) for (const k of Object.keys(attrs)) e.setAttribute(k, String(attrs[k]));
    return e;
  }
  function html(tag, cls, text) {
    const e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function isNum(v) { return typeof v === 'number' && Number.isFinite(v); }
  function isPoint(p) { return Array.isArray(p) && p.length >= 2 && isNum(p[0]) && isNum(p[1]); }
  function num(s) {            // CSV cell -> number; '' and junk -> NaN
    if (s === undefined) return NaN;
    const t = s.trim();
    return t === '' ? NaN : Number(t);
  }
  function r4(v) { return v.toFixed(4); }
  function fmt(v, digits) { return isNum(v) ? v.toFixed(digits) : '–'; }
  function setText(node, text) { if (node.textContent !== text) node.textContent = text; }
  function setAttr(node, name, value) { if (node.getAttribute(name) !== value) node.setAttribute(name, value); }
  // the same for the hot path, against values remembered in `cache` (no DOM reads)
  function put(cache, key, node, name, value) {
    if (cache[key] !== value) { cache[key] = value; node.setAttribute(name, value); }
  }
  function putText(cache, key, node, text) {
    if (cache[key] !== text) { cache[key] = text; node.textContent = text; }
  }
  function short(s, n) { s = String(s); return s.length > n ? s.slice(0, n) + '…' : s; }

  async function fetchText(url, timeoutMs) {
    const ctrl = typeof AbortController === 'function' ? new AbortController() : null;
    const timer = ctrl ? setTimeout(() => ctrl.abort(), timeoutMs || 10000) : 0;
    try {
      const res = await fetch(url, { cache: 'no-store', signal: ctrl ? ctrl.signal : undefined });
      const text = await res.text();
      if (!res.ok) {
        let reason = '';
        try { const j = JSON.parse(text); if (j && typeof j.reason === 'string') reason = ': ' + j.reason; } catch (e) { /* not JSON */ }
        throw new Error(url + ': HTTP ' + res.status + reason);
      }
      return text;
    } catch (e) {
      if (e && e.name === 'AbortError') throw new Error(url + ': no answer within ' + ((timeoutMs || 10000) / 1000) + ' s');
      throw e;
    } finally {
      clearTimeout(timer);
    }
  }
  async function fetchJSON(url, timeoutMs) {
    const text = await fetchText(url, timeoutMs);
    try { return JSON.parse(text); } catch (e) { throw new Error(url + ': malformed JSON (' + e.message + ')'); }
  }

  // ---------------------------------------------------------------- errors

  function showError(msg) {
    msg = String(msg);
    const known = state.errors.find((e) => e.msg === msg);
    if (known) known.count++;
    else {
      state.errors.push({ msg: msg, count: 1 });
      if (state.errors.length > MAX_ERRORS_SHOWN) state.errors.shift();
    }
    renderErrors();
  }
  function renderErrors() {
    const box = el.error;
    while (box.firstChild) box.removeChild(box.firstChild);
    if (!state.errors.length) { box.hidden = true; return; }
    for (const e of state.errors) {
      box.appendChild(html('div', 'error-line', e.count > 1 ? e.msg + ' (×' + e.count + ')' : e.msg));
    }
    const dismiss = html('button', 'dismiss');   // label from CSS, so #error's text is the messages only
    dismiss.type = 'button';
    dismiss.setAttribute('aria-label', 'dismiss');
    dismiss.addEventListener('click', () => { state.errors = []; renderErrors(); });
    box.appendChild(dismiss);
    box.hidden = false;
  }

  // ---------------------------------------------------------------- world

  // -> {name, dt, bounds: {minx, miny, maxx, maxy} | null, walls: [[[x, y], ...]], agents: Map id -> {radius, goal}}
  function parseWorld(obj, source) {
    const w = { name: '', dt: NaN, bounds: null, walls: [], agents: new Map() };
    if (!obj || typeof obj !== 'object' || Array.isArray(obj)) {
      showError(source + ': not a JSON object');
      return w;
    }
    if (typeof obj.name === 'string') w.name = obj.name;
    if (isNum(obj.dt) && obj.dt > 0) w.dt = obj.dt;
    const b = obj.bounds;
    if (b && isPoint(b.min) && isPoint(b.max) && b.max[0] > b.min[0] && b.max[1] > b.min[1]) {
      w.bounds = { minx: b.min[0], miny: b.min[1], maxx: b.max[0], maxy: b.max[1] };
    } else if (b !== undefined) {
      showError(source + ': malformed bounds, using the extent of the data instead');
    }
    if (Array.isArray(obj.walls)) {
      obj.walls.forEach((poly, i) => {
        if (!Array.isArray(poly)) { showError(source + ': wall ' + i + ' is not a vertex list, skipped'); return; }
        const pts = poly.filter(isPoint).map((p) => [p[0], p[1]]);
        if (pts.length < 3 || pts.length !== poly.length) {
          showError(source + ': wall ' + i + ' has malformed vertices' + (pts.length >= 3 ? ', bad ones skipped' : ', skipped'));
        }
        if (pts.length >= 3) w.walls.push(pts);
      });
    } else if (obj.walls !== undefined) {
      showError(source + ': "walls" is not a list');
    }
    if (Array.isArray(obj.agents)) {
      obj.agents.forEach((a, i) => {
        if (!a || typeof a.id !== 'string') { showError(source + ': agent ' + i + ' has no id, skipped'); return; }
        w.agents.set(a.id, {
          radius: isNum(a.radius) && a.radius > 0 ? a.radius : DEFAULT_RADIUS,
          goal: isPoint(a.goal) ? [a.goal[0], a.goal[1]] : null,
        });
      });
    }
    return w;
  }

  function looksLikeWorld(obj) {
    return !!obj && typeof obj === 'object' && (obj.bounds !== undefined || Array.isArray(obj.walls));
  }

  function setWorld(world) {
    state.world = world;
    const layer = el.walls;
    while (layer.firstChild) layer.removeChild(layer.firstChild);
    for (const poly of world.walls) {
      layer.appendChild(svg('polygon', { class: 'wall', points: poly.map((p) => p[0] + ',' + (-p[1])).join(' ') }));
    }
    setText(el.worldName, world.name ? 'world: ' + world.name : '');
    let b = world.bounds;
    if (!b) b = extentOfWalls(world.walls);
    if (b) setViewBounds(b);
  }

  function extentOfWalls(walls) {
    let b = null;
    for (const poly of walls) for (const p of poly) b = growBounds(b, p[0], p[1], 0);
    return b;
  }
  function growBounds(b, x, y, r) {
    if (!b) return { minx: x - r, miny: y - r, maxx: x + r, maxy: y + r };
    b.minx = Math.min(b.minx, x - r); b.miny = Math.min(b.miny, y - r);
    b.maxx = Math.max(b.maxx, x + r); b.maxy = Math.max(b.maxy, y + r);
    return b;
  }

  function setViewBounds(b) {
    let { minx, miny, maxx, maxy } = b;
    if (!(maxx > minx)) { minx -= 1; maxx += 1; }
    if (!(maxy > miny)) { miny -= 1; maxy += 1; }
    const cur = state.viewBounds;
    if (cur && cur.minx === minx && cur.miny === miny && cur.maxx === maxx && cur.maxy === maxy) return;
    state.viewBounds = { minx, miny, maxx, maxy };
    const w = maxx - minx, h = maxy - miny;
    const m = 0.04 * Math.max(w, h);
    state.fitBox = [minx - m, -(maxy + m), w + 2 * m, h + 2 * m];
    state.box = null;                           // a new world is shown whole
    showBox();
    setAttr(el.bounds, 'x', String(minx));
    setAttr(el.bounds, 'y', String(-maxy));
    setAttr(el.bounds, 'width', String(w));
    setAttr(el.bounds, 'height', String(h));
    drawGrid(state.viewBounds);
    restyle();
  }

  // ---------------------------------------------------------------- zoom and pan

  function showBox() {
    const b = state.box || state.fitBox;
    if (!b) return;
    el.map.setAttribute('viewBox', b.map((v) => +v.toFixed(6)).join(' '));
    el.map.classList.toggle('zoomed', !!state.box);
  }

  // The viewBox point (SVG frame: y down) under a client position.
  function boxPoint(clientX, clientY) {
    const ctm = el.map.getScreenCTM();
    if (!ctm) return null;
    const pt = el.map.createSVGPoint();
    pt.x = clientX; pt.y = clientY;
    return pt.matrixTransform(ctm.inverse());
  }

  // Zooms by `factor` (< 1: closer) keeping the point under (clientX, clientY) where it is.
  function zoomBy(factor, clientX, clientY) {
    const fit = state.fitBox;
    if (!fit || !(factor > 0)) return;
    const b = state.box || fit;
    const w = Math.min(fit[2] * ZOOM_OUT_MAX, Math.max(fit[2] / ZOOM_IN_MAX, b[2] * factor));
    const f = w / b[2];
    const r = el.map.getBoundingClientRect();
    const p = boxPoint(clientX === undefined ? r.left + r.width / 2 : clientX,
                       clientY === undefined ? r.top + r.height / 2 : clientY);
    if (!p) return;
    state.box = [p.x - (p.x - b[0]) * f, p.y - (p.y - b[1]) * f, b[2] * f, b[3] * f];
    showBox();
    restyle();
  }

  function fitView() {
    state.box = null;
    showBox();
    restyle();
  }

  function onWheel(ev) {
    ev.preventDefault();                       // the page does not scroll under the map
    const lines = ev.deltaMode === 1 ? 40 : ev.deltaMode === 2 ? 800 : 1;
    zoomBy(Math.exp(Math.max(-1, Math.min(1, ev.deltaY * lines * 0.0015))), ev.clientX, ev.clientY);
  }

  function onPointerDown(ev) {
    if (ev.button !== 0) return;
    state.panned = false;
    state.drag = { x: ev.clientX, y: ev.clientY, box: (state.box || state.fitBox || [0, 0, 1, 1]).slice(), moved: false };
  }

  function onPointerMove(ev) {
    const d = state.drag;
    if (!d) return;
    const dx = ev.clientX - d.x, dy = ev.clientY - d.y;
    if (!d.moved && Math.hypot(dx, dy) < DRAG_PX) return;
    if (!d.moved && el.map.setPointerCapture && ev.pointerId !== undefined) {
      try { el.map.setPointerCapture(ev.pointerId); } catch (e) { /* synthetic events */ }
    }
    d.moved = true;
    el.map.classList.add('panning');
    state.box = [d.box[0] - dx / state.scale, d.box[1] - dy / state.scale, d.box[2], d.box[3]];
    showBox();
  }

  function onPointerUp() {
    const d = state.drag;
    el.map.classList.remove('panning');
    // a pan's click must not send a goal: onMapClick sees `panned` and drops it
    state.panned = !!(d && d.moved);
    state.drag = null;
  }

  function drawGrid(b) {
    const layer = el.grid;
    while (layer.firstChild) layer.removeChild(layer.firstChild);
    const span = Math.max(b.maxx - b.minx, b.maxy - b.miny);
    const raw = span / 12;
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((k) => k * p).find((s) => s >= raw);
    const g = svg('g', { class: 'grid' });
    let count = 0;
    for (let x = Math.ceil(b.minx / step) * step; x <= b.maxx + 1e-9 && count < 200; x += step, count++) {
      const a = Math.abs(x) < step * 1e-6;
      g.appendChild(svg('line', { x1: x, y1: -b.maxy, x2: x, y2: -b.miny, class: a ? 'axis' : '' }));
    }
    for (let y = Math.ceil(b.miny / step) * step; y <= b.maxy + 1e-9 && count < 400; y += step, count++) {
      const a = Math.abs(y) < step * 1e-6;
      g.appendChild(svg('line', { x1: b.minx, y1: -y, x2: b.maxx, y2: -y, class: a ? 'axis' : '' }));
    }
    layer.appendChild(g);
  }

  // Screen pixels per metre; recomputed on resize and on a new viewBox.
  function computeScale() {
    const ctm = el.map.getScreenCTM && el.map.getScreenCTM();
    if (ctm && ctm.a > 0) return ctm.a;
    const vb = el.map.viewBox.baseVal;
    const wpx = el.map.clientWidth || 800, hpx = el.map.clientHeight || 600;
    return vb && vb.width > 0 ? Math.min(wpx / vb.width, hpx / vb.height) : 100;
  }

  function restyle() {
    state.scale = computeScale();
    const px = 1 / state.scale;                  // one screen pixel in metres
    el.agentsLayer.setAttribute('font-size', String(LABEL_PX * px));
    el.tracesLayer.setAttribute('stroke-width', String(1.5 * px));
    sizeMarkers();
    for (const v of state.views.values()) if (v.data) drawAgent(v, v.data);
    updateCrowded();
  }

  // goal crosses and pseudo-goal diamonds: 2.5..5 px half-size, smaller when the agents are small on screen
  function sizeMarkers() {
    const px = 1 / state.scale;
    const half = Math.max(2.5, Math.min(5, 0.8 * state.minRadius * state.scale)) * px;
    if (half === state.markerHalf) return;
    state.markerHalf = half;
    const s = +half.toFixed(6);
    el.symGoal.setAttribute('d', 'M' + (-s) + ' ' + (-s) + 'L' + s + ' ' + s + 'M' + (-s) + ' ' + s + 'L' + s + ' ' + (-s));
    el.symPseudo.setAttribute('d', 'M0 ' + (-s) + 'L' + s + ' 0L0 ' + s + 'L' + (-s) + ' 0Z');
  }

  // ---------------------------------------------------------------- agents (shared by live and replay)

  function viewFor(id) {
    let v = state.views.get(id);
    if (v) return v;
    const g = svg('g', { class: 'agent', 'data-id': id, 'data-mode': '', 'data-x': '', 'data-y': '' });
    const title = svg('title'); title.textContent = id;
    const disc = svg('circle', { class: 'disc', cx: 0, cy: 0, r: DEFAULT_RADIUS });
    const ring = svg('circle', { class: 'ring', cx: 0, cy: 0, r: DEFAULT_RADIUS * 1.4 });
    const vel = svg('path', { class: 'vel', d: '' });
    const label = svg('text', { class: 'label', x: DEFAULT_RADIUS, y: 0 });
    label.textContent = id;
    g.appendChild(title); g.appendChild(disc); g.appendChild(ring); g.appendChild(vel); g.appendChild(label);
    el.agentsLayer.appendChild(g);

    const tr = document.createElement('tr');
    tr.dataset.id = id;
    const tdId = html('td', '', id);
    tdId.title = id;
    const tdMode = html('td');
    const badge = html('span', 'mode-badge', '');
    tdMode.appendChild(badge);
    const tdSpeed = html('td', 'num', '');
    const tdReason = html('td', '', '');
    tr.appendChild(tdId); tr.appendChild(tdMode); tr.appendChild(tdSpeed); tr.appendChild(tdReason);

    v = { id, g, disc, ring, vel, label, tr, badge, tdSpeed, tdReason, goal: null, pseudo: null, trace: null,
      data: null, hidden: false, c: {}, rc: {}, rowVisible: true };
    if (id === state.selected) { g.classList.add('selected'); tr.classList.add('selected'); }
    state.views.set(id, v);
    state.rowsDirty = true;
    if (rowObserver) { v.rowVisible = false; rowObserver.observe(tr); }
    return v;
  }

  function removeView(v) {
    if (rowObserver) rowObserver.unobserve(v.tr);
    v.g.remove(); v.tr.remove();
    if (v.goal) v.goal.remove();
    if (v.pseudo) v.pseudo.remove();
    if (v.trace) v.trace.remove();
    state.views.delete(v.id);
    if (state.selected === v.id) select(null);
  }

  function clearViews() {
    for (const v of Array.from(state.views.values())) removeView(v);
    state.rowsDirty = false;
  }

  function sortRows() {
    if (!state.rowsDirty) return;
    state.rowsDirty = false;
    const ids = Array.from(state.views.keys()).sort(collator.compare);
    const body = el.agentsBody;
    const frag = document.createDocumentFragment();
    for (const id of ids) frag.appendChild(state.views.get(id).tr);
    body.appendChild(frag);
    setText(el.agentCount, '(' + ids.length + ')');
    updateCrowded();
  }

  function updateCrowded() {
    let minR = Infinity;
    for (const v of state.views.values()) if (v.data) minR = Math.min(minR, v.data.radius);
    if (!isNum(minR)) minR = DEFAULT_RADIUS;
    if (minR !== state.minRadius) { state.minRadius = minR; sizeMarkers(); }
    const onScreen = minR * state.scale;        // the smallest disc's radius in pixels
    const crowded = onScreen < 4 || (state.views.size > CROWDED_AGENTS && onScreen < LEGIBLE_RADIUS_PX);
    el.map.classList.toggle('crowded', crowded);
  }

  function marker(cls, sym, id) {
    const u = svg('use', { class: cls, 'data-id': id, href: '#' + sym });
    u.setAttributeNS('http://www.w3.org/1999/xlink', 'xlink:href', '#' + sym);
    el.goalsLayer.appendChild(u);
    return u;
  }
  function placeMarker(node, p) {
    const c = node.__c || (node.__c = {});
    put(c, 't', node, 'transform', 'translate(' + p[0] + ' ' + (-p[1]) + ')');
    put(c, 'x', node, 'data-x', r4(p[0]));
    put(c, 'y', node, 'data-y', r4(p[1]));
  }

  // a = {x, y, vx, vy, radius, mode, goal, pseudo_goal, reason, path}
  function drawAgent(v, a) {
    v.data = a;
    const g = v.g, c = v.c;
    if (v.hidden) { g.removeAttribute('display'); v.tr.hidden = false; v.hidden = false; }
    put(c, 'mode', g, 'data-mode', a.mode);
    put(c, 'x', g, 'data-x', r4(a.x));
    put(c, 'y', g, 'data-y', r4(a.y));
    put(c, 't', g, 'transform', 'translate(' + a.x + ' ' + (-a.y) + ')');
    const r = a.radius;
    put(c, 'r', v.disc, 'r', String(r));
    put(c, 'rr', v.ring, 'r', String(r + 3 / state.scale));
    put(c, 'lx', v.label, 'x', String(r + 3 / state.scale));

    // velocity arrow, in the group's (agent-centred, y-down) frame
    const tx = a.vx * ARROW_SECONDS, ty = -a.vy * ARROW_SECONDS;
    const len = Math.hypot(tx, ty);
    let d = '';
    if (len * state.scale > 2) {
      const ux = tx / len, uy = ty / len;
      const h = Math.min(0.45 * len, 7 / state.scale);
      const bx = tx - h * ux, by = ty - h * uy;
      const wx = -uy * h * 0.5, wy = ux * h * 0.5;
      d = 'M0 0L' + tx.toFixed(4) + ' ' + ty.toFixed(4) +
        'M' + (bx + wx).toFixed(4) + ' ' + (by + wy).toFixed(4) + 'L' + tx.toFixed(4) + ' ' + ty.toFixed(4) +
        'L' + (bx - wx).toFixed(4) + ' ' + (by - wy).toFixed(4);
    }
    put(c, 'd', v.vel, 'd', d);

    if (a.goal) {
      if (!v.goal) v.goal = marker('goal', 'sym-goal', v.id);
      placeMarker(v.goal, a.goal);
      v.goal.classList.toggle('selected', v.id === state.selected);
    } else if (v.goal) { v.goal.remove(); v.goal = null; }
    if (a.pseudo_goal) {
      if (!v.pseudo) v.pseudo = marker('pseudo-goal', 'sym-pseudo', v.id);
      placeMarker(v.pseudo, a.pseudo_goal);
    } else if (v.pseudo) { v.pseudo.remove(); v.pseudo = null; }

    if (v.rowVisible || state.views.size <= ALL_ROWS_UP_TO) drawRow(v);
    if (v.id === state.selected) drawSelectedPath();
  }

  // The table's cells. With many agents only the rows in (or near) the scrolled view are
  // written on every update, plus a rolling batch of the others (refreshRows), so that the
  // table's layout does not cost more than the map.
  function drawRow(v) {
    const a = v.data, rc = v.rc;
    if (!a) return;
    put(rc, 'mode', v.badge, 'data-mode', a.mode);
    putText(rc, 'modeText', v.badge, a.mode || '–');
    putText(rc, 'speed', v.tdSpeed, Math.hypot(a.vx, a.vy).toFixed(2) + ' m/s');
    putText(rc, 'reason', v.tdReason, a.reason || '');
    put(rc, 'title', v.tdReason, 'title', a.reason || '');
  }
  let rowCursor = 0;
  function refreshRows() {
    const n = state.views.size;
    if (n <= ALL_ROWS_UP_TO) return;
    const list = Array.from(state.views.values());
    for (let i = 0; i < ROWS_PER_UPDATE; i++) {
      rowCursor = (rowCursor + 1) % n;
      const v = list[rowCursor];
      if (!v.rowVisible) drawRow(v);
    }
  }

  function hideAgent(v) {
    if (v.hidden) return;
    v.hidden = true;
    v.g.setAttribute('display', 'none');
    v.tr.hidden = true;
    if (v.goal) { v.goal.remove(); v.goal = null; }
    if (v.pseudo) { v.pseudo.remove(); v.pseudo = null; }
  }

  function drawSelectedPath() {
    const p = el.selectedPath;
    const v = state.selected !== null ? state.views.get(state.selected) : null;
    const a = v && !v.hidden ? v.data : null;
    let pts = '';
    if (a && Array.isArray(a.path) && a.path.length) {
      const list = [a.x + ',' + (-a.y)];
      for (const q of a.path) if (isPoint(q)) list.push(q[0] + ',' + (-q[1]));
      if (list.length > 1) pts = list.join(' ');
    }
    setAttr(p, 'points', pts);
    setAttr(p, 'data-id', a ? v.id : '');
  }

  function select(id) {
    if (id !== null && !state.views.has(id)) id = null;
    const old = state.selected !== null ? state.views.get(state.selected) : null;
    if (old) {
      old.g.classList.remove('selected'); old.tr.classList.remove('selected');
      if (old.goal) old.goal.classList.remove('selected');
      if (old.trace) old.trace.classList.remove('selected');
    }
    state.selected = id;
    const v = id !== null ? state.views.get(id) : null;
    if (v) {
      v.g.classList.add('selected'); v.tr.classList.add('selected');
      if (v.goal) v.goal.classList.add('selected');
      if (v.trace) v.trace.classList.add('selected');
      el.agentsLayer.appendChild(v.g);  // draw on top
    }
    drawSelectedPath();
    renderSelection();
    document.body.classList.toggle('can-send-goal', !!v && state.view === 'live');
  }

  function renderSelection() {
    const p = el.selection;
    while (p.firstChild) p.removeChild(p.firstChild);
    if (state.selected === null) {
      p.textContent = 'No agent selected. Click a disc or a table row.';
      setText(el.hint, state.view === 'live' ? 'select an agent, then click the map to send it a goal' : '');
      return;
    }
    p.appendChild(document.createTextNode('Selected: '));
    p.appendChild(html('b', '', state.selected));
    p.appendChild(document.createTextNode(state.view === 'live'
      ? ' — click the map to send it a goal (Esc clears)' : ' (replay: goals cannot be sent)'));
    setText(el.hint, state.view === 'live' ? 'click the map to set the goal of ' + short(state.selected, 24) : '');
  }

  // ---------------------------------------------------------------- live

  function setConnection(s, detail) {
    state.connection = s;
    const c = el.connection;
    setText(c, s);
    c.className = 'state-' + s;
    setAttr(c, 'title', detail || s);
  }

  function startLive() {
    state.view = 'live';
    document.body.dataset.view = 'live';
    setConnection('connecting');
    renderSelection();
    loadLiveWorld(0);
    fetchJSON('api/agents').then((obj) => { if (!state.sawSnapshot) applyAgents(obj, 'api/agents'); })
      .catch((e) => showError(e.message));
    fetchJSON('api/diagnostics').then((obj) => { if (!state.sawSnapshot) applyDiagnostics(obj); })
      .catch(() => { /* the stream brings them too */ });
    const q = new URLSearchParams(location.search);
    if (q.get('transport') === 'poll') {       // test and debug aid: no long-lived request (see poll)
      state.pollMs = Math.max(100, Number(q.get('interval')) || 500);
      poll();
    } else {
      openEvents();
    }
    setInterval(() => {
      if (state.view !== 'live' || state.connection !== 'live') return;
      const age = Date.now() - state.lastSnapshotAt;
      if (state.sawSnapshot && age > STALE_STREAM_MS) setConnection('disconnected', 'nothing from the daemon for ' + Math.round(age / 1000) + ' s');
    }, 1000);
  }

  function loadLiveWorld(attempt) {
    fetchJSON('api/world').then((obj) => {
      if (state.view !== 'live') return;
      setWorld(parseWorld(obj, 'api/world'));
      if (state.sawSnapshot || state.views.size) markReady();
    }).catch((e) => {
      if (state.view !== 'live') return;
      state.worldFailed = true;               // ready without walls once agents are there
      if (state.views.size) markReady();
      if (attempt === 0) showError(e.message + ' (retrying)');
      setTimeout(() => loadLiveWorld(attempt + 1), Math.min(10000, 1000 * (attempt + 1)));
    });
  }

  function openEvents() {
    if (state.view !== 'live') return;
    if (typeof EventSource !== 'function') { showError('this browser has no EventSource: polling instead'); poll(); return; }
    const es = new EventSource('api/events');
    state.es = es;
    let hadError = false;
    es.addEventListener('open', () => {
      setConnection('live');
      if (hadError) loadLiveWorld(1);  // the daemon may have restarted with another world
    });
    es.addEventListener('snapshot', onSnapshot);
    es.addEventListener('message', onSnapshot);   // the same payload without an event name
    // a named keep-alive ('event: ping'), unlike an SSE comment, is visible here: the stream is
    // alive even when the daemon has nothing new
    es.addEventListener('ping', () => { state.lastSnapshotAt = Date.now(); if (state.connection !== 'live') setConnection('live'); });
    es.addEventListener('error', () => {
      hadError = true;
      setConnection('disconnected', 'event stream lost; reconnecting');
      if (es.readyState === 2) {               // CLOSED: the browser gave up (e.g. HTTP error); retry ourselves
        es.close();
        if (state.es === es) state.es = null;
        setTimeout(openEvents, 3000);
      }
    });
  }

  // ?transport=poll: GET api/agents and api/diagnostics every ?interval= ms (default 500) instead of
  // the event stream. Headless Chromium's --virtual-time-budget waits while any request is open,
  // so with an open EventSource --dump-dom / --screenshot never return; polling lets them.
  function poll() {
    if (state.view !== 'live') return;
    fetchJSON('api/agents', 4000).then((a) => {
      applyAgents(a, 'api/agents'); state.sawSnapshot = true; state.lastSnapshotAt = Date.now(); setConnection('live');
      return fetchJSON('api/diagnostics', 4000).then(applyDiagnostics);
    }).catch((e) => { setConnection('disconnected', e.message); })
      .then(() => setTimeout(poll, state.pollMs || 500));
  }

  function onSnapshot(ev) {
    if (state.view !== 'live') return;
    let obj;
    try { obj = JSON.parse(ev.data); } catch (e) {
      showError('malformed snapshot from api/events (' + e.message + '): ' + short(ev.data, 80));
      return;
    }
    if (!obj || typeof obj !== 'object') { showError('malformed snapshot from api/events: not an object'); return; }
    state.sawSnapshot = true;
    state.lastSnapshotAt = Date.now();
    if (state.connection !== 'live') setConnection('live');
    if (obj.agents !== undefined) applyAgents(obj.agents, 'snapshot');
    if (obj.diagnostics !== undefined) applyDiagnostics(obj.diagnostics);
  }

  function applyAgents(obj, source) {
    if (!obj || !Array.isArray(obj.agents)) { showError(source + ': no "agents" list'); return; }
    if (isNum(obj.tick)) state.lastTick = obj.tick;
    setText(el.clock, (isNum(obj.tick) ? 'tick ' + obj.tick : '') + (isNum(obj.time) ? ' · t = ' + obj.time.toFixed(2) + ' s' : ''));
    const seen = new Set();
    let grow = null;
    for (let i = 0; i < obj.agents.length; i++) {
      const a = obj.agents[i];
      if (!a || typeof a !== 'object' || typeof a.id !== 'string' || a.id === '') { showError(source + ': agent entry ' + i + ' has no id, skipped'); continue; }
      if (!isNum(a.x) || !isNum(a.y)) { showError(source + ': agent ' + short(a.id, 40) + ' has no valid position, skipped'); continue; }
      if (seen.has(a.id)) { showError(source + ': agent ' + short(a.id, 40) + ' listed twice'); continue; }
      seen.add(a.id);
      const radius = isNum(a.radius) && a.radius > 0 ? a.radius : DEFAULT_RADIUS;
      if (!state.world || !state.world.bounds) grow = growBounds(grow, a.x, a.y, radius);
      drawAgent(viewFor(a.id), {
        x: a.x, y: a.y,
        vx: isNum(a.vx) ? a.vx : 0, vy: isNum(a.vy) ? a.vy : 0,
        radius: radius,
        mode: typeof a.mode === 'string' ? a.mode : '',
        goal: isPoint(a.goal) ? a.goal : null,
        pseudo_goal: isPoint(a.pseudo_goal) ? a.pseudo_goal : null,
        reason: typeof a.reason === 'string' ? a.reason : '',
        path: Array.isArray(a.path) ? a.path : null,
      });
    }
    for (const v of Array.from(state.views.values())) if (!seen.has(v.id)) removeView(v);
    sortRows();
    refreshRows();
    if (grow) {                       // no world bounds yet: show what the agents span (growing only)
      const b = state.viewBounds ? Object.assign({}, state.viewBounds) : null;
      setViewBounds(b ? growBounds(growBounds(b, grow.minx, grow.miny, 0), grow.maxx, grow.maxy, 0) : grow);
    }
    if (state.world || state.worldFailed) markReady();
  }

  function applyDiagnostics(d) {
    if (!d || typeof d !== 'object') { showError('malformed diagnostics'); return; }
    for (const span of el.diagnostics.querySelectorAll('span[data-field]')) {
      const f = span.dataset.field;
      const v = d[f];
      let text = '–';
      if (typeof v === 'boolean') text = v ? 'yes' : 'no';
      else if (isNum(v)) {
        if (/_ms$/.test(f)) text = v.toFixed(2);
        else if (f === 'on_time_ratio') text = v.toFixed(3);
        else text = Number.isInteger(v) ? String(v) : v.toFixed(3);
      } else if (typeof v === 'string') text = v;
      setText(span, text);
      span.dataset.value = v === undefined ? '' : String(v);
      const warn = (f === 'stale_agents' || f === 'fallbacks' || f === 'overruns' || f === 'violations' || f === 'violations_active' || f === 'tasks_stalled' || f.startsWith('refused_')) ? isNum(v) && v > 0
        : f === 'on_time_ratio' ? isNum(v) && v < 0.95
        : f === 'secured' ? v === false : false;
      span.classList.toggle('warn', warn);
    }
  }

  // ---------------------------------------------------------------- goals

  function tokenValue() { return el.token.value.trim(); }

  // POSTs `body` (JSON) to `path` with the token; resolves to the server's JSON reply
  // {accepted, reason, ...} with http_status, or to why it was not sent.
  async function postWithToken(path, body, what) {
    const token = tokenValue();
    if (!token) return { accepted: false, reason: 'no API token: enter it in the panel (or open the page with #token=...) to send ' + what, http_status: 0 };
    if (!/^[\x21-\x7e]+$/.test(token)) return { accepted: false, reason: 'the token has characters an HTTP header cannot carry', http_status: 0 };
    const ctrl = typeof AbortController === 'function' ? new AbortController() : null;
    const timer = ctrl ? setTimeout(() => ctrl.abort(), GOAL_TIMEOUT_MS) : 0;
    try {
      const res = await fetch(path, {
        method: 'POST',
        cache: 'no-store',
        credentials: 'same-origin',
        headers: { 'Content-Type': 'application/json', 'Authorization': 'Bearer ' + token },
        body: JSON.stringify(body),
        signal: ctrl ? ctrl.signal : undefined,
      });
      const text = await res.text();
      let reply = null;
      try { reply = JSON.parse(text); } catch (e) { /* not JSON */ }
      if (!reply || typeof reply !== 'object' || Array.isArray(reply)) {
        reply = { accepted: false, reason: 'HTTP ' + res.status + (res.statusText ? ' ' + res.statusText : '') + ': ' + (short(text.trim(), 200) || 'empty reply') };
      } else if (typeof reply.reason !== 'string') {
        reply.reason = res.ok ? (reply.accepted === true ? 'accepted' : 'not accepted') : 'HTTP ' + res.status;
      }
      if (!res.ok && reply.accepted === true) reply.accepted = false;
      reply.http_status = res.status;
      return reply;
    } catch (e) {
      const reason = e && e.name === 'AbortError' ? 'no answer from the server within ' + GOAL_TIMEOUT_MS / 1000 + ' s' : 'network error: ' + (e && e.message ? e.message : e);
      return { accepted: false, reason: reason, http_status: 0 };
    } finally {
      clearTimeout(timer);
    }
  }

  async function sendGoal(agentId, x, y) {
    if (typeof agentId !== 'string' || agentId === '') return { accepted: false, reason: 'no agent given', http_status: 0 };
    x = Number(x); y = Number(y);
    if (!isNum(x) || !isNum(y)) return { accepted: false, reason: 'the goal must be two finite numbers', http_status: 0 };
    return postWithToken('api/goal', { agent: agentId, x: x, y: y }, 'goals');
  }

  function showReply(out, reply) {
    const ok = reply.accepted === true;
    out.className = ok ? 'accepted' : 'rejected';
    out.textContent = (ok ? 'accepted: ' : (reply.http_status ? 'rejected (' + reply.http_status + '): ' : 'not sent: ')) + reply.reason;
  }

  // sendGoal with its reply shown in #goal-result
  async function sendGoalShown(agentId, x, y) {
    const out = el.goalResult;
    out.className = 'pending';
    out.textContent = 'sending goal (' + Number(x).toFixed(2) + ', ' + Number(y).toFixed(2) + ') to ' + short(agentId, 40) + '…';
    const reply = await sendGoal(agentId, x, y);
    showReply(out, reply);
    return reply;
  }

  // ---------------------------------------------------------------- tasks

  // One stop per line: "x, y" or "x, y, dwell" (metres, metres, seconds).
  function parseStops(text) {
    const stops = [];
    const lines = String(text).split('\n').map((l) => l.trim()).filter((l) => l !== '');
    for (let k = 0; k < lines.length; ++k) {
      const parts = lines[k].split(/[\s,]+/).filter((p) => p !== '').map(Number);
      if (parts.length < 2 || parts.length > 3 || !parts.every(isNum))
        return { error: 'stop ' + (k + 1) + ': "' + short(lines[k], 40) + '" is not x, y or x, y, dwell' };
      stops.push(parts);
    }
    if (!stops.length) return { error: 'a task needs at least one stop (x, y per line)' };
    if (stops.length > 100) return { error: 'a task has at most 100 stops' };
    return { stops: stops };
  }

  async function addTask(ev) {
    if (ev) ev.preventDefault();
    const parsed = parseStops(el.taskStops.value);
    if (parsed.error) { showReply(el.taskResult, { accepted: false, reason: parsed.error, http_status: 0 }); return null; }
    const body = { stops: parsed.stops, repeat: el.taskRepeat.checked };
    if (el.taskId.value.trim()) body.id = el.taskId.value.trim();
    if (el.taskAgent.value.trim()) body.agent = el.taskAgent.value.trim();
    el.taskResult.className = 'pending';
    el.taskResult.textContent = 'sending the task…';
    const reply = await postWithToken('api/tasks', body, 'tasks');
    showReply(el.taskResult, reply);
    refreshTasks();
    return reply;
  }

  async function cancelTask(id) {
    const reply = await postWithToken('api/tasks/' + encodeURIComponent(id) + '/cancel', {}, 'tasks');
    showReply(el.taskResult, reply);
    refreshTasks();
    return reply;
  }

  async function refreshTasks() {
    let list = null;
    try {
      const res = await fetch('api/tasks', { cache: 'no-store' });
      if (res.ok) list = await res.json();
    } catch (e) { /* the next refresh tries again */ }
    if (!Array.isArray(list)) return;
    const body = el.tasksBody;
    while (body.firstChild) body.removeChild(body.firstChild);
    setText(el.taskCount, '(' + list.length + ')');
    for (const t of list.slice().reverse()) {
      if (!t || typeof t.id !== 'string') continue;
      const tr = html('tr');
      tr.dataset.id = t.id;
      tr.appendChild(html('td', '', short(t.id, 24)));
      tr.appendChild(html('td', t.stalled ? 'stalled' : '', String(t.state) + (t.stalled ? ' (no progress)' : '')));
      tr.appendChild(html('td', '', t.agent ? short(t.agent, 16) : '–'));
      tr.appendChild(html('td', 'num', t.stop + '/' + t.stops + (t.repeat ? ' ×' + t.laps : '')));
      tr.appendChild(html('td', '', short(t.reason || '', 80)));
      const td = html('td');
      if (t.state === 'queued' || t.state === 'active') {
        const b = html('button', 'cancel', 'cancel');
        b.type = 'button';
        b.addEventListener('click', () => cancelTask(t.id));
        td.appendChild(b);
      }
      tr.appendChild(td);
      body.appendChild(tr);
    }
  }

  function mapPoint(ev) {
    const p = boxPoint(ev.clientX, ev.clientY);
    return p ? [p.x, -p.y] : null;
  }

  function onMapClick(ev) {
    if (state.panned) { state.panned = false; return; }
    const g = ev.target.closest ? ev.target.closest('.agent') : null;
    if (g) {
      select(g.getAttribute('data-id'));
      const v = state.views.get(state.selected);
      if (v && v.tr.scrollIntoView) v.tr.scrollIntoView({ block: 'nearest' });
      return;
    }
    if (state.view !== 'live') return;
    if (state.selected === null) {
      el.goalResult.className = 'rejected';
      el.goalResult.textContent = 'select an agent first (click its disc or its table row), then click its goal on the map';
      return;
    }
    const p = mapPoint(ev);
    if (!p) return;
    if (!tokenValue()) {
      el.goalResult.className = 'rejected';
      el.goalResult.textContent = 'no API token: enter it above (or open the page with #token=...) to send goals';
      el.token.focus();
      return;
    }
    const mark = svg('circle', { class: 'click-mark', cx: p[0], cy: -p[1], r: 6 / state.scale });
    el.overlay.appendChild(mark);
    setTimeout(() => mark.remove(), 1500);
    sendGoalShown(state.selected, +p[0].toFixed(4), +p[1].toFixed(4));
  }

  function initToken() {
    let fromHash = null;
    if (location.hash.length > 1) {
      const params = new URLSearchParams(location.hash.slice(1));
      if (params.has('token')) {
        fromHash = params.get('token');
        params.delete('token');
        // keep the token out of the address bar and the history
        const rest = params.toString();
        try { history.replaceState(null, '', location.pathname + location.search + (rest ? '#' + rest : '')); } catch (e) { /* ignore */ }
      }
    }
    let stored = null;
    try { stored = sessionStorage.getItem(TOKEN_KEY); } catch (e) { /* storage disabled */ }
    const token = fromHash !== null ? fromHash : stored;
    if (token) el.token.value = token;
    const remember = () => { try { sessionStorage.setItem(TOKEN_KEY, el.token.value); } catch (e) { /* ignore */ } };
    if (fromHash !== null) remember();
    el.token.addEventListener('input', remember);
    el.token.form.addEventListener('submit', (ev) => ev.preventDefault());
  }

  // ---------------------------------------------------------------- CSV

  // Calls onRecord(fields, lineNumber, error) per record (RFC 4180: "" escapes, quoted fields
  // may hold commas and newlines). A record with a broken quote is reported and parsing
  // resumes at the next line. Blank lines are skipped.
  // expectedFields(): the field count a record must have (0 = any); a quoted field that runs
  // over several lines into a record of the wrong size is taken as a broken quote on its first
  // line, so that one stray quote does not swallow the lines after it.
  function parseCsv(text, onRecord, expectedFields) {
    const n = text.length;
    let pos = text.charCodeAt(0) === 0xfeff ? 1 : 0;
    let line = 1;
    while (pos < n) {
      let nl = text.indexOf('\n', pos);
      if (nl < 0) nl = n;
      let end = nl;
      if (end > pos && text.charCodeAt(end - 1) === 13) end--;
      const s = text.slice(pos, end);
      if (s.indexOf('"') < 0) {
        if (s.length) onRecord(s.split(','), line, null);
        pos = nl + 1; line++;
        continue;
      }
      let r = parseQuotedRecord(text, pos, nl);
      const want = expectedFields ? expectedFields() : 0;
      if (r.lines > 1 && r.fields && (r.error || (want && r.fields.length !== want))) {
        r = { fields: null, next: nl + 1, lines: 1, error: 'unbalanced quote' };
      }
      onRecord(r.fields, line, r.error);
      line += r.lines; pos = r.next;
    }
  }

  function parseQuotedRecord(text, pos, firstNl) {
    const n = text.length;
    const fields = [];
    let field = '', i = pos, lines = 1, quoted = false, afterQuote = false, error = null;
    while (i < n) {
      const c = text.charCodeAt(i);
      if (quoted) {
        if (c === 34) {
          if (text.charCodeAt(i + 1) === 34) { field += '"'; i += 2; continue; }
          quoted = false; afterQuote = true; i++; continue;
        }
        if (c === 10) lines++;
        field += text[i]; i++;
        continue;
      }
      if (c === 44) { fields.push(field); field = ''; afterQuote = false; i++; continue; }
      if (c === 10 || c === 13) {
        fields.push(field);
        if (c === 13 && text.charCodeAt(i + 1) === 10) i++;
        return { fields, next: i + 1, lines, error };
      }
      if (c === 34) {
        if (field === '' && !afterQuote) { quoted = true; i++; continue; }
        error = error || 'stray quote in an unquoted field';
      } else if (afterQuote) {
        error = error || 'text after a closing quote';
      }
      field += text[i]; i++;
    }
    if (quoted) return { fields: null, next: firstNl + 1, lines: 1, error: 'unterminated quoted field' };
    fields.push(field);
    return { fields, next: n, lines, error };
  }

  // CSV text -> replay data: {ids, times, nT, nA, pos (Float64Array nT*nA*4: x, y, vx, vy; NaN = absent),
  //                           modes (Uint8Array nT*nA: 0 = none, k = MODE_NAMES[k-1]), modeNames, bad}
  function parseTrajectory(text, source) {
    let header = null, col = null;
    const bad = [];
    let badCount = 0;
    const note = (line, msg) => { badCount++; if (bad.length < 5) bad.push('line ' + line + ': ' + msg); };
    const ids = [], idIndex = new Map();
    const modeNames = MODES.slice(), modeIndex = new Map(MODES.map((m, i) => [m, i + 1]));
    const rowKey = [], rowAgent = [], rowLine = [], rowVals = [], rowMode = [];
    const timeOfKey = new Map();
    parseCsv(text, (fields, line, error) => {
      if (header === null) {
        if (!fields) { note(line, error); return; }
        header = fields.map((f) => f.trim().toLowerCase());
        col = {};
        header.forEach((h, i) => { if (!(h in col)) col[h] = i; });
        return;
      }
      if (!fields) { note(line, error); return; }
      if (error) { note(line, error); return; }
      if (fields.length !== header.length) { note(line, 'expected ' + header.length + ' fields, got ' + fields.length); return; }
      const id = fields[col.agent];
      const t = num(fields[col.t]), x = num(fields[col.x]), y = num(fields[col.y]);
      if (id === '') { note(line, 'empty agent id'); return; }
      if (!isNum(t) || t < 0) { note(line, 'bad time "' + short(fields[col.t], 20) + '"'); return; }
      if (!isNum(x) || !isNum(y)) { note(line, 'bad position'); return; }
      let vx = col.vx !== undefined ? num(fields[col.vx]) : 0;
      let vy = col.vy !== undefined ? num(fields[col.vy]) : 0;
      if (!isNum(vx)) vx = 0;
      if (!isNum(vy)) vy = 0;
      const m = col.mode !== undefined ? fields[col.mode].trim() : '';
      let mi = 0;
      if (m !== '') {
        mi = modeIndex.get(m);
        if (mi === undefined) {
          if (modeNames.length >= 250) { note(line, 'too many distinct modes'); return; }
          modeNames.push(m); mi = modeNames.length; modeIndex.set(m, mi);
        }
      }
      let ai = idIndex.get(id);
      if (ai === undefined) { ai = ids.length; ids.push(id); idIndex.set(id, ai); }
      const key = Math.round(t * 1e6);
      if (!timeOfKey.has(key)) timeOfKey.set(key, t);
      rowKey.push(key); rowAgent.push(ai); rowLine.push(line); rowVals.push(x, y, vx, vy); rowMode.push(mi);
    }, () => (header ? header.length : 0));
    if (header === null) throw new Error(source + ': empty CSV');
    for (const need of ['t', 'agent', 'x', 'y']) {
      if (col[need] === undefined) throw new Error(source + ': the CSV header has no "' + need + '" column (header: ' + short(header.join(','), 120) + ')');
    }
    const keys = Array.from(timeOfKey.keys()).sort((a, b) => a - b);
    const tickOfKey = new Map(keys.map((k, i) => [k, i]));
    const nT = keys.length, nA = ids.length;
    if (!nT) throw new Error(source + ': no valid rows' + (bad.length ? ' (' + bad[0] + ')' : ''));
    const pos = new Float64Array(nT * nA * 4).fill(NaN);
    const modes = new Uint8Array(nT * nA);
    for (let r = 0; r < rowKey.length; r++) {
      const k = tickOfKey.get(rowKey[r]), a = rowAgent[r], o = (k * nA + a) * 4;
      if (!Number.isNaN(pos[o])) note(rowLine[r], 'second row for agent ' + short(ids[a], 30) + ' at t = ' + timeOfKey.get(rowKey[r]) + ' (later one kept)');
      pos[o] = rowVals[4 * r]; pos[o + 1] = rowVals[4 * r + 1]; pos[o + 2] = rowVals[4 * r + 2]; pos[o + 3] = rowVals[4 * r + 3];
      modes[k * nA + a] = rowMode[r];
    }
    // an empty mode cell (the last tick of a recording) keeps the agent's previous mode
    for (let a = 0; a < nA; a++) {
      let last = 0;
      for (let k = 0; k < nT; k++) {
        const i = k * nA + a;
        if (modes[i]) last = modes[i];
        else if (!Number.isNaN(pos[i * 4])) modes[i] = last;
      }
    }
    if (badCount) {
      showError(source + ': ' + badCount + ' malformed line' + (badCount > 1 ? 's' : '') + ' skipped — ' + bad.join('; ') + (badCount > bad.length ? '; …' : ''));
    }
    return { ids, times: keys.map((k) => timeOfKey.get(k)), nT, nA, pos, modes, modeNames, badCount };
  }

  // ---------------------------------------------------------------- replay

  function buildReplay(traj, world) {
    // bounds: the world's, else the data's (and the walls')
    let b = world && world.bounds ? Object.assign({}, world.bounds) : null;
    if (!b) {
      for (let i = 0; i < traj.nT * traj.nA; i++) {
        const x = traj.pos[4 * i], y = traj.pos[4 * i + 1];
        if (!Number.isNaN(x)) b = growBounds(b, x, y, DEFAULT_RADIUS * 2);
      }
      if (world) for (const poly of world.walls) for (const p of poly) b = growBounds(b, p[0], p[1], 0);
    }
    const span = Math.max(b.maxx - b.minx, b.maxy - b.miny) || 1;
    const eps = span / 2000;
    // traces: one polyline per agent (decimated), revealed up to tick k by a dash of length cum[k]
    const traces = [];
    for (let a = 0; a < traj.nA; a++) {
      const cum = new Float64Array(traj.nT);
      const pts = [];
      let lx = NaN, ly = NaN, acc = 0, prev = 0;
      for (let k = 0; k < traj.nT; k++) {
        const o = (k * traj.nA + a) * 4, x = traj.pos[o], y = traj.pos[o + 1];
        if (Number.isNaN(x)) { cum[k] = prev; continue; }
        if (Number.isNaN(lx)) { pts.push(x.toFixed(4) + ',' + (-y).toFixed(4)); lx = x; ly = y; cum[k] = acc; prev = acc; continue; }
        const d = Math.hypot(x - lx, y - ly);
        if (d >= eps) { acc += d; pts.push(x.toFixed(4) + ',' + (-y).toFixed(4)); lx = x; ly = y; cum[k] = acc; }
        else cum[k] = acc + d;
        prev = cum[k];
      }
      traces.push({ points: pts.join(' '), cum, total: acc });
    }
    return Object.assign({}, traj, { world, bounds: b, traces, tick: -1, playing: false, simTime: 0, lastFrame: 0 });
  }

  function enterReplay(traj, world, label) {
    // stop live updates
    state.view = 'replay';
    document.body.dataset.view = 'replay';
    if (state.es) { state.es.close(); state.es = null; }
    setConnection('replay', 'replay of ' + label);
    el.liveLink.hidden = false;
    setText($('goal-title'), 'Selection');
    clearViews();
    const layer = el.tracesLayer;
    while (layer.firstChild) layer.removeChild(layer.firstChild);
    const w = world || { name: '', dt: NaN, bounds: null, walls: [], agents: new Map() };
    const rp = buildReplay(traj, world);
    state.replay = rp;
    setWorld(Object.assign({}, w, { bounds: rp.bounds }));
    setText(el.worldName, (w.name ? 'world: ' + w.name + ' · ' : '') + 'replay: ' + label);
    for (let a = 0; a < rp.nA; a++) {
      const v = viewFor(rp.ids[a]);
      v.trace = svg('polyline', { class: 'trace', 'data-id': rp.ids[a], points: rp.traces[a].points, 'stroke-dasharray': '0 ' + (rp.traces[a].total + 1) });
      layer.appendChild(v.trace);
    }
    sortRows();
    el.replayControls.hidden = false;
    el.slider.max = String(rp.nT - 1);
    el.slider.value = '0';
    pause();
    applyDiagnostics({});
    seek(0);
    renderSelection();
    markReady();
  }

  function renderTick(k) {
    const rp = state.replay;
    rp.tick = k;
    const world = rp.world;
    for (let a = 0; a < rp.nA; a++) {
      const id = rp.ids[a];
      const v = state.views.get(id);
      if (!v) continue;
      const o = (k * rp.nA + a) * 4;
      const tr = rp.traces[a];
      setAttr(v.trace, 'stroke-dasharray', tr.cum[k].toFixed(4) + ' ' + (tr.total + 1).toFixed(4));
      if (Number.isNaN(rp.pos[o])) { hideAgent(v); continue; }
      const spec = world ? world.agents.get(id) : undefined;
      const mi = rp.modes[k * rp.nA + a];
      drawAgent(v, {
        x: rp.pos[o], y: rp.pos[o + 1], vx: rp.pos[o + 2], vy: rp.pos[o + 3],
        radius: spec ? spec.radius : DEFAULT_RADIUS,
        mode: mi ? rp.modeNames[mi - 1] : '',
        goal: spec ? spec.goal : null,
        pseudo_goal: null, reason: '', path: null,
      });
    }
    refreshRows();
    const t = rp.times[k], tEnd = rp.times[rp.nT - 1];
    setText(el.time, 't = ' + t.toFixed(2) + ' / ' + tEnd.toFixed(2) + ' s · tick ' + k + ' / ' + (rp.nT - 1));
    setText(el.clock, 'tick ' + k + ' · t = ' + t.toFixed(2) + ' s');
    if (el.slider.value !== String(k)) el.slider.value = String(k);
    const tickSpan = el.diagnostics.querySelector('span[data-field="tick"]');
    setText(tickSpan, String(k));
    tickSpan.dataset.value = String(k);
  }

  function seek(tick) {
    const rp = state.replay;
    if (!rp) return null;
    let k = Math.round(Number(tick));
    if (!Number.isFinite(k)) k = 0;
    k = Math.max(0, Math.min(rp.nT - 1, k));
    rp.simTime = rp.times[k];
    renderTick(k);
    return k;
  }

  function tickAtTime(t) {
    const times = state.replay.times;
    let lo = 0, hi = times.length - 1;
    if (t >= times[hi]) return hi;
    while (lo < hi) {               // last k with times[k] <= t
      const mid = (lo + hi + 1) >> 1;
      if (times[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  function play() {
    const rp = state.replay;
    if (!rp || rp.playing) return;
    if (rp.tick >= rp.nT - 1) seek(0);
    rp.playing = true;
    rp.lastFrame = performance.now();
    el.play.textContent = 'Pause';
    el.play.setAttribute('aria-label', 'pause');
    requestAnimationFrame(frame);
  }
  function pause() {
    const rp = state.replay;
    if (rp) rp.playing = false;
    el.play.textContent = 'Play';
    el.play.setAttribute('aria-label', 'play');
  }
  function frame(now) {
    const rp = state.replay;
    if (!rp || !rp.playing) return;
    const speed = Number(el.speed.value) || 1;
    rp.simTime += Math.max(0, Math.min(0.25, (now - rp.lastFrame) / 1000)) * speed;
    rp.lastFrame = now;
    const k = tickAtTime(rp.simTime);
    if (k !== rp.tick) renderTick(k);
    if (k >= rp.nT - 1) { pause(); return; }
    requestAnimationFrame(frame);
  }

  async function loadNamedRun(name) {
    const base = 'api/runs/' + encodeURIComponent(name) + '/';
    setConnection('replay', 'loading ' + name);
    document.body.dataset.view = 'replay';
    state.view = 'replay';
    el.liveLink.hidden = false;
    setText(el.worldName, 'replay: ' + name + ' (loading)');
    const [worldRes, csvRes] = await Promise.all([
      fetchJSON(base + 'world.json', 15000).then((v) => ({ ok: true, v }), (e) => ({ ok: false, e })),
      fetchText(base + 'trajectory.csv', 60000).then((v) => ({ ok: true, v }), (e) => ({ ok: false, e })),
    ]);
    let world = null;
    if (worldRes.ok) world = parseWorld(worldRes.v, name + '/world.json');
    else {
      showError(worldRes.e.message);
      world = await liveWorldOrNull();
    }
    if (!csvRes.ok) { showError(csvRes.e.message); setText(el.worldName, 'replay: ' + name + ' (not loaded)'); markReady(); return; }
    let traj;
    try { traj = parseTrajectory(csvRes.v, name + '/trajectory.csv'); } catch (e) { showError(e.message); markReady(); return; }
    enterReplay(traj, world, name);
  }

  async function liveWorldOrNull() {
    try { return parseWorld(await fetchJSON('api/world', 3000), 'api/world'); } catch (e) { return null; }
  }

  async function loadLocalFiles(files) {
    const list = Array.from(files || []);
    if (!list.length) return;
    const csvFiles = list.filter((f) => /\.csv$/i.test(f.name) || f.type === 'text/csv');
    const jsonFiles = list.filter((f) => /\.json$/i.test(f.name) || f.type === 'application/json');
    if (!csvFiles.length) { showError('pick a trajectory CSV (and optionally its world JSON)'); return; }
    if (csvFiles.length > 1) showError('several CSV files picked: replaying ' + csvFiles[0].name);
    let world = null;
    for (const f of jsonFiles) {
      let obj;
      try { obj = JSON.parse(await f.text()); } catch (e) { showError(f.name + ': malformed JSON (' + e.message + ')'); continue; }
      if (!looksLikeWorld(obj)) { showError(f.name + ': not a world JSON (no bounds or walls), ignored'); continue; }
      world = parseWorld(obj, f.name);
      break;
    }
    if (!world) world = await liveWorldOrNull();
    let traj;
    try { traj = parseTrajectory(await csvFiles[0].text(), csvFiles[0].name); } catch (e) { showError(e.message); return; }
    enterReplay(traj, world, csvFiles[0].name);
  }

  async function loadRuns(current) {
    let obj;
    try { obj = await fetchJSON('api/runs', 5000); } catch (e) { return; }   // optional endpoint
    if (!obj || !Array.isArray(obj.runs)) { showError('api/runs: no "runs" list'); return; }
    const ul = el.runs;
    while (ul.firstChild) ul.removeChild(ul.firstChild);
    const names = obj.runs.filter((r) => typeof r === 'string' && r !== '');
    if (!names.length) { ul.appendChild(html('li', 'muted', 'no recorded runs')); return; }
    for (const name of names) {
      const li = html('li');
      const a = html('a', name === current ? 'current' : '', name);
      a.href = '?replay=' + encodeURIComponent(name);
      li.appendChild(a);
      ul.appendChild(li);
    }
  }

  // ---------------------------------------------------------------- start

  function init() {
    for (const [k, id] of Object.entries({
      map: 'map', grid: 'layer-grid', bounds: 'bounds', walls: 'layer-walls', tracesLayer: 'layer-traces',
      selectedPath: 'selected-path', goalsLayer: 'layer-goals', agentsLayer: 'layer-agents', overlay: 'layer-overlay',
      error: 'error', connection: 'connection', worldName: 'world-name', clock: 'clock', liveLink: 'live-link',
      diagnostics: 'diagnostics', agentCount: 'agent-count', selection: 'selection', token: 'token',
      goalResult: 'goal-result', taskForm: 'task-form', taskStops: 'task-stops', taskId: 'task-id',
      taskAgent: 'task-agent', taskRepeat: 'task-repeat', taskResult: 'task-result', taskCount: 'task-count',
      runs: 'runs', files: 'replay-files', replayControls: 'replay-controls',
      play: 'play', slider: 'time-slider', speed: 'speed', time: 'time', cursor: 'cursor', hint: 'hint',
    })) el[k] = $(id);
    el.agentsBody = $('agents').tBodies[0];
    el.tasksBody = $('tasks').tBodies[0];
    el.taskForm.addEventListener('submit', addTask);
    if (typeof IntersectionObserver === 'function') {
      rowObserver = new IntersectionObserver((entries) => {
        for (const e of entries) {
          const v = state.views.get(e.target.dataset.id);
          if (!v || v.tr !== e.target) continue;
          v.rowVisible = e.isIntersecting;
          if (e.isIntersecting) drawRow(v);
        }
      }, { root: $('agents-scroll'), rootMargin: '300px 0px' });
    }

    // marker shapes shared by all goals / pseudo-goals (sized in restyle)
    const defs = svg('defs');
    el.symGoal = svg('path', { id: 'sym-goal', class: 'sym-goal-shape' });
    el.symPseudo = svg('path', { id: 'sym-pseudo', class: 'sym-pseudo-shape' });
    defs.appendChild(el.symGoal); defs.appendChild(el.symPseudo);
    el.map.insertBefore(defs, el.map.firstChild);

    el.map.addEventListener('click', onMapClick);
    el.map.addEventListener('wheel', onWheel, { passive: false });
    el.map.addEventListener('pointerdown', onPointerDown);
    el.map.addEventListener('pointermove', onPointerMove);
    el.map.addEventListener('pointerup', onPointerUp);
    el.map.addEventListener('pointercancel', onPointerUp);
    $('zoom-in').addEventListener('click', () => zoomBy(1 / 1.5));
    $('zoom-out').addEventListener('click', () => zoomBy(1.5));
    $('zoom-fit').addEventListener('click', fitView);
    el.map.addEventListener('mousemove', (ev) => {
      const p = mapPoint(ev);
      if (p) setText(el.cursor, 'x ' + p[0].toFixed(2) + '  y ' + p[1].toFixed(2));
    });
    el.map.addEventListener('mouseleave', () => setText(el.cursor, ''));
    el.agentsBody.addEventListener('click', (ev) => {
      const tr = ev.target.closest('tr');
      if (tr && tr.dataset.id !== undefined) select(tr.dataset.id);
    });
    document.addEventListener('keydown', (ev) => {
      const typing = ev.target && /^(INPUT|SELECT|TEXTAREA)$/.test(ev.target.tagName) && ev.target.type !== 'range';
      if (ev.key === 'Escape') select(null);
      else if (!typing && (ev.key === '+' || ev.key === '=')) zoomBy(1 / 1.5);
      else if (!typing && ev.key === '-') zoomBy(1.5);
      else if (!typing && ev.key === '0') fitView();
      else if (ev.key === ' ' && !typing && state.replay && state.view === 'replay') {
        ev.preventDefault();
        if (state.replay.playing) pause(); else play();
      }
    });
    el.play.addEventListener('click', () => { if (state.replay && state.replay.playing) pause(); else play(); });
    el.slider.addEventListener('input', () => { seek(Number(el.slider.value)); });
    el.files.addEventListener('change', () => { loadLocalFiles(el.files.files).catch((e) => showError(String(e && e.message || e))); });
    if (typeof ResizeObserver === 'function') new ResizeObserver(() => restyle()).observe(el.map);
    else window.addEventListener('resize', restyle);

    initToken();
    restyle();

    const query = new URLSearchParams(location.search);
    const replayName = query.get('replay');
    if (replayName) {
      loadNamedRun(replayName).then(() => {          // ?replay=NAME&tick=K opens at tick K
        if (query.has('tick') && state.replay) seek(Number(query.get('tick')));
      }).catch((e) => { showError(String(e && e.message || e)); markReady(); });
      loadRuns(replayName);
    } else {
      startLive();
      loadRuns(null);
      refreshTasks();
      setInterval(refreshTasks, 2000);
    }
  }

  window.fleetView = {
    sendGoal: (agentId, x, y) => sendGoalShown(agentId, x, y),
    addTask: () => addTask(null),
    cancelTask: (id) => cancelTask(String(id)),
    refreshTasks: refreshTasks,
    seek: seek,
    viewBox: () => (state.box || state.fitBox || []).slice(),
    zoomBy: zoomBy,
    fitView: fitView,
    // the world point (metres) under a client position
    worldAt: (clientX, clientY) => { const p = boxPoint(clientX, clientY); return p ? [p.x, -p.y] : null; },
    replayTicks: () => (state.replay ? state.replay.nT : 0),
    replayTime: () => (state.replay && state.replay.tick >= 0 ? state.replay.times[state.replay.tick] : null),
    play: play,
    pause: pause,
    select: (id) => { select(id === null || id === undefined ? null : String(id)); return state.selected; },
    selected: () => state.selected,
    mode: () => state.view,
    ready: ready,
    loadReplay: (csvText, worldObj, label) => {
      const world = worldObj ? parseWorld(worldObj, 'world') : null;
      enterReplay(parseTrajectory(String(csvText), label || 'trajectory'), world, label || 'script');
      return state.replay.nT;
    },
  };

  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', init);
  else init();
})();
