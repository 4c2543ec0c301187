// orate's browser viewer: the avatar, the live session with `orate serve`, offline playback, and
// the state on window.orate that tests (tests/web/viewer_test.mjs) read.
import * as THREE from 'three';
import { Avatar } from './avatar.js';
import { AudioOut } from './audio.js';
import { LiveSession } from './live.js';
import { Playback } from './playback.js';
import { Stage } from './stage.js';

const params = new URLSearchParams(location.search);
const num = (k, d) => (params.has(k) && Number.isFinite(Number(params.get(k))) ? Number(params.get(k)) : d);
const config = {
  avatar: params.get('avatar') || 'avatar/default.glb',
  ws: params.get('ws') || `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/live`,
  live: params.get('live') !== '0' && location.protocol !== 'file:',
  jitter: num('jitter', 120) / 1000,
  fps: num('fps', 30),
  frames: params.get('frames') === 'binary' ? 'binary' : 'json',
  voice: params.get('voice') || undefined,
  engine: params.get('engine') || undefined,
  language: params.get('language') || undefined,
  rate: params.has('rate') ? num('rate', 175) : undefined,
  seed: params.has('seed') ? num('seed', 0) : undefined,
};

const $ = (id) => document.getElementById(id);
const ui = {
  stage: $('stage'), text: $('say-text'), form: $('say-form'), say: $('say'), interrupt: $('interrupt'),
  conn: $('conn'), avatarFile: $('avatar-file'), avatarDefault: $('avatar-default'), playFile: $('play-file'),
  play: $('play'), stop: $('stop'), playbackInfo: $('playback-info'), events: $('events'),
  readout: $('readout'), status: $('status'),
};

// The state tests read. Samples are read back from the scene (what was really applied).
const SAMPLE_MORPHS = ['jawOpen', 'mouthClose', 'mouthFunnel', 'mouthPucker', 'mouthSmileLeft', 'eyeBlinkLeft', 'browInnerUp'];
const SAMPLE_BONES = /^(mixamorig[:_]?)?(hips|spine2?|neck|head|leftarm|rightarm|leftforearm|rightforearm|lefthand|righthand)$/i;
const orate = {
  version: 1,
  config,
  avatarLoaded: false,
  avatar: null, // {name, meshes, bones, morphTargets}
  connected: false,
  ready: null,
  session: null,
  binding: null, // {blendshapes, joints, root}: how many of ready's names the avatar has
  framesReceived: 0,
  framesApplied: 0,
  lastFrame: null, // {i, t, utterance}
  audioChunks: 0,
  audioSamples: 0,
  audioPlayed: 0,
  audioState: 'none',
  utterances: [],
  serverErrors: [],
  errors: [],
  morph: {},
  bones: {},
  stats: {},
  playback: { mode: null, active: false, time: 0, duration: 0, framesApplied: 0 },
  say: (text, id) => say(text, id),
  interrupt: () => interrupt(),
  loadAvatar: (src) => loadAvatar(src),
  loadFiles: (files) => loadFiles(files),
  loadUrls: (urls) => loadUrls(urls),
  play: () => startPlayback(),
  stop: () => stopPlayback(),
  sample: () => sample(),
  // For debugging from the console: the three.js objects.
  internals: () => ({ THREE, stage, avatar, live, playback, audio }),
};
window.orate = orate;

window.addEventListener('error', (e) => recordError(e.message || String(e.error)));
window.addEventListener('unhandledrejection', (e) => recordError(`unhandled rejection: ${e.reason && e.reason.message ? e.reason.message : e.reason}`));

function recordError(message) {
  orate.errors.push(String(message));
  setStatus(String(message), true);
}

function setStatus(text, bad = false) {
  ui.status.textContent = text;
  ui.status.classList.toggle('bad', !!bad);
}

function logEvent(text, bad = false) {
  const li = document.createElement('li');
  li.textContent = text;
  if (bad) li.className = 'bad';
  ui.events.appendChild(li);
  while (ui.events.children.length > 30) ui.events.firstChild.remove();
  ui.events.scrollTop = ui.events.scrollHeight;
}

