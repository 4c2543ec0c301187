// An avatar loaded from glTF binary (.glb, .vrm): its skeleton as the live protocol wants it, its
// morph targets by ARKit name, its rest pose, and the functions that pose it from a frame.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const loader = new GLTFLoader();

// The 52 ARKit blendshape names (lower case): targets so named are driven by `frame.face` directly.
const ARKIT = new Set(
  ('eyeBlinkLeft eyeLookDownLeft eyeLookInLeft eyeLookOutLeft eyeLookUpLeft eyeSquintLeft eyeWideLeft ' +
    'eyeBlinkRight eyeLookDownRight eyeLookInRight eyeLookOutRight eyeLookUpRight eyeSquintRight eyeWideRight ' +
    'jawForward jawLeft jawRight jawOpen mouthClose mouthFunnel mouthPucker mouthLeft mouthRight ' +
    'mouthSmileLeft mouthSmileRight mouthFrownLeft mouthFrownRight mouthDimpleLeft mouthDimpleRight ' +
    'mouthStretchLeft mouthStretchRight mouthRollLower mouthRollUpper mouthShrugLower mouthShrugUpper ' +
    'mouthPressLeft mouthPressRight mouthLowerDownLeft mouthLowerDownRight mouthUpperUpLeft mouthUpperUpRight ' +
    'browDownLeft browDownRight browInnerUp browOuterUpLeft browOuterUpRight cheekPuff cheekSquintLeft ' +
    'cheekSquintRight noseSneerLeft noseSneerRight tongueOut')
    .toLowerCase()
    .split(' '),
);
// VRM 0.x preset names as VRM 1.0 spells them (docs/avatar.md, "Expressions (VRM)").
const VRM0_PRESETS = {
  a: 'aa', i: 'ih', u: 'ou', e: 'ee', o: 'oh', joy: 'happy', sorrow: 'sad', fun: 'relaxed', angry: 'angry',
  surprised: 'surprised', blink: 'blink', blink_l: 'blinkLeft', blink_r: 'blinkRight', lookup: 'lookUp',
  lookdown: 'lookDown', lookleft: 'lookLeft', lookright: 'lookRight', neutral: 'neutral',
};

// Hips (the bone `frame.root` moves when a skeleton was sent) in the common rigs' spellings.
const HIPS = /^(mixamorig[:_]?)?hips$|^pelvis$|^j_bip_c_hips$|^hips?_?jnt$|^root_?hips$/i;
const HEAD = /^(mixamorig[:_]?)?head$|^j_bip_c_head$/i;
const LEFT_SIDE = /^(mixamorig[:_]?)?left(arm|upleg|shoulder|eye)$|^j_bip_l_(upperarm|upperleg|shoulder)$|^(upperarm|thigh|shoulder)[._]l$/i;

