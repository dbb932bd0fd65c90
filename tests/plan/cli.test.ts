import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { cli } from '../cli-run.ts';
import { defaultLayout } from '../../src/core/plan/multi/layout.ts';
import { box } from './helpers.ts';

const dir = mkdtempSync(join(tmpdir(), 'lw-plan-'));
/** The real binary, as a user runs it (slow: a process per call, so used sparingly). */
const bin = (...args: string[]) => spawnSync('node', ['bin/latticework.js', ...args], { encoding: 'utf8', timeout: 60_000 });
const structure = (voxels: number[][], extra: object = {}) => {
  const path = join(dir, `s${Math.random().toString(36).slice(2)}.json`);
  writeFileSync(path, JSON.stringify({ format: 'latticework/structure', version: 1, voxels, ...extra }));
  return path;
};

describe('latticework plan / verify', () => {
  it('plans a preset to a file that verify accepts, and prints the Table II columns with --stats', () => {
    const out = join(dir, 'beam.json');
    const r = bin('plan', '--shape', 'beam:6', '--out', out, '--stats');
    expect(r.status).toBe(0);
    const stats = JSON.parse(r.stdout);
    for (const k of ['voxels', 'motion_types', 'total_motions', 'avg_motion_s', 'build_time_min', 'time_per_voxel_min', 'ratio_to_lower_bound', 'ratio_to_column_bound']) expect(stats).toHaveProperty(k);
    expect(stats.voxels).toBe(6);
    const plan = JSON.parse(readFileSync(out, 'utf8'));
    expect(plan.motions.length).toBe(stats.total_motions);
    const v = bin('verify', out);
    expect(v.status).toBe(0);
    expect(v.stdout).toMatch(/^valid/);
  });

  it('writes the plan to stdout without --out and picks default seed and station for a bare structure', async () => {
    const path = structure([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]);
    const plan = JSON.parse((await cli('plan', '--structure', path, '--sequence', 'rank')).stdout);
    expect(plan.format).toBe('latticework/plan');
    // The default layout's one-robot pad: 3 wide, 5 long, against the structure's −x side.
    expect(plan.seed).toHaveLength(15);
    expect(plan.seed.every((c: number[]) => c[0] < 0 && c[2] === 0)).toBe(true);
    expect(plan.stations).toHaveLength(1);
    const file = join(dir, 'bare.json');
    writeFileSync(file, JSON.stringify(plan));
    expect((await cli('verify', file)).status).toBe(0);
  });

  it('stops at --max-seconds, writes the partial plan (only rule 6 broken) and exits 1 with one line; refuses a budget of 0', async () => {
    const out = join(dir, 'partial.json');
    const r = bin('plan', '--shape', 'cube:30', '--max-seconds', '1', '--out', out);
    expect(r.status).toBe(1);
    expect(r.stderr.trim().split('\n')).toHaveLength(1);
    const m = /limit: planning time ran out with (\d+) of 27000 voxels placed/.exec(r.stderr);
    expect(m).not.toBeNull();
    const plan = JSON.parse(readFileSync(out, 'utf8'));
    expect(plan.motions.filter((x: { type: string }) => x.type === 'place')).toHaveLength(Number(m![1]));
    const v = await cli('verify', out);
    expect(v.status).toBe(1);
    expect(v.stderr).toMatch(new RegExp(`invalid plan, ${27000 - Number(m![1])} problems, 10000 listed`));
    const others = v.stdout.trim().split('\n').filter((l) => !l.startsWith('rule 6 '));
    expect(others).toEqual([`rule 0 at start or end: ${27000 - Number(m![1]) - 10000} more problems not listed`]);
    const zero = await cli('plan', '--shape', 'beam:6', '--max-seconds', '0');
    expect(zero.status).toBe(2);
    expect(zero.stderr).toMatch(/--max-seconds must be a whole number/);
  });

  it('exits 1 naming the cells of an unbuildable structure, with one robot or several', async () => {
    const floating = await cli('plan', '--structure', structure([[0, 0, 0], [1, 0, 0], [5, 5, 3]]));
    expect(floating.status).toBe(1);
    expect(floating.stderr).toMatch(/unbuildable: .*\[5,5,3\]/);
    const floatingMulti = await cli('plan', '--structure', structure([[0, 0, 0], [1, 0, 0], [5, 5, 3]]), '--robots', '2');
    expect(floatingMulti.status).toBe(1);
    expect(floatingMulti.stderr.trim()).toMatch(/^latticework: plan: unbuildable: unsupported: .*\[5,5,3\]$/);
    const underHang = await cli('plan', '--structure', structure([[0, 0, 0], [0, 0, 1], [0, 0, 2], [1, 0, 2], [2, 0, 2], [2, 0, 1]]));
    expect(underHang.status).toBe(1);
    expect(underHang.stderr).toMatch(/under-hang.*\[2,0,1\]/);
    const seed = [[-3, 0, 0], [-2, 0, 0], [-1, 0, 0]];
    const noPick = await cli('plan', '--structure', structure([[0, 0, 0], [1, 0, 0]], { seed, stations: [{ id: 'S1', supply: [-8, 6, 5] }] }));
    expect(noPick.status).toBe(1);
    expect(noPick.stderr).toMatch(/unbuildable: unreachable: 2 of 2 cells can be placed by no plan: .*\[0,0,0\] \[1,0,0\]; join them with supports/);
    expect(noPick.stderr.trim().split('\n')).toHaveLength(1);
  });

  it('exits 1 saying how far it got, not "unbuildable", when its orders dead-end', async () => {
    const seed = [[-3, 0, 0], [-2, 0, 0], [-1, 0, 0]], stations = [{ id: 'S1', supply: [-4, 0, 0] }];
    // A wall one thick, three wide and four high at the seed's end (tests/plan/simulate.test.ts).
    const wall = await cli('plan', '--structure', structure(box(3, 1, 4), { seed, stations }));
    expect(wall.status).toBe(1);
    expect(wall.stderr).toMatch(/^latticework: plan: stuck after 7 of 12 voxels .*\[2,0,3\]/);
    expect(wall.stderr).not.toMatch(/unbuildable/);
    expect(wall.stderr.trim().split('\n')).toHaveLength(1);
  });

  it('rejects a broken plan listing each problem with its rule and motion', async () => {
    const out = join(dir, 'plate.json');
    expect((await cli('plan', '--shape', 'plate:3x3', '--out', out)).status).toBe(0);
    const plan = JSON.parse(readFileSync(out, 'utf8'));
    const place = plan.motions.findIndex((m: { type: string }) => m.type === 'place');
    plan.motions[place].cell = [9, 9, 9];
    const bad = join(dir, 'bad.json');
    writeFileSync(bad, JSON.stringify(plan));
    const v = await cli('verify', bad);
    expect(v.status).toBe(1);
    expect(v.stdout).toContain(`rule 5 at motion ${place}:`);
    expect(v.stdout).toContain(`rule 6 at motion ${place}:`);
    expect(v.stderr.trim().split('\n')).toHaveLength(1);
  });

  it.each([
    ['a file that is not JSON', ['verify'], '{nope', 1],
    ['a structure file given as a plan', ['verify'], JSON.stringify({ format: 'latticework/structure', version: 1, voxels: [] }), 1],
    ['a plan of another version', ['verify'], JSON.stringify({ format: 'latticework/plan', version: 7 }), 1],
    ['a structure with a fractional cell', ['plan', '--structure'], JSON.stringify({ format: 'latticework/structure', version: 1, voxels: [[0, 0.5, 0]] }), 1],
  ])('answers %s with one line and no stack trace', async (_what, args, content, code) => {
    const path = join(dir, `in${Math.random().toString(36).slice(2)}.json`);
    writeFileSync(path, content);
    const r = await cli(...args, path);
    expect(r.status).toBe(code);
    expect(r.stderr.trim().split('\n')).toHaveLength(1);
    expect(r.stderr).not.toMatch(/\n\s+at /);
  });

  it('refuses more voxels than the planning limit before planning', async () => {
    const r = await cli('plan', '--shape', 'cube:101');
    expect(r.status).toBe(2);
    expect(r.stderr).toMatch(/exceed the limit/);
  });

  it('says in one line that it cannot write the plan where --out points, and exits 1', async () => {
    const r = await cli('plan', '--shape', 'beam:3', '--out', join(dir, 'no-such-dir', 'plan.json'));
    expect(r.status).toBe(1);
    expect(r.stderr).toMatch(/^latticework: plan: cannot write .*no-such-dir.*ENOENT[^\n]*\n$/);
  });

  it('plans an f-rep given with --shape frep:EXPR and --bounds, and the plan verifies', async () => {
    const out = join(dir, 'frep-plan.json');
    const r = await cli('plan', '--shape', 'frep:max(abs(x-1),abs(y-1))-1', '--bounds', '0,0,0,2,2,0', '--out', out);
    expect(r.status).toBe(0);
    const plan = JSON.parse(readFileSync(out, 'utf8'));
    expect(plan.target).toHaveLength(9);
    expect((await cli('verify', out)).status).toBe(0);
  });

  it('takes --sequence for one robot and for several (by default there the better of stepped and rank), and names the choices when it is wrong', async () => {
    const stats = async (...args: string[]) => JSON.parse((await cli('plan', '--shape', 'cube:3', '--stats', ...args)).stdout);
    expect((await stats('--sequence', 'stepped')).sequence).toBe('stepped');
    expect(['stepped', 'rank']).toContain((await stats('--robots', '2', '--stations', '2')).sequence);
    expect((await stats('--robots', '2', '--stations', '2', '--sequence', 'stepped')).sequence).toBe('stepped');
    const rank = await stats('--robots', '2', '--stations', '2', '--sequence', 'rank');
    expect(rank.sequence).toBe('rank');
    expect(rank.status).toBe('complete');
    const bad = await cli('plan', '--shape', 'beam:3', '--sequence', 'spiral');
    expect(bad.stderr.trim()).toBe('latticework: plan: --sequence must be manhattan, rank, stepped, pyramid, got "spiral"');
    const pyramid = await stats('--robots', '2', '--stations', '4', '--sequence', 'pyramid');
    expect(pyramid.sequence).toBe('pyramid');
  });

  it('lays out --stations N default pads whatever stations a structure file lists, with one robot and with several, and builds from its own without the flag; every plan verifies', async () => {
    const c3 = JSON.parse((await cli('shape', 'cube:3')).stdout);
    // Two stations of the structure's own, on pads long enough for two robots each (default pads for two robots are shorter).
    const lay = defaultLayout(c3.voxels, 2, 4);
    const own = { seed: lay.seed, stations: lay.stations.map((st, i) => ({ id: `own${i + 1}`, supply: st.supply })) };
    const path = structure(c3.voxels, own);
    const planOf = async (...args: string[]) => {
      const out = join(dir, `layout${Math.random().toString(36).slice(2)}.json`);
      const r = await cli('plan', '--structure', path, '--out', out, ...args);
      expect([r.status, r.stderr]).toEqual([0, '']);
      expect((await cli('verify', out)).status).toBe(0);
      return JSON.parse(readFileSync(out, 'utf8'));
    };
    for (const robots of ['1', '2', '3']) {
      const mine = await planOf('--robots', robots);
      expect([robots, mine.seed, mine.stations]).toEqual([robots, own.seed, own.stations]);
      for (const asked of ['2', '3']) {
        const pads = defaultLayout(c3.voxels, Number(asked), Number(robots), true);
        const plan = await planOf('--robots', robots, '--stations', asked);
        expect([robots, asked, plan.seed, plan.stations]).toEqual([robots, asked, pads.seed, pads.stations]);
      }
    }
  }, 120_000);

  it('lays out default pads for one robot as for several when the structure\'s own seed has no room for them, and says so in --stats\' layout; the plans verify', async () => {
    const voxels = [[0, 0, 0], [1, 0, 0]];
    // One seed voxel: no robot can stand on it (a robot's feet grip two voxels).
    const path = structure(voxels, { seed: [[-1, 0, 0]], stations: [{ id: 'S1', supply: [-2, 0, 0] }] });
    for (const robots of ['1', '2']) {
      const out = join(dir, `small-seed-${robots}.json`);
      const r = await cli('plan', '--structure', path, '--robots', robots, '--out', out, '--stats');
      expect([r.status, r.stderr]).toEqual([0, '']);
      expect(JSON.parse(r.stdout).layout).toBe(`default pads (the seed has room for 0 robots, not ${robots})`);
      const plan = JSON.parse(readFileSync(out, 'utf8'));
      expect(plan.seed).toEqual(defaultLayout(voxels as [number, number, number][], 1, Number(robots), true).seed);
      expect((await cli('verify', out)).status).toBe(0);
    }
    const own = await cli('plan', '--shape', 'cube:2', '--stats');
    expect(JSON.parse(own.stdout).layout).toBe('structure seed');
  });

  it('lays out as many default pads as a structure lists stations without a seed, and refuses more than four in one line', async () => {
    const c3 = JSON.parse((await cli('shape', 'cube:3')).stdout);
    const supplies = [[-4, 0, 0], [-4, 1, 0], [-4, -1, 0], [-3, 1, 0], [-3, -1, 0], [-2, 1, 0]];
    const listed = (n: number) => structure(c3.voxels, { stations: supplies.slice(0, n).map((supply, i) => ({ id: `S${i + 1}`, supply })) });
    for (const robots of ['1', '2']) {
      const out = join(dir, `no-seed-${robots}.json`);
      expect((await cli('plan', '--structure', listed(2), '--robots', robots, '--out', out)).status).toBe(0);
      expect(JSON.parse(readFileSync(out, 'utf8')).stations).toEqual(defaultLayout(c3.voxels, 2, Number(robots), true).stations);
      expect((await cli('verify', out)).status).toBe(0);
      const six = await cli('plan', '--structure', listed(6), '--robots', robots, '--stats');
      expect([six.status, six.stdout, six.stderr.trim()]).toEqual([1, '',
        'latticework: plan: the structure lists 6 stations and no seed, and default station pads go on at most 4 sides; give a seed for its stations']);
    }
  });

  it('splits a build among its stations with --split on (the merged plan verifies), plans it whole with --split off, and refuses --split for one robot or a value other than on/off', async () => {
    const out = join(dir, 'split.json');
    const on = await cli('plan', '--shape', 'cube:10', '--robots', '8', '--stations', '4', '--split', 'on', '--out', out, '--stats');
    expect(on.status).toBe(0);
    const stats = JSON.parse(on.stdout);
    expect(stats.split).toBe('4 regions');
    expect(stats.regions.map((g: { robots: number }) => g.robots)).toEqual([2, 2, 2, 2]);
    expect((await cli('verify', out)).status).toBe(0);
    const off = JSON.parse((await cli('plan', '--shape', 'cube:3', '--robots', '2', '--stations', '4', '--split', 'off', '--stats')).stdout);
    expect(off.split).toBe('no (not asked for)');
    const bad = await cli('plan', '--shape', 'cube:3', '--robots', '2', '--split', 'maybe');
    expect([bad.status, bad.stderr.trim()]).toEqual([2, 'latticework: plan: --split must be on or off, got "maybe"']);
    const one = await cli('plan', '--shape', 'cube:3', '--split', 'on');
    expect([one.status, one.stderr.trim()]).toEqual([2, 'latticework: plan: --split needs --robots 2 or more (one robot builds alone)']);
  }, 120_000);

  it('treats bad flags as usage errors', async () => {
    expect((await cli('plan', '--shape', 'beam:3', '--sequence', 'spiral')).status).toBe(2);
    expect((await cli('plan', '--shape', 'beam:3', '--gravity', 'maybe')).status).toBe(2);
    expect((await cli('plan')).status).toBe(2);
    expect((await cli('plan', '--shape', 'blob:3')).status).toBe(2);
  });
});