const stage = new Stage(ui.stage, { antialias: params.get('aa') !== '0', pixelRatio: num('dpr', 0) });
const audio = new AudioOut();
const playback = new Playback(audio);
let avatar = null;
let binding = null;
let live = null;

// Audio may only start after a user gesture (except where the browser allows autoplay).
for (const ev of ['pointerdown', 'keydown']) window.addEventListener(ev, () => audio.resume(), { capture: true });

// ---------------------------------------------------------------------------------------------
// Avatar

async function loadAvatar(source, label) {
  const name = label || (typeof source === 'string' ? source : source.name || 'avatar');
  setStatus(`loading avatar ${name}…`);
  let next;
  try {
    next = await Avatar.load(source, name);
  } catch (e) {
    const msg = `cannot load avatar ${name}: ${e && e.message ? e.message : e}`;
    console.error(msg);
    recordError(msg);
    return null;
  }
  if (avatar) avatar.dispose();
  avatar = next;
  stage.scene.add(avatar.root);
  stage.frame(avatar);
  binding = null;
  orate.avatarLoaded = true;
  orate.avatar = {
    name,
    meshes: avatar.meshes.length,
    skinnedMeshes: avatar.skinned.length,
    bones: avatar.boneNames.slice(),
    morphTargets: avatar.morphTargetCount(),
    animations: avatar.animations.length,
  };
  playback.attach(avatar);
  logEvent(`avatar ${shortName(name)}: ${avatar.meshes.length} meshes, ${avatar.bones.length} bones, ${avatar.morphTargetCount()} morph targets`);
  setStatus(`avatar ${shortName(name)} loaded`);
  // The skeleton goes with `open`: a new avatar is a new session.
  if (live) {
    live.close();
    live.connect();
  } else if (config.live) {
    startLive();
  }
  updateButtons();
  return avatar;
}

function shortName(n) {
  return String(n).split('/').pop();
}

// ---------------------------------------------------------------------------------------------
// Live session

function startLive() {
  live = new LiveSession({
    url: config.ws,
    jitter: config.jitter,
    fps: config.fps,
    frames: config.frames,
    voice: config.voice,
    engine: config.engine,
    language: config.language,
    rate: config.rate,
    seed: config.seed,
    audio,
    skeleton: () => (avatar ? avatar.skeletonMessage() : null),
    morphTargets: () => (avatar ? avatar.morphTargetMessage() : []),
    on: {
      status: (text, bad) => {
        setStatus(text, false);
        if (bad) ui.status.classList.add('bad');
        updateButtons();
      },
      ready: (msg) => {
        orate.connected = true;
        orate.ready = msg;
        orate.session = msg.session;
        binding = avatar ? avatar.bind(msg.blendshapes, msg.joints, msg.parents, msg.targets) : null;
        orate.binding = binding
          ? { blendshapes: binding.boundFace, joints: binding.boundBones, targets: binding.boundTargets, root: binding.rootIndex >= 0 ? msg.joints[binding.rootIndex] : null }
          : null;
        const t = binding && msg.targets && msg.targets.length ? `, ${binding.boundTargets} other targets` : '';
        const b = binding ? `${binding.boundFace}/${msg.blendshapes.length} blendshapes${t}, ${binding.boundBones}/${msg.joints.length} joints on the avatar` : 'no avatar';
        setStatus(`live: session ${msg.session}, ${msg.fps} fps, ${b}`);
        logEvent(`ready: session ${msg.session} (${b})`);
        updateButtons();
      },
      utterance: (u) => {
        orate.utterances.push(u);
        const extra = typeof u.duration === 'number' ? ` (${u.duration.toFixed(2)} s)` : u.message ? `: ${u.message}` : '';
        logEvent(`${u.id} ${u.event}${extra}`, u.event === 'failed');
        if (u.event === 'failed') setStatus(`utterance ${u.id} failed: ${u.message || ''}`, true);
        updateButtons();
      },
      serverError: (e) => {
        orate.serverErrors.push(e);
        logEvent(`error ${e.code}: ${e.message}`, true);
        setStatus(`server error ${e.code}: ${e.message}`, true);
      },
      closed: () => {
        orate.connected = false;
        orate.ready = null;
        binding = null;
        if (avatar && !playback.active) {
          avatar.resetPose();
          avatar.resetFace();
        }
        updateButtons();
      },
    },
  });
  live.connect();
}

