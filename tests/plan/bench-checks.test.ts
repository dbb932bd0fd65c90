// The benches' own plan checks: a bench that reports figures for plans that do not verify would be
// measuring a broken planner.
import { spawnSync } from 'node:child_process';
import { readdirSync } from 'node:fs';
import { afterEach, describe, expect, it, vi } from 'vitest';
import singleShapes from '../../bench/single-shapes.bench.ts';
import { planFaults } from '../../bench/small-shapes.bench.ts';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';

const beam = () => planMulti({ pitch_mm: 101.6, gravity: true, target: shapeFromSpec('beam:3').voxels, seed: [], stations: [] }, { robots: 2, stations: 1 });

describe('bench plan checks', () => {
  afterEach(() => { vi.unstubAllEnvs(); vi.restoreAllMocks(); });

  it('find nothing wrong with a complete multi-robot plan, and a place moved onto another voxel\'s cell whether or not the plan completed', () => {
    const p = beam();
    expect(p.report.status).toBe('complete');
    expect(planFaults(p.header, p.log, true)).toEqual([]);
    const places: number[] = [];
    for (let i = 0; i < p.log.length; i++) if (p.log.types[p.log.type[i]] === 'place') places.push(i);
    expect(places.length).toBe(3);
    p.log.arg[places[1]] = p.log.arg[places[0]];
    for (const complete of [true, false]) expect(planFaults(p.header, p.log, complete).some((l) => !l.startsWith('rule 6'))).toBe(true);
  });

  it('allow a plan that stopped short its unfilled cells (rule 6) but not a complete one', () => {
    const p = beam();
    const header = { ...p.header, target: [...p.header.target, [9, 9, 0] as [number, number, number]] };
    expect(planFaults(header, p.log, false)).toEqual([]);
    expect(planFaults(header, p.log, true)).toEqual([expect.stringMatching(/^rule 6 at start or end: /)]);
  });

  it('npm run bench with a name no bench has says so in one line, naming the benches, and exits 1 instead of running nothing', () => {
    const r = spawnSync(process.execPath, ['--import', 'tsx', 'bench/run.ts', 'nosuch'], { encoding: 'utf8', timeout: 60_000 });
    const benches = readdirSync('bench').filter((f) => f.endsWith('.bench.ts')).map((f) => f.replace('.bench.ts', '')).sort();
    const [line, ...rest] = r.stderr.trim().split('\n');
    expect([r.status, rest]).toEqual([1, []]);
    const m = /^bench: no bench\/\*\.bench\.ts name contains "nosuch"; the benches: (.+)$/.exec(line);
    expect(m?.[1].split(', ').sort()).toEqual(benches);
  });

  it('single-shapes verifies the plans of both planners and says how many do not verify', async () => {
    vi.stubEnv('SINGLE_BENCH_SHAPES', 'beam:8,plate:3x3');
    const lines: string[] = [];
    vi.spyOn(console, 'log').mockImplementation((s: unknown) => { lines.push(String(s)); });
    await singleShapes();
    expect(lines.filter((l) => l.startsWith('FAIL'))).toEqual([]);
    expect(lines.at(-1)).toBe('0 of 4 plans do not verify.');
  });
});
