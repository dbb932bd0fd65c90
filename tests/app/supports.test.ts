import { readFileSync } from 'node:fs';
import { describe, expect, it, vi } from 'vitest';
import { VOXLoader } from 'three/examples/jsm/loaders/VOXLoader.js';
import { DesignJobs, runDesignJob, supportedDesign, type DesignWorkerLike, type FromDesignWorker, type ToDesignWorker } from '../../src/app/doc/design-jobs.ts';
import { DesignDocument, designState, type DesignSnapshot } from '../../src/app/doc/document.ts';
import { EditVoxels, History, ReplaceDesign, ToggleSupport } from '../../src/app/doc/commands.ts';
import { AUTOSAVE_KEY, attachAutosave, readAutosaveText, type KeyValueStore } from '../../src/app/doc/autosave.ts';
import { readStructureText, readVoxBytes, voxLeavesOut, writeStructureText, writeVoxBytes } from '../../src/app/doc/io.ts';
import { readVox, SUPPORT_COLOUR_INDEX, VOXEL_COLOUR_INDEX, writeVox } from '../../src/core/lattice/vox.ts';
import { addSupports } from '../../src/core/plan/supports.ts';
import { buildabilityProblems } from '../../src/core/plan/buildability.ts';
import type { Vec3 } from '../../src/core/lattice/faces.ts';
import { planForRequest } from '../../src/app/sim/planner.ts';
import type { PlanDoc } from '../../src/core/plan/planfile.ts';
import { planProblems } from '../plan/helpers.ts';
import { parsePlanText, type LoadedPlan } from '../../src/app/sim/plan-text.ts';
import { orderColour, structureView, SUPPORT_COLOUR } from '../../src/app/structure-view.ts';
import { cellKey } from '../../src/app/doc/document.ts';
import { Color } from 'three';

/** A worker that runs the jobs in process, with the structured clone (and transfer) a real one does. */
function inProcess(): DesignWorkerLike {
  const w: DesignWorkerLike = {
    onmessage: null, onerror: null,
    postMessage(m: ToDesignWorker, transfer: Transferable[] = []) {
      const msg = structuredClone(m, { transfer });
      setTimeout(() => w.onmessage?.({ data: structuredClone({ id: msg.id, result: runDesignJob(msg.job) } satisfies FromDesignWorker) }), 0);
    },
    terminate() {},
  };
  return w;
}

const memory = (): KeyValueStore => {
  const map = new Map<string, string>();
  return { getItem: (k) => map.get(k) ?? null, setItem: (k, v) => { map.set(k, v); } };
};

const key = (c: readonly number[]) => c.join(',');
const sorted = (cells: readonly Vec3[]) => cells.map(key).sort();
/** Two voxels three layers above the table: every rule but support holds, so supports are needed. */
const floating: DesignSnapshot = { pitch_mm: 101.6, voxels: [[0, 0, 3], [1, 0, 3]], seed: [], stations: [] };
/** A design whose supports are known: a beam on two of its voxels' columns. */
const withSupports: DesignSnapshot = {
  pitch_mm: 101.6, voxels: [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 0, 1], [1, 0, 1], [2, 0, 1]],
  seed: [[-3, 0, 0], [-2, 0, 0], [-1, 0, 0]], stations: [{ id: 'S1', supply: [-4, 0, 0] }], supports: [[0, 0, 0], [2, 0, 0]],
};

