import * as THREE from 'three';
import type { P3, RobotFrame } from '../sim/robot-frames.ts';
import { faceStrutGeometry, FACE_ROTATIONS } from './cuboct.ts';

const ROBOT_COLOURS = [0xf25f5c, 0xffe066, 0x70c1b3, 0xc77dff, 0xff9f1c, 0x9ef01a, 0xf15bb5, 0x00bbf9];
/** A robot whose state is not known (live view): grey, whatever its colour. */
export const UNKNOWN_GREY = 0x6b7280;
/** A robot drawn where a hand move should have put it but its sensors do not confirm (live view): amber, with an amber ring. */
export const UNCONFIRMED_AMBER = 0xd97706;
/** Foot colours by its two tactile sensors: both engaged (seated), one, none. */
export const FOOT_SEATED = 0x5ad17a, FOOT_HALF = 0xffb020, FOOT_OPEN = 0xff3b3b;
/** Emissive glow of a robot frozen where it stopped (stopped, failed, stalled). */
const HALTED_GLOW = 0x7a0000;

/**
 * How a robot is drawn: `plain` in its colour (replay), `halted` in its colour with a red glow and a red
 * ring, `unconfirmed` amber with an amber ring (the ring tells it from a yellow or orange robot), `unknown`
 * grey. `feet` are the four tactile sensors (back 1, back 2, front 1, front 2), shown as each foot's colour,
 * or null to draw the feet like the body.
 */
export interface RobotLook { state: 'plain' | 'halted' | 'unconfirmed' | 'unknown'; feet: readonly boolean[] | null }

/** What a robot model shows, for tests: its points (lattice units), colours (hex) and look. */
export interface RobotSnapshot { visible: boolean; points: P3[]; body: number; glow: number; ring: boolean; ringColour: number; feet: [number, number]; state: RobotLook['state']; carrying: boolean }

const footColour = (a: boolean, b: boolean) => (a && b ? FOOT_SEATED : a || b ? FOOT_HALF : FOOT_OPEN);

/** One articulated inchworm: two feet, two two-link legs meeting at the hub, and a carried voxel. */
class RobotModel {
  readonly group = new THREE.Group();
  private links: THREE.Mesh[] = [];
  private joints: THREE.Mesh[] = [];
  private feet: THREE.Mesh[] = [];
  private carried = new THREE.Group();
  private material: THREE.MeshLambertMaterial;
  private footMaterials: THREE.MeshLambertMaterial[];
  private look: RobotLook = { state: 'plain', feet: null };
  private last: RobotFrame | null = null;
  private selected = false;

  /** A ring round the hip of a halted robot, red (its glow alone is lost on a red robot), or of an unconfirmed one, amber. */
  private haltRing: THREE.Mesh;

  constructor(private readonly colour: number, private readonly shared: { link: THREE.CylinderGeometry; joint: THREE.SphereGeometry; foot: THREE.BoxGeometry; strut: THREE.BufferGeometry; strutMaterial: THREE.Material; ring: THREE.TorusGeometry; ringMaterial: THREE.Material; doubtMaterial: THREE.Material }) {
    this.material = new THREE.MeshLambertMaterial({ color: colour });
    for (let i = 0; i < 4; i++) { const m = new THREE.Mesh(shared.link, this.material); this.links.push(m); this.group.add(m); }
    for (let i = 0; i < 5; i++) { const m = new THREE.Mesh(shared.joint, this.material); this.joints.push(m); this.group.add(m); }
    this.footMaterials = [0, 1].map(() => new THREE.MeshLambertMaterial({ color: colour }));
    for (let i = 0; i < 2; i++) { const m = new THREE.Mesh(shared.foot, this.footMaterials[i]); this.feet.push(m); this.group.add(m); }
    for (let f = 0; f < 6; f++) {
      const m = new THREE.Mesh(shared.strut, shared.strutMaterial);
      m.quaternion.copy(FACE_ROTATIONS[f]);
      this.carried.add(m);
    }
    // The carried part is a full voxel (one pitch), as on the real mount.
    this.group.add(this.carried);
    this.haltRing = new THREE.Mesh(shared.ring, shared.ringMaterial);
    this.haltRing.visible = false;
    this.group.add(this.haltRing);
  }

  setSelected(on: boolean): void { this.selected = on; this.paint(); }

  setLook(look: RobotLook): void { this.look = look; this.paint(); }

  private paint(): void {
    const { state, feet } = this.look;
    const body = state === 'unknown' ? UNKNOWN_GREY : state === 'unconfirmed' ? UNCONFIRMED_AMBER : this.colour;
    this.material.color.setHex(body);
    this.material.emissive.setHex(state === 'halted' ? HALTED_GLOW : this.selected ? 0x333333 : 0x000000);
    this.haltRing.visible = state === 'halted' || state === 'unconfirmed';
    this.haltRing.material = state === 'unconfirmed' ? this.shared.doubtMaterial : this.shared.ringMaterial;
    this.footMaterials.forEach((m, i) => m.color.setHex(feet && state !== 'unknown' ? footColour(feet[2 * i], feet[2 * i + 1]) : body));
  }

