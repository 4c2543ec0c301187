// End-to-end test of the browser viewer (web/) against `orate serve`, in headless Chromium.
//
//   node tests/web/viewer_test.mjs ORATE [SCREENSHOT.png] [--web DIR] [--no-offline]
//
// Starts `ORATE serve --port 0` (with --web DIR when given), reads the port from its
// "orate serve: listening on http://127.0.0.1:PORT/" line, opens the viewer, waits for the built-in
// avatar and the session's `ready`, says a sentence with the page's own Say button and checks, over a
// few seconds, that morph-target weights and bone rotations change, that speech audio arrived, that
// Interrupt stops an utterance, and that the page logged no errors. Then (unless --no-offline) it
// writes a performance with `ORATE animate` and plays its .json + .wav and its .glb in the page.
// The screenshot (default docs/images/viewer.png) is taken while the avatar speaks.
//
// Environment: ORATE_CHROMIUM (default /usr/bin/chromium). playwright-core comes from web/node_modules.
import { spawn } from 'node:child_process';
import { mkdtempSync, mkdirSync, rmSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
const require = createRequire(join(root, 'web', 'package.json'));
const { chromium } = require('playwright-core');

const argv = process.argv.slice(2);
const positional = [];
let webDir = null;
let offline = true;
for (let i = 0; i < argv.length; ++i) {
  if (argv[i] === '--web') webDir = argv[++i];
  else if (argv[i] === '--no-offline') offline = false;
  else positional.push(argv[i]);
}
if (!positional.length) {
  console.error('usage: node tests/web/viewer_test.mjs ORATE [SCREENSHOT.png] [--web DIR] [--no-offline]');
  process.exit(2);
}
const orateBin = resolve(positional[0]);
const screenshot = resolve(positional[1] || join(root, 'docs', 'images', 'viewer.png'));
const chromiumPath = process.env.ORATE_CHROMIUM || '/usr/bin/chromium';

const failures = [];
const check = (ok, what) => {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures.push(what);
  return ok;
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function startServer() {
  const args = ['serve', '--port', '0'];
  if (webDir) args.push('--web', webDir);
  const proc = spawn(orateBin, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  let log = '';
  const url = new Promise((resolveUrl, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error(`no "listening" line from orate serve in 30 s; output:\n${log}`)), 30000);
    proc.stdout.on('data', (d) => {
      out += d;
      log += d;
      const m = out.match(/orate serve: listening on (http:\/\/[^\s/]+\/)/);
      if (m) {
        clearTimeout(timer);
        resolveUrl(m[1]);
      }
    });
    proc.stderr.on('data', (d) => {
      log += d;
    });
    proc.on('exit', (code, signal) => {
      clearTimeout(timer);
      reject(new Error(`orate serve exited (${code ?? signal}) before listening; output:\n${log}`));
    });
    proc.on('error', (e) => {
      clearTimeout(timer);
      reject(e);
    });
  });
  return { proc, url, log: () => log };
}

// Runs a command without blocking the event loop (playwright talks to the browser meanwhile).
function run(cmd, args) {
  return new Promise((done) => {
    const p = spawn(cmd, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    let output = '';
    p.stdout.on('data', (d) => (output += d));
    p.stderr.on('data', (d) => (output += d));
    p.on('error', (e) => done({ status: -1, output: String(e) }));
    p.on('exit', (code) => done({ status: code, output }));
  });
}

async function stopServer(proc) {
  if (proc.exitCode !== null || proc.signalCode !== null) return;
  const exited = new Promise((r) => proc.once('exit', r));
  proc.kill('SIGTERM');
  const t = setTimeout(() => proc.kill('SIGKILL'), 3000);
  await exited;
  clearTimeout(t);
}

// The largest change over the samples: of any morph weight, and of any bone (rotation angle, degrees).
function motionRange(samples) {
  let morph = 0;
  let morphName = '';
  let bone = 0;
  let boneName = '';
  const first = samples[0];
  for (const name of Object.keys(first.morph)) {
    const v = samples.map((s) => s.morph[name]).filter((x) => typeof x === 'number');
    const r = Math.max(...v) - Math.min(...v);
    if (r > morph) [morph, morphName] = [r, name];
  }
  for (const name of Object.keys(first.bones)) {
    const q0 = first.bones[name];
    for (const s of samples) {
      const q = s.bones[name];
      if (!q) continue;
      const dot = Math.min(1, Math.abs(q0[0] * q[0] + q0[1] * q[1] + q0[2] * q[2] + q0[3] * q[3]));
      const deg = (2 * Math.acos(dot) * 180) / Math.PI;
      if (deg > bone) [bone, boneName] = [deg, name];
    }
  }
  return { morph, morphName, bone, boneName };
}

async function sampleFor(page, ms, every = 100) {
  const out = [];
  const end = Date.now() + ms;
  while (Date.now() < end) {
    out.push(await page.evaluate(() => window.orate.sample()));
    await sleep(every);
  }
  return out;
}

async function waitEvent(page, id, events, timeout) {
  return page
    .waitForFunction(
      ([uid, evs]) => window.orate.utterances.some((u) => u.id === uid && evs.includes(u.event)),
      [id, events],
      { timeout },
    )
    .then(() => true)
    .catch(() => false);
}

async function main() {
  const server = startServer();
  let browser = null;
  let tmp = null;
  try {
    const base = await server.url;
    console.log(`server at ${base}`);
    browser = await chromium.launch({
      executablePath: chromiumPath,
      headless: true,
      args: [
        '--use-angle=swiftshader',
        '--use-gl=angle',
        '--enable-unsafe-swiftshader',
        '--ignore-gpu-blocklist',
        '--autoplay-policy=no-user-gesture-required',
        '--mute-audio',
      ],
    });
    const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
    const consoleErrors = [];
    const pageErrors = [];
    page.on('console', (m) => {
      if (m.type() === 'error') consoleErrors.push(m.text());
    });
    page.on('pageerror', (e) => pageErrors.push(String(e)));
    page.on('requestfailed', (r) => consoleErrors.push(`request failed: ${r.url()} ${r.failure() ? r.failure().errorText : ''}`));

    await page.goto(base, { waitUntil: 'load' });
    const webgl = await page.evaluate(() => {
      const c = document.createElement('canvas');
      const gl = c.getContext('webgl2');
      const info = gl && gl.getExtension('WEBGL_debug_renderer_info');
      return gl ? (info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : 'webgl2') : null;
    });
    check(!!webgl, `WebGL 2 available (${webgl})`);
    const loaded = await page
      .waitForFunction(() => window.orate && window.orate.avatarLoaded && window.orate.ready, null, { timeout: 60000 })
      .then(() => true)
      .catch(() => false);
    if (!check(loaded, 'avatar loaded and session ready')) {
      const st = await page.evaluate(() => ({ status: document.getElementById('status').textContent, errors: window.orate && window.orate.errors }));
      throw new Error(`not ready: ${JSON.stringify(st)}`);
    }
    const info = await page.evaluate(() => ({ avatar: window.orate.avatar, ready: window.orate.ready, binding: window.orate.binding }));
    check(info.ready.protocol === 1, `ready.protocol is 1 (session ${info.ready.session}, ${info.ready.fps} fps)`);
    check(info.ready.blendshapes.length === 52, `ready has 52 blendshapes (${info.ready.blendshapes.length})`);
    check(info.binding && info.binding.blendshapes === 52, `all 52 blendshapes found on the avatar (${info.binding && info.binding.blendshapes})`);
    check(
      info.binding && info.ready.joints.length > 0 && info.binding.joints === info.ready.joints.length,
      `every ready joint is a bone of the avatar (${info.binding && info.binding.joints}/${info.ready.joints.length}, root ${info.binding && info.binding.root})`,
    );
    const applying = await page
      .waitForFunction(() => window.orate.framesApplied > 10, null, { timeout: 10000 })
      .then(() => true)
      .catch(() => false);
    check(applying, 'idle frames are applied');

    // Say a sentence with the page's controls.
    const sentence = 'Hello there! I have three big ideas, and I will show you all of them.';
    await page.fill('#say-text', sentence);
    await page.click('#say');
    const started = await waitEvent(page, 'u1', ['started'], 20000);
    check(started, 'utterance u1 started');
    const samples = await sampleFor(page, 1500);
    await page.screenshot({ path: screenshot });
    console.log(`screenshot: ${screenshot}`);
    samples.push(...(await sampleFor(page, 1500)));
    const range = motionRange(samples);
    check(range.morph > 0.1, `morph weights change while speaking (largest: ${range.morphName} by ${range.morph.toFixed(3)})`);
    check(range.bone > 0.5, `bone rotations change while speaking (largest: ${range.boneName} by ${range.bone.toFixed(2)}°)`);
    const audio = await page.evaluate(() => ({ chunks: window.orate.audioChunks, samples: window.orate.audioSamples, played: window.orate.audioPlayed, state: window.orate.audioState, rate: window.orate.ready.sample_rate }));
    check(audio.chunks > 0 && audio.samples > 0, `speech audio arrived (${audio.chunks} chunks, ${(audio.samples / audio.rate).toFixed(2)} s; ${audio.played} scheduled, AudioContext ${audio.state})`);
    const finished = await waitEvent(page, 'u1', ['finished'], 30000);
    check(finished, 'utterance u1 finished');
    const stats = await page.evaluate(() => window.orate.stats);
    console.log(`stats: ${JSON.stringify(stats)}`);

    // Interrupt a long utterance.
    await page.fill('#say-text', 'This is a long sentence that goes on and on, so that there is time to interrupt it before it is over.');
    await page.click('#say');
    check(await waitEvent(page, 'u2', ['started'], 20000), 'utterance u2 started');
    await sleep(600);
    await page.click('#interrupt');
    check(await waitEvent(page, 'u2', ['interrupted'], 5000), 'Interrupt: u2 interrupted');

    if (offline) {
      tmp = mkdtempSync(join(tmpdir(), 'orate-web-'));
      const json = join(tmp, 'hello.json');
      const wav = join(tmp, 'hello.wav');
      const glb = join(tmp, 'hello.glb');
      const r = await run(orateBin, ['animate', '--text', 'Hello, this is a recorded performance.', '-o', json, '-o', wav, '-o', glb]);
      if (check(r.status === 0, `orate animate wrote a .json, .wav and .glb${r.status === 0 ? '' : ` (exit ${r.status}): ${r.output}`}`)) {
        await page.click('#more summary'); // the playback controls
        await page.setInputFiles('#play-file', [json, wav]);
        const playing = await page.waitForFunction(() => window.orate.playback.active, null, { timeout: 10000 }).then(() => true).catch(() => false);
        check(playing, 'timeline .json + .wav playback started');
        const s = await sampleFor(page, 1200);
        const rr = motionRange(s);
        check(rr.morph > 0.1, `timeline playback moves the face (${rr.morphName} by ${rr.morph.toFixed(3)})`);
        await page.evaluate(() => window.orate.stop()); // (it may have just ended: no click race)

        await page.setInputFiles('#play-file', [glb]);
        const anim = await page
          .waitForFunction(() => window.orate.playback.active && window.orate.playback.mode === 'animation', null, { timeout: 30000 })
          .then(() => true)
          .catch(() => false);
        check(anim, 'performance .glb playback started (AnimationMixer)');
        const s2 = await sampleFor(page, 1500);
        const r2 = motionRange(s2);
        check(r2.morph > 0.1, `animation playback moves the face (${r2.morphName} by ${r2.morph.toFixed(3)})`);
        check(r2.bone > 0.5, `animation playback moves the body (${r2.boneName} by ${r2.bone.toFixed(2)}°)`);
        await page.evaluate(() => window.orate.stop()); // (it may have just ended: no click race)
        const again = await page.waitForFunction(() => window.orate.ready && window.orate.framesApplied > 0, null, { timeout: 20000 }).then(() => true).catch(() => false);
        check(again, 'live session reopened on the loaded avatar');
      }
    }

    const state = await page.evaluate(() => ({ errors: window.orate.errors, serverErrors: window.orate.serverErrors }));
    check(consoleErrors.length === 0, `no console errors${consoleErrors.length ? `: ${consoleErrors.join(' | ')}` : ''}`);
    check(pageErrors.length === 0, `no page errors${pageErrors.length ? `: ${pageErrors.join(' | ')}` : ''}`);
    check(state.errors.length === 0, `window.orate.errors is empty${state.errors.length ? `: ${state.errors.join(' | ')}` : ''}`);
    check(state.serverErrors.length === 0, `no server error messages${state.serverErrors.length ? `: ${JSON.stringify(state.serverErrors)}` : ''}`);
  } catch (e) {
    failures.push(String(e && e.stack ? e.stack : e));
    console.error(e && e.stack ? e.stack : e);
  } finally {
    if (browser) await browser.close().catch(() => {});
    await stopServer(server.proc);
    if (tmp) rmSync(tmp, { recursive: true, force: true });
  }
  if (failures.length) {
    console.error(`viewer test: ${failures.length} failure(s)`);
    const log = server.log();
    if (log) console.error(`orate serve output (last 2000 characters):\n${log.slice(-2000)}`);
    process.exit(1);
  }
  console.log('viewer test: passed');
}

mkdirSync(dirname(screenshot), { recursive: true });
main();
