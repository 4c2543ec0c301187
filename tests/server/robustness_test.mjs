// The running `orate serve` under hostile and careless clients (docs/protocol.md): malformed and
// oversized messages, garbage TCP, a client that never reads, abrupt disconnects, a storm of
// connections. Node 20 built-ins only (WebSocket, net, child_process):
//
//   node --experimental-websocket tests/server/robustness_test.mjs build/orate
//
// Starts `orate serve --port 0`, runs each case in turn (one line each: ok / FAIL with why) and
// exits non-zero when any failed. A monitor session stays open throughout; the cases that load
// the server check that its frames keep coming.
import { spawn } from 'node:child_process';
import net from 'node:net';
import os from 'node:os';

const orate = process.argv[2];
if (!orate) {
  console.error('usage: node --experimental-websocket robustness_test.mjs path/to/orate');
  process.exit(2);
}
if (typeof WebSocket === 'undefined') {
  console.error('robustness_test: no WebSocket client (Node 20 needs --experimental-websocket)');
  process.exit(2);
}

// --- limits of the checks (generous: a 2-core machine running the server and this test) ---
const kStartSeconds = 120;          // the server loads its defaults before it listens
const kReplySeconds = 10;           // an answer to a message
const kNonReaderSeconds = 30;       // a client that does not read is dropped (4 MiB unsent)
const kSessionsBackSeconds = 15;    // sessions counted down after clients go
// The monitor's frames while the server is loaded: no gap over kMaxStallMs (a server that holds
// up its other sessions). Timing itself is the benchmark's (docs/benchmarks.md, "Live server"):
// these are shared 2-core VMs whose threads at times stop for a while (`bench/timer_jitter --work`:
// a 0.5 ms computation took up to 48 ms here; CI saw a 275 ms gap with this test running alone).
const kMaxStallMs = 1000;
const kRssSlackBytes = 30 * 1024 * 1024;  // allocator slack after the storm
const kTooBigTries = 5;             // oversized messages sent (each on its own connection)
const kOpenTimeoutSeconds = 10;     // ready.limits.open_timeout_seconds
const kStormWebSockets = 100;
const kStormTcp = 100;

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
const now = () => performance.now();

class Failure extends Error {}
function check(condition, message) {
  if (!condition) throw new Failure(message);
}

// --- the server ---

let server = null;
let port = 0;
let host = '';
let serverOutput = '';
let serverExit = null;

async function startServer() {
  server = spawn(orate, ['serve', '--port', '0'], {
    env: { ...process.env, OPENBLAS_NUM_THREADS: '1' },
    stdio: ['ignore', 'pipe', 'pipe'],
  });
  server.on('exit', (code, signal) => { serverExit = { code, signal }; });
  server.stderr.on('data', (d) => { serverOutput += d.toString(); });
  const line = await new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error(`no listening line in ${kStartSeconds} s`)),
                             kStartSeconds * 1000);
    server.stdout.on('data', (d) => {
      out += d.toString();
      serverOutput += d.toString();
      const m = out.match(/orate serve: listening on (\S+)/);
      if (m) {
        clearTimeout(timer);
        resolve(m[0]);
      }
    });
    server.on('exit', (code, signal) => {
      clearTimeout(timer);
      reject(new Error(`orate serve exited (${code ?? signal}) before listening:\n${serverOutput}`));
    });
  });
  const m = line.match(/http:\/\/([^/]+):(\d+)\//);
  if (!m) throw new Error(`cannot read the address from '${line}'`);
  host = m[1];
  port = Number(m[2]);
  return line;
}

function serverAlive() {
  check(serverExit === null,
        `the server exited (${serverExit?.code ?? serverExit?.signal}); its output:\n` +
        serverOutput.slice(-4000));
}

// --- HTTP over a raw socket (Connection: close) ---

function rawExchange(bytes, { timeoutMs = kReplySeconds * 1000, end = false } = {}) {
  return new Promise((resolve, reject) => {
    const socket = net.connect(port, '127.0.0.1');
    let data = Buffer.alloc(0);
    const timer = setTimeout(() => {
      socket.destroy();
      resolve({ data, timedOut: true });
    }, timeoutMs);
    socket.on('connect', () => {
      socket.write(bytes);
      if (end) socket.end();
    });
    socket.on('data', (d) => { data = Buffer.concat([data, d]); });
    socket.on('error', (e) => {
      clearTimeout(timer);
      if (e.code === 'ECONNRESET') resolve({ data, reset: true });
      else reject(e);
    });
    socket.on('close', () => {
      clearTimeout(timer);
      resolve({ data });
    });
  });
}

