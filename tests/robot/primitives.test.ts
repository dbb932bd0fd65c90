import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { FACE_DIR, FACES, type Vec3 } from '../../src/core/lattice/faces.ts';
import { BLOCKED, EMPTY, Occupancy, VOXEL } from '../../src/core/robot/occupancy.ts';
import { HEADING, ORIENTS, bodyCells, localToWorld, makePose, poseOrient, type Pose } from '../../src/core/robot/pose.ts';
import {
  MAY_EMPTY, MAY_VOXEL, MOVE_COUNT, MOVE_TYPES, MoveTable, PRIMITIVES, ReachTable, idToPose, legalMoves, poseAfter, poseProblem, poseToId, reachCells, sweptCells, type MotionType,
} from '../../src/core/robot/primitives.ts';

const flat = (back: Vec3, front: Vec3, face: Pose['back']['face'] = '+z'): Pose => ({ back: { cell: back, face }, front: { cell: front, face } });
const types = (world: Occupancy, pose: Pose): MotionType[] => legalMoves(world, pose).map((m) => m.type);
const moveTo = (world: Occupancy, pose: Pose, type: MotionType): Pose => {
  const m = legalMoves(world, pose).find((x) => x.type === type);
  if (!m) throw new Error(`${type} is not legal`);
  return m.pose;
};
const faceCentre = (f: Pose['back']): Vec3 => {
  const id = FACES.indexOf(f.face);
  return [0, 1, 2].map((i) => f.cell[i] + FACE_DIR[3 * id + i] / 2) as Vec3;
};
const dist = (a: Vec3, b: Vec3) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

describe('orientations', () => {
  it('number 24 distinct (normal, heading) pairs whose next heading is the left turn n × h', () => {
    const seen = new Set<string>();
    for (let o = 0; o < ORIENTS; o++) {
      const n = o >> 2, h = HEADING[o];
      expect(h >> 1).not.toBe(n >> 1);
      seen.add(`${n},${h}`);
      const left = localToWorld(o, 0, 1, 0);
      const nv = [FACE_DIR[3 * n], FACE_DIR[3 * n + 1], FACE_DIR[3 * n + 2]], hv = [FACE_DIR[3 * h], FACE_DIR[3 * h + 1], FACE_DIR[3 * h + 2]];
      expect(left).toEqual([(nv[1] * hv[2] - nv[2] * hv[1]) | 0, (nv[2] * hv[0] - nv[0] * hv[2]) | 0, (nv[0] * hv[1] - nv[1] * hv[0]) | 0]);
      const next = HEADING[(o & ~3) | ((o + 1) & 3)];
      expect([FACE_DIR[3 * next], FACE_DIR[3 * next + 1], FACE_DIR[3 * next + 2]]).toEqual(left);
    }
    expect(seen.size).toBe(24);
  });

  it('reject poses whose feet are not flat on adjacent voxels', () => {
    expect(poseOrient(flat([0, 0, 0], [1, 0, 0]))).toBeTypeOf('number');
    expect(poseOrient(flat([0, 0, 0], [2, 0, 0]))).toMatch(/not on face-adjacent/);
    expect(poseOrient(flat([0, 0, 0], [0, 0, 1]))).toMatch(/not perpendicular/);
    expect(poseOrient({ back: { cell: [0, 0, 0], face: '+z' }, front: { cell: [1, 0, 0], face: '+x' } })).toMatch(/different faces/);
  });
});

