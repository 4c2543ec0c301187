// Offline playback: an exported performance .glb (its glTF animation, through three's
// AnimationMixer), or the face of a performance .json from `orate animate -o F.json`, with an
// optional .wav played alongside on the same clock.
import * as THREE from 'three';

export class Playback {
  constructor(audio) {
    this.audio = audio;
    this.timeline = null; // {fps, start, frames, channels, duration}
    this.clip = null;
    this.mixer = null;
    this.wav = null; // AudioBuffer
    this.wavName = '';
    this.active = false;
    this.startP = 0;
    this.time = 0;
    this.framesApplied = 0;
    this.binding = null;
    this.avatar = null;
  }

  get armed() {
    return !!(this.timeline || this.clip);
  }

  duration() {
    let d = 0;
    if (this.timeline) d = Math.max(d, this.timeline.duration);
    if (this.clip) d = Math.max(d, this.clip.duration);
    if (this.wav) d = Math.max(d, this.wav.duration);
    return d;
  }

  // A performance JSON (docs/timeline-json.md): only its "face" is played.
  setTimeline(json, name) {
    const face = json && json.face;
    if (!face || !Array.isArray(face.frames) || !Array.isArray(face.channels) || !(face.fps > 0)) {
      throw new Error(`${name}: no "face" with fps, channels and frames (write it with orate animate -o F.json)`);
    }
    const frames = face.frames;
    const start = typeof face.start_time === 'number' ? face.start_time : 0;
    this.timeline = {
      name,
      fps: face.fps,
      start,
      channels: face.channels,
      frames,
      duration: start + frames.length / face.fps,
    };
    this.clip = null;
    this.binding = null;
  }

  // The first animation of an avatar loaded from an exported performance .glb.
  setAnimation(avatar) {
    this.clip = avatar.animations[0] || null;
    this.timeline = null;
    this.attach(avatar);
  }

  setWav(buffer, name) {
    this.wav = buffer;
    this.wavName = name;
  }

  // The avatar to play on (after an avatar change the timeline is bound again).
  attach(avatar) {
    this.stop();
    this.avatar = avatar;
    this.binding = null;
    if (this.mixer) this.mixer.stopAllAction();
    this.mixer = null;
    if (this.clip && avatar && avatar.animations.includes(this.clip)) {
      this.mixer = new THREE.AnimationMixer(avatar.scene);
      this.action = this.mixer.clipAction(this.clip);
      this.action.setLoop(THREE.LoopOnce, 1);
      this.action.clampWhenFinished = true;
    } else if (this.clip) {
      this.clip = null;
    }
  }

  start() {
    if (!this.avatar || !this.armed) return false;
    this.stop();
    if (this.timeline) this.binding = this.avatar.bind(this.timeline.channels, [], []);
    if (this.action) {
      this.action.reset();
      this.action.play();
    }
    this.startP = performance.now() / 1000 + 0.1;
    if (this.wav) this.audio.scheduleBuffer(this.wav, this.startP, 'playback');
    this.active = true;
    this.framesApplied = 0;
    return true;
  }

  stop() {
    if (!this.active) return;
    this.active = false;
    this.audio.stop('playback');
    if (this.action) this.action.stop();
    if (this.avatar) {
      this.avatar.resetPose();
      this.avatar.resetFace();
    }
  }

  // Poses the avatar for page time `p`; returns false once the playback has ended.
  update(p) {
    if (!this.active) return false;
    this.time = Math.max(0, p - this.startP);
    if (this.time > this.duration() + 0.05) {
      this.stop();
      return false;
    }
    if (this.timeline && this.binding) {
      const tl = this.timeline;
      const x = (this.time - tl.start) * tl.fps;
      const n = tl.frames.length;
      if (n > 0) {
        const i0 = Math.max(0, Math.min(n - 1, Math.floor(x)));
        const i1 = Math.min(n - 1, i0 + 1);
        const a = Math.min(1, Math.max(0, x - i0));
        const f0 = tl.frames[i0];
        const f1 = tl.frames[i1];
        const w = new Array(f0.length);
        for (let k = 0; k < f0.length; ++k) w[k] = f0[k] + (f1[k] - f0[k]) * a;
        this.avatar.applyFace(this.binding, w);
      }
    }
    if (this.mixer) this.mixer.setTime(this.time);
    this.framesApplied += 1;
    return true;
  }
}