async function httpGet(path) {
  const { data, timedOut } = await rawExchange(
      `GET ${path} HTTP/1.1\r\nHost: 127.0.0.1:${port}\r\nConnection: close\r\n\r\n`);
  check(!timedOut, `GET ${path}: no complete answer in ${kReplySeconds} s`);
  const text = data.toString('latin1');
  const split = text.indexOf('\r\n\r\n');
  check(split > 0, `GET ${path}: not an HTTP response: ${JSON.stringify(text.slice(0, 200))}`);
  const status = Number(text.slice(0, split).split(' ')[1]);
  return { status, head: text.slice(0, split), body: text.slice(split + 4) };
}

async function stats() {
  serverAlive();
  const r = await httpGet('/stats');
  check(r.status === 200, `GET /stats: status ${r.status}`);
  const s = JSON.parse(r.body);
  for (const key of ['connections', 'sessions', 'sessions_total', 'frames', 'late_frames',
                     'max_lateness', 'underruns', 'rss_bytes'])
    check(typeof s[key] === 'number', `/stats has no number '${key}': ${r.body}`);
  return s;
}

// Polls /stats until sessions == expected; returns the seconds it took.
async function sessionsBackTo(expected, seconds = kSessionsBackSeconds) {
  const t0 = now();
  let s = null;
  while (now() - t0 < seconds * 1000) {
    s = await stats();
    if (s.sessions === expected) return (now() - t0) / 1000;
    await sleep(250);
  }
  throw new Failure(`/stats sessions is ${s?.sessions}, not ${expected}, after ${seconds} s`);
}

// --- WebSocket clients ---