function say(text, id) {
  const t = String(text === undefined ? ui.text.value : text).trim();
  if (!t || !live || !live.ready) return null;
  audio.resume();
  if (playback.active) stopPlayback();
  const uid = live.say(t, id);
  logEvent(`${uid}: “${t.length > 60 ? `${t.slice(0, 57)}…` : t}”`);
  return uid;
}

function interrupt() {
  if (!live || !live.ready) return false;
  return live.interrupt();
}

ui.form.addEventListener('submit', (e) => {
  e.preventDefault();
  say();
});
ui.text.addEventListener('keydown', (e) => {
  if (e.key === 'Enter' && !e.shiftKey) {
    e.preventDefault();
    say();
  }
});
ui.interrupt.addEventListener('click', () => interrupt());

function updateButtons() {
  const ready = !!(live && live.ready);
  ui.say.disabled = !ready;
  ui.interrupt.disabled = !ready;
  const speaking = ready && live.speaking;
  ui.conn.textContent = playback.active ? 'playing file' : speaking ? 'speaking' : ready ? 'live' : 'offline';
  ui.conn.className = `pill ${speaking || playback.active ? 'speaking' : ready ? 'on' : 'off'}`;
  ui.play.disabled = !playback.armed;
  ui.stop.disabled = !playback.active;
  orate.playback.mode = playback.timeline ? 'timeline' : playback.clip ? 'animation' : null;
  const d = playback.duration();
  const what = playback.timeline ? shortName(playback.timeline.name) : playback.clip ? `animation “${playback.clip.name || 0}”` : '';
  ui.playbackInfo.textContent = what ? `${what}${playback.wav ? ` + ${shortName(playback.wavName)}` : ''}, ${d.toFixed(2)} s` : playback.wav ? `${shortName(playback.wavName)} (add a .json or .glb)` : '';
}

// ---------------------------------------------------------------------------------------------
// Files: avatars, performances, speech

async function loadFiles(list) {
  const files = [...list];
  const ext = (f) => (f.name.match(/\.([^.]+)$/) || ['', ''])[1].toLowerCase();
  const models = files.filter((f) => ['glb', 'vrm'].includes(ext(f)));
  const jsons = files.filter((f) => ext(f) === 'json');
  const wavs = files.filter((f) => ['wav', 'wave', 'ogg', 'mp3', 'flac'].includes(ext(f)));
  const other = files.filter((f) => !models.includes(f) && !jsons.includes(f) && !wavs.includes(f));
  for (const f of other) logEvent(`${f.name}: not a .glb, .vrm, .json or .wav; ignored`, true);
  let play = false;
  try {
    if (models.length) {
      const a = await loadAvatar(models[0], models[0].name);
      if (a && a.animations.length) {
        playback.setAnimation(a);
        play = true;
      }
    }
    for (const f of jsons) {
      const json = JSON.parse(await f.text());
      playback.setTimeline(json, f.name);
      play = true;
    }
    if (wavs.length) {
      const buffer = await audio.decode(await wavs[0].arrayBuffer());
      playback.setWav(buffer, wavs[0].name);
      play = play || playback.armed;
    }
  } catch (e) {
    const msg = e && e.message ? e.message : String(e);
    console.error(msg);
    recordError(msg);
  }
  updateButtons();
  if (play) startPlayback();
}

async function loadUrls(urls) {
  const files = [];
  for (const u of urls) {
    const r = await fetch(u);
    if (!r.ok) throw new Error(`${u}: HTTP ${r.status}`);
    files.push(new File([await r.blob()], u.split('/').pop()));
  }
  return loadFiles(files);
}

