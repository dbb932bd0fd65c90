import type { Vec3 } from '../../core/lattice/faces.ts';
import { shapeFromSpec, ShapeError, SHAPE_FORMS } from '../../core/lattice/shapes.ts';
import { DEFAULT_FREP_MAX_CELLS } from '../../core/lattice/frep/index.ts';
import { ReplaceDesign, type History } from '../doc/commands.ts';
import { designState, type DesignSnapshot, type DesignState } from '../doc/document.ts';
import { CellSet } from '../doc/cell-set.ts';
import type { DesignJobs } from '../doc/design-jobs.ts';
import { designFromStructure, voxLeavesOut, writeStructureText, writeVoxBytes, type Parsed } from '../doc/io.ts';
import { SUPPORT_COLOUR_INDEX } from '../../core/lattice/vox.ts';
import { download, fieldset, h, numberOf, readFileBytes, row } from '../ui.ts';
import { buildabilityProblems } from '../../core/plan/buildability.ts';
import { defaultLayout } from '../../core/plan/multi/layout.ts';

/** Largest f-rep preview evaluated on every keystroke; bigger bounds wait for Apply. */
const LIVE_FREP_CELLS = 2_000_000;

/** Largest design whose buildability is checked on every change (0.1 s at 1 500 voxels, 0.75 s at 20 000, load 5); Add supports checks any. */
const LIVE_CHECK_VOXELS = 5_000;
/** Problems listed in the Buildability section; the rest are counted. */
const SHOWN_PROBLEMS = 5;

/** Parameters of each preset form, shown next to the preset picker (SHAPE_FORMS of core/lattice/shapes.ts). */
const PRESETS = SHAPE_FORMS.map((form) => {
  const [name, params] = form.split(':');
  return { name, params: params ?? '', example: ({ beam: '6', plate: '3x3', cube: '5', enclosure: '4x4x3', pyramid: '5', branch: '', stairs: '4' } as Record<string, string>)[name] ?? '' };
});

export interface DesignHooks {
  /** Shows a design in the view without changing the document (f-rep preview), or null to stop. */
  preview(s: DesignState | null): void;
  say(msg: string, bad?: boolean): void;
  frame(): void;
}

/**
 * Design tab: presets with their parameters, the f-rep editor (live preview, inline errors with a
 * caret under the column), import/export of structure JSON and .vox, clearing, and buildability (the
 * problems of the design with gravity, Add supports, Remove supports and their count). Every change to
 * the document goes through the history as one ReplaceDesign command. F-rep evaluation, file reading
 * and adding supports run in the design worker (`jobs`), so the page only takes the resulting bits.
 */
export class DesignPanel {
  readonly el: Record<string, HTMLElement> = {};
  private previewTimer: ReturnType<typeof setTimeout> | null = null;
  /** The preview on view and the f-rep text and bounds it was evaluated for (frepKey). */
  private lastPreview: { key: string; design: DesignState } | null = null;
  /** Number of the latest f-rep evaluation asked for; an older one's result is dropped. */
  private evaluation = 0;
  private checkTimer: ReturnType<typeof setTimeout> | null = null;

