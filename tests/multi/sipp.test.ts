import { describe, expect, it } from 'vitest';
import { ReservationTable } from '../../src/core/plan/multi/reservation.ts';
import { SippPlanner, planWaitingAtStart, type SpaceTimeGoal, type SpaceTimeWorld } from '../../src/core/plan/multi/sipp.ts';

/** A 4-connected w×h grid where a robot fills one cell and each move takes 10 s. */
function gridWorld(w: number, h: number, walls: Set<number> = new Set()): SpaceTimeWorld {
  return {
    cells(state, out) { out[0] = state; return 1; },
    expand(state, outS, outD, outT) {
      const x = state % w, y = (state - x) / w;
      let n = 0;
      const add = (nx: number, ny: number) => {
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) return;
        const s = nx + w * ny;
        if (walls.has(s)) return;
        outS[n] = s; outD[n] = 10; outT[n] = 0; n++;
      };
      add(x + 1, y); add(x - 1, y); add(x, y + 1); add(x, y - 1);
      return n;
    },
  };
}

function goalAt(w: number, target: number): SpaceTimeGoal {
  const tx = target % w, ty = Math.floor(target / w);
  return {
    isGoal: (s) => s === target,
    h: (s) => 10 * (Math.abs((s % w) - tx) + Math.abs(Math.floor(s / w) - ty)),
    actionS: 10,
    earliestAction: (_s, t) => t,
  };
}

const limits = { maxExpansions: 100_000, deadlineMs: Infinity };

describe('safe-interval path planning', () => {
  it('finds the shortest path in an empty grid, arriving after one motion per cell', () => {
    const table = new ReservationTable(25);
    const r = new SippPlanner(gridWorld(5, 5), table).plan(0, 0, 0, goalAt(5, 24), limits);
    expect(r.status).toBe('found');
    expect(r.steps.length).toBe(8);
    expect(r.steps.at(-1)!.t1).toBe(80);
    expect(r.actionT0).toBe(80);
  });

  it('waits in a side cell instead of colliding with a robot crossing its corridor', () => {
    // Corridor 0..4 in row 0 with one side pocket at (2,1). Robot 1 sits on cell 3 during [0, 40).
    const w = 5;
    const walls = new Set([5, 6, 8, 9]);
    const table = new ReservationTable(10);
    table.reserve(3, 0, 40, 1);
    const r = new SippPlanner(gridWorld(w, 2, walls), table).plan(0, 0, 0, goalAt(w, 4), limits);
    expect(r.status).toBe('found');
    // Never in cell 3 before 40 s, and arriving at 4 as early as possible: leave 2 at 40, reach 3 at 50, 4 at 60.
    for (const s of r.steps) if (s.state === 3) expect(s.t0).toBeGreaterThanOrEqual(40);
    expect(r.actionT0).toBe(60);
  });

  it('never swaps places with an oncoming robot: the motion fills both cells', () => {
    const table = new ReservationTable(3);
    // Robot 1 moves 1 -> 0 during [0, 10) then parks at 0 forever; robot 0 starts at 0... use 2 -> 1 head-on.
    table.reserve(1, 0, 10, 1); table.reserve(2, 0, 10, 1); table.reserve(2, 10, Infinity, 1);
    const r = new SippPlanner(gridWorld(3, 1), table).plan(0, 0, 0, goalAt(3, 1), limits);
    expect(r.status).toBe('found');
    expect(r.steps[0].t0).toBeGreaterThanOrEqual(10);
  });

  it('reports no path when the goal is held forever by another robot, and a limit when expansions run out', () => {
    const table = new ReservationTable(25);
    table.reserve(24, 0, Infinity, 1);
    const p = new SippPlanner(gridWorld(5, 5), table);
    expect(p.plan(0, 0, 0, goalAt(5, 24), limits).status).toBe('no_path');
    expect(p.plan(0, 0, 0, goalAt(5, 23), { maxExpansions: 3, deadlineMs: Infinity }).status).toBe('limit');
  });

  it('gives up without expanding anything when the goal\'s action can only start before the robot could get there, and searches when it can start later', () => {
    // A 10 × 10 grid, the goal 18 moves (180 s) away; its action is possible only in [0, 100) (a
    // station whose one slot is then taken for ever): no arrival is in time, and the search says so at once.
    const table = new ReservationTable(100);
    const before = (end: number): SpaceTimeGoal => ({ ...goalAt(10, 99), goals: [99], earliestAction: (_s, t) => (t < end ? t : Infinity) });
    const planner = new SippPlanner(gridWorld(10, 10), table);
    const late = planner.plan(0, 0, 0, before(100), limits);
    expect([late.status, late.expansions]).toEqual(['no_path', 0]);
    const inTime = planner.plan(0, 0, 0, before(200), limits);
    expect(inTime.status).toBe('found');
    expect(inTime.actionT0).toBe(180);
    expect(inTime.expansions).toBeGreaterThan(0);
  });

  it('with a charge for what follows each goal, ends at the goal that minimises arrival plus that charge', () => {
    // Goals 2 (two moves away) and 6 (six moves away) on a 7-cell beam; what follows costs 80 s from 2, 0 s from 6.
    const goals = new Set([2, 6]);
    const goal = (afterS?: (s: number) => number): SpaceTimeGoal => ({
      isGoal: (s) => goals.has(s),
      h: (s) => 10 * Math.min(Math.abs(s - 2), Math.abs(s - 6)),
      actionS: 10,
      earliestAction: (_s, t) => t,
      afterS,
    });
    const planner = new SippPlanner(gridWorld(7, 1), new ReservationTable(7));
    expect(planner.plan(0, 0, 0, goal(), limits).goal).toBe(2);
    const charged = planner.plan(0, 0, 0, goal((s) => (s === 2 ? 80 : 0)), limits);
    expect(charged.goal).toBe(6);
    expect(charged.actionT0).toBe(60);
    // A charge smaller than the extra walk does not change the choice.
    expect(planner.plan(0, 0, 0, goal((s) => (s === 2 ? 30 : 0)), limits).goal).toBe(2);
  });

  it('when the action must wait for a station anyway, a bound on its start gives the same action time for a fraction of the expansions', () => {
    // A 20 × 20 grid, goal in the far corner (38 moves), a station busy until 1 000 s.
    const busy = (t: number) => Math.max(t, 1000);
    const goal = (bound: boolean): SpaceTimeGoal => ({ ...goalAt(20, 399), earliestAction: (_s, t) => busy(t), actionBound: bound ? busy : undefined });
    const planner = new SippPlanner(gridWorld(20, 20), new ReservationTable(400));
    const plain = planner.plan(0, 0, 0, goal(false), limits);
    const bounded = planner.plan(0, 0, 0, goal(true), limits);
    expect(plain.actionT0).toBe(1000);
    expect(bounded.status).toBe('found');
    expect(bounded.actionT0).toBe(1000);
    expect(bounded.steps.length).toBe(38);
    expect(bounded.expansions).toBeLessThan(plain.expansions / 5);
  });

  it('without waiting on the way, the paper\'s scheme waits at the start for the corridor to clear', () => {
    const w = 5;
    const walls = new Set([5, 6, 8, 9]);
    const table = new ReservationTable(10);
    table.reserve(3, 0, 40, 1);
    const planner = new SippPlanner(gridWorld(w, 2, walls), table);
    expect(planner.plan(0, 0, 0, goalAt(w, 4), limits, false).status).toBe('no_path');
    const r = planWaitingAtStart(planner, 0, 0, 0, goalAt(w, 4), limits, 10, 10);
    expect(r.status).toBe('found');
    expect(r.steps[0].t0).toBe(20); // leaves late enough to pass cell 3 at 40 without stopping
    expect(r.actionT0).toBe(60);
  });
});