describe('the design document keeps its supports', () => {
  it('takes a removed support voxel out of the supports, puts it back on undo and takes it out again on redo', () => {
    const doc = new DesignDocument();
    const h = new History(doc);
    h.execute(new ReplaceDesign('load', designState(withSupports)));
    h.execute(new EditVoxels('remove', [], [[0, 0, 0], [1, 0, 0]]));
    expect(doc.supports.cells()).toEqual([[2, 0, 0]]);
    expect(doc.count).toBe(4);
    h.undo();
    expect(doc.snapshot()).toEqual(withSupports);
    h.redo();
    expect(doc.supports.cells()).toEqual([[2, 0, 0]]);
  });

  it('adds an ordinary voxel where a support was removed', () => {
    const doc = new DesignDocument();
    const h = new History(doc);
    h.execute(new ReplaceDesign('load', designState(withSupports)));
    h.execute(new EditVoxels('remove', [], [[0, 0, 0]]));
    h.execute(new EditVoxels('add', [[0, 0, 0]]));
    expect(doc.has(0, 0, 0)).toBe(true);
    expect(doc.supports.has(0, 0, 0)).toBe(false);
    h.undo(); h.undo();
    expect(doc.supports.has(0, 0, 0)).toBe(true);
  });

  it('leaves out of a state the supports that are not among its voxels', () => {
    expect(designState({ ...withSupports, supports: [[0, 0, 0], [9, 9, 9]] }).supports.cells()).toEqual([[0, 0, 0]]);
  });

  it('comes back from the autosave with its supports, through the design worker and through the flush on leaving', async () => {
    const jobs = new DesignJobs(() => inProcess());
    for (const viaFlush of [false, true]) {
      const store = memory();
      const doc = new DesignDocument();
      const saver = attachAutosave(doc, store, () => {}, 1, (s) => jobs.autosaveText(s));
      new History(doc).execute(new ReplaceDesign('load', designState(withSupports)));
      if (viaFlush) saver.flush();
      await vi.waitFor(() => expect(store.getItem(AUTOSAVE_KEY)).not.toBeNull());
      const back = new DesignDocument();
      expect(attachAutosave(back, store, () => {}).restored).toBe(true);
      expect(back.snapshot()).toEqual(withSupports);
    }
  });
});

describe('Add supports in the design worker', () => {
  it('adds the supports core addSupports adds, on the default pad it returns, as supports, and the result passes every rule', async () => {
    const jobs = new DesignJobs(() => inProcess());
    const r = await jobs.supports(designState(floating));
    const core = addSupports({ target: floating.voxels, seed: [], stations: [], gravity: true });
    expect(core.added.length).toBeGreaterThan(0);
    if (!r.ok || !r.value.design) throw new Error(`expected supports: ${JSON.stringify(r)}`);
    expect(r.value.added).toBe(core.added.length);
    const s = r.value.design;
    expect(sorted(s.supports.cells())).toEqual(sorted(core.added));
    expect(sorted(s.voxels.cells())).toEqual(sorted(core.cells));
    expect(sorted(s.seed.cells())).toEqual(sorted(core.seed));
    expect(s.stations).toEqual(core.stations);
    expect(buildabilityProblems({ target: s.voxels.cells(), seed: s.seed.cells(), stations: s.stations, gravity: true })).toEqual([]);
  });

  it('keeps the supports a design has and adds none when every rule holds already', async () => {
    const first = supportedDesign(designState(floating));
    if (!first.ok || !first.value.design) throw new Error('expected supports');
    expect(supportedDesign(first.value.design)).toEqual({ ok: true, value: { added: 0, design: null } });
    const jobs = new DesignJobs(() => inProcess());
    expect(await jobs.supports(designState(withSupports))).toEqual({ ok: true, value: { added: 0, design: null } });
  });

  it('says in one line why supports cannot make a design buildable, and that an empty one has nothing to support', async () => {
    const jobs = new DesignJobs(() => inProcess());
    const r = await jobs.supports(designState({ ...floating, voxels: [[0, 0, -1], [0, 0, 0]] }));
    expect(r).toEqual({ ok: false, error: expect.stringMatching(/^supports cannot make it buildable \(no supports added\): below-ground: 1 cell below the table: \[0,0,-1\]$/) });
    expect(await jobs.supports(designState({ ...floating, voxels: [] }))).toEqual({ ok: false, error: 'nothing to support: the design has no voxels' });
  });

  it('is undone and redone as one command with its seed and station, and a plan of the result builds every voxel and verifies', () => {
    const doc = new DesignDocument();
    const h = new History(doc);
    h.execute(new ReplaceDesign('load', designState(floating)));
    const r = supportedDesign(doc.capture());
    if (!r.ok || !r.value.design) throw new Error('expected supports');
    h.execute(new ReplaceDesign('add supports', r.value.design));
    const supported = doc.snapshot();
    h.undo();
    expect(doc.snapshot()).toEqual(floating);
    h.redo();
    expect(doc.snapshot()).toEqual(supported);
    const plan = planForRequest({
      structure: supported, robots: 1, stations: 1, layout: 'design', gravity: true, timing: {}, geometry: { a1_mm: 60, a2_mm: 60 },
    }, { progress: () => {} }) as unknown as PlanDoc;
    expect(planProblems(plan)).toEqual([]);
    expect(sorted(plan.target)).toEqual(sorted(supported.voxels));
    expect(plan.seed).toEqual(supported.seed);
  });
});