function startPlayback() {
  if (!playback.armed || !avatar) return false;
  audio.resume();
  if (avatar) {
    avatar.resetPose();
    avatar.resetFace();
  }
  const ok = playback.start();
  if (ok) {
    const note = playback.wav && !audio.running ? ' (audio is blocked until you click the page)' : '';
    setStatus(`playing ${ui.playbackInfo.textContent}${note}`);
  }
  updateButtons();
  return ok;
}

function stopPlayback() {
  playback.stop();
  updateButtons();
  setStatus(live && live.ready ? 'live' : 'stopped');
}

ui.play.addEventListener('click', () => startPlayback());
ui.stop.addEventListener('click', () => stopPlayback());
ui.avatarFile.addEventListener('change', () => {
  if (ui.avatarFile.files.length) loadAvatar(ui.avatarFile.files[0], ui.avatarFile.files[0].name);
});
ui.avatarDefault.addEventListener('click', () => loadAvatar(config.avatar, 'built-in avatar'));
ui.playFile.addEventListener('change', () => {
  if (ui.playFile.files.length) loadFiles(ui.playFile.files);
});

let dragDepth = 0;
window.addEventListener('dragenter', (e) => {
  e.preventDefault();
  dragDepth += 1;
  document.body.classList.add('dragging');
});
window.addEventListener('dragleave', () => {
  dragDepth = Math.max(0, dragDepth - 1);
  if (!dragDepth) document.body.classList.remove('dragging');
});
window.addEventListener('dragover', (e) => e.preventDefault());
window.addEventListener('drop', (e) => {
  e.preventDefault();
  dragDepth = 0;
  document.body.classList.remove('dragging');
  if (e.dataTransfer && e.dataTransfer.files.length) loadFiles(e.dataTransfer.files);
});

// ---------------------------------------------------------------------------------------------
// The frame loop

const face = new Float32Array(64);
let targetsTmp = new Float32Array(0);
let jointsTmp = [];
const qa = [0, 0, 0, 1];
const rootTmp = [0, 0, 0];
let lastShown = -1;
let renderTimes = [];
let lastReadout = 0;

function applyLive(s, faceToo) {
  const { a, b, alpha } = s;
  const nf = a.face.length;
  for (let k = 0; k < nf; ++k) face[k] = b ? a.face[k] + (b.face[k] - a.face[k]) * alpha : a.face[k];
  const nj = a.joints.length;
  if (jointsTmp.length !== nj) jointsTmp = Array.from({ length: nj }, () => [0, 0, 0, 1]);
  for (let j = 0; j < nj; ++j) {
    const qa0 = a.joints[j];
    const qb0 = b && b.joints[j] ? b.joints[j] : qa0;
    qa[0] = qa0[0]; qa[1] = qa0[1]; qa[2] = qa0[2]; qa[3] = qa0[3];
    THREE.Quaternion.slerpFlat(jointsTmp[j], 0, qa, 0, qb0, 0, alpha);
  }
  const ra = a.root || [0, 0, 0];
  const rb = (b && b.root) || ra;
  for (let k = 0; k < 3; ++k) rootTmp[k] = ra[k] + (rb[k] - ra[k]) * alpha;
  if (faceToo) {
    avatar.applyFace(binding, face.subarray(0, nf));
    if (a.targets && a.targets.length) {
      const nt = a.targets.length;
      if (targetsTmp.length !== nt) targetsTmp = new Float32Array(nt);
      const bt = b && b.targets && b.targets.length === nt ? b.targets : a.targets;
      for (let k = 0; k < nt; ++k) targetsTmp[k] = a.targets[k] + (bt[k] - a.targets[k]) * alpha;
      avatar.applyTargets(binding, targetsTmp);
    }
  }
  avatar.applyBody(binding, jointsTmp, a.root ? rootTmp : null);
  orate.framesApplied += 1;
  if (a.i !== lastShown) {
    lastShown = a.i;
    orate.lastFrame = { i: a.i, t: a.t, utterance: a.utterance === undefined ? null : a.utterance };
  }
}

