import { mkdtempSync, readFileSync, statSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { verifyPlanFile } from '../../src/cli/commands/verify.ts';
import { CliError } from '../../src/cli/errors.ts';
import { cli } from '../cli-run.ts';
import { PLAN_CHUNK_BYTES } from '../../src/cli/plan-stream.ts';
import { parsePlan, type PlanDoc } from '../../src/core/plan/planfile.ts';
import { verifyPlan } from '../../src/core/plan/verify.ts';
import { sweptCells } from '../../src/core/robot/primitives.ts';

const dir = mkdtempSync(join(tmpdir(), 'lw-vstream-'));
let n = 0;
const file = (text: string): string => {
  const path = join(dir, `p${n++}.json`);
  writeFileSync(path, text);
  return path;
};
/** The whole-file verdict (JSON.parse + verifyPlan) and the streamed one for the same text. */
async function bothVerdicts(text: string, chunkBytes?: number) {
  const whole = verifyPlan(parsePlan(text));
  const streamed = await verifyPlanFile(file(text), chunkBytes);
  return { whole, streamed, same: { ok: streamed.ok, problems: streamed.problems, total: streamed.total } };
}
const notInTimeOrder = (doc: PlanDoc): boolean => doc.motions.some((m, i) => i > 0 && m.t0 < doc.motions[i - 1].t0);

/** Plans the CLI writes for the shapes the test-suite uses, by name. */
const plans = new Map<string, string>();
beforeAll(async () => {
  plans.set('contract example', readFileSync('tests/fixtures/plan-contract-example.json', 'utf8'));
  for (const [name, args] of [
    ['beam:6', ['--shape', 'beam:6']], ['plate:3x3', ['--shape', 'plate:3x3']], ['enclosure:3x3x2', ['--shape', 'enclosure:3x3x2']],
    ['pyramid:3', ['--shape', 'pyramid:3']], ['branch, 2 robots', ['--shape', 'branch', '--robots', '2']],
    ['cube:5, 3 robots, 2 stations', ['--shape', 'cube:5', '--robots', '3', '--stations', '2']], ['cube:8', ['--shape', 'cube:8']],
  ] as const) {
    const out = join(dir, `${name.replace(/\W+/g, '-')}.json`);
    const r = await cli('plan', ...args, '--out', out);
    if (r.status !== 0) throw new Error(`planning ${name} failed: ${r.stderr}`);
    plans.set(name, readFileSync(out, 'utf8'));
  }
}, 60_000);
const plan = (name: string): PlanDoc => parsePlan(plans.get(name)!);

describe('verify streaming a plan file', () => {
  it('gives the whole-file verdict on every plan of the fixtures, all of them valid', async () => {
    expect(plans.size).toBe(8);
    for (const [name, text] of plans) {
      const { whole, same } = await bothVerdicts(text);
      expect(same, name).toEqual(whole);
      expect(whole.problems, name).toEqual([]);
    }
  });

  it('verifies a multi-robot plan written in planning order in a second pass that restores time order', async () => {
    const text = plans.get('cube:5, 3 robots, 2 stations')!;
    expect(notInTimeOrder(parsePlan(text))).toBe(true);
    const v = await verifyPlanFile(file(text));
    expect(v.ok).toBe(true);
    expect(v.passes).toBe(2);
    expect(v.peakHeld).toBeGreaterThan(0);
    expect(v.peakHeld).toBeLessThanOrEqual(v.motions);
    const single = await verifyPlanFile(file(plans.get('pyramid:3')!));
    expect([single.passes, single.peakHeld]).toEqual([1, 0]);
  });

  it('gives the whole-file verdict on a plan whose motions are shuffled, and on one whose header follows the motions', async () => {
    const doc = plan('plate:3x3');
    let seed = 7;
    const rand = (): number => (seed = (seed * 1103515245 + 12345) % 2 ** 31) / 2 ** 31;
    const shuffled = { ...doc, motions: [...doc.motions].sort(() => rand() - 0.5) };
    expect(notInTimeOrder(shuffled)).toBe(true);
    const a = await bothVerdicts(JSON.stringify(shuffled));
    expect(a.same).toEqual(a.whole);
    expect(a.streamed.passes).toBe(2);
    const { motions, ...header } = doc;
    const b = await bothVerdicts(JSON.stringify({ motions, ...header }));
    expect(b.same).toEqual(b.whole);
    expect(b.whole.ok).toBe(true);
    expect(b.streamed.passes).toBe(2);
  });

  it('verifies a plan larger than the parser chunk, and the same plan cut into chunks of a few bytes', async () => {
    const text = plans.get('cube:8')!;
    expect(Buffer.byteLength(text)).toBeGreaterThan(PLAN_CHUNK_BYTES);
    const big = await bothVerdicts(text);
    expect(big.same).toEqual(big.whole);
    expect(big.streamed.motions).toBe(parsePlan(text).motions.length);
    const tiny = await bothVerdicts(plans.get('branch, 2 robots')!, 7);
    expect(tiny.same).toEqual(tiny.whole);
    expect(tiny.whole.ok).toBe(true);
  });

  /** One corruption per rule, each on a real plan: the rule it must break and the plan text. */
  const corruptions: [string, number, string, (p: PlanDoc) => void][] = [
    ['a motion of an unknown robot', 0, 'plate:3x3', (p) => { p.motions[5].robot = 'R9'; }],
    ['wrong stats', 0, 'beam:6', (p) => { p.stats.motions += 1; p.stats.makespan_s += 1; }],
    ['a motion overlapping the one before', 0, 'beam:6', (p) => { p.motions[4].t0 -= 5; }],
    ['a foot on a voxel that is not there', 1, 'plate:3x3', (p) => {
      const m = p.motions.find((q) => q.pose)!;
      m.pose!.front.cell = [40, 40, 0];
    }],
    ['a body in a station supply cell', 2, 'plate:3x3', (p) => {
      const f = p.robots[0].start.front;
      const n = { '+x': [1, 0, 0], '-x': [-1, 0, 0], '+y': [0, 1, 0], '-y': [0, -1, 0], '+z': [0, 0, 1], '-z': [0, 0, -1] }[f.face];
      p.stations[0].supply = [f.cell[0] + n[0], f.cell[1] + n[1], f.cell[2] + n[2]];
    }],
    ['two robots in the same cells', 2, 'branch, 2 robots', (p) => { p.robots[1].start = p.robots[0].start; }],
    ['a foot moved three cells', 3, 'plate:3x3', (p) => {
      const m = p.motions.filter((q) => q.pose && q.type === 'step_forward')[2];
      m.pose!.front.cell = [m.pose!.front.cell[0] + 3, m.pose!.front.cell[1], m.pose!.front.cell[2]];
    }],
    ['a place without a pick', 4, 'cube:5, 3 robots, 2 stations', (p) => {
      const i = p.motions.findIndex((q) => q.type === 'pick');
      p.motions[i] = { ...p.motions[i], type: 'wait', station: undefined };
    }],
    ['a place out of reach', 5, 'enclosure:3x3x2', (p) => {
      const places = p.motions.filter((q) => q.type === 'place');
      [places[0].cell, places[places.length - 1].cell] = [places[places.length - 1].cell, places[0].cell];
    }],
    ['a target cell never filled', 6, 'pyramid:3', (p) => {
      const last = p.motions.map((q) => q.type).lastIndexOf('place');
      p.motions.splice(last, 1);
      p.stats.motions -= 1;
    }],
  ];
  it.each(corruptions)('reports %s (rule %i) exactly as the whole-file verifier does', async (_what, rule, name, corrupt) => {
    const doc = plan(name);
    corrupt(doc);
    const { whole, same } = await bothVerdicts(JSON.stringify(doc));
    expect(whole.problems.map((p) => p.rule)).toContain(rule);
    expect(same).toEqual(whole);
  });

  it('rejects on the command line a real plan whose place sweeps its voxel through a voxel, naming the cell', async () => {
    const doc = plan('plate:3x3');
    // The first place whose voxel passes through a cell: from R1's pose then, which cell.
    let pose = doc.robots[0].start, at = -1, swept: number[] = [];
    for (const [i, m] of doc.motions.entries()) {
      if (m.pose) pose = m.pose;
      if (m.type === 'place' && (sweptCells(pose, m.cell!) ?? []).length > 0) { at = i; swept = sweptCells(pose, m.cell!)![0]; break; }
    }
    expect(at).toBeGreaterThanOrEqual(0);
    doc.seed.push([swept[0], swept[1], swept[2]]);
    const { whole, same } = await bothVerdicts(JSON.stringify(doc));
    expect(same).toEqual(whole);
    const r = await cli('verify', file(JSON.stringify(doc)));
    expect(r.status).toBe(1);
    expect(r.stdout).toContain(`rule 5 at motion ${at}: R1 places [${doc.motions[at].cell!.join(',')}], sweeping the carried voxel through [${swept.join(',')}], which a voxel fills`);
  });

  it('rejects on the command line a plan whose place sweeps its voxel through another robot\'s body', async () => {
    // The contract example placing [2,1,0] (left of the front voxel, swept over [1,1,1]) while R2 stands with its front body there.
    const doc = plan('contract example');
    doc.target = [[2, 1, 0]];
    doc.motions[2].cell = [2, 1, 0];
    doc.seed.push([1, 1, 0], [1, 2, 0]);
    doc.robots.push({ id: 'R2', start: { back: { cell: [1, 2, 0], face: '+z' }, front: { cell: [1, 1, 0], face: '+z' } } });
    const { whole, same } = await bothVerdicts(JSON.stringify(doc));
    expect(same).toEqual(whole);
    const r = await cli('verify', file(JSON.stringify(doc)));
    expect(r.status).toBe(1);
    expect(r.stdout.trim()).toBe("rule 5 at motion 2: R1's place sweeps the cell [1,1,1] while R2's body fills it (from 20 s)");
  });

  it('lists the earliest collisions of a plan full of them and counts the rest, as with no limit', () => {
    const doc = plan('pyramid:3');
    // Two more robots start where the single builder R1 does and, two seconds late, make its moves too:
    // collisions all along, and (R1 placing every voxel they stand on) few problems of other kinds.
    const r1 = doc.motions.filter((m) => m.robot === 'R1' && m.pose);
    doc.robots = ['R1', 'R2', 'R3'].map((id) => ({ id, start: doc.robots[0].start }));
    for (const r of doc.robots.slice(1)) for (const m of r1) doc.motions.push({ ...m, robot: r.id, t0: m.t0 + 2, t1: m.t1 + 2 });
    const listed = verifyPlan(doc).problems;
    const collisions = listed.filter((p) => p.rule === 2).length;
    // Room for every other problem and the first 5 collisions: the rest must be trimmed and counted.
    const limit = listed.length - collisions + 5;
    expect(collisions).toBeGreaterThan(2 * limit);
    const few = verifyPlan(doc, { maxProblems: limit }).problems;
    expect(few.slice(0, limit)).toEqual(listed.slice(0, limit));
    expect(few[limit - 1].rule).toBe(2);
    expect(few[limit].message).toBe(`${listed.length - limit} more problems not listed`);
  });

  it('answers a truncated plan file with one line saying it ends early, exit 1', async () => {
    const text = plans.get('plate:3x3')!;
    const path = file(text.slice(0, Math.floor(text.length / 2)));
    await expect(verifyPlanFile(path)).rejects.toThrow(/ends early, after \d+ bytes/);
    const r = await cli('verify', path);
    expect(r.status).toBe(1);
    expect(r.stderr.trim().split('\n')).toHaveLength(1);
    expect(r.stderr).not.toMatch(/\n\s+at /);
  });

  it('names the byte, line and column of invalid JSON in the middle of a plan file, beyond the first chunk', async () => {
    const lines = JSON.stringify(plan('cube:8'), null, 1).split('\n');
    let bad = Math.floor(lines.length * 0.8);
    while (!lines[bad].includes('"')) bad++; // a line with a quote to break (not a bare number or bracket)
    const col = lines[bad].indexOf('"') + 1;
    lines[bad] = lines[bad].replace('"', '@');
    const text = lines.join('\n');
    const byte = Buffer.byteLength(lines.slice(0, bad).join('\n')) + 1 + col - 1;
    expect(byte).toBeGreaterThan(PLAN_CHUNK_BYTES);
    const err = await verifyPlanFile(file(text)).catch((e: unknown) => e);
    expect(err).toBeInstanceOf(CliError);
    expect((err as Error).message).toMatch(new RegExp(`plan file is not JSON: unexpected "@" at byte ${byte} \\(line ${bad + 1}, column ${col}\\)$`));
  });

  it('names the motion and field of a motion that breaks the schema, and stops there', async () => {
    const doc = plan('cube:8');
    const i = Math.floor(doc.motions.length * 0.9);
    doc.motions[i].t1 = -3;
    doc.motions[i + 1].type = '';
    const err = await verifyPlanFile(file(JSON.stringify(doc))).catch((e: unknown) => e);
    expect((err as Error).message).toMatch(new RegExp(`: plan file: motions\\[${i}\\]\\.t1: Too small: expected number to be >=0$`));
  });

  it.each([
    ['a wrong format', (p: Record<string, unknown>) => { p.format = 'latticework/structure'; }, /format is "latticework\/structure"/],
    ['a bad header field', (p: Record<string, unknown>) => { p.gravity = 'yes'; }, /plan file: gravity: /],
    ['no motions', (p: Record<string, unknown>) => { delete p.motions; }, /plan file: motions: .*expected array/],
    ['no stats', (p: Record<string, unknown>) => { delete p.stats; }, /plan file: stats: /],
  ])('rejects a plan file with %s in one line naming the field', async (_what, change, pattern) => {
    const doc = plan('beam:6') as unknown as Record<string, unknown>;
    change(doc);
    const r = await cli('verify', file(JSON.stringify(doc)));
    expect(r.status).toBe(1);
    expect(r.stderr).toMatch(pattern);
    expect(r.stderr.trim().split('\n')).toHaveLength(1);
  });
});