// Node's WebSocket, with its messages collected and waited on.
class Client {
  constructor(name) {
    this.name = name;
    this.ws = new WebSocket(`ws://127.0.0.1:${port}/live`);
    this.ws.binaryType = 'arraybuffer';
    this.messages = [];
    this.frameTimes = [];
    this.closed = null;
    this.waiters = new Set();
    this.ws.onmessage = (e) => {
      let m;
      if (typeof e.data === 'string') {
        try {
          m = JSON.parse(e.data);
        } catch {
          m = { type: '(not JSON)', text: e.data.slice(0, 100) };
        }
      } else {
        m = { type: '(binary)', bytes: e.data.byteLength };
      }
      if (m.type === 'frame') {
        this.frameTimes.push(now());
        this.lastFrame = m;
        this.frameCount = (this.frameCount ?? 0) + 1;
      } else {
        this.messages.push(m);
      }
      this.notify();
    };
    this.ws.onclose = (e) => {
      this.closed = { code: e.code, reason: e.reason };
      this.notify();
    };
    this.ws.onerror = () => {};
  }
  notify() {
    for (const w of [...this.waiters]) w();
  }
  // Waits until f() is truthy (checked on every message); returns its value.
  until(f, what, seconds = kReplySeconds) {
    return new Promise((resolve, reject) => {
      const test = () => {
        let v;
        try {
          v = f();
        } catch (e) {
          done();
          reject(e);
          return;
        }
        if (v) {
          done();
          resolve(v);
        }
      };
      const timer = setTimeout(() => {
        done();
        reject(new Failure(`${this.name}: no ${what} in ${seconds} s (closed: ${
            JSON.stringify(this.closed)}; last messages: ${
            JSON.stringify(this.messages.slice(-3))})`));
      }, seconds * 1000);
      const done = () => {
        clearTimeout(timer);
        this.waiters.delete(test);
      };
      this.waiters.add(test);
      test();
    });
  }
  // The first message after index `from` matching f.
  next(f, what, from = 0, seconds = kReplySeconds) {
    return this.until(() => this.messages.slice(from).find(f), what, seconds);
  }
  async connected() {
    if (this.ws.readyState === WebSocket.OPEN) return;
    await new Promise((resolve, reject) => {
      const timer = setTimeout(() => reject(new Failure(`${this.name}: no WebSocket handshake`)),
                               kReplySeconds * 1000);
      this.ws.addEventListener('open', () => { clearTimeout(timer); resolve(); });
      this.ws.addEventListener('close', (e) => {
        clearTimeout(timer);
        reject(new Failure(`${this.name}: closed (${e.code}) before the handshake`));
      });
    });
  }
  send(message) {
    this.ws.send(typeof message === 'string' || message instanceof ArrayBuffer ||
                 ArrayBuffer.isView(message) ? message : JSON.stringify(message));
  }
  async open(options = {}) {
    await this.connected();
    const from = this.messages.length;
    this.send({ type: 'open', protocol: 1, ...options });
    const ready = await this.next((m) => m.type === 'ready' || m.type === 'error', 'ready', from);
    check(ready.type === 'ready', `${this.name}: open answered ${JSON.stringify(ready)}`);
    this.ready = ready;
    await this.until(() => this.frameCount > 0, 'first frame');
    return ready;
  }
  async ping(id) {
    const from = this.messages.length;
    this.send({ type: 'ping', id });
    const pong = await this.next((m) => m.type === 'pong', `pong ${id}`, from);
    check(pong.id === id, `${this.name}: pong id ${JSON.stringify(pong.id)}, not ${id}`);
    return pong;
  }
  async expectError(code, from) {
    const m = await this.next((x) => x.type === 'error', `error ${code}`, from);
    check(m.code === code, `${this.name}: error ${m.code} (${m.message}), not ${code}`);
    check(typeof m.message === 'string' && m.message.length > 0, 'the error has no message');
    return m;
  }
  // Frames keep coming: `count` more within a few seconds.
  async framesContinue(count = 10) {
    const start = this.frameCount;
    await this.until(() => this.frameCount >= start + count, `${count} more frames`);
  }
  // The gaps between frames (ms) in [t0, t1], the window's ends included, largest first.
  frameGaps(t0, t1) {
    const gaps = [];
    let last = t0;
    for (const t of this.frameTimes) {
      if (t < t0) continue;
      if (t > t1) break;
      gaps.push(t - last);
      last = t;
    }
    gaps.push(t1 - last);
    return gaps.sort((a, b) => b - a);
  }
  largestGaps(t0, t1) {
    return `${this.frameGaps(t0, t1).slice(0, 2).map((g) => g.toFixed(0)).join(' and ')} ms`;
  }
  // Checks that the frames kept coming in [t0, t1] (see kMaxStallMs).
  checkFramesKeptComing(t0, t1) {
    const [gap] = this.frameGaps(t0, t1);
    check(gap <= kMaxStallMs, `the monitor's frames stalled for ${gap.toFixed(0)} ms`);
  }
  close() {
    this.ws.close();
  }
  // Closes and waits until the server has ended the session.
  async closeAndWait(sessionsLeft = 1) {
    this.ws.close();
    await this.closedWith();
    await sessionsBackTo(sessionsLeft);
  }
  async closedWith(seconds = kReplySeconds) {
    await this.until(() => this.closed, 'close', seconds);
    return this.closed.code;
  }
}

