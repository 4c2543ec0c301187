// Speech audio with WebAudio: PCM chunks scheduled at a time on the page's clock
// (performance.now(), in seconds), so the voice plays in step with the frames.

export class AudioOut {
  constructor() {
    const Ctx = window.AudioContext || window.webkitAudioContext;
    this.ctx = Ctx ? new Ctx({ latencyHint: 'interactive' }) : null;
    this.gain = null;
    if (this.ctx) {
      this.gain = this.ctx.createGain();
      this.gain.connect(this.ctx.destination);
    }
    this.sources = new Set(); // {source, tag, start, end}
    this.chunks = 0;
    this.samples = 0;
    this.played = 0; // chunks handed to the audio output
    this.skipped = 0; // chunks that arrived after their end, or while audio is blocked
  }

  get running() {
    return !!this.ctx && this.ctx.state === 'running';
  }

  // Browsers start audio only after a user gesture: call from a click or key handler.
  resume() {
    if (this.ctx && this.ctx.state === 'suspended') this.ctx.resume().catch(() => {});
  }

  // The audio context time at which a sample is heard at page time `p` (seconds).
  contextTimeAt(p) {
    const ctx = this.ctx;
    const nowP = performance.now() / 1000;
    if (ctx.getOutputTimestamp) {
      const ts = ctx.getOutputTimestamp();
      if (ts && ts.performanceTime > 0 && ts.contextTime > 0) {
        return ts.contextTime + (p - ts.performanceTime / 1000);
      }
    }
    const latency = ctx.outputLatency || ctx.baseLatency || 0;
    return ctx.currentTime + (p - nowP) - latency;
  }

  // Schedules signed 16-bit mono samples (an Int16Array) to be heard from page time `p`.
  // Returns true when the chunk was scheduled.
  schedulePcm(pcm, sampleRate, p, tag) {
    this.chunks += 1;
    this.samples += pcm.length;
    if (!this.running || pcm.length === 0) {
      this.skipped += 1;
      return false;
    }
    const buffer = this.ctx.createBuffer(1, pcm.length, sampleRate);
    const data = buffer.getChannelData(0);
    for (let i = 0; i < pcm.length; ++i) data[i] = pcm[i] / 32768;
    return this.scheduleBuffer(buffer, p, tag);
  }

  scheduleBuffer(buffer, p, tag, offset = 0) {
    if (!this.running) {
      this.skipped += 1;
      return false;
    }
    let when = this.contextTimeAt(p);
    const now = this.ctx.currentTime;
    if (when < now) {
      // Late: start now, that far into the chunk.
      offset += now - when;
      when = now;
    }
    if (offset >= buffer.duration) {
      this.skipped += 1;
      return false;
    }
    const source = this.ctx.createBufferSource();
    source.buffer = buffer;
    source.connect(this.gain);
    const entry = { source, tag, end: when + buffer.duration - offset };
    source.onended = () => this.sources.delete(entry);
    this.sources.add(entry);
    source.start(when, offset);
    this.played += 1;
    return true;
  }

  // Stops what is scheduled (with `tag`, or everything) from page time `p` (default: now).
  stop(tag, p) {
    if (!this.ctx) return;
    const when = p === undefined ? 0 : Math.max(this.ctx.currentTime, this.contextTimeAt(p));
    for (const e of [...this.sources]) {
      if (tag !== undefined && e.tag !== tag) continue;
      try {
        e.source.stop(when);
      } catch (_) {
        // never started or already stopped
      }
      if (!when) this.sources.delete(e);
    }
  }

  // Page time until which audio is scheduled (0 when nothing is).
  busyUntil() {
    if (!this.running || this.sources.size === 0) return 0;
    let end = 0;
    for (const e of this.sources) end = Math.max(end, e.end);
    return performance.now() / 1000 + (end - this.ctx.currentTime);
  }

  async decode(arrayBuffer) {
    if (!this.ctx) throw new Error('WebAudio is not available in this browser');
    return this.ctx.decodeAudioData(arrayBuffer);
  }
}

export function base64ToInt16(b64) {
  const bin = atob(b64);
  const n = bin.length >> 1;
  const out = new Int16Array(n);
  for (let i = 0; i < n; ++i) {
    const v = bin.charCodeAt(2 * i) | (bin.charCodeAt(2 * i + 1) << 8);
    out[i] = v >= 0x8000 ? v - 0x10000 : v;
  }
  return out;
}