describe('the primitive table', () => {
  it('moves no foot more than √5 pitches (contract limit 2.25) in any orientation', () => {
    for (let o = 0; o < ORIENTS; o++) {
      const start = makePose([0, 0, 0], o);
      for (const type of MOVE_TYPES) {
        const s = PRIMITIVES[type];
        const w = (c: readonly number[]) => localToWorld(o, c[0], c[1], c[2]);
        const faceOf = (v: Vec3) => FACES[[0, 1, 2, 3, 4, 5].find((f) => FACE_DIR[3 * f] === v[0] && FACE_DIR[3 * f + 1] === v[1] && FACE_DIR[3 * f + 2] === v[2])!];
        const end: Pose = { back: { cell: w(s.back!.cell), face: faceOf(w(s.back!.normal)) }, front: { cell: w(s.front!.cell), face: faceOf(w(s.front!.normal)) } };
        expect(dist(faceCentre(start.back), faceCentre(end.back))).toBeLessThanOrEqual(Math.sqrt(5) + 1e-12);
        expect(dist(faceCentre(start.front), faceCentre(end.front))).toBeLessThanOrEqual(Math.sqrt(5) + 1e-12);
      }
    }
  });

  it('requires every new body cell to be empty and every new foot to be on a voxel', () => {
    for (const type of MOVE_TYPES) {
      const s = PRIMITIVES[type];
      const key = (c: readonly number[]) => c.join(',');
      const voxels = new Set([...s.voxels.map(key), '0,0,0', '1,0,0']);
      const empty = new Set([...s.empty.map(key), '0,0,1', '1,0,1']);
      for (const f of [s.back!, s.front!]) {
        expect(voxels.has(key(f.cell)), `${type} foot voxel`).toBe(true);
        expect(empty.has(key([0, 1, 2].map((i) => f.cell[i] + f.normal[i]))), `${type} body cell`).toBe(true);
      }
    }
  });
});