describe('reservation table', () => {
  it('refuses overlapping reservations of two owners but accepts touching ones', () => {
    const t = new ReservationTable(1);
    t.reserve(0, 0, 10, 1);
    t.reserve(0, 10, 20, 2);
    expect(() => t.reserve(0, 15, 25, 3)).toThrow(/conflict/);
    expect(t.isFree(0, 20, 30)).toBe(true);
    expect(t.isFree(0, 5, 6)).toBe(false);
    expect(t.isFree(0, 5, 6, 1)).toBe(true);
  });

  it('releases a parked robot\'s open hold from a given time', () => {
    const t = new ReservationTable(2);
    t.reserve(0, 5, Infinity, 1); t.reserve(1, 30, Infinity, 1);
    t.release(1, 20);
    expect(t.isFree(0, 20, 1e9)).toBe(true);
    expect(t.isFree(0, 10, 11)).toBe(false);
    expect(t.count(1)).toBe(0);
  });

  it('finds the earliest free span among thousands of reservations as a scan from the first one does, also after holds are released and old ones pruned', () => {
    const t = new ReservationTable(2);
    // Cell 0: a station's queue, one 10 s pick per robot in turn with gaps; cell 1: held for ever from 20 000 s.
    for (let i = 0; i < 3000; i++) t.reserve(0, 25 * i, 25 * i + 10 + (i % 3) * 5, i % 16);
    t.reserve(1, 20_000, Infinity, 3);
    const scan = (t0: number, dur: number, self: number): number => {
      let start = t0;
      for (let i = 0; i < 3000; i++) {
        const a = 25 * i, b = 25 * i + 10 + (i % 3) * 5;
        if (i % 16 === self || b <= start) continue;
        if (a >= start + dur) break;
        start = b;
      }
      return start;
    };
    for (const [t0, dur, self] of [[0, 10, -2], [12, 10, -2], [12, 5, -2], [40_000, 10, 5], [51_234, 12, 2], [74_990, 10, -2], [80_000, 10, -2]]) {
      expect(t.earliestFree(0, t0, dur, self)).toBe(scan(t0, dur, self));
    }
    expect(t.earliestFree(1, 100, 10)).toBe(100);
    expect(t.earliestFree(1, 19_995, 10)).toBe(Infinity);
    t.release(3, 30_000);
    expect(t.earliestFree(1, 29_000, 10)).toBe(30_000);
    expect(t.isFree(1, 30_000, Infinity)).toBe(true);
    t.prune(60_000);
    expect(t.count(0)).toBe(3000 - 2400);
    expect(t.earliestFree(0, 60_000, 10)).toBe(scan(60_000, 10, -2));
    t.prune(1e9);
    expect(t.isFree(0, 0, Infinity)).toBe(true);
    expect(t.earliestFree(0, 5, 10)).toBe(5);
  });

  it('lists the free spans of a set of cells as the complement of their union', () => {
    const t = new ReservationTable(2);
    t.reserve(0, 10, 20, 1); t.reserve(1, 15, 30, 2); t.reserve(0, 50, Infinity, 3);
    const out = new Float64Array(16), scratch = new Float64Array(16);
    const n = t.freeIntervals([0, 1], 2, 0, -2, out, scratch);
    expect(Array.from(out.slice(0, 2 * n))).toEqual([-Infinity, 10, 30, 50]);
  });
});
