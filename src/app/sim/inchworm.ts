import type { Face, Vec3 } from '../../core/lattice/faces.ts';
import { FACE_DIR, faceId } from '../../core/lattice/faces.ts';
import type { ReplayFoot, RobotMoment } from './replay.ts';

/** Drawn robot geometry in lattice units (1 = one pitch). */
export interface InchwormGeometry { a1: number; a2: number; ankle: number; clearance: number }

export type P3 = [number, number, number];

/** World points of one robot at one moment, plus the joint angles (degrees) that produce them. */
export interface InchwormFrame {
  backFoot: P3; frontFoot: P3; backAnkle: P3; frontAnkle: P3; backKnee: P3; frontKnee: P3; hub: P3;
  backNormal: P3; frontNormal: P3;
  /** Per leg: hip θ1 between the hub's normal axis and link a1, knee θ2 between the links, ankle θ3 between link a2 and the foot normal. */
  angles: { back: [number, number, number]; front: [number, number, number] };
  reachable: boolean;
}

const add = (a: P3, b: P3, s = 1): P3 => [a[0] + b[0] * s, a[1] + b[1] * s, a[2] + b[2] * s];
const sub = (a: P3, b: P3): P3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a: P3, b: P3): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const len = (a: P3): number => Math.sqrt(dot(a, a));
const norm = (a: P3): P3 => { const l = len(a) || 1; return [a[0] / l, a[1] / l, a[2] / l]; };
const lerp = (a: P3, b: P3, u: number): P3 => [a[0] + (b[0] - a[0]) * u, a[1] + (b[1] - a[1]) * u, a[2] + (b[2] - a[2]) * u];
const deg = (r: number): number => (r * 180) / Math.PI;
const angle = (a: P3, b: P3): number => deg(Math.acos(Math.max(-1, Math.min(1, dot(norm(a), norm(b))))));

function normalOf(face: Face): P3 {
  const f = faceId(face);
  return [FACE_DIR[3 * f], FACE_DIR[3 * f + 1], FACE_DIR[3 * f + 2]];
}
/** Centre of the gripped face (lattice units). */
function faceCentre(foot: ReplayFoot): P3 {
  const n = normalOf(foot.face);
  return [foot.cell[0] + n[0] / 2, foot.cell[1] + n[1] / 2, foot.cell[2] + n[2] / 2];
}

/**
 * Where a foot is during a motion: on a parabola between its start and end face centres
 * (the paper's y = -x² + Px, scaled so its top is `clearance` above the straight line), lifted along
 * the mean of the two face normals. A foot that does not move stays put.
 */
function footAt(from: ReplayFoot, to: ReplayFoot, u: number, clearance: number, pivot: P3 | null): { p: P3; n: P3 } {
  const p0 = faceCentre(from), p1 = faceCentre(to);
  const n0 = normalOf(from.face), n1 = normalOf(to.face);
  const moved = len(sub(p1, p0)) > 1e-9 || from.face !== to.face;
  if (!moved) return { p: p0, n: n0 };
  if (pivot && from.face === to.face) {
    // A turn: the foot swings about the pivot foot's normal, counter-clockwise, lifted mid-way.
    const r0 = sub(p0, pivot), r1 = sub(p1, pivot);
    const cross = cross_(r0, r1);
    let a = Math.atan2(dot(cross, n0), dot(r0, r1));
    if (Math.abs(Math.abs(a) - Math.PI) < 1e-6) a = Math.PI;
    const b = norm(cross_(n0, r0)), rl = len(r0);
    const c = Math.cos(a * u), s = Math.sin(a * u);
    const p = add(add(pivot, r0, c), b, s * rl);
    return { p: add(p, n0, 4 * u * (1 - u) * clearance * 0.5), n: n0 };
  }
  const n = norm(lerp(n0, n1, u));
  const lift = 4 * u * (1 - u) * clearance;
  return { p: add(lerp(p0, p1, u), norm(add(n0, n1)), lift), n };
}

const cross_ = (a: P3, b: P3): P3 => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];

/**
 * Planar two-link leg from the ankle to the hub: the knee lies in the plane of (ankle, hub, normal),
 * bent away from the other leg. Returns null when the hub is out of reach.
 */
function knee(ankle: P3, hub: P3, bendAway: P3, a1: number, a2: number): P3 | null {
  const d = sub(hub, ankle), dl = len(d);
  if (dl > a1 + a2 - 1e-6 || dl < Math.abs(a1 - a2) + 1e-6) return null;
  // Distance along ankle→hub of the knee's foot point, and the knee's offset from the line.
  const x = (a2 * a2 - a1 * a1 + dl * dl) / (2 * dl);
  const h = Math.sqrt(Math.max(0, a2 * a2 - x * x));
  const dir = norm(d);
  const side = norm(sub(bendAway, dir.map((c) => c * dot(bendAway, dir)) as P3));
  return add(add(ankle, dir, x), side, h);
}

const sameFoot = (a: ReplayFoot, b: ReplayFoot): boolean =>
  a.face === b.face && a.cell[0] === b.cell[0] && a.cell[1] === b.cell[1] && a.cell[2] === b.cell[2];

/** The robot's joint positions and angles for one replay moment. */
export function inchwormFrame(m: RobotMoment, g: InchwormGeometry): InchwormFrame {
  const backFixed = sameFoot(m.from.back, m.to.back), frontFixed = sameFoot(m.from.front, m.to.front);
  const turnType = m.motion?.type.startsWith('turn') ?? false;
  const back = footAt(m.from.back, m.to.back, m.u, g.clearance, turnType && frontFixed ? faceCentre(m.from.front) : null);
  const front = footAt(m.from.front, m.to.front, m.u, g.clearance, turnType && backFixed ? faceCentre(m.from.back) : null);
  const backAnkle = add(back.p, back.n, g.ankle), frontAnkle = add(front.p, front.n, g.ankle);
  const mid = lerp(backAnkle, frontAnkle, 0.5);
  const up = norm(add(back.n, front.n));
  const half = len(sub(frontAnkle, backAnkle)) / 2;
  // Hub height: legs at 85 % of full reach, never lower than the ankles.
  const reach = 0.85 * (g.a1 + g.a2);
  const hub = add(mid, len(up) > 0.1 ? up : back.n, Math.sqrt(Math.max(0.01, reach * reach - half * half)));
  const span = norm(sub(frontAnkle, backAnkle));
  const bk = knee(backAnkle, hub, span.map((c) => -c) as P3, g.a1, g.a2);
  const fk = knee(frontAnkle, hub, span, g.a1, g.a2);
  const reachable = bk !== null && fk !== null;
  const backKnee = bk ?? lerp(backAnkle, hub, 0.5), frontKnee = fk ?? lerp(frontAnkle, hub, 0.5);
  const legAngles = (ankle: P3, kn: P3, n: P3): [number, number, number] => [
    angle(sub(kn, hub), up.map((c) => -c) as P3),
    180 - angle(sub(hub, kn), sub(ankle, kn)) + 0,
    angle(sub(kn, ankle), n),
  ];
  return {
    backFoot: back.p, frontFoot: front.p, backAnkle, frontAnkle, backKnee, frontKnee, hub,
    backNormal: back.n, frontNormal: front.n,
    angles: { back: legAngles(backAnkle, backKnee, back.n), front: legAngles(frontAnkle, frontKnee, front.n) },
    reachable,
  };
}

/** The face centre of a foot, exported for path drawing. */
export const footCentre = (f: ReplayFoot): Vec3 => faceCentre(f) as Vec3;
