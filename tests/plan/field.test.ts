import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { PoseField } from '../../src/core/plan/astar.ts';
import { EMPTY, Occupancy, VOXEL } from '../../src/core/robot/occupancy.ts';
import { ORIENTS } from '../../src/core/robot/pose.ts';
import { MOVE_COUNT, MoveTable, ReachTable } from '../../src/core/robot/primitives.ts';

const W = 5, D = 4, H = 4;

/** A random world: a full floor (so poses exist) and random voxels above it, in a padded box. */
function world(bits: boolean[]): Occupancy {
  const occ = new Occupancy([-3, -3, -3], [W + 6, D + 6, H + 6]);
  for (let z = 0; z < H; z++) for (let y = 0; y < D; y++) for (let x = 0; x < W; x++) {
    if (z === 0 || bits[x + W * (y + D * (z - 1))]) occ.set(x, y, z, VOXEL);
  }
  return occ;
}

/** Index of the k-th cell (mod the count) of the part of the box a change may touch (above the floor). */
function changeCell(occ: Occupancy, k: number): number {
  const n = W * D * (H - 1), i = k % n;
  return occ.index(i % W, Math.floor(i / W) % D, 1 + Math.floor(i / (W * D)));
}

/** The first standing pose in id order at or after the k-th voxel, or −1. */
function standingPose(occ: Occupancy, k: number): number {
  const geo = new ReachTable(occ);
  for (let j = 0; j < occ.cells.length; j++) {
    const b = (k * 7919 + j) % occ.cells.length;
    for (let o = 0; o < ORIENTS; o++) if (occ.cells[b] === VOXEL && geo.stands(occ.cells, b, o)) return b * ORIENTS + o;
  }
  return -1;
}

function expectSameField(a: PoseField, b: PoseField, nPoses: number): void {
  const diff: string[] = [];
  for (let id = 0; id < nPoses && diff.length < 5; id++) {
    if (a.has(id) !== b.has(id) || (a.has(id) && a.distance(id) !== b.distance(id))) {
      diff.push(`pose ${id}: ${a.has(id) ? a.distance(id) : '-'} vs ${b.has(id) ? b.distance(id) : '-'}`);
    }
  }
  expect(diff).toEqual([]);
}

const worldArb = fc.array(fc.boolean(), { minLength: W * D * (H - 1), maxLength: W * D * (H - 1) });

describe('MoveTable.expandInto and touching', () => {
  it('lists exactly the moves into a pose that expand lists out of their starting poses', () => {
    fc.assert(fc.property(worldArb, (bits) => {
      const occ = world(bits), table = new MoveTable(occ), n = occ.cells.length * ORIENTS;
      const t = new Uint8Array(MOVE_COUNT), p = new Int32Array(MOVE_COUNT);
      const ti = new Uint8Array(table.intoMax), pi = new Int32Array(table.intoMax);
      const forward = new Set<string>(), backward = new Set<string>();
      for (let u = 0; u < n; u++) {
        if (!occ.isInterior(...occ.cellOf(Math.floor(u / ORIENTS)))) continue;
        const k = table.expand(occ.cells, u, t, p);
        for (let j = 0; j < k; j++) forward.add(`${u} ${t[j]} ${p[j]}`);
      }
      for (const e of forward) {
        const [u, j, v] = e.split(' ').map(Number);
        const k = table.expandInto(occ.cells, v, ti, pi);
        for (let i = 0; i < k; i++) if (pi[i] === u && ti[i] === j) backward.add(e);
        expect(table.moveTo(occ.cells, u, j)).toBe(v);
      }
      expect(backward.size).toBe(forward.size);
    }), { numRuns: 10 });
  });

  it('says a legal move leads from one pose to another exactly when expand lists the second from the first', () => {
    fc.assert(fc.property(worldArb, (bits) => {
      const occ = world(bits), table = new MoveTable(occ), n = occ.cells.length * ORIENTS;
      const t = new Uint8Array(MOVE_COUNT), p = new Int32Array(MOVE_COUNT);
      for (let u = 0; u < n; u++) {
        if (!occ.isInterior(...occ.cellOf(Math.floor(u / ORIENTS)))) continue;
        const k = table.expand(occ.cells, u, t, p);
        const listed = new Set(Array.from(p.subarray(0, k)));
        // Besides the listed poses, u itself and what the other orientations on u's back cell move to.
        const asked = new Set([...listed, u]);
        for (let o = 0, b = u - (u % ORIENTS); o < ORIENTS; o++) {
          const m = table.expand(occ.cells, b + o, t, p);
          for (let i = 0; i < m; i++) asked.add(p[i]);
        }
        for (const v of asked) expect(table.leadsTo(occ.cells, u, v)).toBe(listed.has(v));
      }
    }), { numRuns: 5 });
  });

  for (const standing of [false, true]) {
    it(`names every move whose legality${standing ? ' from a standing pose' : ''} changes when one cell changes`, () => {
      fc.assert(fc.property(worldArb, fc.nat(), (bits, k) => {
        const occ = world(bits), table = new MoveTable(occ), n = occ.cells.length * ORIENTS;
        const c = changeCell(occ, k);
        const from = new Int32Array(table.touchCount), moves = new Uint16Array(table.touchCount), stands = new Uint8Array(table.touchCount);
        const m = table.touching(c, occ.cells.length, from, moves, stands, standing);
        const named = new Set<number>();
        for (let i = 0; i < m; i++) for (let j = 0; j < MOVE_COUNT; j++) if (stands[i] || (moves[i] >> j) & 1) named.add(from[i] * MOVE_COUNT + j);
        const edge = (u: number, j: number): number => (standing && !table.stands(occ.cells, u) ? -1 : table.moveTo(occ.cells, u, j));
        const before = new Int32Array(n * MOVE_COUNT);
        for (let u = 0; u < n; u++) for (let j = 0; j < MOVE_COUNT; j++) before[u * MOVE_COUNT + j] = edge(u, j);
        occ.cells[c] = occ.cells[c] === VOXEL ? EMPTY : VOXEL;
        for (let u = 0; u < n; u++) for (let j = 0; j < MOVE_COUNT; j++) {
          if (edge(u, j) !== before[u * MOVE_COUNT + j]) expect(named.has(u * MOVE_COUNT + j)).toBe(true);
        }
      }), { numRuns: 10 });
    });
  }
});

