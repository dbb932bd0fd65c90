// Designs in pieces (docs/planning.md, "Buildability", the start rule, and "Supports", the join):
// 1. the start rule's time (buildability.ts `growthProblems` from the robot's start: the growth search of the may world) on cubes of
//    25³ and 50³ with their default layout, beside the lower bound's;
// 2. a fuzz: 40 random sparse designs (up to 40 cells in an 8 × 6 × 6 box, fast-check seed 7) and 40
//    designs of two or three blocks apart on the table (seed 8), at 1 robot × 4 stations, 4 × 4 and
//    1 × 1 on default pads, planned as `plan` does (one robot: simulateSingle; several: planMulti; 10 s
//    each) without supports and with them (`addSupports` with the same robots and stations, then the
//    plan on the layout it returns): how many complete, how many are refused at once by the start rule,
//    and how many stop after a search, with the CPU spent.
// `LW_ROOT=DIR npm run bench pieces` plans with the checkout in DIR instead (the same figures on main:
// DIR needs src/ and node_modules/; on a checkout without the start rule its row stays 0).
// `npm run bench pieces` (about 2–4 minutes of CPU); quote the load average printed with it.
import fc from 'fast-check';
import { loadavg } from 'node:os';
import { resolve } from 'node:path';
import type { Cell } from '../src/core/plan/planfile.ts';

const root = process.env.LW_ROOT ? resolve(process.env.LW_ROOT) : new URL('..', import.meta.url).pathname;
const load = async <T>(path: string): Promise<T> => import(`${root}/src/core/${path}`) as Promise<T>;
type Layout = typeof import('../src/core/plan/multi/layout.ts');
type Single = typeof import('../src/core/plan/simulate.ts');
type Multi = typeof import('../src/core/plan/multi/plan.ts');
type Sup = typeof import('../src/core/plan/supports.ts');
type Build = typeof import('../src/core/plan/buildability.ts');
type Shapes = typeof import('../src/core/lattice/shapes.ts');
type Bounds = typeof import('../src/core/plan/bounds.ts');

const cpuMs = (f: () => void): number => { const c0 = process.cpuUsage(); f(); const c = process.cpuUsage(c0); return (c.user + c.system) / 1000; };

/** How a plan ended: complete, refused before any search (by the static rules or the start rule), or stopped after one. */
type Outcome = 'complete' | 'static' | 'start' | 'searched';
const START = /can be placed by no plan: no pose that places them can be reached from where/;