describe('supports in files', () => {
  it('writes the supports field to a structure file and reads it back as supports', () => {
    const text = writeStructureText(withSupports);
    expect(JSON.parse(text).supports).toEqual(withSupports.supports);
    expect(readStructureText(text)).toEqual({ ok: true, value: withSupports });
    expect(JSON.parse(writeStructureText({ ...withSupports, supports: [] }))).not.toHaveProperty('supports');
  });

  it('refuses a structure file whose supports are not among its voxels, naming the support', () => {
    const bad = JSON.stringify({ format: 'latticework/structure', version: 1, voxels: [[0, 0, 0]], supports: [[0, 0, 1]] });
    expect(readStructureText(bad)).toEqual({ ok: false, error: 'supports[0]: cell [0,0,1] is not one of the voxels' });
  });

  it('writes supports to .vox in their own colour, which three.js VOXLoader reads as orange, and reads them back from the LWKS chunk', () => {
    const bytes = writeVoxBytes(withSupports);
    const model = readVox(bytes).models[0];
    const colourOf = new Map<string, number>();
    for (let i = 0; i < model.xyzi.length; i += 4) colourOf.set(key([model.xyzi[i], model.xyzi[i + 1], model.xyzi[i + 2]]), model.xyzi[i + 3]);
    // The model's box starts at the voxels' minimum, [0,0,0] here.
    for (const c of withSupports.voxels) {
      const support = withSupports.supports!.some((s) => key(s) === key(c));
      expect(colourOf.get(key(c))).toBe(support ? SUPPORT_COLOUR_INDEX : VOXEL_COLOUR_INDEX);
    }
    const three = new VOXLoader().parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer);
    const palette = (three.chunks[0] as { palette: number[] }).palette;
    const rgb = (v: number) => [v & 0xff, (v >>> 8) & 0xff, (v >>> 16) & 0xff];
    expect(rgb(palette[SUPPORT_COLOUR_INDEX])).toEqual([0xff, 0x66, 0x00]);
    expect(rgb(palette[VOXEL_COLOUR_INDEX])).toEqual([0xff, 0xff, 0xff]);
    expect(readVoxBytes(bytes)).toEqual({ ok: true, value: withSupports });
  });

  it('reads no supports from the colours of a .vox without the LWKS chunk (a model from elsewhere uses its palette freely)', () => {
    const file = readVox(writeVoxBytes(withSupports));
    file.chunks = file.chunks.filter((c) => c.id !== 'LWKS');
    const r = readVoxBytes(writeVox(file));
    expect(r.ok && r.value.voxels).toHaveLength(withSupports.voxels.length);
    expect(r.ok && r.value.supports).toBeUndefined();
    const cat = readVoxBytes(new Uint8Array(readFileSync('tests/fixtures/vox/chr_cat.vox')));
    expect(cat.ok && cat.value.supports).toBeUndefined();
  });

  it('names the seed and stations a .vox keeps only in its LWKS chunk, and says nothing for a design without them', () => {
    expect(voxLeavesOut(withSupports)).toBe(".vox keeps the seed (3 voxels: [-3,0,0] [-2,0,0] [-1,0,0]) and the station (S1) only in latticework's LWKS chunk, which MagicaVoxel does not show and drops when it saves");
    expect(voxLeavesOut({ ...withSupports, seed: [[0, 1, 0], [1, 1, 0], [2, 1, 0], [3, 1, 0]], stations: [] })).toBe(".vox keeps the seed (4 voxels: [0,1,0] [1,1,0] [2,1,0] …) only in latticework's LWKS chunk, which MagicaVoxel does not show and drops when it saves");
    expect(voxLeavesOut(floating)).toBeNull();
  });
});

