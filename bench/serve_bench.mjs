// Latency and sustained load of `orate serve` (docs/benchmarks.md, "Live server"). Node 20:
//
//   node --experimental-websocket bench/serve_bench.mjs build/orate latency [--requests 100]
//   node --experimental-websocket bench/serve_bench.mjs build/orate sustained [--sessions 8]
//        [--seconds 60] [--frames json|binary]
//   node --experimental-websocket bench/serve_bench.mjs build/orate capacity [--seconds 20]
//
// latency: one session; each request says a 10-word sentence and times, on the client, the text
// message to the utterance's first frame and to its first audio chunk (then interrupts and
// waits for idle). Prints p50 / p95 / max.
// sustained: N sessions each speaking continuously (a sentence queued whenever one starts) for
// the given time; per session the frames received, gaps, and frames arriving more than 50 ms
// after their time on the session's clock (the clock fixed by the earliest frame: arrival minus
// frame time, less its minimum), plus the server's own count of frames sent late (GET /stats).
// capacity: sustained runs with 8, 12, 16, ... sessions until one has a frame due before it
// was made (an underrun) or more than 0.5% of its frames sent over 50 ms late (this machine's
// timer alone wakes that late now and then: bench/timer_jitter); the largest before is what the
// machine holds.
import { spawn } from 'node:child_process';

const [binary, mode = 'latency', ...rest] = process.argv.slice(2);
const arg = (name, fallback) => {
  const i = rest.indexOf(`--${name}`);
  return i >= 0 ? rest[i + 1] : fallback;
};
if (!binary) {
  console.error('usage: serve_bench.mjs ORATE latency|sustained|capacity [options]');
  process.exit(2);
}

const sentences = [
  'Hello there, I want to show you three big ideas.',
  'Today we will look at the numbers from last year.',
  'Please raise your hand if you have a question now.',
  'The first idea is simple and the second is bigger.',
  'Look to the left and then look up at the sky.',
];

function startServer() {
  return new Promise((resolve, reject) => {
    const server = spawn(binary, ['serve', '--port', '0', '--max-sessions', '1000'], {
      env: { ...process.env, OPENBLAS_NUM_THREADS: '1' },
      stdio: ['ignore', 'pipe', 'inherit'],
    });
    let out = '';
    server.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/listening on http:\/\/([\d.]+):(\d+)\//);
      if (m) resolve({ server, port: Number(m[2]) });
    });
    server.on('exit', (code) => reject(new Error(`orate serve exited (${code})`)));
  });
}

function connect(port, open) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(`ws://127.0.0.1:${port}/live`);
    ws.binaryType = 'arraybuffer';
    ws.onopen = () => ws.send(JSON.stringify({ type: 'open', protocol: 1, ...open }));
    ws.onerror = (e) => reject(new Error(e.message || 'WebSocket error'));
    ws.onmessage = (m) => {
      const msg = JSON.parse(m.data);
      if (msg.type === 'ready') {
        ws.onmessage = null;
        resolve({ ws, ready: msg });
      }
    };
  });
}

const kCapacityLateFraction = 0.005;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const percentile = (values, p) => {
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.min(sorted.length - 1, Math.floor((p / 100) * sorted.length))];
};
const stats = async (port) => (await fetch(`http://127.0.0.1:${port}/stats`)).json();

async function latency(port, requests) {
  const { ws } = await connect(port, {});
  const frame = [], audio = [];
  let pending = null;
  ws.onmessage = (m) => {
    const msg = JSON.parse(m.data);
    if (!pending) return;
    const now = performance.now();
    if (msg.type === 'audio' && msg.utterance === pending.id && pending.audio === undefined)
      pending.audio = now - pending.sent;
    if (msg.type === 'frame' && msg.utterance === pending.id && pending.frame === undefined) {
      pending.frame = now - pending.sent;
      pending.done();
    }
  };
  await sleep(1000);  // the first idle chunks
  for (let r = 0; r < requests + 3; ++r) {
    const id = `r${r}`;
    await new Promise((done) => {
      pending = { id, done, sent: performance.now() };
      ws.send(JSON.stringify({ type: 'say', id, text: sentences[r % sentences.length] }));
    });
    if (r >= 3) {  // the first three warm the caches
      frame.push(pending.frame);
      audio.push(pending.audio);
    }
    pending = null;
    ws.send(JSON.stringify({ type: 'interrupt' }));
    await sleep(300 + Math.random() * 100);
  }
  ws.close();
  const row = (name, v) =>
    console.log(`| ${name} | ${v.length} | ${percentile(v, 50).toFixed(1)} | ` +
                `${percentile(v, 95).toFixed(1)} | ${Math.max(...v).toFixed(1)} |`);
  console.log('| text to | requests | p50 ms | p95 ms | max ms |\n|---|---|---|---|---|');
  row('first frame', frame);
  row('first audio chunk', audio);
}

