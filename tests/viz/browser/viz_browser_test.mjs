// Browser test of gust_viz (ctest gust_viz.browser): starts gust_viz in lockstep mode on a
// scenario, opens the page in headless Debian chromium (playwright-core, no downloaded
// browser), waits until the drawn scene holds the vehicle, the reference path, corridor
// polytopes and safe ellipsoids (window.gustScene counts), saves a screenshot, then opens a
// report page written by gust_viz_report_sample and checks its figures rendered.
import { spawn, execFileSync } from 'node:child_process';
import { mkdtempSync, mkdirSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
for (const k of ['viz', 'viz-config', 'report-sample', 'scenario', 'config-dir', 'web-dir', 'chromium', 'out'])
  if (!args[k]) {
    console.error(`missing --${k}`);
    process.exit(2);
  }
mkdirSync(args.out, { recursive: true });

const t0 = Date.now();
const log = (...m) => console.log(`[${((Date.now() - t0) / 1000).toFixed(1)} s]`, ...m);
let viz = null;
let browser = null;
const profile = mkdtempSync(join(tmpdir(), 'gust-viz-chromium-'));

function fail(message) {
  throw new Error(message);
}

async function startViz() {
  viz = spawn(
    args.viz,
    ['--lockstep-scenario', args.scenario, '--config-dir', args['config-dir'], '--realtime-factor', '2',
     '--config', args['viz-config'],
     '--linger', '60', '--port', '0', '--web-dir', args['web-dir'], '--log-level', 'warn'],
    { stdio: ['ignore', 'pipe', 'pipe'] },
  );
  viz.stderr.on('data', (d) => process.stderr.write(`gust_viz: ${d}`));
  return new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error('gust_viz printed no address within 20 s')), 20000);
    viz.stdout.on('data', (d) => {
      out += d.toString();
      const m = out.match(/gust_viz: (http:\/\/[^\s]+)/);
      if (m) {
        clearTimeout(timer);
        resolve(m[1]);
      }
    });
    viz.on('exit', (code) => reject(new Error(`gust_viz exited early with ${code}`)));
  });
}

async function main() {
  const url = await startViz();
  log('gust_viz at', url);
  // A fresh profile per run (playwright passes it as --user-data-dir).
  browser = await chromium.launchPersistentContext(profile, {
    executablePath: args.chromium,
    headless: true,
    viewport: { width: 1024, height: 640 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      // Software WebGL (SwiftShader) so the screenshot shows the 3D scene without a GPU.
      '--enable-unsafe-swiftshader', '--use-angle=swiftshader'],
  });
  const page = browser.pages()[0] || (await browser.newPage());
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(url, { waitUntil: 'load' });
  log('page loaded');
  // The vehicle, the path, the corridor and the ellipsoids drawn (counts > 0).
  await page.waitForFunction(
    () => {
      const s = window.gustScene;
      return s && s.vehicle && s.pathPoints > 0 && s.polytopes > 0 && s.ellipsoids > 0 && s.trailPoints > 1;
    },
    null,
    { timeout: 45000, polling: 200 },
  ).catch(async (e) => {
    const s = await page.evaluate(() => JSON.stringify(window.gustScene));
    fail(`scene incomplete after 45 s: ${s} (${e.message})`);
  });
  // The map too, if it is there within a few seconds (the screenshot is nicer with it).
  await page.waitForFunction(() => window.gustScene.voxels > 0, null, { timeout: 5000, polling: 200 }).catch(() => {});
  const scene = await page.evaluate(() => window.gustScene);
  log('scene', JSON.stringify(scene));
  if (scene.errors > 0 || errors.length) fail(`page errors: ${scene.errors} bad updates, ${errors.join('; ')}`);
  if (!scene.connected) fail('page not connected');
  // Stop the trial first: the screenshot then waits for one frame of a still scene, not
  // for a software rasteriser racing live updates on a loaded machine.
  viz.removeAllListeners('exit');
  const exited = new Promise((resolve) => viz.once('exit', (code, signal) => resolve({ code, signal })));
  viz.kill('SIGTERM');
  const timeout = new Promise((resolve) => setTimeout(() => resolve(null), 15000));
  const ended = await Promise.race([exited, timeout]);
  if (!ended) fail('gust_viz did not stop within 15 s of SIGTERM');
  if (ended.code !== 0) fail(`gust_viz stopped with ${JSON.stringify(ended)} after SIGTERM, expected exit 0`);
  log('gust_viz stopped cleanly');
  const shot = join(args.out, 'gust_viz.png');
  await page.screenshot({ path: shot });
  log('screenshot', shot);

  // The report page.
  const reportDir = join(args.out, 'report');
  execFileSync(args['report-sample'], [reportDir]);
  await page.goto('file://' + join(reportDir, 'index.html'), { waitUntil: 'load' });
  const report = await page.evaluate(() => {
    const size = (sel) => {
      const e = document.querySelector(sel);
      if (!e) return null;
      const r = e.getBoundingClientRect();
      return { w: r.width, h: r.height };
    };
    return {
      rows: document.querySelectorAll('#results tbody tr').length,
      success: size('#success-vs-force'),
      successSeries: document.querySelectorAll('#success-vs-force polyline.series').length,
      trajPanels: document.querySelectorAll('svg.traj').length,
      trajSegments: document.querySelectorAll('svg.traj line.seg').length,
      forcePanels: document.querySelectorAll('svg.force').length,
      forceLines: document.querySelectorAll('svg.force polyline').length,
      firstTraj: size('svg.traj'),
    };
  });
  log('report', JSON.stringify(report));
  if (report.rows !== 4) fail(`report: ${report.rows} table rows, expected 4`);
  if (!report.success || report.success.w < 100 || report.success.h < 100) fail('report: success figure not rendered');
  if (report.successSeries !== 2) fail(`report: ${report.successSeries} success series, expected 2`);
  if (report.trajPanels !== 4 || report.trajSegments !== 4 * 150) fail('report: trajectory panels incomplete');
  if (!report.firstTraj || report.firstTraj.w < 100) fail('report: trajectory panel not rendered');
  if (report.forcePanels !== 4 || report.forceLines !== 4 * 6) fail('report: force panels incomplete');
  await page.screenshot({ path: join(args.out, 'report.png'), fullPage: false });
  log('report screenshot', join(args.out, 'report.png'));
}

let code = 0;
try {
  await main();
  log('PASS');
} catch (e) {
  console.error('FAIL:', e.message);
  code = 1;
} finally {
  if (browser) await browser.close().catch(() => {});
  if (viz && viz.exitCode === null) viz.kill('SIGTERM');
  rmSync(profile, { recursive: true, force: true });
}
process.exit(code);
