// Renders OUT/report/index.html in headless Chromium (playwright-core, /usr/bin/chromium): no console
// errors, no network requests, the landing plot drawn with its points, the hover tooltip and the
// click card showing the rerun command; writes screenshots.
// Also: histograms bin the data whatever the thresholds (touchdown_vertical_speed with its 1 m/s
// threshold above every run), solver internals and constant metrics are not plotted, angles are in
// degrees, ECDF and metric-vs-input charts render, each chart offers PNG/SVG export, wheel zoom
// changes the landing axes, the tooltip stays on screen, and clicking a landing point highlights
// that run's track. With MODE "trade": the heat map on the trade's axes, cells named by design values
// in the user's units, per-cell histograms and the per-cell table. The ground under the landings is
// drawn (one image) where the terrain is not flat.
// Usage: node render_check.js INDEX_HTML SCREENSHOT_PNG NODE_MODULES [MODE]   (exit 77 = skipped)
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');

const [html, shot, modules, mode] = process.argv.slice(2);
const chromium = '/usr/bin/chromium';
let pw;
try {
  pw = require(path.join(modules, 'playwright-core'));
} catch (e) {
  console.log(`SKIPPED: playwright-core not installed in ${modules} (run scripts/install-deps)`);
  process.exit(77);
}
if (!fs.existsSync(chromium)) {
  console.log(`SKIPPED: ${chromium} not installed (Debian package chromium)`);
  process.exit(77);
}