describe('PoseField', () => {
  for (const towards of [false, true]) {
    const dir = towards ? 'towards the root' : 'from the root';
    it(`keeps its distances ${dir} equal to a fresh flood while cells change one at a time, and undoes the last change exactly`, () => {
      fc.assert(fc.property(worldArb, fc.nat(), fc.array(fc.nat(), { minLength: 1, maxLength: 12 }), fc.array(fc.boolean(), { minLength: 12, maxLength: 12 }),
        (bits, k, changes, undos) => {
          const occ = world(bits), table = new MoveTable(occ), n = occ.cells.length * ORIENTS;
          const root = standingPose(occ, k);
          expect(root).toBeGreaterThanOrEqual(0);
          const live = new PoseField(table, towards), fresh = new PoseField(table, towards);
          live.reset(occ.cells, root);
          changes.forEach((ch, i) => {
            const c = changeCell(occ, ch), was = occ.cells[c];
            occ.cells[c] = was === VOXEL ? EMPTY : VOXEL;
            live.update(occ.cells, c, was);
            fresh.reset(occ.cells, root);
            expectSameField(live, fresh, n);
            if (undos[i]) {
              occ.cells[c] = was;
              live.undo();
              fresh.reset(occ.cells, root);
              expectSameField(live, fresh, n);
            }
          });
        }), { numRuns: 40 });
    });
  }

  it('replays a recorded update into the same distances and the same undo, after the update was undone', () => {
    fc.assert(fc.property(worldArb, fc.nat(), fc.array(fc.nat(), { minLength: 1, maxLength: 8 }), (bits, k, changes) => {
      const occ = world(bits), table = new MoveTable(occ), n = occ.cells.length * ORIENTS;
      const live = new PoseField(table, true), fresh = new PoseField(table, true);
      live.reset(occ.cells, standingPose(occ, k));
      for (const ch of changes) {
        const c = changeCell(occ, ch), was = occ.cells[c];
        const before = new PoseField(table, true);
        before.reset(occ.cells, live.start);
        occ.cells[c] = was === VOXEL ? EMPTY : VOXEL;
        live.update(occ.cells, c, was);
        const ids = Int32Array.from({ length: live.changes }, (_, i) => live.changedAt(i));
        const dists = Int32Array.from(ids, (id) => live.distance(id));
        live.undo();
        live.replay(ids, dists, ids.length);
        fresh.reset(occ.cells, live.start);
        expectSameField(live, fresh, n);
        live.undo();
        expectSameField(live, before, n);
        live.replay(ids, dists, ids.length);
      }
    }), { numRuns: 20 });
  });

  it('with several roots keeps the distance to the nearest root, equal to a fresh flood while cells change one at a time', () => {
    fc.assert(fc.property(worldArb, fc.array(fc.nat(), { minLength: 2, maxLength: 4 }), fc.array(fc.nat(), { minLength: 1, maxLength: 8 }),
      (bits, ks, changes) => {
        const occ = world(bits), table = new MoveTable(occ), n = occ.cells.length * ORIENTS;
        const roots = ks.map((k) => standingPose(occ, k));
        const live = new PoseField(table, true), fresh = new PoseField(table, true), one = new PoseField(table, true);
        live.resetRoots(occ.cells, roots);
        for (const ch of changes) {
          const c = changeCell(occ, ch), was = occ.cells[c];
          occ.cells[c] = was === VOXEL ? EMPTY : VOXEL;
          live.update(occ.cells, c, was);
          fresh.resetRoots(occ.cells, roots);
          expectSameField(live, fresh, n);
        }
        // The nearest root's distance, from one single-root field per root.
        const best = new Int32Array(n).fill(-1);
        for (const root of roots) {
          one.reset(occ.cells, root);
          for (let id = 0; id < n; id++) if (one.has(id) && (best[id] < 0 || one.distance(id) < best[id])) best[id] = one.distance(id);
        }
        const wrong: number[] = [];
        for (let id = 0; id < n && wrong.length < 5; id++) if ((live.has(id) ? live.distance(id) : -1) !== best[id]) wrong.push(id);
        expect(wrong).toEqual([]);
      }), { numRuns: 30 });
  });

  it('reads shortest paths of legal moves off the field from the root and the field towards it', () => {
    fc.assert(fc.property(worldArb, fc.nat(), (bits, k) => {
      const occ = world(bits), table = new MoveTable(occ), n = occ.cells.length * ORIENTS;
      const root = standingPose(occ, k);
      const from = new PoseField(table), to = new PoseField(table, true);
      from.reset(occ.cells, root); to.reset(occ.cells, root);
      const t = new Uint8Array(MOVE_COUNT), p = new Int32Array(MOVE_COUNT);
      const legal = (u: number, j: number, v: number): boolean => {
        const m = table.expand(occ.cells, u, t, p);
        for (let i = 0; i < m; i++) if (t[i] === j && p[i] === v) return true;
        return false;
      };
      const moves = new Uint8Array(n), poses = new Int32Array(n);
      for (let id = 0; id < n; id++) {
        if (from.has(id)) {
          const path = from.path(occ.cells, id);
          expect(path.moves.length).toBe(from.distance(id));
          let at = root;
          path.moves.forEach((j, i) => { expect(legal(at, j, path.poses[i])).toBe(true); at = path.poses[i]; });
          expect(at).toBe(id);
        }
        if (to.has(id)) expect(table.stands(occ.cells, id)).toBe(true);
        if (from.has(id) && to.has(id)) {
          const len = to.descend(occ.cells, id, moves, poses);
          expect(len).toBe(to.distance(id));
          let at = id;
          for (let i = 0; i < len; i++) { expect(legal(at, moves[i], poses[i])).toBe(true); at = poses[i]; }
          expect(at).toBe(root);
        }
      }
    }), { numRuns: 10 });
  });

  it('says a pose still descends to a root after one cell changes only when a fresh flood on the new cells reaches it, and says so for most poses', () => {
    let proved = 0, reached = 0;
    fc.assert(fc.property(worldArb, fc.array(fc.nat(), { minLength: 1, maxLength: 3 }), fc.nat(), (bits, ks, ch) => {
      const occ = world(bits), table = new MoveTable(occ), n = occ.cells.length * ORIENTS;
      const roots = ks.map((k) => standingPose(occ, k));
      const field = new PoseField(table, true), fresh = new PoseField(table, true);
      field.resetRoots(occ.cells, roots);
      const c = changeCell(occ, ch);
      occ.cells[c] = occ.cells[c] === VOXEL ? EMPTY : VOXEL;
      fresh.resetRoots(occ.cells, roots);
      field.beginDescents();
      // Asked in two orders, so that the second half also meets poses an earlier answer proved.
      for (const id of [...Array(n).keys()].filter((i) => i % 2 === 0).concat([...Array(n).keys()].filter((i) => i % 2 === 1))) {
        if (!field.descends(occ.cells, id)) continue;
        expect(fresh.has(id)).toBe(true);
        proved++;
      }
      for (let id = 0; id < n; id++) if (fresh.has(id)) reached++;
    }), { numRuns: 20 });
    // Not a vacuous check: one change leaves most ways to the roots as they were.
    expect(proved).toBeGreaterThan(reached / 2);
  });

  it('answers whether a pose reaches a root after a few cells change exactly as a fresh flood does, or not at all within a small budget', () => {
    let unknown = 0, asked = 0;
    fc.assert(fc.property(worldArb, fc.array(fc.nat(), { minLength: 1, maxLength: 3 }), fc.array(fc.nat(), { minLength: 1, maxLength: 4 }), (bits, ks, chs) => {
      const occ = world(bits), table = new MoveTable(occ), n = occ.cells.length * ORIENTS;
      const roots = ks.map((k) => standingPose(occ, k));
      const field = new PoseField(table, true), fresh = new PoseField(table, true);
      field.resetRoots(occ.cells, roots);
      // Several changes not reported to the field, as between two placements tried in a row.
      for (const ch of chs) { const c = changeCell(occ, ch); occ.cells[c] = occ.cells[c] === VOXEL ? EMPTY : VOXEL; }
      fresh.resetRoots(occ.cells, roots);
      field.beginDescents();
      for (let id = 0; id < n; id += 5) {
        expect(field.reachesRoot(occ.cells, id, n)).toBe(fresh.has(id));
        const small = field.reachesRoot(occ.cells, id, 3);
        asked++;
        if (small === null) unknown++; else expect(small).toBe(fresh.has(id));
      }
    }), { numRuns: 10 });
    expect(unknown).toBeGreaterThan(0);
    expect(unknown).toBeLessThan(asked);
  });
});
