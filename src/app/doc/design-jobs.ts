import type { Vec3 } from '../../core/lattice/faces.ts';
import { VoxelGrid } from '../../core/lattice/grid.ts';
import { compileFrepText, voxelizeFrep, FrepError, DEFAULT_FREP_MAX_CELLS } from '../../core/lattice/frep/index.ts';
import { DEFAULT_MAX_VOXELS } from '../../core/lattice/structure-file.ts';
import { CellSet } from './cell-set.ts';
import { CELL_LIMIT, designState, snapshotOf, type DesignState, type StationSpec } from './document.ts';
import { readStructureText, readVoxBytes, type Parsed } from './io.ts';
import { writeAutosaveText } from './autosave.ts';
import { addSupports } from '../../core/plan/supports.ts';
import { parsePlanText, type LoadedPlan } from '../sim/plan-text.ts';

/**
 * The page's heavy file and design work (f-rep evaluation, reading and writing structure files, adding
 * supports, reading and verifying plan files)
 * as jobs that run in a worker (design.worker.ts), so that a design of a million voxels does not hold
 * the page; and in process in Node tests, with the same code.
 */
export type DesignJob =
  | { kind: 'frep'; text: string; lo: Vec3; hi: Vec3; pitch_mm: number; maxCells?: number }
  /** A structure file (.json) or, when the name ends with .vox, a MagicaVoxel model. */
  | { kind: 'read'; name: string; bytes: Uint8Array }
  /** The autosave text of a design (writeAutosaveText). */
  | { kind: 'autosave'; design: DesignData }
  /** The design with sacrificial supports added (supportedDesign). */
  | { kind: 'supports'; design: DesignData }
  /** A plan file's text read with the contract's schema and verified (parsePlanText): the same text back, or why not. */
  | { kind: 'plan'; text: string };

/** A cell set as it crosses between threads: its box and its bit words (see VoxelGrid). */
export interface GridData { min: Vec3; size: Vec3; bits: Uint32Array }
/** A DesignState as it crosses between threads. */
export interface DesignData { pitch_mm: number; voxels: GridData; seed: GridData; stations: StationSpec[]; supports: GridData }

export type JobResult =
  | { ok: true; design: DesignData }
  | { ok: true; text: string }
  /** Supports added: how many, and the design with them (null when none were needed). */
  | { ok: true; added: number; supported: DesignData | null }
  /** `column` (1-based) when the f-rep text is at fault there. */
  | { ok: false; error: string; column?: number };

const gridData = (s: CellSet): GridData => ({ min: [s.grid.ox, s.grid.oy, s.grid.oz], size: [s.grid.nx, s.grid.ny, s.grid.nz], bits: s.grid.bits });

/** The state as data; its bit words are shared, not copied (post a capture(), transferring dataBuffers()). */
export function toData(s: DesignState): DesignData {
  return { pitch_mm: s.pitch_mm, voxels: gridData(s.voxels), seed: gridData(s.seed), stations: s.stations, supports: gridData(s.supports) };
}

/** The buffers of a design's bits, to transfer with postMessage instead of copying them. */
export function dataBuffers(d: DesignData): ArrayBuffer[] { return [d.voxels, d.seed, d.supports].map((g) => g.bits.buffer as ArrayBuffer); }

/** The buffers a job's result transfers (its design's bits). */
export function resultBuffers(r: JobResult): ArrayBuffer[] {
  if (!r.ok) return [];
  if ('design' in r) return dataBuffers(r.design);
  return 'supported' in r && r.supported ? dataBuffers(r.supported) : [];
}

/** A state from data; throws RangeError when a box's words do not match its size (a malformed message). */
export function fromData(d: DesignData): DesignState {
  const cells = (g: GridData): CellSet => {
    const grid = new VoxelGrid(g.min, g.size, Infinity);
    if (g.bits.length !== grid.bits.length) throw new RangeError(`design data: ${g.bits.length} bit words for a ${g.size.join('×')} box`);
    grid.bits.set(g.bits);
    grid.recount();
    return new CellSet(grid);
  };
  return { pitch_mm: d.pitch_mm, voxels: cells(d.voxels), seed: cells(d.seed), stations: d.stations, supports: cells(d.supports) };
}