(async () => {
  const userDir = fs.mkdtempSync(path.join(os.tmpdir(), 'rs-report-chromium-'));
  const problems = [];
  const ctx = await pw.chromium.launchPersistentContext(userDir, {
    executablePath: chromium, headless: true, viewport: {width: 1400, height: 1000},
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  try {
    await ctx.route('**/*', route => {
      const url = route.request().url();
      if (url.startsWith('file:') || url.startsWith('data:') || url.startsWith('blob:')) return route.continue();
      problems.push(`network request: ${url}`);
      return route.abort();
    });
    const page = ctx.pages()[0] || await ctx.newPage();
    page.on('console', m => { if (m.type() === 'error' || m.type() === 'warning') problems.push(`console ${m.type()}: ${m.text()}`); });
    page.on('pageerror', e => problems.push(`page error: ${e.message}`));
    await page.goto('file://' + path.resolve(html), {timeout: 90000});
    await page.waitForSelector('#landing-plot svg .mark-symbol path', {timeout: 20000});
    await page.waitForTimeout(1500);
    const points = await page.locator('#landing-plot svg .mark-symbol path').count();
    if (points < 10) problems.push(`landing plot shows only ${points} points`);
    const charts = await page.locator('.vega-embed svg.marks').count();
    const failed = await page.locator('.err').count();
    if (failed) problems.push(`${failed} chart(s) failed to render`);
    const verdicts = await page.locator('.verdict').count();
    if (verdicts < 1) problems.push('no requirement verdicts on the page');
    // Hover a landing point: the tooltip names the run and the rerun command.
    const p = page.locator('#landing-plot svg .mark-symbol path').nth(3);
    await p.hover({force: true});
    await page.waitForTimeout(400);
    const tip = await page.locator('#vg-tooltip-element').textContent().catch(() => '');
    if (!/rotorsweep rerun/.test(tip || '')) problems.push(`hover tooltip lacks the rerun command: "${(tip || '').slice(0, 120)}"`);
    const tipBox = await page.locator('#vg-tooltip-element').boundingBox().catch(() => null);
    if (tipBox && (tipBox.x < 0 || tipBox.x + tipBox.width > 1400 + 1)) problems.push(`tooltip cut off: x ${tipBox.x}, width ${tipBox.width}`);
    await p.click({force: true});
    const card = await page.locator('#runcard').textContent();
    if (!/rotorsweep rerun/.test(card)) problems.push('clicking a point does not show the rerun command');
    await page.waitForTimeout(500);
    // Linked highlight: the clicked run's track is drawn in the highlight colour.
    if (await page.locator('#track-plot svg.marks').count()) {
      const hl = await page.locator('#track-plot svg path[stroke="#e63946"]').count();
      if (hl < 1) problems.push('clicking a landing point does not highlight its track');
    }
    // Histograms: every plotted metric draws bars; the threshold outside the data does not empty it.
    const hists = await page.$$eval('#histograms > div', ds => ds.map(d => ({title: (d.querySelector('.role-title-text') || {}).textContent || '', bars: d.querySelectorAll('.mark-rect path').length})));
    for (const h of hists) if (h.bars < 1) problems.push(`histogram ${h.title} draws no bars`);
    const titles = hists.map(h => h.title);
    if (!titles.includes('touchdown_vertical_speed')) problems.push('no touchdown_vertical_speed histogram');
    for (const hidden of ['integrator_steps', 'flight_time', 'target_north']) if (titles.includes(hidden)) problems.push(`${hidden} plotted as a histogram`);
    const internals = await page.locator('#internals-table').textContent();
    if (!/integrator_steps/.test(internals)) problems.push('integrator_steps missing from the internals table');
    if (!/flight_time/.test(await page.locator('#constant-metrics').textContent())) problems.push('the constant flight_time is not listed as constant');
    if (!/max_tilt \[deg\]/.test(await page.locator('#histograms').textContent())) problems.push('max_tilt not in degrees');
    for (const id of ['#ecdf-plot', '#scatter-plot']) if (!(await page.locator(id + ' svg.marks').count())) problems.push(`${id} not drawn`);
    if (!(await page.locator('#ecdf-plot svg .mark-area path').count())) problems.push('ECDF without its DKW band');
    // Export: vega-embed's menu offers PNG and SVG for each chart.
    const actions = await page.locator('#landing-plot .vega-actions a').allTextContents();
    if (!actions.some(a => /PNG/.test(a)) || !actions.some(a => /SVG/.test(a))) problems.push(`landing plot export actions: ${actions.join(', ')}`);
    // Zoom: the wheel over the landing plot changes its axis labels.
    const axisText = () => page.$$eval('#landing-plot svg .role-axis-label text', ts => ts.map(t => t.textContent).join(' '));
    const before = await axisText();
    const box = await page.locator('#landing-plot svg.marks').boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.wheel(0, -400);
    await page.waitForTimeout(500);
    if ((await axisText()) === before) problems.push('wheel zoom does not change the landing plot');
    const prov = await page.locator('#provenance').textContent();
    if (!/monte_carlo/.test(prov) || !/seed/.test(prov) || !/Dispersions/.test(prov)) problems.push('provenance lacks sampling method, seed or dispersions');
    // The ground under the landings: one image layer (a hillshade) when the scenario's terrain is not
    // flat (the main campaign's plane + sinusoid), none over flat ground (the trade's).
    const ground = await page.locator('#landing-plot svg image').count();
    if (mode !== 'trade' && ground !== 1) problems.push(`landing plot has ${ground} terrain images, expected 1`);
    if (mode === 'trade' && ground !== 0) problems.push(`flat ground drawn as ${ground} terrain images`);
    if (mode !== 'trade' && !/ground: plane \+ sinusoid, hillshade/.test(await page.locator('#landing-legend').textContent())) problems.push('legend does not name the ground');
    if (mode === 'trade') {
      const heat = await page.locator('#trade-plot svg .mark-rect.role-mark path').count();
      if (heat !== 6) problems.push(`trade heat map has ${heat} cells, expected 6`);
      const tradeText = await page.locator('#sec-trade').textContent();
      for (const want of ['rpm', 'kg/m³', '2550', '0.016']) if (!tradeText.includes(want)) problems.push(`trade section lacks "${want}"`);
      if (/cell 0…|\bcell 5\b/.test(await page.locator('#trade-plot').textContent())) problems.push('trade chart labelled by cell numbers');
      const facets = await page.locator('#trade-hist svg .mark-rect.role-mark').count();
      if (facets < 6) problems.push(`per-cell histograms: ${facets} panels, expected 6`);
      const options = await page.locator('#landing-cell option').allTextContents();
      if (!options.includes('2400 rpm, 0.012 kg/m³')) problems.push(`landing cell choices: ${options.join(' | ')}`);
      const verdictText = await page.locator('#verdicts').textContent();
      if (!/NOT DEMONSTRATED/.test(verdictText) || !/2700 rpm, 0.016 kg\/m³/.test(verdictText)) problems.push('verdicts lack NOT DEMONSTRATED or the design labels');
      if (await page.locator('.kpi').count()) problems.push('per-cell KPI tiles instead of one table');
      await page.locator('#sec-trade').screenshot({path: shot.replace(/\.png$/, '_trade.png')});
    }
    await page.locator('#sec-landing').screenshot({path: shot});
    await page.screenshot({path: shot.replace(/\.png$/, '_full.png'), fullPage: true});
    console.log(`rendered ${charts} charts, ${points} landing points, ${verdicts} verdicts; screenshots ${shot}`);
  } finally {
    await ctx.close();
    fs.rmSync(userDir, {recursive: true, force: true});
  }
  if (problems.length) {
    for (const m of problems) console.log('PROBLEM: ' + m);
    process.exit(1);
  }
})().catch(e => { console.log('PROBLEM: ' + e.stack); process.exit(1); });
