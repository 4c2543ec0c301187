// The live session with `orate serve` (docs/protocol.md): the WebSocket, the frame buffer and the
// clock that maps session time to page time, and the speech audio scheduled on that clock.
import { base64ToInt16 } from './audio.js';

const MAGIC = 0x4d52464f; // "OFRM" read as a little-endian u32

// Session time -> page time (performance.now() in seconds). Frames are sent when the server's
// clock reaches their `t`, so (arrival - t) is the network and pacing delay; the smallest recent
// one is the path's own delay, and each frame is shown `jitter` seconds after it. The offset only
// moves while no speech is scheduled, so voice and frames never drift apart.
export class SessionClock {
  constructor(jitter) {
    this.jitter = jitter;
    this.offset = null;
    this.delays = [];
    this.resyncs = 0;
    this.late = 0; // frames that arrived after the time they were due on screen
  }

  observe(t, arrival, quiet) {
    const d = arrival - t;
    this.delays.push(d);
    if (this.delays.length > 150) this.delays.shift();
    if (this.offset === null) {
      this.offset = d + this.jitter;
      return;
    }
    if (arrival > t + this.offset) this.late += 1;
    const desired = Math.min(...this.delays) + this.jitter;
    if (quiet) {
      // Hysteresis: a page that renders slowly delays some messages; follow only real changes.
      if (Math.abs(this.offset - desired) > 0.05) {
        this.offset = desired;
        this.resyncs += 1;
      }
    } else if (arrival - (t + this.offset) > 0.25) {
      // Far behind even while speaking: the buffer has run dry, start again from here.
      this.offset = d + this.jitter;
      this.resyncs += 1;
    }
  }

  pageTime(t) {
    return t + (this.offset || 0);
  }

  sessionTime(p) {
    return p - (this.offset || 0);
  }

  // The smallest recent delay (the path's latency in the server's clock, plus the clock offset).
  minDelay() {
    return this.delays.length ? Math.min(...this.delays) : 0;
  }
}

export function parseBinary(buf) {
  const v = new DataView(buf);
  if (buf.byteLength < 8 || v.getUint32(0, true) !== MAGIC) throw new Error('binary message without the OFRM tag');
  const version = v.getUint16(4, true);
  const kind = v.getUint16(6, true);
  if (version !== 1) throw new Error(`binary message version ${version} (expected 1)`);
  if (kind === 1) {
    // u32 i, f64 t, u16 face_count, head_count, joint_count, flags, target_count, then f32 data
    const i = v.getUint32(8, true);
    const t = v.getFloat64(12, true);
    const nf = v.getUint16(20, true);
    const nh = v.getUint16(22, true);
    const nj = v.getUint16(24, true);
    const flags = v.getUint16(26, true);
    const nt = v.getUint16(28, true);
    const need = 30 + 4 * (nf + nh + 3 + 4 * nj + nt);
    if (buf.byteLength < need) throw new Error(`binary frame of ${buf.byteLength} bytes (expected ${need})`);
    const f = new Float32Array(buf.slice(30, need));
    let o = 0;
    const take = (n) => f.subarray(o, (o += n));
    const face = take(nf);
    const head = take(nh);
    const root = take(3);
    const joints = [];
    for (let j = 0; j < nj; ++j) joints.push(take(4));
    const targets = nt ? take(nt) : undefined;
    return { type: 'frame', i, t, face, head, root, joints, targets, speaking: (flags & 1) !== 0 };
  }
  if (kind === 2) {
    const sampleRate = v.getUint32(8, true);
    const t = v.getFloat64(12, true);
    const n = v.getUint32(20, true);
    if (buf.byteLength < 24 + 2 * n) throw new Error('binary audio message shorter than its sample count');
    const pcm = new Int16Array(buf.slice(24, 24 + 2 * n));
    return { type: 'audio', t, sample_rate: sampleRate, pcm };
  }
  throw new Error(`binary message of unknown kind ${kind}`);
}