// A WebSocket client on a raw socket: the handshake by hand, masked frames out, a minimal frame
// parser in (fragments joined). It can stop reading, or vanish without a close frame.
class RawClient {
  constructor(name, { parse = true } = {}) {
    this.name = name;
    this.parse = parse;
    this.buffer = Buffer.alloc(0);
    this.fragments = [];
    this.texts = [];
    this.closeCode = null;
    this.received = 0;
    this.ended = false;
  }
  connect({ handshake = true, readableHighWaterMark = 16 * 1024 } = {}) {
    return new Promise((resolve, reject) => {
      this.socket = new net.Socket({ readableHighWaterMark });
      this.socket.on('error', () => {});
      this.socket.on('close', () => { this.ended = true; });
      let head = Buffer.alloc(0);
      const timer = setTimeout(() => reject(new Failure(`${this.name}: no handshake answer`)),
                               kReplySeconds * 1000);
      const onHead = (d) => {
        head = Buffer.concat([head, d]);
        const end = head.indexOf('\r\n\r\n');
        if (end < 0) return;
        clearTimeout(timer);
        this.socket.off('data', onHead);
        const status = head.slice(0, end).toString('latin1');
        if (!status.startsWith('HTTP/1.1 101')) {
          reject(new Failure(`${this.name}: handshake answered ${status.split('\r\n')[0]}`));
          return;
        }
        this.socket.on('data', (x) => this.onData(x));
        if (head.length > end + 4) this.onData(head.slice(end + 4));
        resolve();
      };
      this.socket.connect(port, '127.0.0.1', () => {
        if (!handshake) {
          clearTimeout(timer);
          resolve();
          return;
        }
        this.socket.on('data', onHead);
        this.socket.write(`GET /live HTTP/1.1\r\nHost: 127.0.0.1:${port}\r\nUpgrade: websocket\r\n` +
                          `Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n` +
                          `Sec-WebSocket-Version: 13\r\n\r\n`);
      });
      this.socket.on('close', () => reject(new Failure(`${this.name}: closed during the handshake`)));
    });
  }
  onData(d) {
    this.received += d.length;
    if (!this.parse) return;
    this.buffer = this.buffer.length ? Buffer.concat([this.buffer, d]) : d;
    for (;;) {
      if (this.buffer.length < 2) return;
      const opcode = this.buffer[0] & 0x0f, fin = (this.buffer[0] & 0x80) !== 0;
      let length = this.buffer[1] & 0x7f, at = 2;
      if (length === 126) {
        if (this.buffer.length < 4) return;
        length = this.buffer.readUInt16BE(2);
        at = 4;
      } else if (length === 127) {
        if (this.buffer.length < 10) return;
        length = Number(this.buffer.readBigUInt64BE(2));
        at = 10;
      }
      if (this.buffer.length < at + length) return;
      const payload = this.buffer.subarray(at, at + length);
      this.buffer = this.buffer.subarray(at + length);
      if (opcode === 8) {
        this.closeCode = payload.length >= 2 ? payload.readUInt16BE(0) : 1005;
        continue;
      }
      if (opcode >= 8) continue;  // ping, pong
      if (opcode !== 0) this.opcode = opcode;
      this.fragments.push(Buffer.from(payload));
      if (!fin) continue;
      const message = Buffer.concat(this.fragments);
      this.fragments = [];
      if (this.opcode === 1) {
        const text = message.toString('utf8');
        if (!text.startsWith('{"type":"frame"')) this.texts.push(JSON.parse(text));
        else this.frames = (this.frames ?? 0) + 1;
      }
    }
  }
  static frame(opcode, payload, fin = true) {
    const mask = Buffer.from([0x12, 0x34, 0x56, 0x78]);
    const n = payload.length;
    const first = (fin ? 0x80 : 0) | opcode;
    const head = n < 126 ? Buffer.from([first, 0x80 | n])
               : n < 65536 ? Buffer.from([first, 0x80 | 126, n >> 8, n & 0xff])
               : Buffer.concat([Buffer.from([first, 0x80 | 127]),
                                (() => { const b = Buffer.alloc(8); b.writeBigUInt64BE(BigInt(n)); return b; })()]);
    const body = Buffer.from(payload);
    for (let i = 0; i < n; ++i) body[i] ^= mask[i & 3];
    return Buffer.concat([head, mask, body]);
  }
  sendText(message) {
    this.socket.write(RawClient.frame(1, Buffer.from(typeof message === 'string' ? message
                                                                                 : JSON.stringify(message))));
  }
  async until(f, what, seconds = kReplySeconds) {
    const t0 = now();
    while (!f()) {
      check(now() - t0 < seconds * 1000, `${this.name}: no ${what} in ${seconds} s`);
      await sleep(20);
    }
  }
  stopReading() {
    this.socket.pause();
  }
  destroy() {
    this.socket.destroy();
  }
  reset() {
    if (this.socket.resetAndDestroy) this.socket.resetAndDestroy();
    else this.socket.destroy();
  }
}

// --- the cases ---

let monitor = null;  // a session open from the start to the end
const cases = [];
function test(name, body) {
  cases.push({ name, body });
}