export class Avatar {
  // gltf: GLTFLoader's result; label: a name for messages.
  constructor(gltf, label) {
    this.label = label;
    this.gltf = gltf;
    this.scene = gltf.scene || gltf.scenes[0];
    this.animations = gltf.animations || [];
    this.root = new THREE.Group();
    this.root.add(this.scene);
    this.scene.updateMatrixWorld(true);

    // The glTF node names as written (three sanitises them: "mixamorig:Hips" -> "mixamorigHips").
    const json = gltf.parser ? gltf.parser.json : null;
    const assoc = gltf.parser ? gltf.parser.associations : null;
    const originalName = (obj) => {
      const a = assoc && assoc.get(obj);
      if (a && a.nodes !== undefined && json && json.nodes[a.nodes] && json.nodes[a.nodes].name) {
        return json.nodes[a.nodes].name;
      }
      return obj.name;
    };

    this.meshes = [];
    this.skinned = [];
    this.scene.traverse((o) => {
      if (o.isMesh) {
        this.meshes.push(o);
        o.frustumCulled = false; // skinned bounds do not follow the pose
        if (o.isSkinnedMesh) this.skinned.push(o);
      }
    });

    // Bones: those of the first skinned mesh's skeleton, plus any other skin's, parents first.
    const boneSet = new Set();
    for (const m of this.skinned) for (const b of m.skeleton.bones) boneSet.add(b);
    const roots = [...boneSet].filter((b) => !boneSet.has(b.parent));
    this.bones = [];
    const visit = (b) => {
      this.bones.push(b);
      for (const c of b.children) if (boneSet.has(c)) visit(c);
    };
    roots.forEach(visit);
    const index = new Map(this.bones.map((b, i) => [b, i]));
    this.boneByName = new Map();
    this.boneNames = this.bones.map((b) => {
      const n = originalName(b);
      if (!this.boneByName.has(n)) this.boneByName.set(n, b);
      if (!this.boneByName.has(b.name)) this.boneByName.set(b.name, b);
      return n;
    });

    // Rest pose (glTF node TRS), and the scale of each bone's parent so that translations can be
    // given in metres (armatures exported from FBX often carry a 0.01 scale above the bones).
    this.rest = this.bones.map((b) => ({ position: b.position.clone(), quaternion: b.quaternion.clone(), scale: b.scale.clone() }));
    this.parentScale = this.bones.map((b) => {
      const s = new THREE.Vector3(1, 1, 1);
      if (b.parent) b.parent.getWorldScale(s);
      return (Math.abs(s.x) + Math.abs(s.y) + Math.abs(s.z)) / 3 || 1;
    });
    this.skeletonJoints = this.bones.map((b, i) => {
      const p = b.parent && index.has(b.parent) ? index.get(b.parent) : -1;
      const s = this.parentScale[i];
      const t = this.rest[i].position;
      const q = this.rest[i].quaternion;
      return {
        name: this.boneNames[i],
        parent: p,
        translation: [t.x * s, t.y * s, t.z * s].map(round6),
        rotation: [q.x, q.y, q.z, q.w].map(round6),
      };
    });

    // Morph targets by lower-case name over every mesh (also after a "prefix." as Maya writes),
    // and by exact name.
    this.morphs = new Map();
    this.morphsExact = new Map();
    const add = (map, key, entry) => {
      if (!map.has(key)) map.set(key, []);
      if (!map.get(key).some((e) => e.mesh === entry.mesh && e.index === entry.index)) map.get(key).push(entry);
    };
    for (const m of this.meshes) {
      if (!m.morphTargetDictionary || !m.morphTargetInfluences) continue;
      for (const [name, i] of Object.entries(m.morphTargetDictionary)) {
        const entry = { mesh: m, index: i };
        add(this.morphs, name.toLowerCase(), entry);
        const dot = name.lastIndexOf('.');
        if (dot >= 0) add(this.morphs, name.slice(dot + 1).toLowerCase(), entry);
        add(this.morphsExact, name, entry);
      }
    }
    this.expressions = readVrmExpressions(json, assoc, this.scene);

    this.hips = this.findBone(HIPS);
    this.head = this.findBone(HEAD);
    this.binding = null;
  }

  static async load(source, label) {
    let gltf;
    if (typeof source === 'string') {
      gltf = await loader.loadAsync(source);
    } else {
      const data = source instanceof ArrayBuffer ? source : await source.arrayBuffer();
      gltf = await new Promise((resolve, reject) => loader.parse(data, '', resolve, reject));
    }
    return new Avatar(gltf, label || (typeof source === 'string' ? source : source.name));
  }

  findBone(re) {
    for (let i = 0; i < this.bones.length; ++i) {
      if (re.test(this.boneNames[i]) || re.test(this.bones[i].name)) return this.bones[i];
    }
    return null;
  }

  // +1 when the avatar faces +Z (glTF's convention, VRM 1.0), -1 when it faces -Z (VRM 0.x):
  // a left-side bone lies at +X in the first case.
  facing() {
    const left = this.findBone(LEFT_SIDE);
    if (!left || !this.hips) return 1;
    this.resetPose();
    this.scene.updateMatrixWorld(true);
    const l = left.getWorldPosition(new THREE.Vector3());
    const h = this.hips.getWorldPosition(new THREE.Vector3());
    return l.x - h.x >= 0 ? 1 : -1;
  }