describe('legal moves on tiny structures', () => {
  const beam = (n: number, extra: Vec3[] = []) => Occupancy.around([...Array.from({ length: n }, (_, i) => [i, 0, 0] as Vec3), ...extra], { gravity: true });

  it('step forward is legal with a voxel ahead and absent without it or with the cell above it filled', () => {
    expect(types(beam(3), flat([0, 0, 0], [1, 0, 0]))).toContain('step_forward');
    expect(moveTo(beam(3), flat([0, 0, 0], [1, 0, 0]), 'step_forward')).toEqual(flat([1, 0, 0], [2, 0, 0]));
    expect(types(beam(2), flat([0, 0, 0], [1, 0, 0]))).not.toContain('step_forward');
    expect(types(beam(3, [[2, 0, 1]]), flat([0, 0, 0], [1, 0, 0]))).not.toContain('step_forward');
  });

  it('step back needs a voxel behind the back foot', () => {
    expect(moveTo(beam(3), flat([1, 0, 0], [2, 0, 0]), 'step_back')).toEqual(flat([0, 0, 0], [1, 0, 0]));
    expect(types(beam(3), flat([0, 0, 0], [1, 0, 0]))).not.toContain('step_back');
  });

  it('turns pivot on the back foot or the front foot onto existing voxels only', () => {
    const plate = Occupancy.around([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0, -1, 0], [1, -1, 0], [-1, 0, 0], [-1, 1, 0]], { gravity: true });
    const p = flat([0, 0, 0], [1, 0, 0]);
    expect(moveTo(plate, p, 'turn_90')).toEqual(flat([0, 0, 0], [0, 1, 0]));
    expect(moveTo(plate, p, 'turn_270')).toEqual(flat([0, 0, 0], [0, -1, 0]));
    expect(moveTo(plate, p, 'turn_180')).toEqual(flat([0, 0, 0], [-1, 0, 0]));
    expect(moveTo(plate, p, 'turn_front_90')).toEqual(flat([1, -1, 0], [1, 0, 0]));
    expect(moveTo(plate, p, 'turn_front_270')).toEqual(flat([1, 1, 0], [1, 0, 0]));
    expect(types(beam(2), p).filter((t) => t.startsWith('turn'))).toEqual([]);
  });

  it('a wall at the side blocks the turn that would sweep through it', () => {
    const plate = Occupancy.around([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 1], [1, 1, 0]], { gravity: true });
    expect(types(plate, flat([0, 0, 0], [1, 0, 0]))).not.toContain('turn_90');
  });

  it('steps up onto two voxels one level higher ahead and down again', () => {
    const stair = Occupancy.around([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0], [2, 0, 1], [3, 0, 1]], { gravity: true });
    const up = moveTo(stair, flat([0, 0, 0], [1, 0, 0]), 'step_up');
    expect(up).toEqual(flat([2, 0, 1], [3, 0, 1]));
    const down = Occupancy.around([[0, 0, 1], [1, 0, 1], [2, 0, 0], [3, 0, 0], [0, 0, 0], [1, 0, 0]], { gravity: true });
    expect(moveTo(down, flat([0, 0, 1], [1, 0, 1]), 'step_down')).toEqual(flat([2, 0, 0], [3, 0, 0]));
  });

  it('climbs a wall by a concave corner and onto its top by a convex one', () => {
    // floor x = 0..1 at z = 0; a wall two voxels thick (x = 2..3) rising to z = 3
    const wall: Vec3[] = [[0, 0, 0], [1, 0, 0]];
    for (let z = 0; z <= 3; z++) wall.push([2, 0, z], [3, 0, z]);
    const w = Occupancy.around(wall, { gravity: true });
    const onWall = moveTo(w, flat([0, 0, 0], [1, 0, 0]), 'corner_concave');
    expect(onWall).toEqual(flat([2, 0, 1], [2, 0, 2], '-x'));
    const higher = moveTo(w, onWall, 'step_forward');
    expect(higher).toEqual(flat([2, 0, 2], [2, 0, 3], '-x'));
    expect(types(w, higher)).not.toContain('step_forward');
    expect(moveTo(w, higher, 'corner_convex')).toEqual(flat([2, 0, 3], [3, 0, 3], '+z'));
  });

  it('has no convex corner over the top of a one-voxel-thick wall (nowhere to stand)', () => {
    const thin: Vec3[] = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 0, 1], [2, 0, 2], [2, 0, 3]];
    const w = Occupancy.around(thin, { gravity: true });
    expect(types(w, flat([2, 0, 2], [2, 0, 3], '-x'))).not.toContain('corner_convex');
  });

  it('never grips the underside of a voxel on the table when gravity is on', () => {
    const w = Occupancy.around([[0, 0, 0], [1, 0, 0]], { gravity: true });
    expect(poseProblem(w, flat([0, 0, 0], [1, 0, 0], '-z'))).toMatch(/not exposed/);
    expect(poseProblem(w, flat([0, 0, 0], [1, 0, 0]))).toBeNull();
    const zeroG = Occupancy.around([[0, 0, 0], [1, 0, 0]]);
    expect(poseProblem(zeroG, flat([0, 0, 0], [1, 0, 0], '-z'))).toBeNull();
  });

  it('reaches the cells beside the front voxel on plane and one level above them', () => {
    expect(reachCells(flat([0, 0, 0], [1, 0, 0]))).toEqual([[2, 0, 0], [1, 1, 0], [1, -1, 0], [2, 0, 1], [1, 1, 1], [1, -1, 1]]);
    // on a wall facing -x, walking up: ahead is up, "above plane" is towards -x
    expect(reachCells(flat([2, 0, 1], [2, 0, 2], '-x'))[0]).toEqual([2, 0, 3]);
    expect(reachCells(flat([2, 0, 1], [2, 0, 2], '-x'))[3]).toEqual([1, 0, 3]);
  });

  it('names the cells a pick or place sweeps: over an on-plane cell, beside the back body cell for a side cell, none ahead one level up', () => {
    const pose = flat([0, 0, 0], [1, 0, 0]);
    expect(sweptCells(pose, [2, 0, 0])).toEqual([[2, 0, 1]]);
    expect(sweptCells(pose, [1, 1, 0])).toEqual([[1, 1, 1], [0, 1, 1]]);
    expect(sweptCells(pose, [1, -1, 1])).toEqual([[0, -1, 1]]);
    expect(sweptCells(pose, [2, 0, 1])).toEqual([]);
    // on a wall facing -x, walking up: the cell ahead on plane is swept from beside the wall
    expect(sweptCells(flat([2, 0, 1], [2, 0, 2], '-x'), [2, 0, 3])).toEqual([[1, 0, 3]]);
  });

  it('sweeps nothing known for a cell out of reach or a pose that is not flat, without throwing', () => {
    expect(sweptCells(flat([0, 0, 0], [1, 0, 0]), [3, 0, 0])).toBeNull();
    expect(sweptCells(flat([0, 0, 0], [2, 0, 0]), [3, 0, 0])).toBeNull();
    expect(sweptCells({ back: { cell: [0, 0, 0], face: '+z' }, front: { cell: [1, 0, 0], face: '+x' } }, [2, 0, 0])).toBeNull();
    const unknownFace = { cell: [0, 0, 0], face: 'up' } as unknown as Pose['back'];
    expect(sweptCells({ back: unknownFace, front: { ...unknownFace, cell: [1, 0, 0] } }, [2, 0, 0])).toBeNull();
  });

  it('keeps every reach cell within one cell of the front voxel or its body cell (contract rules 4–5)', () => {
    for (let o = 0; o < ORIENTS; o++) {
      const pose = makePose([0, 0, 0], o);
      const [, frontBody] = bodyCells(pose);
      for (const c of reachCells(pose)) {
        const cheb = (a: Vec3) => Math.max(...[0, 1, 2].map((i) => Math.abs(a[i] - c[i])));
        expect(Math.min(cheb(pose.front.cell), cheb(frontBody))).toBeLessThanOrEqual(1);
        expect(c).not.toEqual(frontBody);
      }
    }
  });

  it('lets a robot on the table reach the top of a tower by climbing its side', () => {
    const cells: Vec3[] = [[0, 0, 0], [1, 0, 0]];
    for (let z = 0; z < 4; z++) for (let x = 2; x < 4; x++) cells.push([x, 0, z]);
    const w = Occupancy.around(cells, { gravity: true });
    const table = new MoveTable(w);
    const start = poseToId(w, flat([0, 0, 0], [1, 0, 0]));
    const seen = new Set([start]);
    const queue = [start];
    const t = new Uint8Array(MOVE_COUNT), p = new Int32Array(MOVE_COUNT);
    while (queue.length) {
      const id = queue.shift()!;
      for (let k = table.expand(w.cells, id, t, p), i = 0; i < k; i++) if (!seen.has(p[i])) { seen.add(p[i]); queue.push(p[i]); }
    }
    const tops = [...seen].map((id) => idToPose(w, id)).filter((q) => q.back.face === '+z' && q.back.cell[2] === 3);
    expect(tops.length).toBeGreaterThan(0);
  });
});