/**
 * Evaluates f-rep text over inclusive bounds into a design (no seed, no stations), its grid kept as the
 * design's voxels (no cell lists); errors point at the column.
 */
export function frepDesign(text: string, lo: Vec3, hi: Vec3, pitch_mm: number, maxCells = DEFAULT_FREP_MAX_CELLS): Parsed<DesignState> & { column?: number } {
  if (text.trim() === '') return { ok: false, error: 'f-rep: type an expression, e.g. sqrt(x^2+y^2+z^2)-3' };
  try {
    const grid = voxelizeFrep(compileFrepText(text), { min: lo, max: hi }, { maxCells });
    if (grid.count === 0) return { ok: false, error: 'f-rep: no cell inside the bounds has f ≤ 0' };
    if (grid.count > DEFAULT_MAX_VOXELS) return { ok: false, error: `f-rep: fills ${grid.count} cells, more than the ${DEFAULT_MAX_VOXELS} voxels of a structure` };
    const b = grid.bounds()!;
    const out = [...b.min, ...b.max].find((v) => Math.abs(v) > CELL_LIMIT);
    if (out !== undefined) return { ok: false, error: `f-rep: fills cells out to ${out}, outside the ±${CELL_LIMIT} cells the editor handles` };
    return { ok: true, value: { pitch_mm, voxels: new CellSet(grid), seed: new CellSet(), stations: [], supports: new CellSet() } };
  } catch (e) {
    if (e instanceof FrepError) return { ok: false, error: e.message, column: e.column };
    throw e;
  }
}

/**
 * The design with sacrificial supports (core plan/supports.ts) that make every buildability rule hold
 * with gravity, on its own seed and stations, or, when it lacks either, on the default pad, which the
 * result then carries (so that a plan uses the layout the supports were checked on). The new supports
 * join those it has (`supports`); `added` 0 and `design` null when every rule holds already. An error
 * (one line) when supports cannot make it buildable or the result spans too large a box.
 */
export function supportedDesign(s: DesignState): Parsed<{ added: number; design: DesignState | null }> {
  const snap = snapshotOf(s);
  if (snap.voxels.length === 0) return { ok: false, error: 'nothing to support: the design has no voxels' };
  const own = snap.seed.length > 0 && snap.stations.length > 0;
  const r = addSupports({ target: snap.voxels, seed: own ? snap.seed : [], stations: own ? snap.stations : [], gravity: true });
  if (r.status !== 'ok') return { ok: false, error: r.message };
  if (r.added.length === 0) return { ok: true, value: { added: 0, design: null } };
  try {
    const design = designState({ ...snap, voxels: r.cells, seed: r.seed, stations: r.stations, supports: (snap.supports ?? []).concat(r.added) });
    return { ok: true, value: { added: r.added.length, design } };
  } catch (e) {
    if (e instanceof RangeError) return { ok: false, error: `cannot add supports: ${e.message}` };
    throw e;
  }
}

/** Runs one job; bad content is an error result, never an exception. */
export function runDesignJob(job: DesignJob): JobResult {
  if (job.kind === 'autosave') return { ok: true, text: writeAutosaveText(fromData(job.design)) };
  if (job.kind === 'supports') {
    const r = supportedDesign(fromData(job.design));
    return r.ok ? { ok: true, added: r.value.added, supported: r.value.design && toData(r.value.design) } : r;
  }
  if (job.kind === 'plan') {
    const r = parsePlanText(job.text);
    return r.ok ? { ok: true, text: job.text } : r;
  }
  if (job.kind === 'frep') {
    const r = frepDesign(job.text, job.lo, job.hi, job.pitch_mm, job.maxCells);
    return r.ok ? { ok: true, design: toData(r.value) } : r;
  }
  const r = job.name.toLowerCase().endsWith('.vox') ? readVoxBytes(job.bytes) : readStructureText(new TextDecoder().decode(job.bytes));
  // designFromStructure refused boxes too large for a CellSet, so designState does not throw here.
  return r.ok ? { ok: true, design: toData(designState(r.value)) } : r;
}