export class LiveSession {
  // options: {url, jitter (s), fps, frames ('json'|'binary'), audio: AudioOut, skeleton: () => obj,
  //           on: {status, ready, utterance, serverError, closed}}
  constructor(options) {
    this.options = options;
    this.audio = options.audio;
    this.clock = new SessionClock(options.jitter);
    this.ws = null;
    this.ready = null;
    this.connected = false;
    this.frames = [];
    this.framesReceived = 0;
    this.lastReceived = null;
    this.audioChunks = 0;
    this.audioSamples = 0;
    this.speaking = null;
    this.sayCount = 0;
    this.saySent = new Map();
    this.sayToVoice = null;
    this.pings = new Map();
    this.rtt = null;
    this.serverZero = null; // page time of session time 0, from ping/pong
    this.frameDelay = null;
    this.arrivals = [];
    this.retryMs = 1000;
    this.closedByUs = false;
    this.timer = null;
    this.pingTimer = null;
  }

  emit(name, ...args) {
    const f = this.options.on && this.options.on[name];
    if (f) f(...args);
  }

  connect() {
    this.closedByUs = false;
    clearTimeout(this.timer);
    let ws;
    try {
      ws = new WebSocket(this.options.url);
    } catch (e) {
      this.emit('status', `cannot open ${this.options.url}: ${e.message}`, true);
      return;
    }
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    this.emit('status', `connecting to ${this.options.url}…`);
    ws.onopen = () => {
      this.retryMs = 1000;
      const open = { type: 'open', protocol: 1, fps: this.options.fps, frames: this.options.frames, audio: true };
      const skeleton = this.options.skeleton && this.options.skeleton();
      if (skeleton && skeleton.joints.length) open.skeleton = skeleton;
      const targets = this.options.morphTargets && this.options.morphTargets();
      if (targets && targets.length) open.morph_targets = targets;
      for (const k of ['voice', 'engine', 'language', 'rate', 'seed', 'lookahead']) {
        if (this.options[k] !== undefined) open[k] = this.options[k];
      }
      ws.send(JSON.stringify(open));
      this.emit('status', 'connected; waiting for ready…');
    };
    ws.onmessage = (ev) => this.onMessage(ev.data);
    ws.onclose = (ev) => {
      if (this.ws !== ws) return;
      this.ws = null;
      const wasReady = !!this.ready;
      this.connected = false;
      this.ready = null;
      this.speaking = null;
      this.frames = [];
      clearInterval(this.pingTimer);
      this.audio.stop();
      this.emit('closed', ev.code, ev.reason);
      if (this.closedByUs) return;
      const why = ev.code === 1000 || ev.code === 1005 ? '' : ` (code ${ev.code}${ev.reason ? `: ${ev.reason}` : ''})`;
      this.emit('status', `${wasReady ? 'disconnected' : 'no live server'}${why}; retrying in ${(this.retryMs / 1000).toFixed(0)} s`, !wasReady);
      this.timer = setTimeout(() => this.connect(), this.retryMs);
      this.retryMs = Math.min(this.retryMs * 2, 8000);
    };
  }

  close() {
    this.closedByUs = true;
    clearTimeout(this.timer);
    clearInterval(this.pingTimer);
    if (this.ws) {
      const ws = this.ws;
      try {
        if (ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify({ type: 'close' }));
        ws.close(1000);
      } catch (_) {
        // closing anyway
      }
      ws.onclose({ code: 1000, reason: '' });
    }
  }

  send(obj) {
    if (!this.ws || this.ws.readyState !== WebSocket.OPEN) return false;
    this.ws.send(JSON.stringify(obj));
    return true;
  }

  say(text, id) {
    if (!this.ready) return null;
    this.sayCount += 1;
    const uid = id || `u${this.sayCount}`;
    this.saySent.set(uid, performance.now() / 1000);
    this.send({ type: 'say', id: uid, text });
    return uid;
  }

  interrupt() {
    return this.send({ type: 'interrupt' });
  }

  ping() {
    const id = `p${this.pings.size + 1}-${Math.round(performance.now())}`;
    this.pings.set(id, performance.now() / 1000);
    if (this.pings.size > 16) this.pings.delete(this.pings.keys().next().value);
    this.send({ type: 'ping', id });
  }

