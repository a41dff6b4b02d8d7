// A screenshot of report.html's replay player in headless chromium (docs/results/report.png):
// the chosen task, policy and episode, shown at a fraction of the episode.
// Usage: NODE_PATH=<build>/report-assets/node_modules node screenshot.js REPORT.html OUT.png
//        [TASK] [POLICY] [EPISODE_ROLE] [FRACTION]
'use strict';
const { chromium } = require('playwright-core');

(async () => {
  const [file, out, task, policy, role, fraction] = process.argv.slice(2);
  const browser = await chromium.launch({
    executablePath: process.env.AUVTRACK_CHROMIUM || '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const page = await browser.newPage({ viewport: { width: 1100, height: 900 } });
  await page.goto('file://' + file);
  await page.waitForSelector('body[data-ready="1"]');
  const pick = async (selector, text) => {
    if (!text) return;
    const value = await page.$eval(selector, (s, t) => {
      const o = Array.from(s.options).find((x) => x.textContent.includes(t));
      return o ? o.value : null;
    }, text);
    if (value === null) throw new Error(`${selector}: no option '${text}'`);
    await page.selectOption(selector, value);
  };
  await pick('#replay-task', task);
  await pick('#replay-run', policy);
  await pick('#replay-episode', role);
  await page.evaluate((f) => {
    const r = window.auvtrackReplay;
    r.show(Math.round((r.state.frames.t.length - 1) * f));
  }, Number(fraction || 0.6));
  const box = await (await page.$('#replays')).boundingBox();
  await page.screenshot({ path: out, fullPage: true, clip: { x: box.x, y: box.y, width: box.width, height: Math.min(box.height, 760) } });
  await browser.close();
})().catch((e) => { console.log(String(e && e.stack || e)); process.exit(1); });