export type ToDesignWorker = { id: number; job: DesignJob };
export type FromDesignWorker = { id: number; result: JobResult };

/** The part of a Worker that DesignJobs uses, so Node tests can pass an in-process fake. */
export interface DesignWorkerLike {
  postMessage(m: ToDesignWorker, transfer?: Transferable[]): void;
  terminate(): void;
  onmessage: ((e: { data: FromDesignWorker }) => void) | null;
  onerror: ((e: { message: string }) => void) | null;
}

/**
 * The page's side: one worker, started on the first job, answering jobs by id in any order. A worker
 * that fails answers every job in flight with one error line and is replaced on the next job.
 */
export class DesignJobs {
  private worker: DesignWorkerLike | null = null;
  private nextId = 1;
  private pending = new Map<number, (r: JobResult) => void>();

  constructor(private readonly spawn: () => DesignWorkerLike) {}

  run(job: DesignJob, transfer: Transferable[] = []): Promise<JobResult> {
    const w = this.worker ?? this.start();
    const id = this.nextId++;
    return new Promise((resolve) => {
      this.pending.set(id, resolve);
      w.postMessage({ id, job }, transfer);
    });
  }

  /** Evaluates f-rep text (see frepDesign) off the page. */
  async frep(text: string, lo: Vec3, hi: Vec3, pitch_mm: number): Promise<Parsed<DesignState> & { column?: number }> {
    return this.design(await this.run({ kind: 'frep', text, lo, hi, pitch_mm }));
  }

  /** Reads a structure or .vox file off the page; the bytes are handed over (transferred). */
  async read(name: string, bytes: Uint8Array): Promise<Parsed<DesignState>> {
    return this.design(await this.run({ kind: 'read', name, bytes }, [bytes.buffer as ArrayBuffer]));
  }

  /** The autosave text of a design, written off the page; `s` is handed over (take a capture()). */
  async autosaveText(s: DesignState): Promise<Parsed<string>> {
    const design = toData(s);
    const r = await this.run({ kind: 'autosave', design }, dataBuffers(design));
    return r.ok ? ('text' in r ? { ok: true, value: r.text } : { ok: false, error: 'design worker: expected text' }) : r;
  }

  /** The design with supports added (supportedDesign), worked out off the page; `s` is handed over (take a capture()). */
  async supports(s: DesignState): Promise<Parsed<{ added: number; design: DesignState | null }>> {
    const design = toData(s);
    const r = await this.run({ kind: 'supports', design }, dataBuffers(design));
    if (!r.ok) return r;
    if (!('supported' in r)) return { ok: false, error: 'design worker: expected a supported design' };
    try { return { ok: true, value: { added: r.added, design: r.supported && fromData(r.supported) } }; } catch (e) { return { ok: false, error: (e as Error).message }; }
  }

  /**
   * Reads and verifies plan file text off the page (a 27 658-motion plan holds a thread 0.6–1 s): the
   * plan, or one line saying what is wrong. Only the JSON parse of the text runs on the page.
   */
  async plan(text: string): Promise<Parsed<LoadedPlan>> {
    const r = await this.run({ kind: 'plan', text });
    if (!r.ok) return r;
    if (!('text' in r)) return { ok: false, error: 'design worker: expected plan text' };
    return { ok: true, value: JSON.parse(r.text) as LoadedPlan };
  }

  private design(r: JobResult): Parsed<DesignState> & { column?: number } {
    if (!r.ok) return r;
    if (!('design' in r)) return { ok: false, error: 'design worker: expected a design' };
    try { return { ok: true, value: fromData(r.design) }; } catch (e) { return { ok: false, error: (e as Error).message }; }
  }

  private start(): DesignWorkerLike {
    const w = this.spawn();
    w.onmessage = (e) => {
      const done = this.pending.get(e.data.id);
      this.pending.delete(e.data.id);
      done?.(e.data.result);
    };
    w.onerror = (e) => {
      w.terminate();
      if (this.worker === w) this.worker = null;
      const waiting = [...this.pending.values()];
      this.pending.clear();
      for (const done of waiting) done({ ok: false, error: `design worker failed: ${e.message}` });
    };
    this.worker = w;
    return w;
  }
}