  onMessage(data) {
    const arrival = performance.now() / 1000;
    let msg;
    try {
      msg = typeof data === 'string' ? JSON.parse(data) : parseBinary(data);
    } catch (e) {
      this.emit('serverError', { code: 'client', message: `unreadable message from the server: ${e.message}` });
      return;
    }
    switch (msg.type) {
      case 'ready':
        this.ready = msg;
        this.connected = true;
        this.clock = new SessionClock(this.options.jitter);
        this.clock.observe(0, arrival, true);
        this.frames = [];
        this.ping();
        clearInterval(this.pingTimer);
        this.pingTimer = setInterval(() => this.ping(), 2000);
        this.emit('ready', msg);
        break;
      case 'frame':
        this.onFrame(msg, arrival);
        break;
      case 'audio':
        this.onAudio(msg);
        break;
      case 'utterance':
        this.onUtterance(msg);
        break;
      case 'pong': {
        const sent = this.pings.get(msg.id);
        if (sent !== undefined) {
          this.pings.delete(msg.id);
          this.rtt = arrival - sent;
          if (typeof msg.t === 'number') this.serverZero = arrival - this.rtt / 2 - msg.t;
        }
        break;
      }
      case 'error':
        this.emit('serverError', msg);
        break;
      default:
        break; // unknown types are ignored, as unknown fields are
    }
  }

  onFrame(f, arrival) {
    this.framesReceived += 1;
    this.lastReceived = f;
    this.arrivals.push(arrival);
    if (this.arrivals.length > 60) this.arrivals.shift();
    const quiet = this.audio.busyUntil() < arrival;
    this.clock.observe(f.t, arrival, quiet);
    if (this.serverZero !== null) this.frameDelay = arrival - f.t - this.serverZero;
    if (f.speaking !== undefined && f.utterance === undefined) f.utterance = f.speaking ? this.speaking : null;
    const last = this.frames[this.frames.length - 1];
    if (last && f.i <= last.i) {
      this.frames = this.frames.filter((x) => x.i < f.i);
    }
    this.frames.push(f);
    if (this.frames.length > 600) this.frames.splice(0, this.frames.length - 600);
  }

  onAudio(a) {
    const pcm = typeof a.pcm === 'string' ? base64ToInt16(a.pcm) : a.pcm;
    this.audioChunks += 1;
    this.audioSamples += pcm.length;
    const tag = a.utterance !== undefined ? a.utterance : this.speaking;
    this.audio.schedulePcm(pcm, a.sample_rate || (this.ready && this.ready.sample_rate) || 22050, this.clock.pageTime(a.t), tag);
  }

  onUtterance(u) {
    if (u.event === 'started') {
      this.speaking = u.id;
      const sent = this.saySent.get(u.id);
      if (sent !== undefined && typeof u.t === 'number') this.sayToVoice = this.clock.pageTime(u.t) - sent;
    } else if (u.event === 'finished' || u.event === 'interrupted' || u.event === 'failed') {
      if (this.speaking === u.id) this.speaking = null;
      this.saySent.delete(u.id);
    }
    if (u.event === 'interrupted') {
      // Everything queued is dropped with it: silence from the interruption on.
      this.audio.stop(undefined, this.clock.pageTime(typeof u.t === 'number' ? u.t : 0));
    }
    this.emit('utterance', u);
  }

  // The frames around page time `p`: {a, b, alpha} (b null when a is the newest), or null.
  at(p) {
    const s = this.clock.sessionTime(p);
    const fr = this.frames;
    while (fr.length >= 2 && fr[1].t <= s) fr.shift();
    if (!fr.length || fr[0].t > s) return null;
    const a = fr[0];
    const b = fr.length > 1 ? fr[1] : null;
    const alpha = b ? Math.min(1, Math.max(0, (s - a.t) / (b.t - a.t || 1))) : 0;
    return { a, b, alpha };
  }

  // Frames received per second, over the last two seconds.
  receiveRate() {
    const a = this.arrivals;
    if (a.length < 2) return 0;
    return (a.length - 1) / (a[a.length - 1] - a[0] || 1);
  }
}
