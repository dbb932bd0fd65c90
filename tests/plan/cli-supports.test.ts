import { mkdtempSync, readFileSync, writeFileSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { parseStructureJson } from '../../src/core/lattice/structure-file.ts';
import { readVox, structureFromVox, SUPPORT_COLOUR_INDEX, VOXEL_COLOUR_INDEX } from '../../src/core/lattice/vox.ts';
import type { PlanDoc } from '../../src/core/plan/planfile.ts';
import { cli } from '../cli-run.ts';
import { key, planProblems } from './helpers.ts';

const dir = mkdtempSync(join(tmpdir(), 'lw-supports-'));

describe('latticework shape --supports', () => {
  it('writes the cat with supports, its seed, station and the added cells, and plan builds that file', async () => {
    const out = join(dir, 'cat.json');
    const r = await cli('shape', 'tests/fixtures/vox/chr_cat.vox', '--supports', '--out', out);
    expect(r.status).toBe(0);
    expect(r.stderr).toMatch(/^shape: \d+ support voxels added; every buildability rule holds\nshape: wrote \d+ voxels to /);
    const doc = parseStructureJson(readFileSync(out, 'utf8'));
    expect(doc.voxels.length).toBe(563 + doc.supports!.length);
    expect(doc.seed!.length).toBeGreaterThan(0);
    expect(doc.stations).toHaveLength(1);
    const voxels = new Set(doc.voxels.map(key));
    expect(doc.supports!.every((c) => voxels.has(key(c)))).toBe(true);
    const planFile = join(dir, 'cat-plan.json');
    const planned = await cli('plan', '--structure', out, '--out', planFile);
    expect(planned.status).toBe(0);
    const plan = JSON.parse(readFileSync(planFile, 'utf8')) as PlanDoc;
    expect(plan.seed).toEqual(doc.seed);
    expect(plan.supports).toEqual(doc.supports);
    expect(planProblems(plan)).toEqual([]);
  }, 60_000);

  it('writes the supports to .vox in their own colour and in the LWKS chunk, and says the seed and station are only there', async () => {
    const out = join(dir, 'cat.vox');
    const r = await cli('shape', 'tests/fixtures/vox/chr_cat.vox', '--supports', '--out', out);
    expect(r.status).toBe(0);
    expect(r.stderr).toMatch(new RegExp(String.raw`\nshape: ${out}: \.vox keeps the seed \(\d+ voxels: \[.*\) and the station \(S1\) only in latticework's LWKS chunk, which MagicaVoxel does not show and drops when it saves\nshape: wrote \d+ voxels to `));
    const file = readVox(readFileSync(out));
    const doc = structureFromVox(file);
    expect(doc.voxels.length).toBe(563 + doc.supports!.length);
    const colours = new Map<number, number>();
    for (let i = 3; i < file.models[0].xyzi.length; i += 4) colours.set(file.models[0].xyzi[i], (colours.get(file.models[0].xyzi[i]) ?? 0) + 1);
    expect(Object.fromEntries(colours)).toEqual({ [VOXEL_COLOUR_INDEX]: 563, [SUPPORT_COLOUR_INDEX]: doc.supports!.length });
  });

  it('leaves a buildable structure as it is and says so', async () => {
    const plain = await cli('shape', 'cube:3');
    const r = await cli('shape', 'cube:3', '--supports');
    expect(r.status).toBe(0);
    expect(r.stdout).toBe(plain.stdout);
    expect(r.stderr).toBe('shape: no supports added; every buildability rule holds\n');
  });

  it('fails with one line and writes nothing when supports cannot make it buildable', async () => {
    const file = join(dir, 'under-seed.json');
    writeFileSync(file, JSON.stringify({ format: 'latticework/structure', version: 1, voxels: [[0, 0, 0], [1, 0, 0]], seed: [[0, 0, 1], [-1, 0, 0]], stations: [{ id: 'S1', supply: [-2, 0, 0] }] }));
    const out = join(dir, 'never.json');
    const r = await cli('shape', file, '--supports', '--out', out);
    expect(r.status).toBe(1);
    expect(r.stderr).toBe('latticework: shape: supports cannot make it buildable (no supports added): under-hang: 1 target cells lie right under a seed voxel, where nothing can be placed: [0,0,0]\n');
    expect(existsSync(out)).toBe(false);
    const limited = await cli('shape', 'tests/fixtures/vox/chr_cat.vox', '--supports', '--max-supports', '10');
    expect(limited.status).toBe(1);
    expect(limited.stderr).toMatch(/^latticework: shape: supports cannot make it buildable \(no supports added\): unsupported: filling needs \d+ support voxels, over the limit of 10\n$/);
    expect(limited.stdout).toBe('');
  });

  it.each([
    [['cube:3', '--max-supports', '5'], 'latticework: shape: --max-supports needs --supports\n'],
    [['cube:3', '--supports', '--max-supports', '0'], 'latticework: shape: --max-supports must be a whole number from 1 to 1000000, got "0"\n'],
    [['cube:3', '--supports', '--max-supports', '2.5'], 'latticework: shape: --max-supports must be a whole number from 1 to 1000000, got "2.5"\n'],
  ])('refuses bad support flags %j as a usage error', async (args, line) => {
    const r = await cli('shape', ...args);
    expect(r.status).toBe(2);
    expect(r.stderr).toBe(line);
    expect(r.stdout).toBe('');
  });
});

describe('latticework plan --supports', () => {
  it('plans the cat with supports on two stations with two robots, into a plan that verifies, the supports in its target', async () => {
    const out = join(dir, 'cat-2x2.json');
    const r = await cli('plan', '--shape', 'tests/fixtures/vox/chr_cat.vox', '--supports', '--robots', '2', '--stations', '2', '--out', out);
    expect(r.status).toBe(0);
    expect(r.stderr).toMatch(/^plan: \d+ support voxels added; every buildability rule holds\n/);
    const plan = JSON.parse(readFileSync(out, 'utf8')) as PlanDoc;
    expect(plan.stations).toHaveLength(2);
    expect(plan.target.length).toBeGreaterThan(563);
    const cat = structureFromVox(readVox(readFileSync('tests/fixtures/vox/chr_cat.vox'))).voxels;
    expect(plan.target.slice(0, cat.length)).toEqual(cat);
    // The plan names its supports: the target cells after the cat's, as the app's plans do.
    expect(plan.supports).toEqual(plan.target.slice(cat.length));
    expect(planProblems(plan)).toEqual([]);
  }, 60_000);

  it('fails with one line when supports cannot help, and refuses --max-supports without --supports', async () => {
    const file = join(dir, 'under-seed-plan.json');
    writeFileSync(file, JSON.stringify({ format: 'latticework/structure', version: 1, voxels: [[0, 0, 0], [1, 0, 0]], seed: [[0, 0, 1], [-1, 0, 0]], stations: [{ id: 'S1', supply: [-2, 0, 0] }] }));
    const r = await cli('plan', '--structure', file, '--supports', '--stats');
    expect(r.status).toBe(1);
    expect(r.stderr).toBe('latticework: plan: supports cannot make it buildable (no supports added): under-hang: 1 target cells lie right under a seed voxel, where nothing can be placed: [0,0,0]\n');
    const usage = await cli('plan', '--shape', 'cube:3', '--max-supports', '5');
    expect(usage.status).toBe(2);
    expect(usage.stderr).toBe('latticework: plan: --max-supports needs --supports\n');
    const bad = await cli('plan', '--shape', 'cube:3', '--supports', '--max-supports', 'lots');
    expect(bad.status).toBe(2);
    expect(bad.stderr).toMatch(/^latticework: plan: --max-supports must be a whole number from 1 to \d+, got "lots"\n$/);
  });
});