describe('supports in plans and the Simulate view', () => {
  const planOf = (s: DesignSnapshot) => planForRequest({
    structure: s, ...(s.supports ? { supports: s.supports } : {}), robots: 1, stations: 1, layout: 'design', gravity: true, timing: {}, geometry: { a1_mm: 60, a2_mm: 60 },
  }, { progress: () => {} }) as unknown as LoadedPlan & PlanDoc;

  it("names the design's supports in the plan it makes, which still verifies and reads back with them through the design worker", async () => {
    const plan = planOf(withSupports);
    expect(planProblems(plan)).toEqual([]);
    expect(sorted(plan.supports!)).toEqual(sorted(withSupports.supports!));
    const read = await new DesignJobs(inProcess).plan(JSON.stringify(plan));
    expect(read.ok && sorted(read.value.supports!)).toEqual(sorted(withSupports.supports!));
    // A design without supports: a plan without the field.
    expect('supports' in planOf({ ...withSupports, supports: undefined })).toBe(false);
  });

  it('refuses a plan file whose supports are not target cells, naming the first, and one that is not valid, as the in-page reader does', async () => {
    const plan = planOf(withSupports);
    const jobs = new DesignJobs(inProcess);
    const bad = { ...plan, supports: [[0, 0, 0], [9, 9, 9]] };
    expect(await jobs.plan(JSON.stringify(bad))).toEqual({ ok: false, error: 'plan supports[1]: cell [9,9,9] is not one of the target cells' });
    expect(parsePlanText(JSON.stringify({ ...plan, supports: 'all' }))).toEqual({ ok: false, error: 'plan supports: expected a list of target cells' });
    const invalid = { ...plan, motions: plan.motions.slice(1) };
    const r = await jobs.plan(JSON.stringify(invalid));
    expect(r).toEqual(parsePlanText(JSON.stringify(invalid)));
    expect(r.ok).toBe(false);
  });

  it('draws the supports orange in a replay coloured by build order, and the other voxels by their order', () => {
    const plan = planOf(withSupports);
    const doc = new DesignDocument();
    doc.load({ pitch_mm: 101.6, voxels: plan.target, seed: plan.seed, stations: plan.stations, supports: plan.supports });
    const order = new Map(plan.target.map((c, i) => [cellKey(c[0], c[1], c[2]), i]));
    const { view } = structureView(doc, Infinity, { order, max: plan.target.length - 1 }, new Set(order.keys()));
    const isSupport = new Set(withSupports.supports!.map(key));
    for (const [c, i] of plan.target.map((c, i) => [c, i] as const)) {
      const got = new Color();
      view.colour(c[0], c[1], c[2], got);
      const want = isSupport.has(key(c)) ? SUPPORT_COLOUR : orderColour(i, plan.target.length - 1, new Color());
      expect(got.getHex()).toBe(want.getHex());
    }
  });
});

describe('the Support tool marks and unmarks one voxel', () => {
  it('marks an ordinary voxel and unmarks a support as one undoable command each, kept by the autosave, and refuses empty and seed cells', async () => {
    const doc = new DesignDocument();
    const h = new History(doc);
    h.execute(new ReplaceDesign('load', designState(withSupports)));
    const store = memory();
    attachAutosave(doc, store, () => {}, 0);
    const mark = ToggleSupport.of(doc, [1, 0, 1]);
    if (typeof mark === 'string') throw new Error(mark);
    expect([mark.label, mark.marks]).toEqual(['mark support 1,0,1', true]);
    h.execute(mark);
    expect(sorted(doc.supports.cells())).toEqual(sorted([[0, 0, 0], [2, 0, 0], [1, 0, 1]]));
    const unmark = ToggleSupport.of(doc, [0, 0, 0]);
    if (typeof unmark === 'string') throw new Error(unmark);
    expect(unmark.label).toBe('unmark support 0,0,0');
    h.execute(unmark);
    expect(sorted(doc.supports.cells())).toEqual(sorted([[2, 0, 0], [1, 0, 1]]));
    // The voxels stay as they were; only which are supports changes.
    expect(sorted(doc.voxels.cells())).toEqual(sorted(withSupports.voxels));
    await vi.waitFor(() => {
      const saved = readAutosaveText(store.getItem(AUTOSAVE_KEY) ?? '');
      expect(saved.ok && sorted(saved.value.supports.cells())).toEqual(sorted([[2, 0, 0], [1, 0, 1]]));
    });
    h.undo();
    h.undo();
    expect(sorted(doc.supports.cells())).toEqual(sorted(withSupports.supports!));
    h.redo();
    expect(doc.supports.has(1, 0, 1)).toBe(true);
    expect(ToggleSupport.of(doc, [5, 5, 5])).toBe('no voxel at 5,5,5 to mark as a support');
    expect(ToggleSupport.of(doc, [-2, 0, 0])).toBe('a seed voxel cannot be a support (the robots start on it)');
  });
});
