import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import type { Vec3 } from '../../src/core/lattice/faces.ts';
import { BLOCKED, EMPTY, Occupancy, VOXEL } from '../../src/core/robot/occupancy.ts';
import { ORIENTS } from '../../src/core/robot/pose.ts';
import { MOVE_COUNT, idToPose, poseToId, reachCells, sweptCells } from '../../src/core/robot/primitives.ts';
import { KeptField, KeptWay, KeptWays, RobotWorld } from '../../src/core/plan/multi/world.ts';
import { PoseField } from '../../src/core/plan/astar.ts';

/** Random little structures on the table: up to 40 voxels in a 5×5×3 box, with gravity. */
const structures = fc.array(fc.tuple(fc.integer({ min: 0, max: 4 }), fc.integer({ min: 0, max: 4 }), fc.integer({ min: 0, max: 2 })), { minLength: 4, maxLength: 40 });
const runs = { numRuns: 60, seed: 5 };

function worldOf(cells: [number, number, number][]): { world: RobotWorld; standing: number[] } {
  const occ = Occupancy.around(cells as Vec3[], { gravity: true, include: [[0, 0, 0], [4, 4, 2]] });
  const world = new RobotWorld(occ);
  const standing: number[] = [];
  for (let id = 0; id < occ.cells.length * ORIENTS; id++) if (world.canStand(id)) standing.push(id);
  return { world, standing };
}

/** Plain breadth-first search forwards: fewest moves from `from` to a pose of `goal`, or Infinity. */
function forwardMoves(world: RobotWorld, from: number, goal: (p: number) => boolean): number {
  const dist = new Map([[from, 0]]);
  const queue = [from];
  const types = new Uint8Array(MOVE_COUNT), poses = new Int32Array(MOVE_COUNT);
  for (let i = 0; i < queue.length; i++) {
    const p = queue[i];
    if (goal(p)) return dist.get(p)!;
    const k = world.moves.expand(world.occ.cells, p, types, poses);
    for (let j = 0; j < k; j++) if (!dist.has(poses[j])) { dist.set(poses[j], dist.get(p)! + 1); queue.push(poses[j]); }
  }
  return Infinity;
}

/** A 12 × 12 plate, a goal cell above its far corner, and a standing pose on its x = 0 edge. */
function plateWithFarGoal() {
  const cells: [number, number, number][] = [];
  for (let x = 0; x < 12; x++) for (let y = 0; y < 12; y++) cells.push([x, y, 0]);
  const { world, standing } = worldOf(cells);
  const goal = world.cellGoal();
  goal.add(world.occ.index(11, 11, 1));
  const corner = standing.find((p) => world.occ.cellOf((p - (p % ORIENTS)) / ORIENTS)[0] === 0)!;
  return { world, standing, goal, corner };
}

