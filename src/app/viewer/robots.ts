import * as THREE from 'three';
import type { InchwormFrame, P3 } from '../sim/inchworm.ts';
import { faceStrutGeometry, FACE_ROTATIONS } from './cuboct.ts';

const ROBOT_COLOURS = [0xf25f5c, 0xffe066, 0x70c1b3, 0xc77dff, 0xff9f1c, 0x9ef01a, 0xf15bb5, 0x00bbf9];

/** One articulated inchworm: two feet, two two-link legs meeting at the hub, and a carried voxel. */
class RobotModel {
  readonly group = new THREE.Group();
  private links: THREE.Mesh[] = [];
  private joints: THREE.Mesh[] = [];
  private feet: THREE.Mesh[] = [];
  private carried = new THREE.Group();
  private material: THREE.MeshLambertMaterial;

  constructor(colour: number, shared: { link: THREE.CylinderGeometry; joint: THREE.SphereGeometry; foot: THREE.BoxGeometry; strut: THREE.BufferGeometry; strutMaterial: THREE.Material }) {
    this.material = new THREE.MeshLambertMaterial({ color: colour });
    for (let i = 0; i < 4; i++) { const m = new THREE.Mesh(shared.link, this.material); this.links.push(m); this.group.add(m); }
    for (let i = 0; i < 5; i++) { const m = new THREE.Mesh(shared.joint, this.material); this.joints.push(m); this.group.add(m); }
    for (let i = 0; i < 2; i++) { const m = new THREE.Mesh(shared.foot, this.material); this.feet.push(m); this.group.add(m); }
    for (let f = 0; f < 6; f++) {
      const m = new THREE.Mesh(shared.strut, shared.strutMaterial);
      m.quaternion.copy(FACE_ROTATIONS[f]);
      this.carried.add(m);
    }
    this.carried.scale.setScalar(0.45);
    this.group.add(this.carried);
  }

  setSelected(on: boolean): void { this.material.emissive.setHex(on ? 0x333333 : 0x000000); }

  update(f: InchwormFrame, carrying: boolean): void {
    const v = (p: P3) => new THREE.Vector3(p[0], p[1], p[2]);
    const segs: [P3, P3][] = [[f.backAnkle, f.backKnee], [f.backKnee, f.hub], [f.hub, f.frontKnee], [f.frontKnee, f.frontAnkle]];
    segs.forEach(([a, b], i) => placeLink(this.links[i], v(a), v(b)));
    [f.backAnkle, f.backKnee, f.hub, f.frontKnee, f.frontAnkle].forEach((p, i) => this.joints[i].position.copy(v(p)));
    const up = new THREE.Vector3(0, 1, 0);
    [[f.backFoot, f.backNormal], [f.frontFoot, f.frontNormal]].forEach(([p, n], i) => {
      this.feet[i].position.copy(v(p)).addScaledVector(v(n), 0.03);
      this.feet[i].quaternion.setFromUnitVectors(up, v(n).normalize());
    });
    this.carried.visible = carrying;
    // The part rides on the placement mount, just beyond the front ankle away from the back leg.
    if (carrying) {
      const ahead = v(f.frontAnkle).sub(v(f.backAnkle)).normalize();
      this.carried.position.copy(v(f.frontAnkle)).addScaledVector(ahead, 0.3).addScaledVector(v(f.frontNormal), 0.25);
    }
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
  };

  setRobots(count: number): void {
    while (this.models.length > count) this.group.remove(this.models.pop()!.group);
    while (this.models.length < count) {
      const m = new RobotModel(ROBOT_COLOURS[this.models.length % ROBOT_COLOURS.length], this.shared);
      this.models.push(m);
      this.group.add(m.group);
    }
  }

  update(frames: InchwormFrame[], carrying: boolean[], selected: number): void {
    frames.forEach((f, i) => { this.models[i]?.update(f, carrying[i]); this.models[i]?.setSelected(i === selected); });
  }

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
