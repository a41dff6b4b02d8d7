// report.html's page: renders the JSON of <script id="auvtrack-data"> (src/report/html_report.cpp)
// into the result tables, the training curves (uPlot, where the build inlined it) and the
// episode replay player. Plain browser JavaScript, no modules, no network.
(function () {
  'use strict';

  performance.mark('auvtrack-start');
  const data = JSON.parse(document.getElementById('auvtrack-data').textContent);
  performance.mark('auvtrack-parsed');
  const app = document.getElementById('app');
  const hasCharts = typeof window.uPlot === 'function';
  const palette = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#e377c2',
    '#17becf', '#bcbd22', '#7f7f7f'];

  function el(tag, attrs, ...children) {
    const node = document.createElement(tag);
    for (const [key, value] of Object.entries(attrs || {})) {
      if (value === null || value === undefined || value === false) continue;
      if (key === 'text') node.textContent = value;
      else if (key.startsWith('on')) node.addEventListener(key.slice(2), value);
      else node.setAttribute(key, value === true ? '' : value);
    }
    for (const child of children.flat()) {
      if (child === null || child === undefined) continue;
      node.append(child instanceof Node ? child : document.createTextNode(String(child)));
    }
    return node;
  }

  function fixed(value, digits) {
    return typeof value === 'number' && isFinite(value) ? value.toFixed(digits) : '–';
  }
  // "0.812 [0.790, 0.835]" of a {mean, ci95} summary.
  function withCi(summary, digits) {
    if (!summary || typeof summary !== 'object') return '–';
    const ci = Array.isArray(summary.ci95) ? summary.ci95 : [null, null];
    return fixed(summary.mean, digits) + ' [' + fixed(ci[0], digits) + ', ' + fixed(ci[1], digits) + ']';
  }
  function sortValue(summary) {
    return summary && typeof summary.mean === 'number' ? summary.mean : -Infinity;
  }
  function taskName(experiment) {
    return experiment.path || experiment.scenario_name || data.folder;
  }

  // A table whose header cells sort its rows (numbers by data-sort, text otherwise).
  function sortableTable(id, columns, rows) {
    const body = el('tbody');
    const head = el('tr');
    columns.forEach((column, index) => {
      const th = el('th', { title: column.title || 'click to sort', 'data-column': index },
        column.label);
      th.addEventListener('click', () => {
        const ascending = th.getAttribute('aria-sort') !== 'ascending';
        head.querySelectorAll('th').forEach((other) => other.removeAttribute('aria-sort'));
        th.setAttribute('aria-sort', ascending ? 'ascending' : 'descending');
        const ordered = Array.from(body.rows).sort((a, b) => {
          const x = a.cells[index], y = b.cells[index];
          const nx = parseFloat(x.dataset.sort), ny = parseFloat(y.dataset.sort);
          const cmp = !isNaN(nx) && !isNaN(ny) ? nx - ny : x.textContent.localeCompare(y.textContent);
          return ascending ? cmp : -cmp;
        });
        ordered.forEach((row) => body.append(row));
      });
      head.append(th);
    });
    for (const row of rows) {
      const tr = el('tr', row.attrs || {});
      row.cells.forEach((cell) => {
        tr.append(el('td', { 'data-sort': cell.sort, class: cell.cls }, cell.text));
      });
      body.append(tr);
    }
    return el('div', { class: 'table-wrap' },
      el('table', { id: id, class: 'sortable' }, el('thead', {}, head), body));
  }

  // ---------------------------------------------------------------------------------------
  // Header and what is missing

  function header() {
    const kindNames = { reproduce: 'reproduce experiment', suite: 'suite', sweep: 'sweep',
      robustness: 'robustness study', folder: 'results folder' };
    const parts = [el('h1', {}, 'auvtrack report: ' + data.folder),
      el('p', { class: 'meta' }, (kindNames[data.kind] || data.kind) + ' · ' +
        data.experiments.length + ' experiment' + (data.experiments.length === 1 ? '' : 's') +
        (data.date ? ' · ' + data.date : ''))];
    if (data.command) parts.push(el('p', { class: 'meta' }, el('code', {}, data.command)));
    if (data.machine) parts.push(el('p', { class: 'meta' }, data.machine));
    const missing = [];
    if (!hasCharts) {
      missing.push('Interactive charts are not available: this auvtrack was built without the ' +
        'charting library (npm was absent, or the npm registry could not be reached, when its ' +
        'build was configured). The tables, the replays and the static figures are complete.');
    }
    for (const m of data.missing || []) missing.push(m);
    for (const e of data.experiments) {
      for (const m of e.missing || []) missing.push((e.path ? e.path + ': ' : '') + m);
    }
    if (missing.length) {
      parts.push(el('section', { id: 'missing', class: 'notice' }, el('h2', {}, 'Not in this report'),
        el('ul', {}, missing.map((m) => el('li', {}, m)))));
    }
    parts.push(el('nav', {}, el('a', { href: '#results' }, 'Results'), ' · ',
      el('a', { href: '#curves' }, 'Training curves'), ' · ',
      el('a', { href: '#replays' }, 'Episode replays'), ' · ',
      el('a', { href: '#figures' }, 'Figures')));
    return parts;
  }

  // ---------------------------------------------------------------------------------------
  // Result tables

  function resultsSection() {
    const columns = [
      { label: 'Task' }, { label: 'Policy' }, { label: 'Seeds' },
      { label: 'Mean per-AUV success [95% CI]' }, { label: 'IQM' },
      { label: 'System success [95% CI]' }, { label: 'Per-AUV success' },
      { label: 'Collisions / episode [95% CI]' }, { label: 'Formation error m [95% CI]' },
      { label: 'Return [95% CI]' }];
    const rows = [];
    for (const e of data.experiments) {
      for (const a of e.algorithms) {
        const perAuv = (a.per_auv_success || []).map((s) => fixed(s.mean, 3)).join(' / ');
        rows.push({
          attrs: { 'data-task': taskName(e), 'data-policy': a.name },
          cells: [
            { text: taskName(e) }, { text: a.name },
            { text: (a.seeds || []).length, sort: (a.seeds || []).length },
            { text: withCi(a.mean_per_auv_success, 3), sort: sortValue(a.mean_per_auv_success),
              cls: 'num mean-per-auv' },
            { text: fixed(a.mean_per_auv_success && a.mean_per_auv_success.iqm, 3),
              sort: a.mean_per_auv_success ? a.mean_per_auv_success.iqm : null, cls: 'num' },
            { text: withCi(a.system_success, 3), sort: sortValue(a.system_success),
              cls: 'num system' },
            { text: perAuv, cls: 'num' },
            { text: withCi(a.collisions_per_episode, 2), sort: sortValue(a.collisions_per_episode),
              cls: 'num' },
            { text: withCi(a.formation_error_m, 2), sort: sortValue(a.formation_error_m), cls: 'num' },
            { text: withCi(a.return, 1), sort: sortValue(a.return), cls: 'num' }]
        });
      }
    }
    const parts = [el('h2', {}, 'Results'),
      el('p', {}, 'One row per task and policy; click a column to sort.' +
        (data.statistics ? ' Statistics: ' + data.statistics + '.' : ''))];
    parts.push(sortableTable('results-table', columns, rows));
    // A sweep's points share a policy name: its own table below ranks them over the tasks.
    if (data.experiments.length > 1 && data.kind !== 'sweep') parts.push(aggregateTable());
    if (data.summary && Array.isArray(data.summary.points)) parts.push(sweepTable(data.summary));
    return el('section', { id: 'results' }, parts);
  }

  // Per policy, the mean over tasks of the task means (every task weighs the same).
  function aggregateTable() {
    const byPolicy = new Map();
    for (const e of data.experiments) {
      for (const a of e.algorithms) {
        if (!byPolicy.has(a.name)) byPolicy.set(a.name, { system: [], mean: [] });
        const entry = byPolicy.get(a.name);
        if (a.system_success && typeof a.system_success.mean === 'number') entry.system.push(a.system_success.mean);
        if (a.mean_per_auv_success && typeof a.mean_per_auv_success.mean === 'number') entry.mean.push(a.mean_per_auv_success.mean);
      }
    }
    const average = (values) => values.length ? values.reduce((s, v) => s + v, 0) / values.length : null;
    const rows = Array.from(byPolicy.entries()).map(([name, v]) => ({
      attrs: { 'data-policy': name },
      cells: [{ text: name }, { text: v.system.length, sort: v.system.length },
        { text: fixed(average(v.mean), 3), sort: average(v.mean), cls: 'num' },
        { text: fixed(average(v.system), 3), sort: average(v.system), cls: 'num' }]
    }));
    return el('div', {}, el('h3', {}, 'Over the tasks'),
      el('p', {}, 'Mean over the tasks of each task\'s mean (no CI: the tasks are not a sample).'),
      sortableTable('aggregate-table', [{ label: 'Policy' }, { label: 'Tasks' },
        { label: 'Mean per-AUV success' }, { label: 'System success' }], rows));
  }

  function sweepTable(sweep) {
    const taskNames = [];
    for (const p of sweep.points) for (const t of p.tasks || []) if (!taskNames.includes(t.name)) taskNames.push(t.name);
    const extra = [];
    for (const p of sweep.points) {
      for (const [key, value] of Object.entries(p)) {
        if (typeof value === 'number' && !extra.includes(key)) extra.push(key);
      }
    }
    const columns = [{ label: 'Point' }, { label: 'Algorithm' }, { label: 'Overrides' }]
      .concat(taskNames.map((t) => ({ label: t + ': system success [95% CI]' })))
      .concat(extra.map((key) => ({ label: key.replace(/_/g, ' ') })));
    const rows = sweep.points.map((p) => ({
      attrs: { 'data-point': p.id },
      cells: [{ text: p.id }, { text: p.algorithm || '' }, { text: p.overrides_text || '' }]
        .concat(taskNames.map((name) => {
          const t = (p.tasks || []).find((x) => x.name === name);
          return t ? { text: withCi(t.system_success, 3), sort: sortValue(t.system_success), cls: 'num' } : { text: '–' };
        }))
        .concat(extra.map((key) => ({ text: fixed(p[key], Number.isInteger(p[key]) ? 0 : 3), sort: p[key], cls: 'num' })))
    }));
    return el('div', {}, el('h3', {}, 'Sweep points'), sortableTable('sweep-table', columns, rows));
  }

  // ---------------------------------------------------------------------------------------
  // Training curves

  // Curves on one x grid (linear interpolation; null outside a curve's own range).
  function aligned(curves, points) {
    let lo = Infinity, hi = -Infinity;
    for (const c of curves) {
      if (c.x.length) { lo = Math.min(lo, c.x[0]); hi = Math.max(hi, c.x[c.x.length - 1]); }
    }
    if (!isFinite(lo)) return null;
    const n = hi > lo ? points : 1;
    const xs = Array.from({ length: n }, (_, k) => (n === 1 ? lo : lo + (hi - lo) * k / (n - 1)));
    const ys = curves.map((c) => xs.map((x) => {
      if (!c.x.length || x < c.x[0] || x > c.x[c.x.length - 1]) return null;
      let k = 0;
      while (k + 1 < c.x.length && c.x[k + 1] < x) k++;
      if (k + 1 >= c.x.length || c.x[k] === x) return c.y[k];
      const f = (x - c.x[k]) / (c.x[k + 1] - c.x[k]);
      return c.y[k] === null || c.y[k + 1] === null ? null : c.y[k] + f * (c.y[k + 1] - c.y[k]);
    }));
    return [xs].concat(ys);
  }

  function curveChart(container, runs, key, xLabel, yLabel) {
    const withCurve = runs.filter((r) => r[key] && r[key].x.length);
    if (!withCurve.length) return null;
    const table = aligned(withCurve.map((r) => r[key]), 240);
    const opts = {
      width: Math.min(900, Math.max(320, container.clientWidth || 900)), height: 300,
      scales: { x: { time: false } },
      axes: [{ label: xLabel }, { label: yLabel }],
      series: [{ label: xLabel, value: (u, v) => (v === null ? '–' : Math.round(v).toString()) }]
        .concat(withCurve.map((r, k) => ({ label: r.label, stroke: palette[k % palette.length],
          width: 1.5, spanGaps: true, value: (u, v) => fixed(v, 3) })))
    };
    const holder = el('div', { class: 'chart' });
    container.append(holder);
    return new window.uPlot(opts, table, holder);
  }

  function curvesSection() {
    const parts = [el('h2', {}, 'Training curves')];
    const learning = data.experiments.filter((e) => e.runs.some((r) => r.returns));
    if (!learning.length) {
      parts.push(el('p', { class: 'notice' }, 'No training curves: no run of this folder has a ' +
        'training log (metrics.csv).'));
      return el('section', { id: 'curves' }, parts);
    }
    if (!hasCharts) {
      parts.push(el('p', { class: 'notice' }, 'Interactive charts are not available in this ' +
        'report (built without the charting library); the static figures below include the ' +
        'training curves where gnuplot drew them.'));
      return el('section', { id: 'curves' }, parts);
    }
    parts.push(el('p', {}, 'Episode return (means of consecutive training episodes) and the ' +
      'success evaluated during training, against env decisions. Hover for the values; pick a ' +
      'policy, and click a seed in the legend to hide or show it.'));
    const section = el('section', { id: 'curves' }, parts);
    for (const e of learning) {
      const learners = Array.from(new Set(e.runs.filter((r) => r.returns).map((r) => r.algorithm)));
      const select = el('select', { 'aria-label': 'policy' },
        learners.map((name) => el('option', { value: name }, name)));
      const box = el('div', { class: 'charts' });
      const draw = () => {
        box.replaceChildren();
        const runs = e.runs.filter((r) => r.algorithm === select.value);
        box.append(el('h4', {}, 'Episode return'));
        curveChart(box, runs, 'returns', 'env decisions', 'return');
        if (runs.some((r) => r.evaluations)) {
          box.append(el('h4', {}, 'Evaluated mean per-AUV success'));
          curveChart(box, runs, 'evaluations', 'env decisions', 'success');
        }
      };
      select.addEventListener('change', draw);
      section.append(el('h3', {}, taskName(e)), el('label', {}, 'Policy ', select), box);
      requestAnimationFrame(draw);
    }
    return section;
  }

  // ---------------------------------------------------------------------------------------
  // Episode replay player

  // The little-endian base64 arrays of a replay (html_report.cpp, replay_json), decoded once.
  function bytesOf(b64) {
    const text = atob(b64);
    const bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    return new DataView(bytes.buffer);
  }
  function decodeReplay(rep) {
    if (rep.decoded) return rep.decoded;
    const n = rep.frames;
    const steps = bytesOf(rep.step), times = bytesOf(rep.t);
    const vehicle = (b64) => {
      const view = bytesOf(b64), out = new Float64Array(3 * n);
      for (let i = 0; i < 3 * n; i++) {
        out[i] = view.getInt16(2 * i, true) * (i % 3 === 2 ? rep.heading_scale_rad : rep.position_scale_m);
      }
      return out;
    };
    rep.decoded = {
      step: Array.from({ length: n }, (_, k) => steps.getInt32(4 * k, true)),
      t: Array.from({ length: n }, (_, k) => times.getFloat32(4 * k, true)),
      target: vehicle(rep.target),
      auvs: rep.auvs.map(vehicle)
    };
    return rep.decoded;
  }

  function replaySection() {
    const section = el('section', { id: 'replays' }, el('h2', {}, 'Episode replays'));
    const choices = [];
    for (const e of data.experiments) {
      for (const r of e.runs) {
        for (const rep of r.replays || []) choices.push({ experiment: e, run: r, replay: rep });
      }
    }
    if (!choices.length) {
      section.append(el('p', { class: 'notice' }, 'No replays: no run of this folder kept an ' +
        'episode trajectory (replays/ or trajectory.csv).'));
      return section;
    }
    const taskSelect = el('select', { id: 'replay-task', 'aria-label': 'task' });
    const runSelect = el('select', { id: 'replay-run', 'aria-label': 'policy' });
    const episodeSelect = el('select', { id: 'replay-episode', 'aria-label': 'episode' });
    data.experiments.forEach((e, k) => {
      if (e.runs.some((r) => (r.replays || []).length)) taskSelect.append(el('option', { value: k }, taskName(e)));
    });
    const canvas = el('canvas', { id: 'replay-canvas', width: 640, height: 640 });
    const play = el('button', { id: 'replay-play', type: 'button' }, 'Play');
    const scrub = el('input', { id: 'replay-scrub', type: 'range', min: 0, max: 0, value: 0, step: 1,
      'aria-label': 'time' });
    const speed = el('select', { id: 'replay-speed', 'aria-label': 'speed' },
      [0.25, 0.5, 1, 2, 4, 8].map((s) => el('option', { value: s, selected: s === 1 }, s + '×')));
    const clock = el('span', { id: 'replay-time', class: 'clock' });
    const legend = el('ul', { id: 'replay-legend', class: 'legend' });
    const about = el('div', { class: 'about' });
    section.append(
      el('p', {}, 'The first, the median and the worst evaluation episode (by mean per-AUV ' +
        'success) of every evaluated policy. Arrows: the current (its speed by the arrow length); ' +
        'sand: land; grey discs: obstacles; green ring: the success band around the target, dashed: the ' +
        'standoff circle.'),
      el('div', { class: 'controls' }, el('label', {}, 'Task ', taskSelect),
        el('label', {}, 'Policy ', runSelect), el('label', {}, 'Episode ', episodeSelect)),
      el('div', { class: 'player' }, canvas,
        el('div', { class: 'side' }, el('div', { class: 'controls' }, play, ' ', speed, ' ', clock),
          scrub, legend, about)));

    const state = { experiment: null, run: null, replay: null, frames: null, frame: 0, playing: false,
      last: 0, position: 0 };

    function fillRuns() {
      const e = data.experiments[Number(taskSelect.value)];
      runSelect.replaceChildren(...e.runs.map((r, k) => ((r.replays || []).length
        ? el('option', { value: k }, r.label) : null)).filter(Boolean));
      fillEpisodes();
    }
    function fillEpisodes() {
      const e = data.experiments[Number(taskSelect.value)];
      const r = e.runs[Number(runSelect.value)];
      episodeSelect.replaceChildren(...r.replays.map((rep, k) => el('option', { value: k },
        (rep.roles || []).join(' + ') + ' (episode ' + rep.episode + ')')));
      load();
    }
    function load() {
      state.experiment = data.experiments[Number(taskSelect.value)];
      state.run = state.experiment.runs[Number(runSelect.value)];
      state.replay = state.run.replays[Number(episodeSelect.value)];
      state.frames = decodeReplay(state.replay);
      state.position = 0;
      scrub.max = state.frames.t.length - 1;
      describe();
      show(0);
    }
    function describe() {
      const e = state.experiment, rep = state.replay, m = rep.metrics;
      about.replaceChildren();
      if (m) {
        const perAuv = (m.per_auv_success || []).map((v) => fixed(v, 3)).join(' / ');
        about.append(el('p', {}, 'Episode ' + rep.episode + ' (' + (rep.roles || []).join(', ') +
          '): per-AUV success ' + perAuv + ', system success ' + fixed(m.system_success, 3) +
          (m.return !== undefined ? ', return ' + fixed(m.return, 1) : '') + '.'));
      }
      if (rep.decimation > 1) {
        about.append(el('p', { class: 'meta' }, 'Every ' + rep.decimation + 'th decision shown (' +
          rep.frames + ' frames).'));
      }
      if (rep.instance_toml) {
        about.append(el('details', {}, el('summary', {}, 'This episode\'s instance (TOML)'),
          el('pre', {}, rep.instance_toml)));
      } else {
        about.append(el('p', { class: 'meta', id: 'instance-note' }, 'Instances are not ' +
          'randomized: every episode of this task starts from the scenario below; only the ' +
          'episode seed (the AUVs\' initial headings, the sensing noise) differs.'));
        if (e.scenario_toml) {
          about.append(el('details', {}, el('summary', {}, 'scenario.toml'), el('pre', {}, e.scenario_toml)));
        }
      }
      if (!e.scenario) about.append(el('p', { class: 'notice' }, 'No scenario: the arena and the current are not drawn.'));
    }

    const ctx = canvas.getContext('2d');
    function show(frame) {
      state.frame = Math.max(0, Math.min(frame, state.frames.t.length - 1));
      scrub.value = state.frame;
      draw();
    }
    function vehicleAt(flat, k) { return { x: flat[3 * k], y: flat[3 * k + 1], h: flat[3 * k + 2] }; }

    function draw() {
      const rep = state.frames, sc = state.experiment.scenario, k = state.frame;
      const W = canvas.width, H = canvas.height, pad = 16;
      const target = vehicleAt(rep.target, k);
      let half = sc ? sc.arena_half_width_m : 0;
      if (!sc) {
        for (const flat of [rep.target].concat(rep.auvs)) {
          for (let i = 0; i < flat.length; i += 3) half = Math.max(half, Math.abs(flat[i]), Math.abs(flat[i + 1]));
        }
        half = half * 1.1 || 1;
      }
      const s = (W - 2 * pad) / (2 * half);
      const X = (x) => pad + (x + half) * s, Y = (y) => H - pad - (y + half) * s;
      ctx.fillStyle = '#ffffff';
      ctx.fillRect(0, 0, W, H);
      ctx.fillStyle = '#f3f7fb';
      ctx.fillRect(X(-half), Y(half), 2 * half * s, 2 * half * s);
      const t = rep.t[k];
      if (sc) {
        // The current: the snapshot nearest in time.
        const snaps = sc.field.snapshots;
        let snap = snaps[0];
        for (const candidate of snaps) if (Math.abs(candidate.t - t) < Math.abs(snap.t - t)) snap = candidate;
        const n = sc.field.grid, cell = 2 * half / n, top = sc.field.max_speed_mps || 1;
        ctx.strokeStyle = '#7d9cc0';
        ctx.fillStyle = '#c9b99a';
        ctx.lineWidth = 1;
        for (let j = 0; j < n; j++) {
          for (let i = 0; i < n; i++) {
            const u = snap.u[j * n + i], v = snap.v[j * n + i];
            const cx = -half + (i + 0.5) * cell, cy = -half + (j + 0.5) * cell;
            if (u === null || v === null) {  // land, or outside a gridded current
              ctx.fillRect(X(cx - cell / 2), Y(cy + cell / 2), cell * s, cell * s);
              continue;
            }
            const speed = Math.hypot(u, v);
            if (speed === 0) continue;
            const len = 0.45 * cell * s * Math.min(1, speed / top) + 2;
            const ax = X(cx), ay = Y(cy), dx = u / speed, dy = -v / speed;
            ctx.beginPath();
            ctx.moveTo(ax - dx * len, ay - dy * len);
            ctx.lineTo(ax + dx * len, ay + dy * len);
            ctx.lineTo(ax + dx * len - 4 * (dx - 0.5 * dy), ay + dy * len - 4 * (dy + 0.5 * dx));
            ctx.moveTo(ax + dx * len, ay + dy * len);
            ctx.lineTo(ax + dx * len - 4 * (dx + 0.5 * dy), ay + dy * len - 4 * (dy - 0.5 * dx));
            ctx.stroke();
          }
        }
        ctx.fillStyle = '#c9b99a';
        for (const [x, y] of sc.land ? sc.land.nodes : []) {
          ctx.beginPath();
          ctx.arc(X(x), Y(y), Math.max(1, sc.land.radius_m * s), 0, 2 * Math.PI);
          ctx.fill();
        }
        ctx.fillStyle = '#9a9a9a';
        for (const o of sc.obstacles) {
          ctx.beginPath();
          ctx.arc(X(o.x + o.vx * t), Y(o.y + o.vy * t), o.r * s, 0, 2 * Math.PI);
          ctx.fill();
        }
        // The success band and the standoff circle around the target.
        ctx.fillStyle = 'rgba(44, 160, 44, 0.18)';
        ctx.beginPath();
        ctx.arc(X(target.x), Y(target.y), sc.band_outer_m * s, 0, 2 * Math.PI);
        ctx.arc(X(target.x), Y(target.y), sc.band_inner_m * s, 0, 2 * Math.PI, true);
        ctx.fill();
        ctx.setLineDash([4, 4]);
        ctx.strokeStyle = '#2ca02c';
        ctx.beginPath();
        ctx.arc(X(target.x), Y(target.y), sc.standoff_radius_m * s, 0, 2 * Math.PI);
        ctx.stroke();
        ctx.setLineDash([]);
      }
      ctx.strokeStyle = '#333';
      ctx.lineWidth = 1;
      ctx.strokeRect(X(-half), Y(half), 2 * half * s, 2 * half * s);
      const trail = (flat, color) => {
        ctx.strokeStyle = color;
        ctx.lineWidth = 1.5;
        ctx.beginPath();
        for (let i = 0; i <= k; i++) {
          const p = vehicleAt(flat, i);
          if (i === 0) ctx.moveTo(X(p.x), Y(p.y)); else ctx.lineTo(X(p.x), Y(p.y));
        }
        ctx.stroke();
      };
      const marker = (p, color, size) => {
        ctx.fillStyle = color;
        ctx.beginPath();
        const c = Math.cos(p.h), sn = -Math.sin(p.h);
        ctx.moveTo(X(p.x) + c * size, Y(p.y) + sn * size);
        ctx.lineTo(X(p.x) - c * size * 0.6 - sn * size * 0.6, Y(p.y) - sn * size * 0.6 + c * size * 0.6);
        ctx.lineTo(X(p.x) - c * size * 0.6 + sn * size * 0.6, Y(p.y) - sn * size * 0.6 - c * size * 0.6);
        ctx.closePath();
        ctx.fill();
      };
      trail(rep.target, '#000000');
      marker(target, '#000000', 8);
      legend.replaceChildren();
      rep.auvs.forEach((flat, i) => {
        const color = palette[i % palette.length];
        trail(flat, color);
        const p = vehicleAt(flat, k);
        marker(p, color, 7);
        const d = Math.hypot(p.x - target.x, p.y - target.y);
        const inBand = sc ? d > sc.band_inner_m && d < sc.band_outer_m : false;
        if (inBand) {
          ctx.strokeStyle = '#2ca02c';
          ctx.lineWidth = 2;
          ctx.beginPath();
          ctx.arc(X(p.x), Y(p.y), 10, 0, 2 * Math.PI);
          ctx.stroke();
        }
        legend.append(el('li', { class: inBand ? 'in-band' : 'out-band', 'data-auv': i },
          el('span', { class: 'swatch', style: 'background:' + color }),
          'auv' + i + ': ' + fixed(d, 2) + ' m, ' + (sc ? (inBand ? 'in band' : 'out of band') : 'band unknown')));
      });
      clock.textContent = 't = ' + fixed(t, 1) + ' s · decision ' + rep.step[k] + ' / ' +
        rep.step[rep.step.length - 1];
    }

    function tick(now) {
      if (!state.playing) return;
      const elapsed = state.last ? now - state.last : 0;
      state.last = now;
      state.position += elapsed / 1000 * 30 * Number(speed.value);  // 30 frames a second at 1×
      if (state.position >= state.frames.t.length - 1) {
        state.position = state.frames.t.length - 1;
        show(state.position);
        pause();
        return;
      }
      show(Math.floor(state.position));
      requestAnimationFrame(tick);
    }
    function start() {
      if (state.frame >= state.frames.t.length - 1) state.position = 0;
      state.playing = true;
      state.last = 0;
      play.textContent = 'Pause';
      requestAnimationFrame(tick);
    }
    function pause() {
      state.playing = false;
      play.textContent = 'Play';
    }
    play.addEventListener('click', () => (state.playing ? pause() : start()));
    scrub.addEventListener('input', () => { state.position = Number(scrub.value); show(state.position); });
    taskSelect.addEventListener('change', () => { pause(); fillRuns(); });
    runSelect.addEventListener('change', () => { pause(); fillEpisodes(); });
    episodeSelect.addEventListener('change', () => { pause(); load(); });
    fillRuns();
    window.auvtrackReplay = { state: state, play: start, pause: pause, show: show };
    return section;
  }

  // ---------------------------------------------------------------------------------------
  // Figures

  function figuresSection() {
    const section = el('section', { id: 'figures' }, el('h2', {}, 'Figures'));
    const groups = [{ name: data.kind === 'reproduce' ? '' : 'Summary', figures: data.figures || [] }]
      .concat(data.experiments.map((e) => ({ name: taskName(e), figures: e.figures || [] })));
    let any = false;
    for (const g of groups) {
      if (!g.figures.length) continue;
      any = true;
      const details = el('details', { open: true }, el('summary', {}, g.name || 'Figures'));
      for (const f of g.figures) {
        details.append(el('figure', {}, el('img', { src: f.src, alt: f.name, loading: 'lazy' }),
          el('figcaption', {}, f.name)));
      }
      section.append(details);
    }
    if (!any) {
      section.append(el('p', { class: 'notice', id: 'no-figures' }, 'No figures: this folder ' +
        'has no figures/*.png (made without gnuplot, or with --no-figures).'));
    }
    return section;
  }

  app.replaceChildren(...header(), resultsSection(), curvesSection(), replaySection(),
    figuresSection());
  document.body.dataset.ready = '1';
  performance.mark('auvtrack-ready');
})();