describe('the multi-robot world: reachability and distances on the structure as it stands', () => {
  it('names the cells a pick or place sweeps as the robot model does, in every orientation', () => {
    const { world } = worldOf([[2, 2, 1]]);
    const occ = world.occ, out = new Int32Array(2);
    for (let o = 0; o < ORIENTS; o++) {
      const id = occ.index(2, 2, 1) * ORIENTS + o, pose = idToPose(occ, id);
      for (const c of reachCells(pose)) {
        const n = world.sweptCells(id, occ.index(c[0], c[1], c[2]), out);
        expect(Array.from(out.subarray(0, n), (k) => occ.cellOf(k))).toEqual(sweptCells(pose, c));
      }
      expect(world.sweptCells(id, occ.index(2, 2, 1), out)).toBe(0);
    }
  });

  it('places from a pose only while the cells its pick or place sweeps are empty', () => {
    const { world } = worldOf([[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 1, 0]]);
    const occ = world.occ;
    // Back foot [0,0,0], front [1,0,0] facing +x: [1,1,1] is the cell beside the front body cell, swept over [0,1,1].
    const pose = poseToId(occ, { back: { cell: [0, 0, 0], face: '+z' }, front: { cell: [1, 0, 0], face: '+z' } });
    const target = occ.index(1, 1, 1), goal = world.cellGoal(), out = new Int32Array(24 * 6);
    goal.add(target);
    const reaching = () => Array.from(out.subarray(0, world.posesReaching(target, out)));
    expect(world.reachesCell(pose, goal)).toBe(true);
    expect(reaching()).toContain(pose);
    occ.cells[occ.index(0, 1, 1)] = BLOCKED;
    expect(world.reachesCell(pose, goal)).toBe(false);
    expect(reaching()).not.toContain(pose);
  });

  it('a best-first reachability search answers exactly as a breadth-first search over the moves', () => {
    fc.assert(fc.property(structures, fc.nat(), fc.nat(), (cells, a, b) => {
      const { world, standing } = worldOf(cells);
      if (standing.length === 0) return;
      const from = standing[a % standing.length];
      const target = cells[b % cells.length];
      const goal = world.cellGoal();
      const cell = world.occ.index(target[0] + 1, target[1], target[2] + 1);
      goal.add(cell);
      const buf = new Int32Array(24 * 6);
      const n = world.posesReaching(cell, buf);
      const goals = new Set(buf.subarray(0, n));
      const expected = forwardMoves(world, from, (p) => goals.has(p)) < Infinity;
      expect(world.reaches([from], 1, goal, 1e9)).toBe(expected);
      expect(world.reachesCached(from, goal, world.reachMemo(), 1e9)).toBe(expected);
    }), runs);
  });

  it('a reachability search that runs out of budget before it can tell says so (null), never a wrong answer', () => {
    const { world, goal, corner } = plateWithFarGoal();
    expect(world.reaches([corner], 1, goal, 3)).toBeNull();
    expect(world.reaches([corner], 1, goal, 1e9)).toBe(true);
  });

  it('the distance field gives every pose the fewest moves to the goal poses, and Infinity where none leads there', () => {
    fc.assert(fc.property(structures, fc.nat(), fc.array(fc.nat(), { minLength: 1, maxLength: 3 }), (cells, a, g) => {
      const { world, standing } = worldOf(cells);
      if (standing.length === 0) return;
      const goals = [...new Set(g.map((i) => standing[i % standing.length]))];
      const field = world.distanceField();
      field.use(goals, 0);
      const goalSet = new Set(goals);
      // Ask in an arbitrary order: the answers must not depend on how far the field had to be explored.
      for (let k = 0; k < standing.length; k += 1 + (a % 3)) {
        const p = standing[(k * 7 + a) % standing.length];
        expect(field.moves(p)).toBe(forwardMoves(world, p, (q) => goalSet.has(q)));
      }
    }), runs);
  });

  it('a distance field bound from what is explored never exceeds the fewest moves, and is exact for the poses explored', () => {
    fc.assert(fc.property(structures, fc.nat(), fc.nat(), (cells, a, b) => {
      const { world, standing } = worldOf(cells);
      if (standing.length === 0) return;
      const goal = standing[a % standing.length], start = standing[b % standing.length];
      const field = world.distanceField();
      field.use([goal], 0);
      const exact = (p: number) => forwardMoves(world, p, (q) => q === goal);
      expect(field.moves(start)).toBe(exact(start));
      for (const p of standing) {
        const bound = field.atLeast(p);
        expect(bound).toBeLessThanOrEqual(exact(p));
        if (exact(p) <= exact(start) && exact(start) < Infinity) expect(bound).toBe(exact(p));
      }
    }), runs);
  });

  it('the distance field keeps what it explored while the structure version and goals stay, and starts again when either changes', () => {
    const cells: [number, number, number][] = [];
    for (let x = 0; x < 6; x++) cells.push([x, 0, 0], [x, 1, 0]);
    const { world, standing } = worldOf(cells);
    const field = world.distanceField();
    // Poses on the top face (normal +z, face id 4) at the two ends of the beam.
    const onTopAt = (x: number) => standing.find((s) => (s % ORIENTS) >> 2 === 4 && world.occ.cellOf((s - (s % ORIENTS)) / ORIENTS)[0] === x)!;
    const [p, q] = [onTopAt(0), onTopAt(5)];
    field.use([q], 1);
    const d = field.moves(p);
    expect(d).toBe(forwardMoves(world, p, (s) => s === q));
    expect(d).toBeGreaterThan(0);
    expect(d).toBeLessThan(Infinity);
    field.use([p], 1);
    expect(field.moves(p)).toBe(0);
    // Cut the beam in two: the same version and goals keep the old answer, a new version sees the cut.
    field.use([q], 1);
    expect(field.moves(p)).toBe(d);
    world.occ.cells[world.occ.index(2, 0, 0)] = 0;
    world.occ.cells[world.occ.index(2, 1, 0)] = 0;
    field.use([q], 1);
    expect(field.moves(p)).toBe(d);
    field.use([q], 2);
    expect(field.moves(p)).toBe(Infinity);
  });

  it('a search guided by a field towards its goal answers as the unguided one, and walks straight down the field', () => {
    fc.assert(fc.property(structures, fc.nat(), fc.nat(), (cells, a, b) => {
      const { world, standing } = worldOf(cells);
      if (standing.length < 2) return;
      const from = standing[a % standing.length], to = standing[(a + 1 + b) % standing.length];
      const goal = world.cellGoal();
      goal.addPose(to);
      const expected = world.reaches([from], 1, goal, 1e9);
      const field = new PoseField(world.moves, true);
      field.reset(world.occ.cells, to);
      goal.guide = field;
      expect(world.reaches([from], 1, goal, 1e9)).toBe(expected);
      // Best-first on exact distances pops one pose per move of the way (and the goal itself).
      if (expected) expect(world.reaches([from], 1, goal, field.distance(from) + 1)).toBe(true);
    }), runs);
  });

  it('a kept field gives the distance field\'s fewest moves while the structure changes cell by cell', () => {
    const change = fc.tuple(fc.integer({ min: 0, max: 4 }), fc.integer({ min: 0, max: 4 }), fc.integer({ min: 0, max: 2 }));
    fc.assert(fc.property(structures, fc.nat(), fc.array(change, { minLength: 1, maxLength: 10 }), (cells, a, changes) => {
      const { world, standing } = worldOf(cells);
      if (standing.length < 3) return;
      const goals = [standing[a % standing.length], standing[(a + 1) % standing.length]];
      const kept = new KeptField(world), fresh = world.distanceField();
      kept.use(goals);
      changes.forEach(([x, y, z], version) => {
        const c = world.occ.index(x + 1, y + 1, z + 1), was = world.occ.cells[c];
        world.occ.cells[c] = was === EMPTY ? VOXEL : EMPTY;
        kept.changed(c, was);
        kept.use(goals);
        fresh.use(goals, version);
        for (const p of standing) expect(kept.moves(p)).toBe(fresh.moves(p));
      });
    }), runs);
  });

  it('a kept way answers as a fresh search would while the structure changes cell by cell, and a search that says false leaves every reachable pose in its visited set', () => {
    const change = fc.tuple(fc.integer({ min: 0, max: 4 }), fc.integer({ min: 0, max: 4 }), fc.integer({ min: 0, max: 2 }));
    fc.assert(fc.property(structures, fc.nat(), fc.nat(), fc.array(change, { minLength: 1, maxLength: 12 }), (cells, a, b, changes) => {
      const { world, standing } = worldOf(cells);
      if (standing.length < 2) return;
      const from = standing[a % standing.length], to = standing[(a + 1 + b) % standing.length];
      const goal = world.cellGoal();
      goal.addPose(to);
      const ways = new KeptWays(world, 1, goal, 1e9);
      const visited = world.poseSet();
      for (const [x, y, z] of changes) {
        const c = world.occ.index(x + 1, y + 1, z + 1);
        world.occ.cells[c] = world.occ.cells[c] === EMPTY ? VOXEL : EMPTY;
        const expected = forwardMoves(world, from, (p) => p === to && world.canStand(p)) < Infinity;
        expect(ways.mayReach(0, from)).toBe(expected);
        expect(world.reaches([from], 1, goal, 1e9, -1, visited)).toBe(expected);
        if (!expected) for (const p of standing) if (forwardMoves(world, from, (q) => q === p) < Infinity) expect(visited.has(p)).toBe(true);
      }
    }), runs);
  });

  it('a kept way says false exactly when a fresh search does, and true whenever the fresh one does, while the structure changes cell by cell', () => {
    const change = fc.tuple(fc.integer({ min: 0, max: 4 }), fc.integer({ min: 0, max: 4 }), fc.integer({ min: 0, max: 2 }));
    fc.assert(fc.property(structures, fc.nat(), fc.nat(), fc.array(change, { minLength: 1, maxLength: 12 }), (cells, a, b, changes) => {
      const { world, standing } = worldOf(cells);
      if (standing.length < 3) return;
      const starts = [standing[a % standing.length], standing[(a + 1) % standing.length]];
      const to = standing[(a + 2 + b) % standing.length];
      const goal = world.cellGoal();
      const reach = reachCells(idToPose(world.occ, to)).filter((c) => world.occ.inBounds(c[0], c[1], c[2])).map((c) => world.occ.index(c[0], c[1], c[2]));
      for (const c of reach) goal.add(c);
      // One goal cell left out, as the access checks leave out the candidate's.
      const except = reach[0];
      const way = new KeptWay(world);
      for (const [x, y, z] of changes) {
        const c = world.occ.index(x + 1, y + 1, z + 1);
        world.occ.cells[c] = world.occ.cells[c] === EMPTY ? VOXEL : EMPTY;
        // A budget small enough to run out on some structures: a kept way may then still say true.
        const fresh = world.reaches(starts, 2, goal, 6, except), kept = way.reaches(starts, 2, goal, 6, except);
        expect(kept === false).toBe(fresh === false);
        if (fresh === true) expect(kept).toBe(true);
        if (kept === true) expect(world.reaches(starts, 2, goal, 1e9, except)).toBe(true);
      }
    }), runs);
  });

  it('a search that spent its budget still cannot say false after the structure changes outside the bounds of what it visited', () => {
    const { world, goal, corner } = plateWithFarGoal();
    expect(world.reaches([corner], 1, goal, 20)).toBeNull();
    const box = new Int32Array(6);
    world.visitedBounds(box);
    expect(world.inBox(box, (corner - (corner % ORIENTS)) / ORIENTS)).toBe(true);
    let outside = 0;
    for (let c = 0; c < world.occ.cells.length; c++) {
      if (world.inBox(box, c)) continue;
      world.occ.cells[c] = BLOCKED;
      outside++;
    }
    expect(outside).toBeGreaterThan(0);
    expect(world.reaches([corner], 1, goal, 20)).not.toBe(false);
    // Blocking inside the bounds can make it say false: the floor under the corner gone.
    for (let c = 0; c < world.occ.cells.length; c++) if (world.occ.cells[c] === VOXEL) world.occ.cells[c] = BLOCKED;
    expect(world.reaches([corner], 1, goal, 20)).toBe(false);
  });
});