  skeletonMessage() {
    return { joints: this.skeletonJoints };
  }

  // The names for `open.morph_targets`: every target name and VRM expression, when any of them is
  // not an ARKit name (the server then drives visemes and expressions); none otherwise, as the 52
  // ARKit weights of every frame already drive all the targets.
  morphTargetMessage() {
    const names = [...this.expressions.keys(), ...this.morphsExact.keys()];
    const unique = [...new Set(names)];
    const other = unique.some((n) => !ARKIT.has(n.toLowerCase()) && !ARKIT.has(n.slice(n.lastIndexOf('.') + 1).toLowerCase()));
    return other ? unique : [];
  }

  morphTargetCount() {
    return this.morphs.size;
  }

  resetPose() {
    this.bones.forEach((b, i) => {
      b.position.copy(this.rest[i].position);
      b.quaternion.copy(this.rest[i].quaternion);
      b.scale.copy(this.rest[i].scale);
    });
  }

  resetFace() {
    for (const m of this.meshes) if (m.morphTargetInfluences) m.morphTargetInfluences.fill(0);
  }

  // Binds the names of a `ready` message (or of a timeline's channels) to this avatar.
  bind(blendshapes, joints, parents, targetNames) {
    const face = (blendshapes || []).map((n) => this.morphs.get(String(n).toLowerCase()) || []);
    const bones = (joints || []).map((n) => this.boneByName.get(n) || null);
    let rootIndex = -1;
    if (joints && joints.length) {
      // `root` is the hips' translation (protocol.md, "Skeleton"); the first root joint otherwise.
      rootIndex = joints.findIndex((n) => HIPS.test(n));
      if (rootIndex < 0 && parents) rootIndex = parents.findIndex((p) => p < 0);
      if (rootIndex < 0) rootIndex = 0;
    }
    const rootBone = rootIndex >= 0 ? bones[rootIndex] : null;
    const rootScale = rootBone ? this.parentScale[this.bones.indexOf(rootBone)] : 1;
    const boundFace = face.filter((l) => l.length).length;
    const targets = (targetNames || []).map((n) => {
      if (this.expressions.has(n)) return this.expressions.get(n);
      const l = this.morphsExact.get(n) || this.morphs.get(String(n).toLowerCase()) || [];
      return l.map((e) => ({ mesh: e.mesh, index: e.index, weight: 1 }));
    });
    const targetSlots = [...new Set(targets.flat().map((e) => e.mesh))].map((mesh) => ({
      mesh,
      indices: [...new Set(targets.flat().filter((e) => e.mesh === mesh).map((e) => e.index))],
    }));
    const boundBones = bones.filter((b) => b).length;
    return {
      blendshapes: blendshapes || [], face, joints: joints || [], bones, rootIndex, rootBone, rootScale, boundFace, boundBones,
      targets, targetSlots, boundTargets: targets.filter((l) => l.length).length,
    };
  }

  applyFace(binding, weights) {
    const n = Math.min(weights.length, binding.face.length);
    for (let i = 0; i < n; ++i) {
      const w = weights[i];
      for (const t of binding.face[i]) t.mesh.morphTargetInfluences[t.index] = w;
    }
  }

  // `frame.targets` (one weight per `ready.targets` name): a morph target, or a VRM expression
  // through its binds (summed where expressions share a target, clamped to [0, 1]).
  applyTargets(binding, weights) {
    if (!weights || !binding.targets.length) return;
    for (const s of binding.targetSlots) for (const i of s.indices) s.mesh.morphTargetInfluences[i] = 0;
    const n = Math.min(weights.length, binding.targets.length);
    for (let k = 0; k < n; ++k) {
      const w = weights[k];
      if (!w) continue;
      for (const e of binding.targets[k]) e.mesh.morphTargetInfluences[e.index] += e.weight * w;
    }
    for (const s of binding.targetSlots) {
      for (const i of s.indices) s.mesh.morphTargetInfluences[i] = Math.min(1, Math.max(0, s.mesh.morphTargetInfluences[i]));
    }
  }

