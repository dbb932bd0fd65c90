// Where the makespan goes (docs/multi-robot.md): moves per voxel, out from its pick and back to the
// next, by layer and by ring (ring 0 the outer wall) of a solid cube, the mix of moves, the robots' idle
// share, and the makespan over both lower bounds; beside them the same for the lower bound's own optimal
// trips. Issue 5's lab: one robot at 4 stations in each build order (no interference), then the default
// plan with 4 robots. `npm run bench walk`; WALK_BENCH_SIDE (default 10).
import { loadavg } from 'node:os';
import { faceId } from '../src/core/lattice/faces.ts';
import { shapeFromSpec } from '../src/core/lattice/shapes.ts';
import { boundTrip, columnSearches, maySearches } from '../src/core/plan/bounds.ts';
import { defaultLayout } from '../src/core/plan/multi/layout.ts';
import { planMulti, type MultiPlan } from '../src/core/plan/multi/plan.ts';
import type { Cell } from '../src/core/plan/planfile.ts';
import type { SequenceName } from '../src/core/plan/sequence.ts';
import { HEADING, ORIENTS } from '../src/core/robot/pose.ts';

/** Move kinds, the primitive families the mix is counted in; a move is 2·kind + 1 when it starts on a wall (any face but +z). */
const KINDS = ['step', 'turn', 'up/down', 'corner'] as const;
const UP = faceId('+z');
const kindOfType = (t: string, wall: boolean): number =>
  2 * (t.startsWith('turn') ? 1 : t === 'step_up' || t === 'step_down' ? 2 : t.startsWith('corner') ? 3 : 0) + (wall ? 1 : 0);

/** Per-voxel sums by layer, by ring and by move kind. */
class Tally {
  private readonly z: Float64Array; private readonly zn: Float64Array;
  private readonly ring: Float64Array; private readonly rn: Float64Array;
  private readonly kinds = new Float64Array(2 * KINDS.length);
  private moves = 0; private count = 0;
  constructor(private readonly side: number) {
    this.z = new Float64Array(side); this.zn = new Float64Array(side);
    this.ring = new Float64Array(Math.ceil(side / 2)); this.rn = new Float64Array(this.ring.length);
  }
  /** One voxel's round trip: its cell and its moves (kindOfType). */
  add(cell: readonly number[], kinds: readonly number[]): void {
    const s = this.side, k = Math.min(cell[0], cell[1], s - 1 - cell[0], s - 1 - cell[1]);
    this.z[cell[2]] += kinds.length; this.zn[cell[2]]++; this.ring[k] += kinds.length; this.rn[k]++;
    for (const kind of kinds) this.kinds[kind]++;
    this.moves += kinds.length; this.count++;
  }
  get mean(): number { return this.moves / this.count; }
  lines(): string[] {
    const row = (a: Float64Array, n: Float64Array) => Array.from(a, (v, i) => (v / Math.max(1, n[i])).toFixed(1).padStart(5)).join('');
    const per = (v: number) => (v / this.count).toFixed(2);
    const mix = KINDS.map((k, i) => `${k} ${per(this.kinds[2 * i] + this.kinds[2 * i + 1])} (on walls ${per(this.kinds[2 * i + 1])})`).join(', ');
    return [`  by z    ${row(this.z, this.zn)}`, `  by ring ${row(this.ring, this.rn)}`, `  moves   ${mix}`];
  }
}

/**
 * A plan's walks (each robot's moves from a pick to the next), the idle share of the robots' time and
 * the share of the picks made at each robot's most used station (robots that roam between stations
 * walk more: "Where the makespan goes", lanes and crews).
 */