async function sustained(port, sessions, seconds, frames) {
  const before = await stats(port);
  const clients = [];
  for (let s = 0; s < sessions; ++s) {
    const { ws, ready } = await connect(port, { frames, seed: s });
    const c = { ws, fps: ready.fps, offsets: [], count: 0, maxGap: 0, last: null, said: 0 };
    const say = () =>
      ws.send(JSON.stringify({ type: 'say', id: `s${s}-${c.said}`,
                               text: sentences[(s + c.said++) % sentences.length] }));
    ws.onmessage = (m) => {
      const now = performance.now();
      let t = null;
      if (typeof m.data === 'string') {
        const msg = JSON.parse(m.data);
        if (msg.type === 'frame') t = msg.t;
        if (msg.type === 'utterance' && msg.event === 'started') say();
      } else {
        const view = new DataView(m.data);
        if (view.getUint16(6, true) === 1) t = view.getFloat64(12, true);
      }
      if (t === null) return;
      c.offsets.push(now - t * 1000);
      if (c.last !== null) c.maxGap = Math.max(c.maxGap, now - c.last);
      c.last = now;
      ++c.count;
    };
    say();
    say();
    clients.push(c);
  }
  await sleep(seconds * 1000);
  for (const c of clients) c.ws.close();
  await sleep(500);
  const after = await stats(port);
  let late = 0, worst = 0, received = 0, gap = 0;
  for (const c of clients) {
    // Session clock on this machine: the smallest arrival offset (the earliest any frame came).
    const base = Math.min(...c.offsets);
    for (const o of c.offsets) {
      worst = Math.max(worst, o - base);
      if (o - base > 50) ++late;
    }
    received += c.count;
    gap = Math.max(gap, c.maxGap);
  }
  const expected = Math.round(sessions * seconds * 30);
  return {
    sessions, seconds, frames, received, expected, late, worst, gap,
    serverLate: after.late_frames - before.late_frames,
    underruns: after.underruns - before.underruns,
    serverWorst: after.max_lateness * 1000,
  };
}

function report(r) {
  console.log(`| ${r.sessions} | ${r.frames} | ${r.seconds} | ${r.received} (of ~${r.expected}) | ` +
              `${r.late} | ${r.worst.toFixed(1)} | ${r.gap.toFixed(1)} | ${r.serverLate} | ${r.underruns} |`);
}
const header = '| sessions | frames | seconds | frames received | late > 50 ms (client) | ' +
               'worst ms | longest gap ms | late (server) | underruns (server) |\n' +
               '|---|---|---|---|---|---|---|---|---|';

const { server, port } = await startServer();
try {
  if (mode === 'latency') {
    await latency(port, Number(arg('requests', 100)));
  } else if (mode === 'sustained') {
    console.log(header);
    report(await sustained(port, Number(arg('sessions', 8)), Number(arg('seconds', 60)),
                           arg('frames', 'json')));
  } else if (mode === 'capacity') {
    console.log(header);
    for (let n = 8; n <= 64; n += 4) {
      const r = await sustained(port, n, Number(arg('seconds', 20)), arg('frames', 'json'));
      report(r);
      if (r.underruns > 0 || r.serverLate > kCapacityLateFraction * r.expected) break;
      await sleep(1000);
    }
  } else {
    throw new Error(`unknown mode '${mode}' (latency, sustained, capacity)`);
  }
} finally {
  server.kill('SIGTERM');
}
process.exit(0);