  snapshot(): RobotSnapshot {
    return {
      visible: true, points: this.last?.points ?? [], body: this.material.color.getHex(), glow: this.material.emissive.getHex(), ring: this.haltRing.visible,
      ringColour: (this.haltRing.material as THREE.MeshBasicMaterial).color.getHex(),
      feet: [this.footMaterials[0].color.getHex(), this.footMaterials[1].color.getHex()], state: this.look.state, carrying: this.carried.visible,
    };
  }

  /** Points: back sole, back ankle, back knee, hip, front knee, front ankle, front sole, carried voxel. */
  update(f: RobotFrame): void {
    this.last = f;
    const p = f.points.map((q: P3) => new THREE.Vector3(q[0], q[1], q[2]));
    [[1, 2], [2, 3], [3, 4], [4, 5]].forEach(([a, b], i) => placeLink(this.links[i], p[a], p[b]));
    [1, 2, 3, 4, 5].forEach((k, i) => this.joints[i].position.copy(p[k]));
    const up = new THREE.Vector3(0, 1, 0);
    [[0, 1], [6, 5]].forEach(([sole, ankle], i) => {
      // The foot plate lies on the sole, facing from the sole towards its ankle.
      const n = new THREE.Vector3().subVectors(p[ankle], p[sole]).normalize();
      this.feet[i].position.copy(p[sole]).addScaledVector(n, 0.03);
      this.feet[i].quaternion.setFromUnitVectors(up, n);
    });
    this.carried.visible = f.carrying;
    if (f.carrying) this.carried.position.copy(p[7]);
    // The ring lies round the hip, square to the line from the soles' midpoint up to it.
    const mid = new THREE.Vector3().addVectors(p[0], p[6]).multiplyScalar(0.5);
    this.haltRing.position.copy(p[3]);
    this.haltRing.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), mid.sub(p[3]).negate().normalize());
  }
}

function placeLink(mesh: THREE.Mesh, a: THREE.Vector3, b: THREE.Vector3): void {
  const d = new THREE.Vector3().subVectors(b, a);
  mesh.position.copy(a).addScaledVector(d, 0.5);
  mesh.scale.set(1, d.length(), 1);
  mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), d.normalize());
}

/** All robots of a replay plus the selected robot's path. Geometry is shared between robots. */
export class RobotLayer {
  readonly group = new THREE.Group();
  private models: RobotModel[] = [];
  private path: THREE.Line | null = null;
  private shared = {
    link: new THREE.CylinderGeometry(0.05, 0.05, 1, 8),
    joint: new THREE.SphereGeometry(0.08, 10, 8),
    foot: new THREE.BoxGeometry(0.5, 0.06, 0.5),
    strut: faceStrutGeometry(0.04),
    strutMaterial: new THREE.MeshLambertMaterial({ color: 0xb9f2ff }),
    ring: new THREE.TorusGeometry(0.28, 0.035, 8, 32),
    ringMaterial: new THREE.MeshBasicMaterial({ color: FOOT_OPEN }),
    doubtMaterial: new THREE.MeshBasicMaterial({ color: UNCONFIRMED_AMBER }),
  };

  setRobots(count: number): void {
    while (this.models.length > count) this.group.remove(this.models.pop()!.group);
    while (this.models.length < count) {
      const m = new RobotModel(ROBOT_COLOURS[this.models.length % ROBOT_COLOURS.length], this.shared);
      this.models.push(m);
      this.group.add(m.group);
    }
  }

  update(frames: RobotFrame[], selected: number): void {
    frames.forEach((f, i) => { this.models[i]?.update(f); this.models[i]?.setSelected(i === selected); });
  }

  /** Sets how each robot is drawn (by index; missing ones unchanged). */
  setLooks(looks: readonly RobotLook[]): void { looks.forEach((l, i) => this.models[i]?.setLook(l)); }

  /** What each robot model shows now (for tests and debugging). */
  snapshot(): RobotSnapshot[] { return this.models.map((m) => ({ ...m.snapshot(), visible: this.group.visible })); }

  /** Draws a polyline through the points (the selected robot's foot positions over its plan). */
  setPath(points: P3[] | null, colourIndex = 0): void {
    if (this.path) { this.group.remove(this.path); this.path.geometry.dispose(); this.path = null; }
    if (!points || points.length < 2) return;
    const g = new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(p[0], p[1], p[2] + 0.02)));
    this.path = new THREE.Line(g, new THREE.LineBasicMaterial({ color: ROBOT_COLOURS[colourIndex % ROBOT_COLOURS.length] }));
    this.group.add(this.path);
  }

  static colour(i: number): string { return `#${ROBOT_COLOURS[i % ROBOT_COLOURS.length].toString(16).padStart(6, '0')}`; }
}