export default async function (): Promise<void> {
  const { defaultLayout } = await load<Layout>('plan/multi/layout.ts');
  const { simulateSingle } = await load<Single>('plan/simulate.ts');
  const { planMulti } = await load<Multi>('plan/multi/plan.ts');
  const { addSupports } = await load<Sup>('plan/supports.ts');
  const build = await load<Build>('plan/buildability.ts');
  const { shapeFromSpec } = await load<Shapes>('lattice/shapes.ts');
  const { lowerBound } = await load<Bounds>('plan/bounds.ts');
  console.log(`root ${root}; load average ${loadavg().map((l) => l.toFixed(2)).join(' ')}`);

  if (build.growthProblems) {
    console.log('cube  voxels  growth rule wall_ms / cpu_ms  lower bound wall_ms / cpu_ms');
    for (const n of [25, 50]) {
      const doc = shapeFromSpec(`cube:${n}`, { maxVoxels: 1_000_000 });
      const lay = defaultLayout(doc.voxels, 1, 1, true);
      const inp = { target: doc.voxels, seed: lay.seed, stations: lay.stations, gravity: true };
      let t0 = performance.now();
      let named = -1;
      const cs = cpuMs(() => { named = build.growthProblems!(inp, lay.robots.map((r) => r.start))!.length; });
      const ws = performance.now() - t0;
      t0 = performance.now();
      const cb = cpuMs(() => lowerBound({ target: doc.voxels, seed: lay.seed, supplies: lay.stations.map((s) => s.supply), gravity: true, robots: 1, moveS: 10, pickS: 10, placeS: 10 }));
      const wb = performance.now() - t0;
      console.log(`${String(n).padStart(4)}  ${String(doc.voxels.length).padStart(6)}  ${ws.toFixed(0).padStart(12)} / ${cs.toFixed(0).padEnd(12)} ${wb.toFixed(0).padStart(12)} / ${cb.toFixed(0)}   (problems named: ${named})`);
    }
  }

  const sparse = fc.sample(fc.uniqueArray(fc.tuple(fc.integer({ min: 0, max: 7 }), fc.integer({ min: 0, max: 5 }), fc.integer({ min: 0, max: 5 })), { minLength: 1, maxLength: 40, selector: (c) => c.join(',') }), { numRuns: 40, seed: 7 }) as Cell[][];
  // Two or three solid blocks (2–3 wide and deep, 1–3 high) in a row along x, 2–6 cells apart.
  const block = fc.tuple(fc.integer({ min: 2, max: 3 }), fc.integer({ min: 2, max: 3 }), fc.integer({ min: 1, max: 3 }), fc.integer({ min: 2, max: 6 }), fc.integer({ min: 0, max: 3 }));
  const blocks = fc.sample(fc.array(block, { minLength: 2, maxLength: 3 }), { numRuns: 40, seed: 8 }).map((bs) => {
    const out: Cell[] = [];
    let x0 = 0;
    for (const [w, d, h, gap, y0] of bs) {
      for (let z = 0; z < h; z++) for (let y = y0; y < y0 + d; y++) for (let x = x0; x < x0 + w; x++) out.push([x, y, z]);
      x0 += w + gap;
    }
    return out;
  });

  const MAX_MS = 10_000;
  const plan = (target: Cell[], seed: Cell[], stations: { id: string; supply: Cell }[], robots: number, pads?: number): Outcome => {
    const spec = { pitch_mm: 101.6, gravity: true, target, seed, stations };
    if (robots === 1) {
      const lay = pads ? defaultLayout(target, pads, 1, true) : { seed, stations };
      const r = simulateSingle({ ...spec, seed: lay.seed, stations: lay.stations }, { maxMs: MAX_MS });
      if (r.status === 'ok') return 'complete';
      if (r.status === 'unbuildable' && r.report.expansions === 0) return START.test(r.problems[0]?.message ?? '') ? 'start' : 'static';
      return 'searched';
    }
    try {
      const p = planMulti(pads ? { ...spec, seed: [], stations: [] } : spec, { robots, stations: pads, maxMs: MAX_MS, padsWhenSeedTooSmall: true });
      return p.report.status === 'complete' ? 'complete' : 'searched';
    } catch (e) {
      if (!(e instanceof RangeError) || !/^unbuildable: /.test(e.message)) throw e;
      return START.test(e.message) ? 'start' : 'static';
    }
  };
  console.log('\nfamily  robots×stations  supports  complete  refused: start rule  static rules  stopped after a search  cpu_s (the searched ones)  supports: ok / cannot');
  for (const [family, designs] of [['sparse', sparse], ['blocks', blocks]] as const) {
    for (const [R, S] of [[1, 4], [4, 4], [1, 1]]) {
      for (const withSupports of [false, true]) {
        const n: Record<Outcome, number> = { complete: 0, static: 0, start: 0, searched: 0 };
        let searchedCpu = 0, ok = 0, cannot = 0;
        for (const target of designs) {
          let out = 'static' as Outcome;
          const ms = cpuMs(() => {
            if (!withSupports) { out = plan(target, [], [], R, S); return; }
            const s = addSupports({ target, seed: [], stations: [], gravity: true }, { stations: S, robots: R });
            if (s.status !== 'ok') { cannot++; out = 'static'; return; }
            ok++;
            out = plan(s.cells, s.seed, s.stations, R);
          });
          n[out]++;
          if (out === 'searched') searchedCpu += ms;
        }
        console.log(`${family.padEnd(7)} ${`${R}×${S}`.padStart(16)}  ${(withSupports ? 'yes' : 'no').padEnd(8)}  ${String(n.complete).padStart(8)}  ${String(n.start).padStart(19)}  ${String(n.static).padStart(12)}  ${String(n.searched).padStart(22)}  ${(searchedCpu / 1000).toFixed(1).padStart(25)}  ${withSupports ? `${ok} / ${cannot}` : ''}`);
      }
    }
  }
}