  constructor(host: HTMLElement, private readonly history: History, private readonly hooks: DesignHooks, private readonly jobs: DesignJobs) {
    const keep = <T extends HTMLElement>(id: string, e: T): T => { e.id = id; this.el[id] = e; return e; };
    const presetSel = keep('preset', h('select', {}, ...PRESETS.map((p) => h('option', { value: p.name }, p.params ? `${p.name}:${p.params}` : p.name))));
    const presetArg = keep('preset-arg', h('input', { type: 'text', value: PRESETS[0].example, size: 8, 'aria-label': 'preset parameters' }));
    const bound = (id: string, v: number) => keep(id, h('input', { type: 'number', value: v, min: -1023, max: 1023, step: 1 }));
    host.append(
      fieldset('Preset',
        row('shape', presetSel, presetArg, keep('preset-load', h('button', {}, 'Load'))),
        keep('preset-error', h('div', { class: 'error', hidden: true })),
      ),
      fieldset('F-rep  f(x, y, z) ≤ 0 is solid',
        keep('frep', h('textarea', { rows: 3, spellcheck: false, 'aria-label': 'f-rep expression' }, 'sqrt(x^2+y^2+(z-3)^2)-3')),
        keep('frep-error', h('div', { class: 'error', hidden: true, role: 'alert' })),
        row('min x y z', bound('frep-x0', -4), bound('frep-y0', -4), bound('frep-z0', 0)),
        row('max x y z', bound('frep-x1', 4), bound('frep-y1', 4), bound('frep-z1', 6)),
        h('div', { class: 'row' }, keep('frep-apply', h('button', { title: 'Replace the design with the f-rep (undoable)' }, 'Apply')),
          keep('frep-info', h('span', { class: 'note' }))),
      ),
      fieldset('File',
        h('div', { class: 'row' },
          h('label', { for: 'import' }, 'import'), keep('import', h('input', { type: 'file', accept: '.json,.vox' }))),
        h('div', { class: 'row' }, keep('export-json', h('button', {}, 'Export JSON')), keep('export-vox', h('button', {}, 'Export .vox')),
          keep('clear', h('button', { title: 'Remove every voxel (undoable)' }, 'Clear'))),
        keep('file-error', h('div', { class: 'error', hidden: true, role: 'alert' })),
      ),
      fieldset('Buildability (gravity on)',
        keep('build-status', h('div', { class: 'note', role: 'status' })),
        keep('build-problems', h('div', { class: 'error', hidden: true })),
        keep('build-supports', h('div', { class: 'note' })),
        h('div', { class: 'row' }, keep('add-supports', h('button', { title: 'Add sacrificial support voxels so that every rule holds (undoable; docs/planning.md, "Supports")' }, 'Add supports')),
          keep('remove-supports', h('button', { title: 'Take every support voxel out of the design (undoable)' }, 'Remove supports'))),
      ),
      fieldset('Help', h('div', { class: 'note' },
        'Add: click a face (Shift-click removes). Box: click two corners (Shift: delete). ',
        'Drag to orbit, right-drag to pan, wheel to zoom. Keys: A R B O tools, Ctrl+Z / Ctrl+Shift+Z, F frame, Space play, Esc stop.')),
    );
    presetSel.addEventListener('change', () => {
      (presetArg as HTMLInputElement).value = PRESETS.find((p) => p.name === (presetSel as HTMLSelectElement).value)?.example ?? '';
    });
    this.el['preset-load'].addEventListener('click', () => this.loadPreset());
    this.el['frep'].addEventListener('input', () => this.schedulePreview());
    for (const id of ['frep-x0', 'frep-y0', 'frep-z0', 'frep-x1', 'frep-y1', 'frep-z1']) this.el[id].addEventListener('input', () => this.schedulePreview());
    this.el['frep'].addEventListener('focus', () => this.schedulePreview());
    this.el['frep-apply'].addEventListener('click', () => void this.applyFrep());
    this.el['import'].addEventListener('change', () => {
      const input = this.el['import'] as HTMLInputElement;
      const file = input.files?.[0];
      input.value = '';
      if (file) void this.importFile(file);
    });
    this.el['export-json'].addEventListener('click', () => download('structure.json', writeStructureText(this.history.doc.snapshot())));
    this.el['export-vox'].addEventListener('click', () => this.exportVox());
    this.el['add-supports'].addEventListener('click', () => void this.addSupports());
    this.el['remove-supports'].addEventListener('click', () => this.removeSupports());
    history.doc.onChange(() => this.scheduleCheck());
    this.showSupports();
    this.el['clear'].addEventListener('click', () => {
      const n = this.history.doc.count;
      this.history.execute(new ReplaceDesign('clear', { ...this.history.doc.capture(), voxels: new CellSet(), supports: new CellSet() }));
      this.hooks.say(`cleared ${n} voxels (Ctrl+Z brings them back)`);
    });
  }

  private showError(id: string, msg: string | null): void {
    const e = this.el[id];
    e.hidden = msg === null;
    e.textContent = msg ?? '';
  }

  private loadPreset(): void {
    const name = (this.el['preset'] as HTMLSelectElement).value;
    const arg = (this.el['preset-arg'] as HTMLInputElement).value.trim();
    let parsed: ReturnType<typeof designFromStructure>;
    try {
      parsed = designFromStructure(shapeFromSpec(arg ? `${name}:${arg}` : name));
    } catch (e) {
      if (!(e instanceof ShapeError)) throw e;
      parsed = { ok: false, error: e.message };
    }
    if (!parsed.ok) { this.showError('preset-error', parsed.error); return; }
    this.showError('preset-error', null);
    this.history.execute(new ReplaceDesign(`preset ${name}${arg ? `:${arg}` : ''}`, designState(parsed.value)));
    this.hooks.frame();
  }

  private bounds(): { lo: Vec3; hi: Vec3 } {
    const n = (id: string, d: number) => Math.round(numberOf(this.el[id] as HTMLInputElement, d));
    return { lo: [n('frep-x0', -4), n('frep-y0', -4), n('frep-z0', 0)], hi: [n('frep-x1', 4), n('frep-y1', 4), n('frep-z1', 6)] };
  }

  private schedulePreview(): void {
    if (this.previewTimer) clearTimeout(this.previewTimer);
    this.previewTimer = setTimeout(() => void this.preview(true), 120);
  }