test('binds 127.0.0.1 by default', async () => {
  check(host === '127.0.0.1', `the listening line names ${host}, not 127.0.0.1`);
  // Not reachable on another address of this machine.
  for (const addresses of Object.values(os.networkInterfaces())) {
    for (const a of addresses ?? []) {
      if (a.internal || a.family !== 'IPv4') continue;
      const reached = await new Promise((resolve) => {
        const s = net.connect(port, a.address);
        s.setTimeout(2000, () => { s.destroy(); resolve(false); });
        s.on('connect', () => { s.destroy(); resolve(true); });
        s.on('error', () => resolve(false));
      });
      check(!reached, `the server answers on ${a.address}:${port}`);
    }
  }
});

test('GET /stats is the documented JSON', async () => {
  const s = await stats();
  check(s.sessions === 1, `sessions ${s.sessions} with the monitor open`);
  check(s.sessions_total >= 1 && s.connections >= 1 && s.frames > 0 && s.rss_bytes > 0,
        `implausible counters ${JSON.stringify(s)}`);
  const missing = await httpGet('/no-such-file');
  check(missing.status === 404, `GET /no-such-file: ${missing.status}`);
  const live = await httpGet('/live');
  check(live.status === 426, `GET /live without an upgrade: ${live.status}`);
});

test('malformed JSON: error bad_json, the session goes on', async () => {
  const c = new Client('bad-json');
  await c.open();
  for (const text of ['{not json', '', '{"type":"say",', '\u00ff\u00fe', '[1, 2']) {
    const from = c.messages.length;
    c.send(text);
    await c.expectError('bad_json', from);
  }
  const from = c.messages.length;
  c.send('[{"type":"ping"}]');
  await c.expectError('bad_json', from);
  await c.ping('after-bad-json');
  await c.framesContinue();
  check(!c.closed, `closed: ${JSON.stringify(c.closed)}`);
  await c.closeAndWait();
});

test('unknown type, missing fields, wrong types: errors, the session goes on', async () => {
  const c = new Client('unknown-type');
  await c.connected();
  // Before open: only open, ping and close.
  let from = c.messages.length;
  c.send({ type: 'say', text: 'Hello.' });
  await c.expectError('not_open', from);
  await c.ping('before-open');
  await c.open();
  from = c.messages.length;
  c.send({ type: 'dance' });
  await c.expectError('unknown_type', from);
  from = c.messages.length;
  c.send({ text: 'no type' });
  await c.expectError('bad_message', from);
  from = c.messages.length;
  c.send({ type: 'say' });
  await c.expectError('bad_message', from);
  from = c.messages.length;
  c.send({ type: 'say', text: 42 });
  await c.expectError('bad_message', from);
  from = c.messages.length;
  c.send({ type: 'say', text: 'x'.repeat(10001) });
  await c.expectError('too_large', from);
  from = c.messages.length;
  c.send({ type: 'open', protocol: 1 });
  await c.expectError('bad_message', from);  // already open
  await c.ping('after-unknown');
  await c.framesContinue();
  check(!c.closed, `closed: ${JSON.stringify(c.closed)}`);
  await c.closeAndWait();
});

test('a message over 1 MiB: closed with 1009, the server serves others', async () => {
  // The whole message sent at once: the server reads it in parts, answers too_large once it
  // passes 1 MiB, and closes with 1009, reading and dropping the rest.
  for (let k = 0; k < kTooBigTries; ++k) {
    const c = new Client(`too-big-${k}`);
    await c.open();
    const from = c.messages.length;
    c.send(JSON.stringify({ type: 'say', text: 'a'.repeat(1024 * 1024 + 100) }));
    const code = await c.closedWith();
    check(code === 1009, `close code ${code}, not 1009`);
    check(c.messages.slice(from).some((m) => m.type === 'error' && m.code === 'too_large'),
          'no too_large error before the close');
    await sessionsBackTo(1);
  }
  // A message in fragments of 512 KiB, none over the limit alone: refused as it passes 1 MiB.
  const raw = new RawClient('too-big-fragments');
  await raw.connect();
  raw.sendText({ type: 'open', protocol: 1 });
  await raw.until(() => raw.texts.some((m) => m.type === 'ready'), 'ready');
  const part = Buffer.alloc(512 * 1024, 0x61);
  raw.socket.write(RawClient.frame(1, part, false));
  raw.socket.write(RawClient.frame(0, part, false));
  raw.socket.write(RawClient.frame(0, part, false));
  await raw.until(() => raw.closeCode !== null || raw.ended, 'close');
  check(raw.closeCode === 1009, `fragments: close code ${raw.closeCode}, not 1009`);
  raw.destroy();
  serverAlive();
  await monitor.ping('after-too-big');
  await monitor.framesContinue();
  const other = new Client('after-too-big');
  await other.open();
  await other.closeAndWait();
});