function sample() {
  if (!avatar) return { morph: {}, bones: {} };
  const morph = {};
  const names = orate.ready ? orate.ready.blendshapes : SAMPLE_MORPHS;
  for (const n of names) {
    const w = avatar.morphWeight(n);
    if (w !== null) morph[n] = w;
  }
  const bones = {};
  avatar.bones.forEach((bn, i) => {
    const name = avatar.boneNames[i];
    if (SAMPLE_BONES.test(name)) bones[name] = [bn.quaternion.x, bn.quaternion.y, bn.quaternion.z, bn.quaternion.w];
  });
  return { morph, bones, root: avatar.hips ? avatar.hips.position.toArray() : null };
}

function tick() {
  requestAnimationFrame(tick);
  const p = performance.now() / 1000;
  renderTimes.push(p);
  if (renderTimes.length > 61) renderTimes.shift();
  try {
    if (avatar) {
      const liveFrame = live && live.ready && binding ? live.at(p) : null;
      if (playback.active) {
        // Playing a file: the file drives the face (and the body for an animation); a live
        // session, when there is one, keeps the body in its idle motion under a face-only file.
        if (!playback.update(p)) {
          updateButtons();
          setStatus(live && live.ready ? 'playback ended; live' : 'playback ended');
        } else if (liveFrame && playback.timeline) {
          applyLive(liveFrame, false);
        }
        orate.playback.active = playback.active;
        orate.playback.time = playback.time;
        orate.playback.duration = playback.duration();
        orate.playback.framesApplied = playback.framesApplied;
      } else if (liveFrame) {
        applyLive(liveFrame, true);
      }
    }
    if (live) {
      orate.framesReceived = live.framesReceived;
      orate.audioChunks = live.audioChunks;
      orate.audioSamples = live.audioSamples;
    }
    orate.audioPlayed = audio.played;
    orate.audioState = audio.ctx ? audio.ctx.state : 'none';
    if (p - lastReadout > 0.25) {
      lastReadout = p;
      const s = sample();
      orate.morph = s.morph;
      orate.bones = s.bones;
      readout(p);
    }
    stage.render();
  } catch (e) {
    recordError(`frame loop: ${e && e.message ? e.message : e}`);
    console.error(e);
  }
}

function readout(p) {
  const r = renderTimes;
  const renderFps = r.length > 1 ? (r.length - 1) / (r[r.length - 1] - r[0] || 1) : 0;
  const ms = (x) => (x === null || x === undefined ? '   –' : `${Math.round(x * 1000)}`.padStart(4));
  const lines = [`render ${renderFps.toFixed(1).padStart(5)} fps`];
  const stats = { renderFps };
  if (live && live.ready) {
    const buffered = live.frames.length ? live.clock.pageTime(live.frames[live.frames.length - 1].t) - p : 0;
    stats.frameFps = live.receiveRate();
    stats.rtt = live.rtt;
    stats.frameDelay = live.frameDelay;
    stats.buffer = buffered;
    stats.sayToVoice = live.sayToVoice;
    stats.lateFrames = live.clock.late;
    stats.resyncs = live.clock.resyncs;
    lines.push(
      `frames ${stats.frameFps.toFixed(1).padStart(5)} /s  #${live.lastReceived ? live.lastReceived.i : '-'}`,
      `buffer ${ms(buffered)} ms  late ${live.clock.late}`,
      `rtt    ${ms(live.rtt)} ms  delay ${ms(live.frameDelay)} ms`,
      `say→voice ${ms(live.sayToVoice)} ms`,
      `audio  ${live.audioChunks} chunks (${audio.ctx ? audio.ctx.state : 'none'})`,
    );
  } else if (playback.active) {
    lines.push(`file   ${playback.time.toFixed(2)} / ${playback.duration().toFixed(2)} s`);
  }
  orate.stats = stats;
  ui.readout.textContent = lines.join('\n');
}

// ---------------------------------------------------------------------------------------------

updateButtons();
requestAnimationFrame(tick);
loadAvatar(config.avatar, config.avatar === 'avatar/default.glb' ? 'built-in avatar' : config.avatar).then((a) => {
  if (!a && config.live && !live) startLive(); // no avatar: still go live, on orate's skeleton
});