describe('MoveTable', () => {
  it('expands exactly the moves legalMoves lists, on random worlds', () => {
    fc.assert(fc.property(fc.array(fc.tuple(fc.integer({ min: 0, max: 3 }), fc.integer({ min: 0, max: 3 }), fc.integer({ min: 0, max: 3 })), { minLength: 2, maxLength: 40 }), fc.boolean(), (cells, gravity) => {
      const w = Occupancy.around(cells as Vec3[], { gravity, include: [[0, 0, 0], [3, 3, 3]] });
      const table = new MoveTable(w);
      const t = new Uint8Array(MOVE_COUNT), p = new Int32Array(MOVE_COUNT);
      for (const c of cells as Vec3[]) {
        for (let o = 0; o < ORIENTS; o++) {
          const pose = makePose(c, o);
          if (poseProblem(w, pose) !== null) continue;
          const expected = legalMoves(w, pose).map((m) => `${m.type}:${poseToId(w, m.pose)}`);
          const n = table.expand(w.cells, poseToId(w, pose), t, p);
          const got = Array.from({ length: n }, (_, i) => `${MOVE_TYPES[t[i]]}:${p[i]}`);
          expect(got).toEqual(expected);
          for (const m of legalMoves(w, pose)) expect(poseProblem(w, m.pose)).toBeNull();
        }
      }
    }), { numRuns: 150, seed: 7 });
  });

  it('round-trips pose ids and keeps body cells out of blocked cells', () => {
    const w = Occupancy.around([[0, 0, 0], [1, 0, 0]], { gravity: true, blocked: [[2, 0, 0]] });
    expect(w.get(2, 0, 0)).toBe(BLOCKED);
    expect(w.get(0, 0, -1)).toBe(BLOCKED);
    expect(w.get(0, 0, 1)).toBe(EMPTY);
    expect(w.get(0, 0, 0)).toBe(VOXEL);
    const pose = flat([1, 0, 0], [0, 0, 0]);
    expect(idToPose(w, poseToId(w, pose))).toEqual(pose);
    expect(bodyCells(pose)).toEqual([[1, 0, 1], [0, 0, 1]]);
  });

  it('refuses voxels too close to the side of the occupancy box', () => {
    const w = Occupancy.around([[0, 0, 0]]);
    expect(() => w.set(w.ox, 0, 0, VOXEL)).toThrow(/within 3 cells/);
  });
});