test('no open within 10 s: closed with 1008', async () => {
  const c = new Client('never-opens');
  await c.connected();
  await c.ping('before-open');  // a ping does not count as open
  const t0 = now();
  const code = await c.closedWith(kOpenTimeoutSeconds + 5);
  const waited = (now() - t0) / 1000;
  check(code === 1008, `close code ${code}, not 1008`);
  check(waited > kOpenTimeoutSeconds - 1, `closed after ${waited.toFixed(1)} s, before the 10 s`);
  serverAlive();
});

test('binary data outside audio: error, the session goes on', async () => {
  const c = new Client('binary');
  await c.open();
  const garbage = new Uint8Array(1000);
  for (let i = 0; i < garbage.length; ++i) garbage[i] = (i * 7919 + 13) & 0xff;
  let from = c.messages.length;
  c.send(garbage.buffer);
  await c.expectError('bad_message', from);
  from = c.messages.length;
  c.send(new ArrayBuffer(0));
  await c.expectError('bad_message', from);
  // Inside audio_start .. audio_end, an odd byte count is an error too.
  c.send({ type: 'audio_start', sample_rate: 16000 });
  from = c.messages.length;
  c.send(new Uint8Array(3).buffer);
  await c.expectError('bad_message', from);
  await c.ping('after-binary');
  await c.framesContinue();
  check(!c.closed, `closed: ${JSON.stringify(c.closed)}`);
  await c.closeAndWait();
});

test('raw TCP garbage and truncated HTTP: the server stays up', async () => {
  await sessionsBackTo(1);
  const garbage = Buffer.alloc(64 * 1024);
  for (let i = 0; i < garbage.length; ++i) garbage[i] = (i * 2654435761) >>> 24;
  const attempts = [
    { what: 'binary garbage', bytes: garbage },
    { what: 'garbage then close', bytes: garbage.subarray(0, 100), end: true },
    { what: 'a text line that is not HTTP', bytes: 'HELLO THERE\r\n\r\n' },
    { what: 'a truncated request line', bytes: 'GET /sta', end: true },
    { what: 'truncated headers, then close', bytes: `GET /stats HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Long: ${'y'.repeat(100)}`, end: true },
    { what: 'truncated headers, left open', bytes: 'GET /stats HTTP/1.1\r\nHost: 127', timeoutMs: 500 },
    { what: 'a huge header', bytes: `GET /stats HTTP/1.1\r\nHost: x\r\nX: ${'z'.repeat(64 * 1024)}\r\n\r\n` },
    { what: 'a truncated WebSocket upgrade', bytes: `GET /live HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n`, end: true },
    { what: 'a bad WebSocket upgrade', bytes: `GET /live HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 13\r\n\r\n` },
    { what: 'a POST with a body over the limit', bytes: `POST /stats HTTP/1.1\r\nHost: x\r\nContent-Length: 1000000\r\n\r\n${'b'.repeat(100000)}` },
  ];
  for (const a of attempts) {
    await rawExchange(a.bytes, { end: a.end, timeoutMs: a.timeoutMs ?? 3000 });
    serverAlive();
    const s = await stats();
    check(s.sessions === 1, `after ${a.what}: sessions ${s.sessions}`);
  }
  await monitor.framesContinue();
});