export function walks(p: MultiPlan, side: number): { tally: Tally; idle: number; home: number } {
  const log = p.log, tally = new Tally(side);
  const byRobot: number[][] = [];
  for (let i = 0; i < log.length; i++) (byRobot[log.robot[i]] ??= []).push(i);
  let idle = 0, busy = 0, picks = 0, atHome = 0;
  for (const list of byRobot) {
    const byStation: number[] = [];
    list.sort((a, b) => log.t0[a] - log.t0[b]);
    let kinds: number[] = [], cell: number[] | null = null, t = 0, wall = false; // robots start on their pads
    for (const i of list) {
      idle += Math.max(0, log.t0[i] - t); busy += log.dur[i]; t = log.t1(i);
      const type = log.types[log.type[i]];
      if (type === 'place') cell = log.cellAt(log.arg[i]);
      else if (type === 'pick') {
        if (cell) tally.add(cell, kinds);
        kinds = []; cell = null; byStation[log.arg[i]] = (byStation[log.arg[i]] ?? 0) + 1; picks++;
      } else {
        kinds.push(kindOfType(type, wall));
        wall = log.unpackPose(log.arg[i]).back.face !== '+z';
      }
    }
    if (cell) tally.add(cell, kinds);
    atHome += Math.max(0, ...byStation.filter((n) => n > 0));
  }
  return { tally, idle: idle / (idle + busy), home: atHome / Math.max(1, picks) };
}

/**
 * The lower bound's optimal round trips (bounds.ts `boundTrip`; the column bound's with `column`), one per voxel, with
 * the pads of one robot per station (the trips keep near the supplies). A move's kind from its two
 * poses: a new face normal is a corner, a new heading a turn, one cell along the heading a step.
 */
function boundWalks(target: Cell[], side: number, stations: number, column: boolean): Tally {
  const lay = defaultLayout(target, stations, stations);
  const m = maySearches({ target, seed: lay.seed, supplies: lay.stations.map((s) => s.supply), gravity: true });
  if (column) columnSearches(m);
  const tally = new Tally(side), NO = ORIENTS, front = m.geo.front;
  const kind = (u: number, v: number): number => {
    const ou = u % NO, ov = v % NO, wall = ou >> 2 !== UP;
    if (ou >> 2 !== ov >> 2) return kindOfType('corner', wall);
    if (HEADING[ou] !== HEADING[ov]) return kindOfType('turn', wall);
    return kindOfType(Math.abs((v - ov) / NO - (u - ou) / NO) === Math.abs(front[ou]) ? 'step' : 'step_up', wall);
  };
  target.forEach((cell, t) => {
    const way = boundTrip(m, t)?.way;
    if (!way) return;
    const kinds: number[] = [];
    for (let i = 1; i < way.length; i++) kinds.push(kind(way[i - 1], way[i]));
    tally.add(cell, kinds);
  });
  return tally;
}

export default async function (): Promise<void> {
  const side = Number(process.env.WALK_BENCH_SIDE ?? 10);
  const doc = shapeFromSpec(`cube:${side}`);
  console.log(`load average ${loadavg().map((l) => l.toFixed(2)).join(' ')}; cube ${side}³, 4 stations`);
  for (const column of [false, true]) {
    const b = boundWalks(doc.voxels, side, 4, column);
    console.log(`\nthe ${column ? 'column' : 'lower'} bound's optimal trips: ${b.mean.toFixed(2)} moves a voxel`);
    for (const l of b.lines()) console.log(l);
  }
  const cases: [number, SequenceName | undefined][] = [[1, 'stepped'], [1, 'rank'], [1, 'pyramid'], [4, 'stepped'], [4, undefined]];
  for (const [robots, sequence] of cases) {
    const c0 = process.cpuUsage().user;
    const p = planMulti({ pitch_mm: 101.6, gravity: true, target: doc.voxels, seed: [], stations: [] }, { robots, stations: 4, sequence, maxMs: 600_000 });
    const r = p.report, w = walks(p, side), cpu = (process.cpuUsage().user - c0) / 1e6;
    console.log(`\n${robots} robot${robots > 1 ? 's' : ''}, ${r.sequence}${sequence ? '' : ' (default)'}: ${r.status}, ${r.ratio_to_lower_bound.toFixed(3)}× the bound, ` +
      `${r.ratio_to_column_bound.toFixed(3)}× the column bound, ${w.tally.mean.toFixed(2)} moves a voxel, idle ${(100 * w.idle).toFixed(1)} %, ` +
      `${(100 * w.home).toFixed(0)} % of the picks at each robot's most used station, ${cpu.toFixed(1)} s CPU`);
    for (const l of w.tally.lines()) console.log(l);
  }
}