describe('MoveTable over may worlds (the lower bound\'s relaxation)', () => {
  /** A world over a 4³ region: per cell 0 free, 1 seed voxel, 2 target (voxel or empty), 3 blocked. */
  const world = (kinds: number[], gravity: boolean) => {
    const cells: Vec3[] = [], both: Vec3[] = [], blocked: Vec3[] = [];
    kinds.forEach((k, i) => {
      const c: Vec3 = [i % 4, (i >> 2) % 4, i >> 4];
      if (k === 1) cells.push(c); else if (k === 2) both.push(c); else if (k === 3) blocked.push(c);
    });
    const occ = Occupancy.around([...cells, ...both], { gravity, blocked, include: [[0, 0, 0], [3, 3, 3]] });
    const may = Uint8Array.from(occ.cells, (v) => (v === VOXEL ? MAY_VOXEL : v === EMPTY ? MAY_EMPTY : 0));
    for (const c of both) may[occ.index(c[0], c[1], c[2])] = MAY_VOXEL | MAY_EMPTY;
    return { occ, may, both };
  };
  const kinds = fc.array(fc.constantFrom(0, 0, 1, 2, 2, 3), { minLength: 64, maxLength: 64 });
  const mayPoses = (may: Uint8Array, geo: ReachTable): number[] => {
    const out: number[] = [];
    for (let b = 0; b < may.length; b++) for (let o = 0; o < ORIENTS; o++) if (geo.mayStand(may, b, o)) out.push(b * ORIENTS + o);
    return out;
  };

  it('allows every move that any one world it stands for allows, from every pose that stands there', () => {
    fc.assert(fc.property(kinds, fc.array(fc.boolean(), { minLength: 64, maxLength: 64 }), fc.boolean(), (k, pick, gravity) => {
      const { occ, may, both } = world(k, gravity);
      const exact = occ.clone();
      both.forEach((c, i) => exact.set(c[0], c[1], c[2], pick[i] ? VOXEL : EMPTY));
      const table = new MoveTable(occ), geo = new ReachTable(occ);
      const t = new Uint8Array(MOVE_COUNT), p = new Int32Array(MOVE_COUNT), q = new Int32Array(MOVE_COUNT);
      for (let b = 0; b < may.length; b++) for (let o = 0; o < ORIENTS; o++) {
        if (!geo.stands(exact.cells, b, o)) continue;
        expect(geo.mayStand(may, b, o)).toBe(true);
        const n = table.expand(exact.cells, b * ORIENTS + o, t, p), m = table.expandMay(may, b * ORIENTS + o, q);
        const relaxed = Array.from(q.subarray(0, m));
        for (let i = 0; i < n; i++) expect(relaxed).toContain(p[i]);
      }
    }), { numRuns: 60, seed: 11 });
  });

  it('matches expand exactly where every cell is one thing, and ends every move in a pose that may stand', () => {
    fc.assert(fc.property(kinds, fc.boolean(), (k0, gravity) => {
      const { occ, may } = world(k0.map((k) => (k === 2 ? 1 : k)), gravity);
      const table = new MoveTable(occ), geo = new ReachTable(occ);
      const t = new Uint8Array(MOVE_COUNT), p = new Int32Array(MOVE_COUNT), q = new Int32Array(MOVE_COUNT);
      for (const id of mayPoses(may, geo)) {
        const n = table.expand(occ.cells, id, t, p), m = table.expandMay(may, id, q);
        expect(Array.from(q.subarray(0, m))).toEqual(Array.from(p.subarray(0, n)));
      }
      const mixed = world(k0, gravity);
      const mTable = new MoveTable(mixed.occ), mGeo = new ReachTable(mixed.occ);
      for (const id of mayPoses(mixed.may, mGeo)) {
        const m = mTable.expandMay(mixed.may, id, q);
        for (let i = 0; i < m; i++) expect(mGeo.mayStand(mixed.may, (q[i] - (q[i] % ORIENTS)) / ORIENTS, q[i] % ORIENTS)).toBe(true);
      }
    }), { numRuns: 60, seed: 12 });
  });

  it('lists as predecessors of a pose exactly the standing poses whose moves reach it', () => {
    fc.assert(fc.property(kinds, fc.boolean(), (k, gravity) => {
      const { occ, may } = world(k, gravity);
      const table = new MoveTable(occ), geo = new ReachTable(occ);
      const fwd = new Int32Array(MOVE_COUNT), rev = new Int32Array(ORIENTS * MOVE_COUNT);
      const standing = mayPoses(may, geo);
      const edges = new Set<string>();
      for (const id of standing) {
        const m = table.expandMay(may, id, fwd);
        for (let i = 0; i < m; i++) edges.add(`${id}>${fwd[i]}`);
      }
      const reversed = new Set<string>();
      for (const id of standing) {
        const m = table.predecessorsMay(may, id, rev);
        for (let i = 0; i < m; i++) {
          const o = rev[i] % ORIENTS;
          if (geo.mayStand(may, (rev[i] - o) / ORIENTS, o)) reversed.add(`${rev[i]}>${id}`);
        }
      }
      expect([...reversed].sort()).toEqual([...edges].sort());
    }), { numRuns: 60, seed: 13 });
  });
});