  /** The f-rep text and bounds as one key: a preview of the same key is what Apply would evaluate. */
  private frepKey(): string {
    const { lo, hi } = this.bounds();
    return `${lo.join()}/${hi.join()}/${(this.el['frep'] as HTMLTextAreaElement).value}`;
  }

  /**
   * Evaluates the f-rep over the bounds in the worker; an error is shown with a caret under its column.
   * Null when a newer evaluation was asked for meanwhile (that one shows its own outcome).
   */
  private async evaluate(): Promise<Parsed<DesignState> | null> {
    const text = (this.el['frep'] as HTMLTextAreaElement).value;
    const { lo, hi } = this.bounds();
    const n = ++this.evaluation;
    const r = await this.jobs.frep(text, lo, hi, this.history.doc.pitch_mm);
    if (n !== this.evaluation) return null;
    if (!r.ok) {
      const caret = r.column !== undefined ? `\n${text.split('\n')[0]}\n${' '.repeat(Math.max(0, r.column - 1))}^` : '';
      this.showError('frep-error', `${r.error}${caret}`);
      this.el['frep-info'].textContent = '';
      return r;
    }
    this.showError('frep-error', null);
    return r;
  }

  /**
   * Evaluates the f-rep and shows it, or shows the error with a caret under its column. `live` (while
   * typing) skips bounds over LIVE_FREP_CELLS and says so; Apply evaluates up to the CLI's limit.
   */
  async preview(live = false): Promise<Parsed<DesignState> | null> {
    const { lo, hi } = this.bounds();
    const cells = [0, 1, 2].reduce((n, a) => n * Math.max(0, hi[a] - lo[a] + 1), 1);
    if (live && cells > LIVE_FREP_CELLS && cells <= DEFAULT_FREP_MAX_CELLS) {
      this.showError('frep-error', null);
      this.el['frep-info'].textContent = `${cells} cells: no live preview above ${LIVE_FREP_CELLS}; Apply evaluates it`;
      this.evaluation++; // an evaluation still running is for other bounds
      return { ok: false, error: 'preview skipped' };
    }
    const key = this.frepKey();
    const r = await this.evaluate();
    if (!r?.ok) return r;
    this.lastPreview = { key, design: r.value };
    this.el['frep-info'].textContent = `preview: ${r.value.voxels.size} voxels (Apply to keep)`;
    this.hooks.preview(r.value);
    return r;
  }

  /** Leaves preview mode (tab change, or the design changed under it); true when a preview was shown. */
  endPreview(): boolean {
    this.evaluation++; // nor may a preview still being evaluated appear after this
    if (!this.lastPreview) return false;
    this.lastPreview = null;
    this.el['frep-info'].textContent = '';
    this.hooks.preview(null);
    return true;
  }

  /**
   * Replaces the design with the f-rep: the preview on view when it is of this text and these bounds
   * (no second evaluation), else evaluated now without showing a preview first. The change of design
   * ends the preview, so the view is rebuilt once (a 268 000-voxel sphere took three rebuilds before).
   */
  private async applyFrep(): Promise<void> {
    const shown = this.lastPreview?.key === this.frepKey() ? this.lastPreview.design : null;
    const r = shown ? { ok: true as const, value: shown } : await this.evaluate();
    if (!r?.ok) return;
    // The f-rep defines the target (evaluated at the design's pitch); a seed or station now inside it
    // would be invalid, so they are dropped (evaluate() leaves none).
    this.history.execute(new ReplaceDesign('f-rep', r.value));
    this.hooks.say(`f-rep applied: ${r.value.voxels.size} voxels`);
  }

  /** Replaces the design with a structure file (.json) or MagicaVoxel file (.vox), picked or dropped. */
  async importFile(file: File): Promise<void> {
    const read = await readFileBytes(file);
    if (!read.ok) { this.showError('file-error', read.error); return; }
    const r = await this.jobs.read(file.name, read.value);
    if (!r.ok) { this.showError('file-error', `${file.name}: ${r.error}`); return; }
    this.showError('file-error', null);
    this.history.execute(new ReplaceDesign(`import ${file.name}`, r.value));
    this.hooks.say(`imported ${file.name}: ${r.value.voxels.size} voxels`);
    this.hooks.frame();
  }

  /** The seed and stations a plan of the design uses by default: its own, or one default seed pad. */
  private layoutOf(s: DesignSnapshot): { seed: Vec3[]; stations: { id: string; supply: Vec3 }[]; own: boolean } {
    const own = s.seed.length > 0 && s.stations.length > 0;
    return own ? { seed: s.seed, stations: s.stations, own } : { ...defaultLayout(s.voxels, 1, 1, true), own };
  }