test('a client that never reads is dropped; another session keeps its frames', async () => {
  await sessionsBackTo(1);
  const before = await stats();
  // A fast, fat stream, so that 4 MiB are unsent in seconds (the kernel's socket buffers hold a
  // few MiB more): 120 fps on a skeleton of 1000 joints (orate's own and leaves under its hips),
  // and speech audio.
  const joints = monitor.ready.joints.map((name, k) => ({
    name, parent: monitor.ready.parents[k], translation: monitor.ready.offsets[k].map((x) => x / 100),
  }));
  const hips = monitor.ready.joints.indexOf('Hips');
  while (joints.length < 1000)
    joints.push({ name: `Extra${joints.length}`, parent: hips, translation: [0, 0.01, 0] });
  const t0 = now();
  const lazy = new RawClient('non-reader');
  await lazy.connect({ readableHighWaterMark: 1024 });
  lazy.sendText({ type: 'open', protocol: 1, fps: 120, skeleton: { joints } });
  await lazy.until(() => lazy.texts.some((m) => m.type === 'ready' || m.type === 'error'), 'ready');
  const answer = lazy.texts.find((m) => m.type === 'ready' || m.type === 'error');
  check(answer.type === 'ready', `open answered ${JSON.stringify(answer)}`);
  check(answer.joints.length === 1000, `${answer.joints.length} joints, not 1000`);
  lazy.sendText({ type: 'say', text: 'This is a long speech that nobody listens to. '.repeat(20) });
  lazy.stopReading();
  const s = await stats();
  check(s.sessions === before.sessions + 1, `sessions ${s.sessions} with the non-reader open`);
  const seconds = await sessionsBackTo(before.sessions, kNonReaderSeconds);
  const t1 = now();
  serverAlive();
  const after = await stats();
  const late = after.late_frames - before.late_frames;
  const underruns = after.underruns - before.underruns;
  console.log(`    (dropped after ${seconds.toFixed(1)} s; monitor's largest frame gaps ${
      monitor.largestGaps(t0, t1)}; ${late} frames sent late, ${underruns} underruns)`);
  monitor.checkFramesKeptComing(t0, t1);
  await monitor.ping('after-non-reader');
  await monitor.framesContinue();
  lazy.destroy();
});

test('a client that vanishes mid-utterance: the server is fine, its session ends', async () => {
  await sessionsBackTo(1);
  for (const how of ['close', 'reset']) {
    const before = await stats();
    const c = new RawClient(`vanish-${how}`);
    await c.connect();
    c.sendText({ type: 'open', protocol: 1 });
    await c.until(() => c.texts.some((m) => m.type === 'ready'), 'ready');
    c.sendText({ type: 'say', id: 'gone', text: 'I will be gone before I finish this long sentence, you will see. And this one too.' });
    c.sendText({ type: 'say', id: 'queued', text: 'And this one is still queued.' });
    await c.until(() => c.texts.some((m) => m.type === 'utterance' && m.event === 'started'), 'started');
    await sleep(300);
    if (how === 'close') c.destroy();
    else c.reset();
    await sessionsBackTo(before.sessions);
    serverAlive();
    await monitor.ping(`after-vanish-${how}`);
  }
  // A WebSocket that closes properly mid-utterance, too.
  const before = await stats();
  const c = new Client('close-mid-utterance');
  await c.open();
  c.send({ type: 'say', text: 'Closing while I speak.' });
  await c.next((m) => m.type === 'utterance' && m.event === 'started', 'started');
  c.send({ type: 'close' });
  check(await c.closedWith() === 1000, `close message: code ${c.closed.code}, not 1000`);
  await sessionsBackTo(before.sessions);
});

