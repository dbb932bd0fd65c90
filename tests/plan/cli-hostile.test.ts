// A hostile user's pass over the command line: every answer is one printable line with the right exit
// code, nothing hangs, and no failure leaves half a file where a good one was.
import { constants } from 'node:buffer';
import { spawn, spawnSync } from 'node:child_process';
import { copyFileSync, mkdirSync, mkdtempSync, readdirSync, readFileSync, symlinkSync, truncateSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { cli, type CliResult } from '../cli-run.ts';

const dir = mkdtempSync(join(tmpdir(), 'lw-hostile-'));
let n = 0;
const file = (content: string | Buffer, ext = '.json') => {
  const path = join(dir, `f${n++}${ext}`);
  writeFileSync(path, content);
  return path;
};

/** One line on stderr, printable ASCII and the usual typography only (no control characters), no stack. */
function oneLine(r: CliResult): string {
  const lines = r.stderr.trimEnd().split('\n');
  expect(lines).toHaveLength(1);
  expect(lines[0]).toMatch(/^latticework: [\x20-\x7e…→≤≥×³−]*$/u);
  return lines[0];
}

describe('f-rep text', () => {
  it('refuses division by the constant zero and a scale of 0 at the column of the zero, and still divides by a coordinate', async () => {
    const b = ['--bounds', '0,0,0,2,2,2'];
    const div = await cli('shape', 'frep:x/0', ...b);
    expect([div.status, oneLine(div)]).toEqual([1, 'latticework: shape: f-rep: division by zero at column 3']);
    const folded = await cli('shape', 'frep:x/(2-2)', ...b);
    expect(oneLine(folded)).toMatch(/division by zero at column 4$/);
    const scale = await cli('shape', 'frep:scale(1,0,1,sphere(3))', ...b);
    expect(oneLine(scale)).toMatch(/scale by 0 .* at column 9$/);
    const ok = await cli('shape', 'frep:x/(y+1)-1', ...b);
    expect(ok.status).toBe(0);
    expect(JSON.parse(ok.stdout).voxels.length).toBeGreaterThan(0);
  });

  it('names --max-voxels for an f-rep over the voxel limit only where the command has that flag', async () => {
    const big = ['frep:x-1000', '--bounds', '0,0,0,130,130,130']; // 131³ = 2 248 091 cells: over shape's default 2 000 000 and plan's 1 000 000
    const shape = await cli('shape', ...big);
    expect([shape.status, oneLine(shape)]).toEqual([1, 'latticework: shape: the f-rep fills 2248091 cells, over the limit of 2000000 voxels (--max-voxels)']);
    const plan = await cli('plan', '--shape', ...big, '--stats');
    expect([plan.status, oneLine(plan)]).toEqual([1, 'latticework: plan: the f-rep fills 2248091 cells, over the limit of 1000000 voxels']);
  });

  it('refuses an f-rep too costly for its bounds in one line at once, where 4 000 characters over 256³ cells ran 7 minutes silently', async () => {
    let waves = '';
    while (waves.length < 3970) waves += 'sin(x*7.1+y)*sin(y*3.3+z)-';
    const t0 = Date.now();
    const r = await cli('shape', `frep:${waves}0.1`, '--bounds', '-16,-16,-16,16,16,16', '--max-cells', '40000');
    expect([r.status, r.stdout, oneLine(r)]).toEqual([1, '', 'latticework: shape: f-rep: evaluating its 1224 operations over the 33×33×33 cells of the bounds takes more than 2560000 operation evaluations; narrow the bounds or simplify the expression']);
    expect(Date.now() - t0).toBeLessThan(10_000);
  });

  it('says that an f-rep fills no cell of its bounds instead of writing an empty structure', async () => {
    const r = await cli('shape', 'frep:sphere(2)', '--bounds', '10,10,10,12,12,12');
    expect([r.status, r.stdout, oneLine(r)]).toEqual([1, '', 'latticework: shape: f-rep: no cell inside the bounds 10,10,10,12,12,12 has f ≤ 0']);
  });
});

describe('flags', () => {
  it('refuses a flag given twice with different values, naming both, and accepts a repeat of the same value', async () => {
    const r = await cli('plan', '--shape', 'beam:2', '--robots', '2', '--robots', '3', '--stats');
    expect([r.status, oneLine(r)]).toEqual([2, 'latticework: plan: --robots given twice ("2", then "3"); give it once']);
    const same = await cli('plan', '--shape', 'beam:2', '--stats', '--stats', '--gravity', 'on', '--gravity=on');
    expect(same.status).toBe(0);
    // --seat-fail collects its repeats: the failure is the port, not the repeat.
    const serve = await cli('serve', '--seat-fail', 'R1:2', '--seat-fail', 'R2:3', '--port', '70000');
    expect(oneLine(serve)).toMatch(/--port must be a whole number from 0 to 65535, got "70000"$/);
  });

  it('refuses absurd robot counts and budgets at once instead of planning for minutes', async () => {
    const t0 = Date.now();
    for (const robots of ['100000', '999999999999999999999']) {
      const r = await cli('plan', '--shape', 'beam:3', '--robots', robots, '--stats');
      expect([r.status, oneLine(r)]).toEqual([2, `latticework: plan: --robots must be a whole number from 1 to 1024, got "${robots}"`]);
    }
    expect((await cli('plan', '--shape', 'beam:3', '--max-seconds', '99999999999')).status).toBe(2);
    expect(Date.now() - t0).toBeLessThan(5000);
  });

  it('refuses more stations than the four sides default pads stand on as one usage line, for one robot, several robots and study', async () => {
    const why = '(default station pads, one on each side of the structure; list more in a structure file)';
    for (const [robots, stations] of [['1', '5'], ['2', '5'], ['2', '1024'], ['3', '999999999999999999999']]) {
      const r = await cli('plan', '--shape', 'cube:2', '--robots', robots, '--stations', stations, '--stats');
      expect([r.status, r.stdout, oneLine(r)]).toEqual([2, '', `latticework: plan: --stations must be a whole number from 1 to 4 ${why}, got "${stations}"`]);
    }
    expect((await cli('plan', '--shape', 'cube:2', '--robots', '2', '--stations', '4', '--stats')).status).toBe(0);
    const study = await cli('study', '--sizes', '3', '--robots', '1', '--stations', '2-6', '--out-dir', join(dir, 'study-stations'));
    expect([study.status, oneLine(study)]).toEqual([2, 'latticework: study: --stations: at most 4 (default station pads, one on each side of the cube), got 6']);
    expect(readdirSync(dir)).not.toContain('study-stations');
  });

  it('refuses to plan a structure\'s six stations on four default pads when its seed has no room for the robots, instead of dropping two', async () => {
    const c3 = JSON.parse((await cli('shape', 'cube:3')).stdout);
    const supplies = [[-4, 0, 0], [-4, 1, 0], [-4, -1, 0], [-3, 1, 0], [-3, -1, 0], [-2, 1, 0]];
    const six = file(JSON.stringify({ ...c3, stations: supplies.map((supply, i) => ({ id: `S${i + 1}`, supply })) }));
    const r = await cli('plan', '--structure', six, '--robots', '4', '--stats');
    expect([r.status, r.stdout, oneLine(r)]).toEqual([1, '', 'latticework: plan: the seed has room for 1 robots, not 4, and default station pads go on at most 4 sides, ' +
      'not the structure\'s 6 stations; give a seed with room for 4 robots']);
    expect(JSON.parse((await cli('plan', '--structure', six, '--robots', '1', '--stats')).stdout).placed).toBe(27);
  });

  it('refuses a structure of two voxels a million cells apart with one line naming its box, for one robot as for several', async () => {
    const far = file(JSON.stringify({ format: 'latticework/structure', version: 1, voxels: [[0, 0, 0], [1_000_000, 1_000_000, 1_000_000]] }));
    const one = await cli('plan', '--structure', far);
    // One robot used to die of the typed array's "Invalid typed array length: 1000027000236000600".
    expect([one.status, oneLine(one)]).toEqual([1, 'latticework: plan: the build\'s box of 1000012×1000008×1000007 cells is over the limit of 64000000 cells']);
    expect(oneLine(await cli('plan', '--structure', far, '--robots', '2'))).toMatch(/^latticework: plan: the build's box of [0-9×]+ cells is over the limit of 64000000 cells$/);
  });

  it('refuses an empty structure with one line, for one robot and several, with or without a seed and stations of its own', async () => {
    const bare = file(JSON.stringify({ format: 'latticework/structure', version: 1, voxels: [] }));
    const own = file(JSON.stringify({ format: 'latticework/structure', version: 1, voxels: [], seed: [[0, 0, 0], [1, 0, 0], [2, 0, 0]], stations: [{ id: 'S1', supply: [3, 0, 0] }] }));
    for (const path of [bare, own]) {
      for (const robots of ['1', '2']) {
        const r = await cli('plan', '--structure', path, '--robots', robots, '--stats');
        expect([r.status, r.stdout, oneLine(r)]).toEqual([1, '', 'latticework: plan: the structure has no voxels']);
      }
    }
  });

  it('refuses a structure floating above the table with gravity, naming its layer, for one robot and several, and plans it in zero-g', async () => {
    const floating = file(JSON.stringify({ format: 'latticework/structure', version: 1, voxels: [[0, 0, 5], [1, 0, 5]] }));
    for (const robots of ['1', '2']) {
      const r = await cli('plan', '--structure', floating, '--robots', robots, '--stats');
      expect([r.status, r.stdout, oneLine(r)]).toEqual([1, '', 'latticework: plan: unbuildable: unsupported: an unconnected area of 2 cells in layer 5 has nothing below: [0,0,5] [1,0,5]']);
      const out = join(dir, `zero-g-${robots}.json`);
      expect((await cli('plan', '--structure', floating, '--robots', robots, '--gravity', 'off', '--out', out)).status).toBe(0);
      expect((await cli('verify', out)).status).toBe(0);
    }
  });

  it('refuses --scale for anything but an .stl (an f-rep, a structure file, a .vox file, a preset) as one usage line', async () => {
    const json = file(JSON.stringify({ format: 'latticework/structure', version: 1, voxels: [[0, 0, 0]] }));
    const frep = ['frep:x', '--bounds', '0,0,0,1,1,1'];
    for (const spec of [frep, [json], [join(dir, 'any.vox')], ['beam:3']]) {
      const r = await cli('shape', ...spec, '--scale', '5');
      expect([r.status, r.stdout, oneLine(r)]).toEqual([2, '', 'latticework: shape: --scale only applies to .stl files']);
    }
    const plan = await cli('plan', '--shape', ...frep, '--scale', '5');
    expect([plan.status, plan.stdout, oneLine(plan)]).toEqual([2, '', 'latticework: plan: --scale only applies to .stl files']);
  });

  it('says a file is in the way of study\'s --out-dir, itself or on the way to it, in one line with exit 1', async () => {
    const f = file('not a directory', '.txt');
    for (const outDir of [f, join(f, 'sub')]) {
      const r = await cli('study', '--sizes', '3', '--robots', '1', '--stations', '1', '--out-dir', outDir, '--no-progress');
      expect([r.status, r.stdout, oneLine(r)]).toEqual([1, '', `latticework: study: cannot create ${outDir}: a file is in the way (give a directory)`]);
    }
  });

  it('ends quietly when the reader of stdout goes away (| head), for shape and verify as for plan', async () => {
    const valid = join(dir, 'long-plan.json');
    expect((await cli('plan', '--shape', 'cube:6', '--out', valid)).status).toBe(0);
    // Every foot on a face against the ground: thousands of problems listed on stdout.
    const broken = file(readFileSync(valid, 'utf8').replaceAll('"face":"+z"', '"face":"-z"'));
    for (const args of [['shape', 'cube:30'], ['verify', broken], ['plan', '--shape', 'cube:6']]) {
      const child = spawn(process.execPath, ['bin/latticework.js', ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
      let err = '';
      child.stderr.on('data', (d: Buffer) => { err += String(d); });
      // Read the first chunk, then go away as `head -c` does.
      await new Promise<void>((resolve) => child.stdout.once('data', () => { child.stdout.destroy(); resolve(); }));
      const code = await new Promise<number | null>((resolve) => child.once('close', (c) => resolve(c)));
      expect([args[0], code, err]).toEqual([args[0], args[0] === 'verify' ? 1 : 0, args[0] === 'verify' ? expect.stringMatching(/^latticework: verify: .*invalid plan[^\n]*\n$/) : '']);
    }
  }, 60_000);

  it('refuses an empty --out instead of writing the plan to stdout', async () => {
    const r = await cli('plan', '--shape', 'beam:2', '--out', '');
    expect([r.status, r.stdout, oneLine(r)]).toEqual([2, '', 'latticework: plan: --out needs a file name (leave it out to write to stdout)']);
  });

  it('answers ik lengths too large to compute and hex numbers as usage errors, never with null angles', async () => {
    const huge = await cli('ik', '--a1', '1e308', '--a2', '1e308', '--x', '1e308', '--y', '1e308');
    expect([huge.status, huge.stdout]).toEqual([2, '']);
    expect(oneLine(huge)).toBe('latticework: ik: --a1 must be a number of mm above 0 and at most 1000000000, got "1e308"');
    const hex = await cli('ik', '--a1', '0x10', '--a2', '60', '--x', '50', '--y', '-60');
    expect([hex.status, oneLine(hex)]).toEqual([2, 'latticework: ik: --a1 must be a number of mm above 0 and at most 1000000000, got "0x10"']);
    const ok = await cli('ik', '--a1', '72', '--a2', '60', '--x', '.5e2', '--y', '-60');
    expect(Object.values(JSON.parse(ok.stdout)).flat().every((v) => Number.isFinite(v))).toBe(true);
  });
});

describe('input files', () => {
  it('names a directory given as an input file', async () => {
    const d = join(dir, 'd.json');
    mkdirSync(d);
    expect(oneLine(await cli('plan', '--structure', d))).toBe(`latticework: plan: cannot read ${d}: it is a directory`);
    expect(oneLine(await cli('verify', d))).toBe(`latticework: verify: cannot read ${d}: it is a directory`);
    expect(oneLine(await cli('verify', join(d, 'none.json')))).toBe(`latticework: verify: cannot read ${join(d, 'none.json')}: no such file`);
  });

  it('quotes no control characters from a binary file and says it looks binary', async () => {
    const bytes = Buffer.from([0x9b, 0x32, 0x4a, 0x0a, 0x1b, 0x5b, 0x32, 0x4a, 0xff, 0x00]);
    const s = await cli('shape', file(bytes));
    expect(s.status).toBe(1);
    expect(oneLine(s)).toMatch(/not JSON \(Unexpected token '\\ufffd': is it a binary file\?\)$/);
    const v = await cli('verify', file(bytes));
    expect(oneLine(v)).toMatch(/plan file is not JSON: unexpected "\\u009b" at byte 0 \(line 1, column 1\)$/);
  });

  it('refuses a plan nested 200 000 deep in a second, where it used to take half a minute', async () => {
    const deep = file(`{"format":"latticework/plan","version":1,"x":${'['.repeat(200_000)}${']'.repeat(200_000)}}`);
    const t0 = Date.now();
    const r = await cli('verify', deep);
    expect([r.status, oneLine(r)]).toEqual([1, `latticework: verify: ${deep}: plan file: nested deeper than 64 levels at byte 108`]);
    expect(Date.now() - t0).toBeLessThan(3000);
  });

  it('refuses a structure file nested 60 000 000 deep in seconds, not minutes and 6 GB, and quotes a plan\'s 100 KB format short', async () => {
    const head = '{"format":"latticework/structure","version":1,"voxels":';
    const deep = file(Buffer.concat([Buffer.from(head), Buffer.alloc(60_000_000, '['), Buffer.alloc(60_000_000, ']'), Buffer.from('}')]));
    const t0 = Date.now();
    const s = await cli('shape', deep);
    expect([s.status, oneLine(s)]).toEqual([1, `latticework: shape: ${deep}: structure: nested deeper than 64 levels at line 1 column ${head.length + 64}`]);
    expect(Date.now() - t0).toBeLessThan(20_000); // 1-3 s (reading 120 MB); JSON.parse of it took 2 min 20 s
    const shallow = file(`${head}[${'['.repeat(60)}${']'.repeat(60)}]}`);
    expect(oneLine(await cli('plan', '--structure', shallow))).toBe(`latticework: plan: ${shallow}: voxels[0]: expected a cell [x, y, z], got ${'['.repeat(37)}...`);
    const format = file(JSON.stringify({ format: `\u001b[2J${'x'.repeat(100_000)}` }));
    expect(oneLine(await cli('verify', format))).toBe(`latticework: verify: ${format}: plan file: format is "\\u001b[2J${'x'.repeat(27)}..., expected "latticework/plan"`);
  });

  it('refuses a link to /dev/zero as a structure or .vox file after the bytes its limit allows, and a 200 MB file by its size unread', async () => {
    const zero = join(dir, 'zero.json'), zeroVox = join(dir, 'zero.vox');
    symlinkSync('/dev/zero', zero);
    symlinkSync('/dev/zero', zeroVox);
    const t0 = Date.now();
    expect(oneLine(await cli('shape', zero))).toBe(`latticework: shape: ${zero} gives more than the 129048576 bytes read for a structure of at most 2000000 voxels`);
    expect(oneLine(await cli('shape', zeroVox, '--max-voxels', '1000'))).toBe(`latticework: shape: ${zeroVox} gives more than the 67112864 bytes read for a model of at most 1000 voxels`);
    expect(Date.now() - t0).toBeLessThan(30_000); // 1-3 s; it read until memory ran out (8.6 GB after 2 minutes)
    const big = file('');
    truncateSync(big, 200_000_000); // sparse: no disk used
    const r = await cli('shape', big);
    expect([r.status, oneLine(r)]).toEqual([1, `latticework: shape: ${big} is 200000000 bytes, more than the 129048576 bytes read for a structure of at most 2000000 voxels`]);
    // With the voxel limit at its top, the limit is the longest string (decoding more failed with V8's own message).
    truncateSync(big, 600_000_000);
    expect(oneLine(await cli('shape', big, '--max-voxels', '16777216'))).toBe(`latticework: shape: ${big} is 600000000 bytes, more than the ${constants.MAX_STRING_LENGTH} bytes read as JSON text (the longest string JavaScript holds)`);
  });

  it('shortens a megabyte-long unknown robot name in the problems it lists', async () => {
    const plan = JSON.parse(readFileSync('tests/fixtures/plan-contract-example.json', 'utf8'));
    plan.motions[0].robot = 'R'.repeat(1 << 20);
    const r = await cli('verify', file(JSON.stringify(plan)));
    expect(r.status).toBe(1);
    expect(r.stdout.split('\n')[0]).toMatch(/^rule 0 at motion 0: motion names the unknown robot "R{36}\.\.\.$/);
    expect(oneLine(r).length).toBeLessThan(200);
  });

  it('names the line of an ASCII STL vertex it cannot read, with nothing else on stderr', async () => {
    const facet = (v: string) => `facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n${v}\nendloop\nendfacet\n`;
    const nan = await cli('shape', file(`solid x\n${facet('vertex 0 1 0')}${facet('vertex nan 1 0')}endsolid x\n`, '.stl'), '--scale', '4');
    expect([nan.status, oneLine(nan)]).toEqual([1, expect.stringMatching(/stl: line 13: a vertex needs three numbers, got "vertex nan 1 0"$/)]);
    const two = await cli('shape', file(`solid x\n${facet('')}endsolid x\n`, '.stl'), '--scale', '4');
    expect(oneLine(two)).toMatch(/stl: line 7: a facet has 2 vertices, not 3$/);
  });

  it('reads a chunk size past 2 GiB in a .vox file as unsigned', async () => {
    const vox = Buffer.from(readFileSync('tests/fixtures/vox/chr_cat.vox'));
    vox.writeUInt32LE(0xffffffff, 16); // MAIN's children size
    expect(oneLine(await cli('shape', file(vox, '.vox')))).toMatch(/chunk "MAIN" at byte 8 claims 0 \+ 4294967295 bytes, past the end/);
  });
});

describe('--out', () => {
  const example = readFileSync('tests/fixtures/plan-contract-example.json');

  it('finds an unwritable --out before planning: the error is the path even when the structure cannot be built', async () => {
    const unbuildable = file(JSON.stringify({ format: 'latticework/structure', version: 1, voxels: [[0, 0, 5]] }));
    const missing = await cli('plan', '--structure', unbuildable, '--out', join(dir, 'nowhere', 'plan.json'));
    expect([missing.status, oneLine(missing)]).toEqual([1, `latticework: plan: cannot write ${join(dir, 'nowhere', 'plan.json')}: ENOENT: no such directory ${join(dir, 'nowhere')}`]);
    const isDir = await cli('plan', '--structure', unbuildable, '--out', dir);
    expect(oneLine(isDir)).toBe(`latticework: plan: cannot write ${dir}: it is a directory`);
  });

  it('reports a full device (written directly, not through a temporary file) with exit 1', async () => {
    const r = await cli('plan', '--shape', 'beam:2', '--out', '/dev/full');
    expect([r.status, oneLine(r)]).toEqual([1, 'latticework: plan: cannot write /dev/full: ENOSPC: no space left on device']);
  });

  it('leaves an existing plan byte for byte when writing the new one fails part-way, and no partial file beside it', () => {
    const sub = mkdtempSync(join(dir, 'out-'));
    const out = join(sub, 'plan.json');
    copyFileSync('tests/fixtures/plan-contract-example.json', out);
    // A file size limit of 1 KiB: the new plan of cube:3 (tens of KiB) fails while it is being written.
    const r = spawnSync('sh', ['-c', `ulimit -f 1; exec "${process.execPath}" bin/latticework.js plan --shape cube:3 --out "${out}"`], { encoding: 'utf8', timeout: 60_000 });
    expect(r.status).toBe(1);
    expect(r.stderr).toBe(`latticework: plan: cannot write ${out}: EFBIG: file too large\n`);
    expect(readFileSync(out).equals(example)).toBe(true);
    expect(readdirSync(sub)).toEqual(['plan.json']);
  });

  it('replaces an existing plan and a structure file when the write succeeds', async () => {
    const sub = mkdtempSync(join(dir, 'ok-'));
    const out = join(sub, 'plan.json');
    copyFileSync('tests/fixtures/plan-contract-example.json', out);
    expect((await cli('plan', '--shape', 'beam:2', '--out', out)).status).toBe(0);
    expect(JSON.parse(readFileSync(out, 'utf8')).target).toEqual([[0, 0, 0], [1, 0, 0]]);
    expect((await cli('verify', out)).stdout).toMatch(/^valid: \d+ motions, 1 robot, makespan/);
    expect((await cli('shape', 'beam:2', '--out', join(sub, 's.json'))).status).toBe(0);
    expect(readdirSync(sub).sort()).toEqual(['plan.json', 's.json']);
  });
});
