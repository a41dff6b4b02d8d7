// Measures how long report.html takes to open in headless chromium: from navigation to the
// page's data-ready mark (script run, tables, charts and the first replay frame drawn), over
// several fresh pages. Not a test (no timing is asserted); docs/report.md quotes its output.
// Usage: NODE_PATH=<build>/report-assets/node_modules node open_time.js REPORT.html [RUNS]
'use strict';
const fs = require('fs');
const { chromium } = require('playwright-core');

(async () => {
  const file = process.argv[2];
  const runs = Number(process.argv[3] || 5);
  const browser = await chromium.launch({
    executablePath: process.env.AUVTRACK_CHROMIUM || '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const times = [];
  for (let k = 0; k < runs; k++) {
    const page = await browser.newPage({ viewport: { width: 1280, height: 1500 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    const started = Date.now();
    await page.goto('file://' + file);
    await page.waitForSelector('body[data-ready="1"]', { timeout: 60000 });
    times.push(Date.now() - started);
    if (errors.length) console.log('page errors: ' + errors.join(' | '));
    await page.close();
  }
  await browser.close();
  times.sort((a, b) => a - b);
  console.log(`${file}: ${(fs.statSync(file).size / 1e6).toFixed(2)} MB; open to rendered over ` +
    `${runs} runs: median ${times[Math.floor(runs / 2)]} ms, min ${times[0]} ms, ` +
    `max ${times[runs - 1]} ms`);
})().catch((e) => { console.log(String(e && e.stack || e)); process.exit(1); });
