// Random connected designs against the planners (issue 5, docs/planning.md "Stuck designs"): how many each
// planner completes at 1 robot × 1 station, 1 × 4 and 4 × 4, and what the rest end in. Each design is
// face-connected and passes the static rules (buildability.ts) on its default layout; every complete plan
// is checked by the verifier. FUZZ_DESIGNS (default 40), FUZZ_SEED (default 20261213), FUZZ_MAX_S (per
// plan, default 10), FUZZ_ROOT (another checkout's root, e.g. main's, to compare: its src is planned with),
// FUZZ_OUT (a file for one JSON line per case).
import fc from 'fast-check';
import { writeFileSync } from 'node:fs';
import type { Cell } from '../src/core/plan/planfile.ts';

type Mod = Record<string, any>;

/**
 * Face-connected designs of 8–40 cells in an 8 × 6 × 6 box, grown from a table cell: each step takes an
 * existing cell and a face (up more often than the others: a design, not a rug) and adds the neighbour
 * there when it is in the box and empty. Drawn by fast-check with a fixed seed, as the property tests do.
 */
export const randomDesigns = fc.record({
  size: fc.integer({ min: 8, max: 40 }),
  start: fc.tuple(fc.integer({ min: 0, max: 7 }), fc.integer({ min: 0, max: 5 })),
  steps: fc.array(fc.tuple(fc.nat(), fc.integer({ min: 0, max: 8 })), { minLength: 600, maxLength: 600 }),
}).map(({ size, start, steps }) => {
  const cells: Cell[] = [[start[0], start[1], 0]];
  const have = new Set([cells[0].join(',')]);
  // Faces +x −x +y −y +z −z; draws 6 to 8 are +z as well.
  const dirs = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1], [0, 0, 1], [0, 0, 1], [0, 0, 1]];
  for (const [pick, face] of steps) {
    if (cells.length >= size) break;
    const from = cells[pick % cells.length], d = dirs[face];
    const c: Cell = [from[0] + d[0], from[1] + d[1], from[2] + d[2]];
    if (c[0] < 0 || c[1] < 0 || c[2] < 0 || c[0] >= 8 || c[1] >= 6 || c[2] >= 6 || have.has(c.join(','))) continue;
    have.add(c.join(',')); cells.push(c);
  }
  return cells;
});

export default async function (): Promise<void> {
  const root = process.env.FUZZ_ROOT ?? new URL('..', import.meta.url).pathname;
  const load = (p: string): Promise<Mod> => import(`${root}/src/core/${p}`);
  const [{ chooseLayout }, { planMulti }, { simulateSingle }, { checkBuildability }, { planDocOf }, { verifyPlan, formatProblem }] = await Promise.all(
    ['plan/multi/layout.ts', 'plan/multi/plan.ts', 'plan/simulate.ts', 'plan/buildability.ts', 'plan/planfile.ts', 'plan/verify.ts'].map(load));
  const designs = Number(process.env.FUZZ_DESIGNS ?? 40), maxMs = 1000 * Number(process.env.FUZZ_MAX_S ?? 10);
  const seed = Number(process.env.FUZZ_SEED ?? 20261213);
  // More than enough draws: the designs that fail the static rules are skipped.
  const pool = fc.sample(randomDesigns, { seed, numRuns: 4 * designs });
  const cases = [
    { name: 'single 1×1', robots: 1, stations: 1, multi: false },
    { name: 'multi 1×1', robots: 1, stations: 1, multi: true },
    { name: 'single 1×4', robots: 1, stations: 4, multi: false },
    { name: 'multi 1×4', robots: 1, stations: 4, multi: true },
    { name: 'multi 4×4', robots: 4, stations: 4, multi: true },
  ];
  const tally = new Map<string, Map<string, number>>(cases.map((c) => [c.name, new Map()]));
  const lines: string[] = [];
  let drawn = 0, invalid = 0;
  const cpu0 = process.cpuUsage(), t0 = performance.now();
  for (let k = 0; k < designs && drawn < pool.length;) {
    const target = pool[drawn++];
    const base = chooseLayout({ target, seed: [], stations: [], gravity: true }, 1, 1, true);
    if (!checkBuildability({ target, seed: base.seed, stations: base.stations, gravity: true }).ok) continue;
    k++;
    for (const c of cases) {
      const lay = chooseLayout({ target, seed: [], stations: [], gravity: true }, 1, c.stations, true);
      const spec = { pitch_mm: 101.6, gravity: true, target, seed: lay.seed, stations: lay.stations };
      let outcome: string, header, log, reason = '';
      if (c.multi) {
        // As `plan --robots R --stations S`: the default pads, laid out for R robots.
        // The growth rule from the robots' starts refuses some designs before any schedule (a RangeError).
        let r;
        try { r = planMulti({ ...spec, seed: [], stations: [] }, { robots: c.robots, stations: c.stations, maxMs }); } catch (e) {
          if (!(e instanceof RangeError && /^unbuildable/.test(e.message))) throw e;
        }
        outcome = !r ? 'unbuildable' : r.report.status === 'complete' ? 'complete' : /unbuildable/.test(r.report.reason) ? `${r.report.status} (unbuildable)` : r.report.status;
        if (r) ({ header, log, report: { reason } } = r);
      } else {
        const r = simulateSingle(spec, { maxMs });
        outcome = r.status === 'ok' ? 'complete' : r.status;
        ({ header, log } = r);
        reason = r.problems.map((p: { message: string }) => p.message).join('; ');
      }
      if (outcome === 'complete') {
        const faults = verifyPlan(planDocOf(header, log)).problems.map(formatProblem);
        if (faults.length) { invalid++; outcome = 'INVALID'; console.log(`design ${k} ${c.name}: ${faults[0]}`); }
      }
      const m = tally.get(c.name)!;
      m.set(outcome, (m.get(outcome) ?? 0) + 1);
      lines.push(JSON.stringify({ design: k, case: c.name, cells: target.length, outcome, reason, target }));
    }
  }
  const cpu = process.cpuUsage(cpu0);
  console.log(`${designs} connected designs (${drawn} drawn, the rest fail the static rules), seed ${seed}, ${maxMs / 1000} s a plan, src ${root}`);
  for (const [name, m] of tally) console.log(`  ${name.padEnd(11)} ${[...m].sort((a, b) => b[1] - a[1]).map(([o, n]) => `${o} ${n}`).join(', ')}`);
  console.log(`  invalid plans: ${invalid}; ${((performance.now() - t0) / 1000).toFixed(1)} s wall, ${((cpu.user + cpu.system) / 1e6).toFixed(1)} s CPU`);
  if (process.env.FUZZ_OUT) writeFileSync(process.env.FUZZ_OUT, lines.join('\n') + '\n');
  if (invalid > 0) process.exitCode = 1;
}
