import { describe, expect, it } from 'vitest';
import { PoseSearch } from '../../src/core/plan/astar.ts';
import { Occupancy } from '../../src/core/robot/occupancy.ts';
import { MOVE_TYPES, MoveTable, idToPose, legalMoves, poseProblem, poseToId, reachCells } from '../../src/core/robot/primitives.ts';
import { ORIENTS, type Pose } from '../../src/core/robot/pose.ts';
import type { Cell } from '../../src/core/plan/planfile.ts';
import { box } from './helpers.ts';

const up = (back: Cell, front: Cell): Pose => ({ back: { cell: back, face: '+z' }, front: { cell: front, face: '+z' } });

/** Every standing pose of a world whose reach cells include `c` (found by brute force over all poses). */
function posesReaching(occ: Occupancy, c: Cell): number[] {
  const out: number[] = [];
  for (let i = 0; i < occ.cells.length; i++) for (let o = 0; o < ORIENTS; o++) {
    if (occ.cells[i] !== 1) continue;
    const p = idToPose(occ, i * ORIENTS + o);
    if (!occ.inBounds(...p.front.cell) || poseProblem(occ, p) !== null) continue;
    if (reachCells(p).some((r) => r[0] === c[0] && r[1] === c[1] && r[2] === c[2])) out.push(i * ORIENTS + o);
  }
  return out;
}

function world(voxels: Cell[]): { occ: Occupancy; search: PoseSearch } {
  const occ = Occupancy.around(voxels, { gravity: true, extra: 1 });
  return { occ, search: new PoseSearch(new MoveTable(occ)) };
}

describe('PoseSearch (A*)', () => {
  it('finds paths as short as breadth-first search on a plate, for many start and goal pairs', () => {
    const { occ, search } = world(box(5, 5, 1));
    const start = poseToId(occ, up([0, 0, 0], [1, 0, 0]));
    for (const goalCell of [[4, 4, 1], [2, 3, 1], [0, 4, 1], [4, 0, 1]] as Cell[]) {
      const goals = posesReaching(occ, goalCell);
      const r = search.search({ cells: occ.cells, start, goals, goalCell: occ.index(...goalCell) });
      expect(r.status).toBe('found');
      expect(r.moves.length).toBe(search.reachable(occ.cells, start, goals));
    }
  });

  it('returns a path of legal moves that ends on a goal', () => {
    const { occ, search } = world(box(4, 3, 1));
    const start = poseToId(occ, up([0, 0, 0], [1, 0, 0]));
    const goal = poseToId(occ, up([3, 2, 0], [2, 2, 0]));
    const r = search.search({ cells: occ.cells, start, goals: [goal], goalCell: occ.index(2, 2, 0) });
    expect(r.status).toBe('found');
    let pose = idToPose(occ, start);
    r.moves.forEach((m, i) => {
      const next = legalMoves(occ, pose).find((lm) => lm.type === MOVE_TYPES[m]);
      expect(next && poseToId(occ, next.pose)).toBe(r.poses[i]);
      pose = next!.pose;
    });
    expect(r.goal).toBe(goal);
  });

  it('climbs the side of a block to reach its top', () => {
    const voxels = [...box(3, 1, 1).map(([x, y, z]) => [x - 3, y, z] as Cell), ...box(3, 3, 3)];
    const { occ, search } = world(voxels);
    const start = poseToId(occ, up([-3, 0, 0], [-2, 0, 0]));
    const goal = poseToId(occ, up([1, 1, 2], [2, 1, 2]));
    const r = search.search({ cells: occ.cells, start, goals: [goal], goalCell: occ.index(2, 1, 2) });
    expect(r.status).toBe('found');
    const types = new Set(Array.from(r.moves, (m) => MOVE_TYPES[m]));
    expect(types.has('corner_concave') && types.has('corner_convex')).toBe(true);
  });

  it('says no-path for a goal on a separate island and stops at the expansion limit', () => {
    const { occ, search } = world([...box(3, 1, 1), [6, 0, 0], [7, 0, 0]]);
    const start = poseToId(occ, up([0, 0, 0], [1, 0, 0]));
    const island = poseToId(occ, up([6, 0, 0], [7, 0, 0]));
    expect(search.search({ cells: occ.cells, start, goals: [island], goalCell: occ.index(7, 0, 0) }).status).toBe('no-path');
    expect(search.reachable(occ.cells, start, [island])).toBe(-1);
    const { occ: big, search: s2 } = world(box(8, 8, 1));
    const far = poseToId(big, up([7, 7, 0], [6, 7, 0]));
    const r = s2.search({ cells: big.cells, start: poseToId(big, up([0, 0, 0], [1, 0, 0])), goals: [far], goalCell: big.index(6, 7, 0), maxExpansions: 5 });
    expect(r).toMatchObject({ status: 'limit', expansions: 5 });
  });

  it('honours an edge filter (a reservation callback) by detouring or failing', () => {
    const { occ, search } = world(box(4, 1, 1));
    const start = poseToId(occ, up([0, 0, 0], [1, 0, 0]));
    const goal = poseToId(occ, up([2, 0, 0], [3, 0, 0]));
    const q = { cells: occ.cells, start, goals: [goal], goalCell: occ.index(3, 0, 0) };
    expect(search.search(q).moves.length).toBe(2);
    expect(search.search({ ...q, edgeOk: (_f, m) => MOVE_TYPES[m] !== 'step_forward' }).status).toBe('no-path');
  });

  it('keeps its heuristic admissible: never above the true remaining motions along a found path', () => {
    const voxels = [...box(3, 1, 1).map(([x, y, z]) => [x - 3, y, z] as Cell), ...box(3, 3, 3)];
    const { occ, search } = world(voxels);
    const start = poseToId(occ, up([-3, 0, 0], [-2, 0, 0]));
    const target: Cell = [1, 1, 3];
    const goals = posesReaching(occ, target);
    const r = search.search({ cells: occ.cells, start, goals, goalCell: occ.index(...target) });
    expect(r.status).toBe('found');
    const path = [start, ...r.poses];
    path.forEach((id, i) => {
      const p = idToPose(occ, id);
      const m = Math.abs(p.front.cell[0] - target[0]) + Math.abs(p.front.cell[1] - target[1]) + Math.abs(p.front.cell[2] - target[2]);
      expect(Math.ceil(Math.max(0, m - 2) / 3)).toBeLessThanOrEqual(path.length - 1 - i);
    });
  });
});
