// report.html in headless chromium (run by run.sh): loads without console errors or network
// requests, its tables show report.json's numbers, sorting works, the charts are drawn where the
// build inlined the charting library, pressing play advances the replay (the canvas changes),
// and a folder without figures or trajectories says so. Keeps screenshots in ARTIFACT_DIR.
// Usage: node browser_test.js SUITE_DIR BARE_DIR ARTIFACT_DIR
'use strict';
const fs = require('fs');
const path = require('path');
const { chromium } = require('playwright-core');

const [suiteDir, bareDir, artifacts] = process.argv.slice(2);
let passed = 0, failed = 0;
function check(condition, what) {
  if (condition) { passed++; } else { failed++; console.log('FAIL: ' + what); }
}
function fixed(v, d) { return typeof v === 'number' && isFinite(v) ? v.toFixed(d) : '–'; }
function withCi(s, d) { return fixed(s.mean, d) + ' [' + fixed(s.ci95[0], d) + ', ' + fixed(s.ci95[1], d) + ']'; }

async function open(browser, file) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 1500 } });
  const errors = [], requests = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.route('**/*', (route) => {
    const url = route.request().url();
    if (url.startsWith('file:') || url.startsWith('data:')) return route.continue();
    requests.push(url);
    return route.abort();
  });
  const started = Date.now();
  await page.goto('file://' + file);
  await page.waitForSelector('body[data-ready="1"]', { timeout: 60000 });
  const openMs = Date.now() - started;
  return { page, errors, requests, openMs };
}

(async () => {
  const browser = await chromium.launch({
    executablePath: process.env.AUVTRACK_CHROMIUM || '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  try {
    const reportFile = path.join(suiteDir, 'report.html');
    const { page, errors, requests, openMs } = await open(browser, reportFile);
    const size = fs.statSync(reportFile).size;
    console.log(`report.html: ${(size / 1e6).toFixed(2)} MB, open to rendered in ${openMs} ms`);
    check(errors.length === 0, 'console errors: ' + errors.join(' | '));
    check(requests.length === 0, 'network requests: ' + requests.join(' '));

    // The table: a row per task and policy, each showing report.json's numbers.
    const tasks = fs.readdirSync(path.join(suiteDir, 'tasks')).sort();
    const expected = [];
    for (const task of tasks) {
      const report = JSON.parse(fs.readFileSync(path.join(suiteDir, 'tasks', task, 'report.json')));
      for (const a of report.algorithms) expected.push({ task: 'tasks/' + task, a });
    }
    const rows = await page.$$eval('#results-table tbody tr', (trs) => trs.map((tr) => ({
      task: tr.dataset.task, policy: tr.dataset.policy,
      cells: Array.from(tr.cells).map((c) => c.textContent) })));
    check(rows.length === expected.length, `results rows: ${rows.length}, expected ${expected.length}`);
    for (const { task, a } of expected) {
      const row = rows.find((r) => r.task === task && r.policy === a.name);
      check(row !== undefined, `no row for ${task} ${a.name}`);
      if (!row) continue;
      check(row.cells[3] === withCi(a.mean_per_auv_success, 3),
        `${task} ${a.name}: mean per-AUV success shown ${row.cells[3]}, report.json ${withCi(a.mean_per_auv_success, 3)}`);
      check(row.cells[5] === withCi(a.system_success, 3),
        `${task} ${a.name}: system success shown ${row.cells[5]}`);
      check(row.cells[9] === withCi(a.return, 1), `${task} ${a.name}: return shown ${row.cells[9]}`);
    }
    const policies = new Set(expected.map((e) => e.a.name));
    check(await page.$$eval('#aggregate-table tbody tr', (t) => t.length) === policies.size,
      'the over-the-tasks table has a row per policy');

    // Sorting by system success: twice, ascending then descending.
    const column = await page.$('#results-table th[data-column="5"]');
    await column.click();
    const up = await page.$$eval('#results-table tbody tr td:nth-child(6)', (t) => t.map((c) => parseFloat(c.dataset.sort)));
    await column.click();
    const down = await page.$$eval('#results-table tbody tr td:nth-child(6)', (t) => t.map((c) => parseFloat(c.dataset.sort)));
    check(up.every((v, k) => k === 0 || up[k - 1] <= v), 'ascending sort: ' + up);
    check(down.every((v, k) => k === 0 || down[k - 1] >= v), 'descending sort: ' + down);

    // The charts, where the page has the library and the suite has learners.
    const data = JSON.parse(await page.$eval('#auvtrack-data', (s) => s.textContent));
    const learners = data.experiments.some((e) => e.runs.some((r) => r.returns));
    if (data.charts && learners) {
      check(await page.$$eval('#curves .uplot', (c) => c.length) >= data.experiments.length,
        'a training-curve chart per task');
    } else if (!data.charts) {
      check((await page.textContent('#missing')).includes('Interactive charts are not available'),
        'the page says it has no interactive charts');
    }

    // The replay: the canvas changes when play is pressed.
    const canvasPixels = () => page.$eval('#replay-canvas', (c) => c.toDataURL());
    const replays = await page.$$eval('#replay-episode option', (o) => o.map((x) => x.textContent));
    check(replays.some((r) => r.includes('worst')) && replays.some((r) => r.includes('first')),
      'first and worst episodes offered: ' + replays);
    const before = await canvasPixels();
    const frameBefore = await page.evaluate(() => window.auvtrackReplay.state.frame);
    await page.screenshot({ path: path.join(artifacts, 'report-top.png') });
    await page.click('#replay-play');
    await page.waitForFunction((f) => window.auvtrackReplay.state.frame > f + 5, frameBefore,
      { timeout: 30000 });
    const after = await canvasPixels();
    check(after !== before, 'pressing play changed the canvas');
    check((await page.textContent('#replay-play')) === 'Pause', 'the play button turned to pause');
    await page.click('#replay-play');
    const legend = await page.textContent('#replay-legend');
    check(/auv0: [0-9.]+ m, (in|out of) band/.test(legend), 'in-band indicator: ' + legend);
    check((await page.textContent('#replays')).includes('Instances are not randomized'),
      'the page says the instances are not randomized');
    await page.$eval('#replays', (s) => s.scrollIntoView());
    await page.screenshot({ path: path.join(artifacts, 'report-replay.png') });
    await page.screenshot({ path: path.join(artifacts, 'report.png'), fullPage: true });
    await page.close();

    // The folder without figures and trajectories.
    const bare = await open(browser, path.join(bareDir, 'report.html'));
    check(bare.errors.length === 0, 'bare folder: console errors: ' + bare.errors.join(' | '));
    const missing = await bare.page.textContent('#missing');
    check(missing.includes('no replay trajectories'), 'bare folder: says the trajectories are missing');
    check(missing.includes('no figures'), 'bare folder: says the figures are missing');
    check((await bare.page.textContent('#replays')).includes('No replays'), 'bare folder: no replay player');
    check((await bare.page.textContent('#figures')).includes('No figures'), 'bare folder: no figures');
    check(await bare.page.$$eval('#results-table tbody tr', (t) => t.length) === expected.length,
      'bare folder: the tables are complete');
    await bare.page.screenshot({ path: path.join(artifacts, 'report-bare.png') });
  } finally {
    await browser.close();
  }
  console.log(`report.browser: ${passed} passed, ${failed} failed`);
  process.exit(failed ? 1 : 0);
})().catch((e) => { console.log('FAIL: ' + (e && e.stack || e)); process.exit(1); });
