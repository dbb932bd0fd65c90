import { describe, expect, it } from 'vitest';
import { DesignJobs, runDesignJob, toData, type DesignWorkerLike, type FromDesignWorker, type ToDesignWorker } from '../../src/app/doc/design-jobs.ts';
import { DesignDocument, designState, snapshotOf } from '../../src/app/doc/document.ts';
import { History, ReplaceDesign } from '../../src/app/doc/commands.ts';
import { writeStructureText, writeVoxBytes } from '../../src/app/doc/io.ts';
import { readAutosaveText, writeAutosaveText } from '../../src/app/doc/autosave.ts';
import type { Vec3 } from '../../src/core/lattice/faces.ts';

/** A worker that runs the jobs in process, with the structured clone (and transfer) a real one does. */
function inProcess(opts: { failOn?: string } = {}): DesignWorkerLike & { started: number } {
  const w: DesignWorkerLike & { started: number } = {
    started: 0, onmessage: null, onerror: null,
    postMessage(m: ToDesignWorker, transfer: Transferable[] = []) {
      const msg = structuredClone(m, { transfer });
      setTimeout(() => {
        if (opts.failOn === msg.job.kind) { w.onerror?.({ message: 'out of memory' }); return; }
        const reply: FromDesignWorker = { id: msg.id, result: runDesignJob(msg.job) };
        w.onmessage?.({ data: structuredClone(reply) });
      }, 0);
    },
    terminate() {},
  };
  return w;
}

const design = { pitch_mm: 80, voxels: [[0, 0, 0], [1, 0, 0], [1, 0, 1]] as Vec3[], seed: [[-1, 0, 0]] as Vec3[], stations: [{ id: 'S1', supply: [-2, 0, 0] as Vec3 }] };

describe('design jobs', () => {
  it('evaluates an f-rep into the cells f ≤ 0 at cell centres, through a worker, and refuses bad text with its column', async () => {
    const jobs = new DesignJobs(() => inProcess());
    const r = await jobs.frep('x^2 + y^2 + z^2 - 1', [-2, -2, -2], [2, 2, 2], 101.6);
    expect(r.ok && r.value.voxels.cells()).toEqual([[0, 0, -1], [0, -1, 0], [-1, 0, 0], [0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]);
    expect(r.ok && r.value.seed.size).toBe(0);
    const bad = await jobs.frep('x + foo', [0, 0, 0], [1, 1, 1], 101.6);
    expect(bad).toEqual({ ok: false, error: expect.stringMatching(/unknown name "foo" at column 5/), column: 5 });
    expect(await jobs.frep('x + 1', [0, 0, 0], [1, 1, 1], 101.6)).toEqual({ ok: false, error: 'f-rep: no cell inside the bounds has f ≤ 0' });
  });

  it('reads structure JSON and .vox into the same design as the in-page readers, and names a malformed file', async () => {
    const jobs = new DesignJobs(() => inProcess());
    const json = await jobs.read('s.json', new TextEncoder().encode(writeStructureText(design)));
    expect(json.ok && snapshotOf(json.value)).toEqual(design);
    const vox = await jobs.read('S.VOX', writeVoxBytes(design));
    expect(vox.ok && snapshotOf(vox.value)).toEqual(design);
    expect(await jobs.read('s.json', new TextEncoder().encode('{"format":"latticework/structure","version":1,"voxels":[[0,0,0.5]]}')))
      .toMatchObject({ ok: false, error: expect.stringMatching(/voxels\[0\]/) });
  });

  it('writes the same autosave text as the in-page writer, answering jobs by id when several are in flight', async () => {
    const jobs = new DesignJobs(() => inProcess());
    const [a, b] = await Promise.all([jobs.autosaveText(designState(design)), jobs.autosaveText(designState({ ...design, voxels: [[5, 5, 5]] }))]);
    expect(a).toEqual({ ok: true, value: writeAutosaveText(designState(design)) });
    const back = b.ok ? readAutosaveText(b.value) : b;
    expect(back.ok && snapshotOf(back.value)).toEqual({ ...design, voxels: [[5, 5, 5]] });
  });

  it('answers every job in flight with one line when the worker fails, and starts a new worker for the next job', async () => {
    let started = 0;
    const jobs = new DesignJobs(() => { started++; return inProcess({ failOn: started === 1 ? 'frep' : undefined }); });
    expect(await jobs.frep('x', [0, 0, 0], [1, 1, 1], 101.6)).toEqual({ ok: false, error: 'design worker failed: out of memory' });
    expect((await jobs.frep('x', [0, 0, 0], [1, 1, 1], 101.6)).ok).toBe(true);
    expect(started).toBe(2);
  });

  it('runs undo and redo of a replaced design from the bits it was given, not sharing them with the document', () => {
    const doc = new DesignDocument();
    const h = new History(doc);
    const state = designState(design);
    h.execute(new ReplaceDesign('import', state));
    doc.voxels.add(9, 9, 9);
    h.undo();
    expect(doc.count).toBe(0);
    h.redo();
    expect(doc.snapshot()).toEqual(design);
    expect(state.voxels.size).toBe(3);
    expect(toData(state).voxels.bits).toBe(state.voxels.grid.bits);
  });
});