  applyBody(binding, joints, root) {
    const n = Math.min(joints.length, binding.bones.length);
    for (let i = 0; i < n; ++i) {
      const b = binding.bones[i];
      const q = joints[i];
      if (b && q) b.quaternion.set(q[0], q[1], q[2], q[3]).normalize();
    }
    if (binding.rootBone && root) {
      const s = binding.rootScale;
      binding.rootBone.position.set(root[0] / s, root[1] / s, root[2] / s);
    }
  }

  // The weight a target has now (read back from the first mesh that has it).
  morphWeight(name) {
    const l = this.morphs.get(name.toLowerCase());
    if (!l || !l.length) return null;
    return l[0].mesh.morphTargetInfluences[l[0].index];
  }

  dispose() {
    this.root.removeFromParent();
    this.root.traverse((o) => {
      if (o.geometry) o.geometry.dispose();
      if (o.material) {
        for (const m of Array.isArray(o.material) ? o.material : [o.material]) {
          for (const v of Object.values(m)) if (v && v.isTexture) v.dispose();
          m.dispose();
        }
      }
    });
  }
}

// VRM expressions (1.0 `VRMC_vrm.expressions`, 0.x `VRM.blendShapeMaster`): name (1.0 spelling)
// -> [{mesh, index, weight}] over the three.js meshes of the bound node (1.0) or glTF mesh (0.x).
function readVrmExpressions(json, assoc, scene) {
  const out = new Map();
  const ext = json && json.extensions;
  if (!ext || !assoc || (!ext.VRMC_vrm && !ext.VRM)) return out;
  const byNode = new Map();
  const byMesh = new Map();
  const push = (map, key, mesh) => {
    if (!map.has(key)) map.set(key, []);
    if (!map.get(key).includes(mesh)) map.get(key).push(mesh);
  };
  scene.traverse((o) => {
    const a = assoc.get(o);
    if (!a) return;
    const meshes = o.isMesh ? [o] : o.children.filter((c) => c.isMesh);
    for (const m of meshes) {
      if (!m.morphTargetInfluences) continue;
      if (a.nodes !== undefined) push(byNode, a.nodes, m);
      const am = assoc.get(m);
      if (am && am.meshes !== undefined) push(byMesh, am.meshes, m);
    }
  });
  const addBinds = (name, binds, meshesOf, scale) => {
    const list = [];
    for (const b of binds || []) {
      const meshes = meshesOf(b) || [];
      const w = (typeof b.weight === 'number' ? b.weight : 1) * scale;
      for (const m of meshes) if (b.index < m.morphTargetInfluences.length) list.push({ mesh: m, index: b.index, weight: w });
    }
    if (list.length && !out.has(name)) out.set(name, list);
  };
  if (ext.VRMC_vrm && ext.VRMC_vrm.expressions) {
    const e = ext.VRMC_vrm.expressions;
    for (const group of [e.preset || {}, e.custom || {}]) {
      for (const [name, def] of Object.entries(group)) addBinds(name, def.morphTargetBinds, (b) => byNode.get(b.node), 1);
    }
  } else if (ext.VRM && ext.VRM.blendShapeMaster) {
    for (const g of ext.VRM.blendShapeMaster.blendShapeGroups || []) {
      const preset = String(g.presetName || '').toLowerCase();
      const name = VRM0_PRESETS[preset] || g.name;
      if (!name || preset === 'unknown' && !g.name) continue;
      addBinds(name, g.binds, (b) => byMesh.get(b.mesh), 0.01);
    }
  }
  return out;
}

function round6(x) {
  return Math.round(x * 1e6) / 1e6;
}