describe('poseAfter (a move by the table alone, as the live view draws a primitive sent by hand)', () => {
  it('ends every legal move where legalMoves says, in every orientation, on random worlds', () => {
    let moves = 0;
    fc.assert(fc.property(fc.array(fc.boolean(), { minLength: 125, maxLength: 125 }), fc.integer({ min: 0, max: ORIENTS - 1 }), (bits, orient) => {
      const voxels: Vec3[] = [];
      bits.forEach((on, i) => { if (on) voxels.push([(i % 5) - 2, (Math.floor(i / 5) % 5) - 2, Math.floor(i / 25) - 2]); });
      const pose = makePose([0, 0, 0], orient);
      const world = Occupancy.around([...voxels, pose.back.cell, pose.front.cell], { gravity: false, extra: 3 });
      for (const b of bodyCells(pose)) world.set(b[0], b[1], b[2], EMPTY);
      for (const m of legalMoves(world, pose)) { expect(poseAfter(pose, m.type)).toEqual(m.pose); moves++; }
    }), { numRuns: 200 });
    // The worlds allow moves of many kinds, so the comparison is not empty.
    expect(moves).toBeGreaterThan(200);
  });

  it('says why there is no pose after a primitive that does not move the robot, or from a pose that is not flat', () => {
    const pose = flat([0, 0, 0], [1, 0, 0]);
    for (const t of ['pick', 'place', 'grip', 'ungrip'] as const) expect(poseAfter(pose, t)).toBe(`${t} does not move the robot`);
    expect(poseAfter(flat([0, 0, 0], [2, 0, 0]), 'step_forward')).toMatch(/^not a standing pose: feet are not on face-adjacent voxels/);
  });
});