test('200 connections at once, dropped at once: the server stays up and frees them', async () => {
  await sessionsBackTo(1);
  // Warm: a session that speaks, so the baseline has what speech allocates.
  const warm = new Client('warm-up');
  await warm.open();
  warm.send({ type: 'say', text: 'Warming up, one two three.' });
  await warm.next((m) => m.type === 'utterance' && m.event === 'finished', 'finished', 0, 20);
  warm.close();
  await sessionsBackTo(1);
  await sleep(500);
  const baseline = await stats();

  const t0 = now();
  const sockets = [];
  const ws = [];
  for (let k = 0; k < kStormTcp; ++k) {
    const s = net.connect(port, '127.0.0.1');
    s.on('error', () => {});
    sockets.push(s);
  }
  for (let k = 0; k < kStormWebSockets; ++k) {
    const c = new RawClient(`storm-${k}`, { parse: true });
    ws.push(c);
  }
  const handshakes = await Promise.allSettled(ws.map((c) => c.connect()));
  const shaken = handshakes.filter((h) => h.status === 'fulfilled').length;
  check(shaken === kStormWebSockets, `${kStormWebSockets - shaken} WebSocket handshakes failed: ${
      handshakes.find((h) => h.status === 'rejected')?.reason?.message}`);
  for (const c of ws) c.sendText({ type: 'open', protocol: 1 });
  // Each is answered: ready, or (over --max-sessions) error unavailable and close 1013.
  await Promise.all(ws.map((c) => c.until(
      () => c.texts.some((m) => m.type === 'ready' || (m.type === 'error' && m.code === 'unavailable')),
      'ready or unavailable', 30)));
  const ready = ws.filter((c) => c.texts.some((m) => m.type === 'ready')).length;
  const refused = ws.filter((c) => c.texts.some((m) => m.type === 'error' && m.code === 'unavailable'));
  const during = await stats();
  check(ready + refused.length === kStormWebSockets, `${ready} ready, ${refused.length} refused`);
  check(during.sessions === 1 + ready, `sessions ${during.sessions} with ${ready} storm sessions open`);
  await Promise.all(refused.map((c) => c.until(() => c.closeCode !== null || c.ended, 'close')));
  for (const c of refused)
    check(c.closeCode === 1013, `a refused session closed with ${c.closeCode}, not 1013`);
  await sleep(1000);
  // All dropped at once, without a close frame.
  for (const c of ws) c.destroy();
  for (const s of sockets) s.destroy();
  await sessionsBackTo(1);
  await sleep(1000);
  const t1 = now();
  serverAlive();
  console.log(`    (${ready} sessions opened, ${refused.length} refused; monitor's largest frame gaps ${
      monitor.largestGaps(t0, t1)})`);
  monitor.checkFramesKeptComing(t0, t1);
  await monitor.ping('after-storm');

  monitor.close();
  await monitor.closedWith();
  await sessionsBackTo(0);
  await sleep(1000);
  const after = await stats();
  const grown = after.rss_bytes - baseline.rss_bytes;
  console.log(`    (rss ${(baseline.rss_bytes / 1048576).toFixed(1)} MiB before, ${
      (after.rss_bytes / 1048576).toFixed(1)} MiB after)`);
  check(grown <= kRssSlackBytes, `rss grew by ${(grown / 1048576).toFixed(1)} MiB`);
  check(after.connections >= baseline.connections + kStormTcp + kStormWebSockets,
        `connections ${after.connections}, baseline ${baseline.connections}`);
});

test('SIGTERM stops the server cleanly', async () => {
  server.kill('SIGTERM');
  const t0 = now();
  while (serverExit === null && now() - t0 < 10000) await sleep(50);
  check(serverExit !== null, 'still running 10 s after SIGTERM');
  check(serverExit.code === 0, `exit ${serverExit.code ?? serverExit.signal}`);
});

// --- run ---

const started = now();
let failures = 0;
try {
  await startAll();
} catch (e) {
  console.error(`robustness_test: FAIL: cannot start: ${e.message}`);
  if (server && serverExit === null) server.kill('SIGKILL');
  process.exit(1);
}
async function startAll() {
  const line = await startServer();
  console.log(`robustness_test: ${line}`);
  monitor = new Client('monitor');
  await monitor.open();
}
for (const c of cases) {
  const t0 = now();
  try {
    if (serverExit !== null) {
      // A case before crashed it: a fresh server, so this case is judged on its own.
      console.log(`      (the server had exited: ${serverExit.code ?? serverExit.signal}; restarting it)`);
      serverExit = null;
      serverOutput = '';
      await startAll();
    }
    await c.body();
    console.log(`ok    ${c.name} (${((now() - t0) / 1000).toFixed(1)} s)`);
  } catch (e) {
    ++failures;
    console.log(`FAIL  ${c.name}\n      ${e instanceof Failure ? e.message : e.stack}`);
    // A crash shows as a failed request before the exit is reported: wait for it a moment.
    for (let k = 0; k < 30 && serverExit === null; ++k) await sleep(100);
    if (serverExit !== null)
      console.log(`      the server crashed in this case (${serverExit.code ?? serverExit.signal})`);
  }
}
if (serverExit === null) server.kill('SIGKILL');
console.log(`robustness_test: ${cases.length - failures} of ${cases.length} cases passed in ${
    ((now() - started) / 1000).toFixed(0)} s`);
if (failures && serverOutput) console.log(`server output (last 2000 bytes):\n${serverOutput.slice(-2000)}`);
process.exit(failures ? 1 : 0);