  /** Checks the design shortly after it changes (edits come in bursts); the supports' count at once. */
  private scheduleCheck(): void {
    this.showSupports();
    if (this.checkTimer) clearTimeout(this.checkTimer);
    this.checkTimer = setTimeout(() => this.check(), 250);
  }

  /** Lists what stops the design from being built (buildability.ts), or says every rule holds. */
  private check(): void {
    const status = this.el['build-status'], list = this.el['build-problems'];
    list.hidden = true; list.textContent = '';
    // Counted before the cell lists are made: a million-voxel design must not cost the page a snapshot here.
    const n = this.history.doc.count;
    if (n === 0) { status.textContent = 'no voxels to check'; return; }
    if (n > LIVE_CHECK_VOXELS) { status.textContent = `${n} voxels: not checked on every change above ${LIVE_CHECK_VOXELS}; Plan build and Add supports check it`; return; }
    const s = this.history.doc.snapshot();
    const lay = this.layoutOf(s);
    const problems = buildabilityProblems({ target: s.voxels, seed: lay.seed, stations: lay.stations, gravity: true });
    const on = lay.own ? "the design's seed and stations" : 'a default seed pad';
    if (problems.length === 0) { status.textContent = `buildable: every rule holds, on ${on}`; return; }
    status.textContent = `cannot be built, on ${on}: ${problems.length} problem${problems.length === 1 ? '' : 's'}`;
    const lines = problems.slice(0, SHOWN_PROBLEMS).map((p) => `• ${p.rule}: ${p.message}`);
    if (problems.length > SHOWN_PROBLEMS) lines.push(`… and ${problems.length - SHOWN_PROBLEMS} more`);
    list.textContent = lines.join('\n');
    list.hidden = false;
  }

  /** The Buildability section's count of support voxels; Remove supports only when there are some. */
  private showSupports(): void {
    const doc = this.history.doc, n = doc.supports.size;
    this.el['build-supports'].textContent = n === 0 ? 'no support voxels' : `${n} of the ${doc.count} voxels are supports (orange): built with the rest, taken away by hand afterwards`;
    (this.el['remove-supports'] as HTMLButtonElement).disabled = n === 0;
  }

  /**
   * Adds sacrificial supports (supportedDesign in design-jobs.ts, in the design worker) as one undoable
   * command, with the seed and station they were checked on; says why when it cannot. A result that
   * arrives after the design changed is dropped, and the status line says so.
   */
  private async addSupports(): Promise<void> {
    const doc = this.history.doc, button = this.el['add-supports'] as HTMLButtonElement;
    if (doc.count === 0) { this.hooks.say('nothing to support: the design has no voxels', true); return; }
    const revision = doc.revision;
    button.disabled = true;
    this.hooks.say(`adding supports to ${doc.count} voxels…`);
    let r: Awaited<ReturnType<DesignJobs['supports']>>;
    try { r = await this.jobs.supports(doc.capture()); } finally { button.disabled = false; }
    if (doc.revision !== revision) { this.hooks.say('Add supports: the design changed while they were worked out, so they were not added (click again)', true); return; }
    if (!r.ok) { this.hooks.say(r.error, true); return; }
    if (!r.value.design) { this.hooks.say('no supports needed: every buildability rule holds'); return; }
    this.history.execute(new ReplaceDesign(`add ${r.value.added} supports`, r.value.design));
    this.hooks.say(`added ${r.value.added} support voxels, drawn in orange (Ctrl+Z takes them away)`);
  }

  /** Takes every support voxel out of the design as one undoable command; the seed and stations stay. */
  private removeSupports(): void {
    const doc = this.history.doc, n = doc.supports.size;
    if (n === 0) { this.hooks.say('no support voxels to remove'); return; }
    const next = doc.capture();
    doc.supports.forEach((x, y, z) => next.voxels.delete(x, y, z));
    next.supports = new CellSet();
    this.history.execute(new ReplaceDesign(`remove ${n} supports`, next));
    this.hooks.say(`removed ${n} support voxels (Ctrl+Z brings them back)`);
  }

  /** Exports .vox, saying what the file keeps only in its LWKS chunk (the seed and stations). */
  private exportVox(): void {
    const s = this.history.doc.snapshot();
    try {
      download('structure.vox', writeVoxBytes(s), 'application/octet-stream');
      this.showError('file-error', null);
      const note = voxLeavesOut(s);
      this.hooks.say(`exported structure.vox${s.supports?.length ? ` (supports in orange, colour ${SUPPORT_COLOUR_INDEX})` : ''}${note ? `; ${note}` : ''}`);
    } catch (e) {
      // .vox models are at most 256 cells a side; say so instead of failing silently.
      this.showError('file-error', (e as Error).message);
    }
  }
}
