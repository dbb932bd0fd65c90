import type { DesignDocument } from '../doc/document.ts';
import { DesignDocument as Doc } from '../doc/document.ts';
import { fieldset, h, numberOf, readFileBytes, row, download } from '../ui.ts';
import type { Viewer } from '../viewer/viewer.ts';
import { RobotLayer } from '../viewer/robots.ts';
import { Replay, utilisation, type ReplayPlan, type ReplayPose } from './replay.ts';
import { footCentre, RobotFrames, type P3 } from './robot-frames.ts';
import { DEFAULT_ROBOT, parseRobot, type RobotDescription } from '../../core/robot/description.ts';
import { checkRobot } from '../../core/robot/trajectory.ts';
import { plansSingle, type PlanClient, type PlanRequest } from './worker-protocol.ts';
import { GanttChart, UtilisationChart } from './charts.ts';
import { orderColour, SUPPORT_COLOUR, type OrderColouring } from '../structure-view.ts';
import { Color } from 'three';
import type { Vec3 } from '../../core/lattice/faces.ts';
import { SEQUENCES, sequenceOf, type SequenceName } from '../../core/plan/sequence.ts';
import { cellKey } from '../doc/document.ts';
import { formatDuration, progressText } from '../../core/plan/progress.ts';
import type { LoadedPlan } from './plan-text.ts';
import type { PlanStore } from './plan-store.ts';
import type { Parsed } from '../doc/io.ts';

export type { LoadedPlan } from './plan-text.ts';


/** How the simulate tab shows its state in the shared 3D view. */
export interface SceneHooks {
  /** Show this document (the plan's seed + placed voxels) instead of the design, or null for the design. */
  show(doc: DesignDocument | null, present: Set<number> | undefined, colouring: OrderColouring | null): void;
  /** The user moved the timeline (play, scrub, step): the view should show the replay. */
  replayWanted?(): void;
}

/** How the tab reads plan files (off the page: DesignJobs.plan) and keeps the last plan for the next visit. */
export interface PlanFiles {
  read(text: string): Promise<Parsed<LoadedPlan>>;
  store: PlanStore | null;
}

/** Playback speeds (simulated seconds per second); the top ones replay a 10³ cube's 77 h in minutes. */
const SPEEDS = [1, 10, 60, 300, 1000, 10_000, 100_000];
/** Problems of a failed plan listed under the Plan button; the rest are counted (and outlined in the view). */
const SHOWN_PROBLEMS = 3;
/** The build orders as the sequence select and the rank legend name them. */
const ORDER_LABELS: Record<SequenceName, string> = { manhattan: 'algorithm 1: Manhattan', rank: 'algorithm 2: distance rank', stepped: 'stepped front', pyramid: 'stepped pyramid' };
/** The sequence select's value for "no --sequence": the planners' own default, as on the command line. */
const DEFAULT_ORDER = 'default';

/**
 * The build order a plan was made in, from its `stats.sequence` (the planner's report: a name, or a
 * name and why, like "manhattan (the stepped order dead-ended)"); null when the plan names none.
 */
export function plannedOrder(stats: Record<string, unknown>): SequenceName | null {
  const s = stats.sequence;
  if (typeof s !== 'string') return null;
  return SEQUENCES.find((n) => s === n || s.startsWith(`${n} `)) ?? null;
}
const fmtPose = (p: ReplayPose) => `back ${p.back.cell.join(',')} ${p.back.face} · front ${p.front.cell.join(',')} ${p.front.face}`;

/**
 * Simulate tab: planner inputs, planning in a worker with progress and cancel, a timeline that
 * replays every robot at once, live statistics, charts, and the selected robot's outputs.
 */
export class SimPanel {
  replay: Replay | null = null;
  plan: LoadedPlan | null = null;
  time = 0;
  speed = 60;
  playing = false;
  private stopAnim: (() => void) | null = null;
  private robots = new RobotLayer();
  private planDoc = new Doc();
  private selected = 0;
  private shownPlaced = -1;
  private colourMode: 'sequence' | 'rank' | 'none' = 'sequence';
  private description: RobotDescription = DEFAULT_ROBOT;
  private frames: RobotFrames | null = null;
  private planningMs = 0;
  private active = false;
  /** Cells the last failed plan named (outlined in the view while this tab shows), until the design changes. */
  private problemCells: Vec3[] | null = null;
  /** True while the plan kept from the last visit is being read back (a plan planned or loaded meanwhile wins). */
  private restoring = false;
  private planListeners: (() => void)[] = [];
  readonly el: Record<string, HTMLElement> = {};
  private gantt: GanttChart;
  private util: UtilisationChart;

  constructor(host: HTMLElement, private readonly viewer: Viewer, private readonly design: DesignDocument,
    private readonly client: PlanClient, private readonly scene: SceneHooks, private readonly legend: HTMLElement,
    private readonly files: PlanFiles) {
    viewer.overlay.add(this.robots.group);
    const num = (id: string, value: number, min: number, max: number, step = 1) => {
      const i = h('input', { id, type: 'number', value, min, max, step });
      this.el[id] = i;
      return i;
    };
    const sel = (id: string, options: [string, string][]) => {
      const s = h('select', { id }, ...options.map(([v, t]) => h('option', { value: v }, t)));
      this.el[id] = s;
      return s;
    };
    const btn = (id: string, text: string, title = '') => { const b = h('button', { id, title }, text); this.el[id] = b; return b; };
    const span = (id: string, cls = '') => { const s = h('span', { id, class: cls }); this.el[id] = s; return s; };

    host.append(
      fieldset('Build',
        row('robots', num('sim-robots', 1, 1, 16)),
        row('stations', num('sim-stations', 1, 1, 8)),
        row('layout', sel('sim-layout', [['design', "design's seed and stations"], ['default', 'default seed pads']])),
        row('sequence', sel('sim-sequence', [[DEFAULT_ORDER, 'default'], ...SEQUENCES.map((n): [string, string] => [n, ORDER_LABELS[n]])])),
        row('gravity', (() => { const c = h('input', { id: 'sim-gravity', type: 'checkbox', checked: true }); this.el['sim-gravity'] = c; return c; })()),
      ),
      fieldset('Robot',
        row('link a1 (mm)', num('sim-a1', DEFAULT_ROBOT.a1_mm, 20, 300)),
        row('link a2 (mm)', num('sim-a2', DEFAULT_ROBOT.a2_mm, 20, 300)),
        span('sim-geometry', 'note'),
        row('step (s)', num('sim-t-step', 10, 0.5, 120, 0.5)),
        row('turn (s)', num('sim-t-turn', 10, 0.5, 120, 0.5)),
        row('pick/place (s)', num('sim-t-pick', 10, 0.5, 120, 0.5)),
      ),
      h('div', { class: 'row' }, btn('sim-plan', 'Plan build', 'Plan the design in a background worker'), btn('sim-cancel', 'Cancel'),
        h('label', { class: 'note', for: 'sim-load' }, 'or load plan'), (() => { const f = h('input', { id: 'sim-load', type: 'file', accept: '.json' }); this.el['sim-load'] = f; return f; })()),
      (() => { const p = h('progress', { id: 'sim-progress', class: 'progress', max: 1, value: 0 }); this.el['sim-progress'] = p; return p; })(),
      span('sim-message', 'note'),
      fieldset('Timeline',
        h('div', { class: 'row' }, btn('sim-play', 'Play', 'Play/pause (Space)'), btn('sim-back', '◀', 'Previous event (,)'), btn('sim-fwd', '▶', 'Next event (.)'),
          sel('sim-speed', SPEEDS.map((s) => [String(s), `${s.toLocaleString('en')}×`])), btn('sim-export', 'Export plan')),
        (() => { const r = h('input', { id: 'sim-scrub', type: 'range', min: 0, max: 1, step: 'any', value: 0, style: 'width:100%' }); this.el['sim-scrub'] = r; return r; })(),
        h('div', { class: 'row' }, span('sim-time'), h('label', { for: 'sim-colour' }, 'colour'), sel('sim-colour', [['sequence', 'sequence index'], ['rank', 'rank in the order planned'], ['none', 'plain']])),
      ),
      fieldset('Statistics', (() => { const t = h('table', { id: 'sim-stats', class: 'stats' }); this.el['sim-stats'] = t; return t; })()),
      fieldset('Robot utilisation', (() => { const d = h('div', { id: 'sim-util' }); this.el['sim-util'] = d; return d; })()),
      fieldset('Motions and waits', (() => { const d = h('div', { id: 'sim-gantt' }); this.el['sim-gantt'] = d; return d; })()),
      fieldset('Selected robot', row('robot', sel('sim-robot', [])), (() => { const t = h('table', { id: 'sim-outputs', class: 'stats' }); this.el['sim-outputs'] = t; return t; })()),
    );
    (this.el['sim-speed'] as HTMLSelectElement).value = String(this.speed);
    this.gantt = new GanttChart(this.el['sim-gantt']);
    this.util = new UtilisationChart(this.el['sim-util']);
    this.gantt.onSeek = (t) => this.seek(t);

    this.el['sim-plan'].addEventListener('click', () => void this.runPlan());
    this.el['sim-cancel'].addEventListener('click', () => this.client.cancel());
    this.el['sim-play'].addEventListener('click', () => this.togglePlay());
    this.el['sim-back'].addEventListener('click', () => this.stepEvent(-1));
    this.el['sim-fwd'].addEventListener('click', () => this.stepEvent(1));
    this.el['sim-speed'].addEventListener('change', () => { this.speed = Number((this.el['sim-speed'] as HTMLSelectElement).value); });
    this.el['sim-scrub'].addEventListener('input', () => this.seek(Number((this.el['sim-scrub'] as HTMLInputElement).value)));
    this.el['sim-robot'].addEventListener('change', () => { this.selected = Number((this.el['sim-robot'] as HTMLSelectElement).value); this.updatePath(); this.render(); });
    this.el['sim-colour'].addEventListener('change', () => { this.colourMode = (this.el['sim-colour'] as HTMLSelectElement).value as 'sequence' | 'rank' | 'none'; this.shownPlaced = -1; this.render(); });
    this.el['sim-export'].addEventListener('click', () => { if (this.plan) download('plan.json', JSON.stringify(this.plan)); });
    this.el['sim-load'].addEventListener('change', () => {
      const input = this.el['sim-load'] as HTMLInputElement;
      const file = input.files?.[0];
      input.value = '';
      if (file) void this.loadFile(file);
    });
    for (const id of ['sim-robots', 'sim-stations', 'sim-layout']) this.el[id].addEventListener('input', () => this.syncDefaultOrder());
    design.onChange(() => { this.syncDefaultOrder(); this.markProblems(null); });
    this.syncDefaultOrder();
    // checkRobot takes ~0.2 s, so typing is debounced rather than checked on every key.
    let geometryTimer: ReturnType<typeof setTimeout> | null = null;
    for (const id of ['sim-a1', 'sim-a2']) {
      this.el[id].addEventListener('input', () => {
        if (geometryTimer) clearTimeout(geometryTimer);
        geometryTimer = setTimeout(() => { this.readGeometry(); this.render(); }, 300);
      });
    }
    this.syncButtons();
  }

  /** The robot the plans are for (DEFAULT_ROBOT with the tab's links): the live view draws the real robots with it. */
  get robotDescription(): RobotDescription { return this.description; }

  /** The replay is shown in the 3D view or not (another tab, or the live robots, has it). */
  setActive(on: boolean): void {
    this.active = on;
    this.viewer.setMarks(on ? this.problemCells : null);
    this.viewer.setGhost(on && this.plan ? this.plan.target : null);
    this.robots.group.visible = on && this.replay !== null;
    this.legend.hidden = !on || this.replay === null || this.colourMode === 'none';
    if (!on) { this.pause(); this.scene.show(null, undefined, null); this.viewer.requestRender(); return; }
    this.shownPlaced = -1;
    this.render();
  }

  /** Names what the default order is for the planner these inputs go to (as `plan` without --sequence). */
  private syncDefaultOrder(): void {
    const n = (id: string) => numberOf(this.el[id] as HTMLInputElement, 1);
    const layout = (this.el['sim-layout'] as HTMLSelectElement).value as PlanRequest['layout'];
    const single = plansSingle({ robots: n('sim-robots'), stations: n('sim-stations'), layout }, this.design.seed.size, this.design.stations.length);
    const option = (this.el['sim-sequence'] as HTMLSelectElement).querySelector(`option[value="${DEFAULT_ORDER}"]`)!;
    option.textContent = `default: ${single ? 'algorithm 1' : 'best of stepped, rank'}`;
  }

  private say(msg: string, bad = false): void {
    this.el['sim-message'].textContent = msg;
    this.el['sim-message'].className = bad ? 'error' : 'note';
  }

  /**
   * The robot description from the inputs (DEFAULT_ROBOT with these links and the plan's pitch), kept
   * only when the core says it can do every primitive; otherwise the message says why and the last
   * good description stays in use.
   */
  private readGeometry(): void {
    const msg = this.el['sim-geometry'];
    try {
      const d = parseRobot({
        ...DEFAULT_ROBOT, pitch_mm: this.plan?.pitch_mm ?? this.design.pitch_mm,
        a1_mm: numberOf(this.el['sim-a1'] as HTMLInputElement, DEFAULT_ROBOT.a1_mm), a2_mm: numberOf(this.el['sim-a2'] as HTMLInputElement, DEFAULT_ROBOT.a2_mm),
      });
      const same = d.a1_mm === this.description.a1_mm && d.a2_mm === this.description.a2_mm && d.pitch_mm === this.description.pitch_mm;
      // checkRobot samples every primitive (~0.2 s), so an unchanged geometry is not checked again.
      const problem = same ? null : checkRobot(d);
      if (problem) { msg.textContent = `robot geometry refused: ${problem}`; msg.className = 'error'; }
      else { this.description = d; msg.textContent = ''; msg.className = 'note'; }
    } catch (e) {
      msg.textContent = `robot geometry refused: ${(e as Error).message}`; msg.className = 'error';
    }
    if (this.plan) this.frames = new RobotFrames(this.description, this.plan);
  }

  request(): PlanRequest {
    const n = (id: string, d: number) => numberOf(this.el[id] as HTMLInputElement, d);
    const structure = this.design.snapshot();
    const step = n('sim-t-step', 10), turn = n('sim-t-turn', 10), pick = n('sim-t-pick', 10);
    const order = (this.el['sim-sequence'] as HTMLSelectElement).value;
    return {
      structure,
      ...(structure.supports ? { supports: structure.supports } : {}),
      robots: n('sim-robots', 1), stations: n('sim-stations', 1),
      layout: (this.el['sim-layout'] as HTMLSelectElement).value as 'design' | 'default',
      ...(order === DEFAULT_ORDER ? {} : { sequence: order as SequenceName }),
      gravity: (this.el['sim-gravity'] as HTMLInputElement).checked,
      // Keys are the core's MotionType names (src/core/robot/primitives.ts).
      timing: {
        step_forward: step, step_back: step, step_up: step, step_down: step, corner_concave: step, corner_convex: step,
        turn_90: turn, turn_180: turn, turn_270: turn, turn_front_90: turn, turn_front_270: turn, pick, place: pick,
      },
      geometry: { a1_mm: this.description.a1_mm, a2_mm: this.description.a2_mm },
    };
  }

  async runPlan(): Promise<void> {
    if (this.design.count === 0) { this.say('the design is empty: add voxels first', true); return; }
    this.restoring = false;
    this.pause();
    this.markProblems(null);
    const request = this.request();
    const progress = this.el['sim-progress'] as HTMLProgressElement;
    // Indeterminate until the planner's first report (core/plan/progress.ts: voxels placed over voxels ×
    // the schedules it makes), then that fraction; the seconds count either way.
    progress.removeAttribute('value');
    const t0 = performance.now();
    // Supports are built like the other voxels (the plan is of all of them), so they are counted in.
    const supports = this.design.supports.size;
    const what = `${request.structure.voxels.length} voxels${supports ? ` (${supports} of them supports)` : ''} with ${request.robots} robot${request.robots === 1 ? '' : 's'}`;
    let measured = '';
    const tick = () => this.say(`planning ${what}… ${measured}${formatDuration(Math.floor((performance.now() - t0) / 1000))} (Cancel stops it)`);
    tick();
    const timer = setInterval(tick, 1000);
    this.syncButtons(true);
    const outcome = await this.client.run(request, (p) => {
      if (p.total > 0) progress.value = p.done / p.total;
      measured = `${progressText(p)}, `;
      tick();
    });
    clearInterval(timer);
    this.syncButtons();
    if (outcome.status === 'cancelled') { this.say(this.plan ? 'planning cancelled; the plan shown is the one before' : 'planning cancelled'); progress.value = 0; return; }
    if (outcome.status === 'failed') {
      progress.value = 0;
      // The plan in view was made for other inputs (or another design): keeping it under a failure
      // reads as if it were the answer, so it goes, and the view shows the design the failure is about.
      this.clearPlan();
      const problems = outcome.problems ?? [];
      if (problems.length === 0) { this.say(outcome.message, true); return; }
      const cells = problems.flatMap((p) => p.cells);
      const marked = this.markProblems(cells);
      const list = problems.slice(0, SHOWN_PROBLEMS).map((p) => `• ${p.message}`);
      if (problems.length > SHOWN_PROBLEMS) list.push(`… and ${problems.length - SHOWN_PROBLEMS} more`);
      const where = marked === 0 ? '' : marked < cells.length ? `, the first ${marked} of their ${cells.length} cells outlined in red` : `, ${cells.length === 1 ? 'its cell' : `their ${cells.length} cells`} outlined in red`;
      this.say(`${outcome.message}: ${problems.length} problem${problems.length === 1 ? '' : 's'}${where}\n${list.join('\n')}`, true);
      return;
    }
    progress.value = 1;
    this.planningMs = outcome.elapsed_ms;
    this.setPlan(outcome.plan as LoadedPlan);
    this.say(`planned in ${(outcome.elapsed_ms / 1000).toFixed(2)} s`);
    this.keep(outcome.planJson, `the plan of ${what}`);
  }

  /** Outlines the cells a failed plan named (shown while this tab is), or clears them; returns how many are outlined. */
  private markProblems(cells: Vec3[] | null): number {
    this.problemCells = cells && cells.length ? cells : null;
    return this.viewer.setMarks(this.active ? this.problemCells : null);
  }

  /** Loads a plan file (picked or dropped) for replay; a malformed or invalid one is refused with one line. */
  async loadFile(file: File): Promise<void> {
    const read = await readFileBytes(file);
    if (!read.ok) { this.say(read.error, true); return; }
    const text = new TextDecoder().decode(read.value);
    this.restoring = false; // the user's plan wins over one still being restored
    const result = await this.files.read(text);
    if (!result.ok) { this.say(`${file.name}: ${result.error}`, true); return; }
    this.planningMs = 0;
    try { this.setPlan(result.value); } catch (e) {
      // The view holds a plan's cells as bits over their box (doc/cell-set.ts); one too large is refused.
      if (!(e instanceof RangeError)) throw e;
      this.say(`${file.name}: ${e.message}`, true);
      return;
    }
    this.say(`loaded ${file.name}`);
    this.keep(text, file.name);
  }

  /** Keeps the plan shown for the next visit (in the background; a failure is said, the plan stays shown). */
  private keep(text: string, name: string): void {
    void this.files.store?.save({ text, name, savedAt: Date.now() }).then((error) => { if (error) this.say(error, true); });
  }

  /**
   * Shows the plan kept from the last visit, read and verified off the page as a loaded file is, with a
   * line saying so; nothing when none was kept, or when a plan was planned or loaded meanwhile. A kept plan
   * that is unreadable or no longer valid is said in one line and forgotten.
   */
  async restore(): Promise<void> {
    const store = this.files.store;
    if (!store || this.plan) return;
    this.restoring = true;
    const saved = await store.load();
    if (!this.restoring || this.plan || this.client.busy || saved === null) { this.restoring = false; return; }
    if (typeof saved === 'string') { this.restoring = false; this.say(saved, true); return; }
    const result = await this.files.read(saved.text);
    if (!this.restoring || this.plan || this.client.busy) return;
    this.restoring = false;
    if (!result.ok) { this.say(`the plan kept from the last visit (${saved.name}) was not restored: ${result.error}`, true); void store.clear(); return; }
    try { this.setPlan(result.value); } catch (e) {
      if (!(e instanceof RangeError)) throw e;
      this.say(`the plan kept from the last visit (${saved.name}) was not restored: ${e.message}`, true);
      return;
    }
    const when = new Date(saved.savedAt).toLocaleString('en-GB', { dateStyle: 'medium', timeStyle: 'short' });
    this.say(`restored the plan from the last visit: ${saved.name}, kept ${when} (${result.value.motions.length} motions)`);
  }

  /** Calls `fn` whenever the plan shown changes (planned, loaded, restored or cleared). */
  onPlan(fn: () => void): void { this.planListeners.push(fn); }

  /** No plan: the view shows the design, the timeline, charts and outputs are empty and the statistics say why. */
  clearPlan(): void {
    this.pause();
    this.plan = null;
    this.replay = null;
    this.frames = null;
    this.robots.setRobots(0);
    this.robots.setPath(null);
    this.robots.group.visible = false;
    this.legend.hidden = true;
    this.gantt.clear();
    this.util.clear();
    (this.el['sim-robot'] as HTMLSelectElement).replaceChildren();
    const scrub = this.el['sim-scrub'] as HTMLInputElement;
    scrub.max = '1'; scrub.value = '0';
    this.el['sim-time'].textContent = '';
    this.el['sim-outputs'].replaceChildren();
    this.el['sim-stats'].replaceChildren(h('tr', {}, h('td', { 'data-stat': 'none' }, 'no plan: the last planning failed (the plan before it was cleared)')));
    // A reload must not bring back the plan this failure cleared.
    void this.files.store?.clear();
    for (const l of this.planListeners) l();
    if (this.active) { this.viewer.setGhost(null); this.scene.show(null, undefined, null); this.viewer.requestRender(); }
    this.syncButtons();
  }

  /** Throws RangeError, keeping the plan before, when the plan's cells spread over too large a box (cell-set.ts). */
  setPlan(plan: LoadedPlan): void {
    this.planDoc.load({ pitch_mm: plan.pitch_mm ?? this.design.pitch_mm, voxels: plan.target, seed: plan.seed, stations: plan.stations, ...(plan.supports ? { supports: plan.supports } : {}) });
    this.pause();
    this.markProblems(null);
    this.plan = plan;
    this.replay = new Replay(plan);
    this.time = 0;
    this.selected = 0;
    const robotSel = this.el['sim-robot'] as HTMLSelectElement;
    robotSel.replaceChildren(...plan.robots.map((r, i) => h('option', { value: i }, r.id)));
    this.robots.setRobots(plan.robots.length);
    this.robots.group.visible = this.active;
    if (this.active) this.viewer.setGhost(plan.target);
    (this.el['sim-scrub'] as HTMLInputElement).max = String(this.replay.makespan);
    this.gantt.set(plan);
    this.util.set(plan);
    this.readGeometry();
    this.updatePath();
    this.renderStats();
    this.shownPlaced = -1;
    this.syncButtons();
    this.render();
    if (this.active) this.viewer.frameAll();
    for (const l of this.planListeners) l();
  }

  private updatePath(): void {
    if (!this.plan) return;
    const r = this.plan.robots[this.selected];
    if (!r) { this.robots.setPath(null); return; }
    const pts: P3[] = [footCentre(r.start.front) as P3];
    for (const m of this.plan.motions) if (m.robot === r.id && m.pose) pts.push(footCentre(m.pose.front) as P3);
    this.robots.setPath(pts, this.selected);
  }

  togglePlay(): void { if (this.playing) this.pause(); else this.play(); }

  play(): void {
    if (!this.replay || this.playing) return;
    this.scene.replayWanted?.();
    if (this.time >= this.replay.makespan) this.time = 0;
    this.playing = true;
    let last = -1;
    this.stopAnim = this.viewer.animate((now) => {
      if (last >= 0) this.time = Math.min(this.replay!.makespan, this.time + ((now - last) / 1000) * this.speed);
      last = now;
      this.render();
      if (this.time >= this.replay!.makespan) this.pause();
    });
    this.syncButtons();
  }

  pause(): void {
    this.playing = false;
    this.stopAnim?.();
    this.stopAnim = null;
    this.syncButtons();
  }

  seek(t: number): void {
    if (!this.replay) return;
    this.scene.replayWanted?.();
    this.time = Math.max(0, Math.min(this.replay.makespan, t));
    this.render();
  }

  stepEvent(dir: 1 | -1): void {
    if (!this.replay) return;
    this.pause();
    const times = this.replay.eventTimes();
    const next = dir > 0 ? times.find((t) => t > this.time + 1e-9) : [...times].reverse().find((t) => t < this.time - 1e-9);
    this.seek(next ?? (dir > 0 ? this.replay.makespan : 0));
  }

  private syncButtons(planning = false): void {
    (this.el['sim-plan'] as HTMLButtonElement).disabled = planning;
    (this.el['sim-cancel'] as HTMLButtonElement).disabled = !planning;
    for (const id of ['sim-play', 'sim-back', 'sim-fwd', 'sim-export']) (this.el[id] as HTMLButtonElement).disabled = this.replay === null;
    this.el['sim-play'].textContent = this.playing ? 'Pause' : 'Play';
  }

  /** Brings the view, the timeline, the outputs and the statistics to `this.time`. */
  render(): void {
    if (!this.replay || !this.plan) return;
    const t = this.time;
    const placed = this.replay.placedAt(t);
    if (this.active && placed.size !== this.shownPlaced) {
      this.shownPlaced = placed.size;
      this.scene.show(this.planDoc, placed, this.colouring());
    }
    const moments = this.replay.robotsAt(t);
    const frames = moments.map((m) => this.frames!.frame(m));
    if (this.active) this.robots.update(frames, this.selected);
    (this.el['sim-scrub'] as HTMLInputElement).value = String(t);
    const ended = t >= this.replay.makespan;
    this.el['sim-time'].textContent = `t = ${formatDuration(t)} / ${formatDuration(this.replay.makespan)} · ${placed.size}/${this.replay.sequence.length} placed${ended ? ' · done' : ''}`;
    this.el['sim-time'].dataset.ended = String(ended);
    this.renderLive(t, placed.size);
    this.gantt.draw(t);
    const m = moments[this.selected], f = frames[this.selected];
    if (m && f) {
      const a = (from: number, to: number) => Array.from(f.angles.subarray(from, to), (x) => `${x.toFixed(1)}°`).join(' ');
      const total = this.plan.motions.filter((x) => x.robot === m.id).length;
      const rows: [string, string][] = [
        ['motion', m.motion ? `${m.motion.type} (#${m.index})` : 'waiting'],
        ['step number', `${m.step} of ${total}`],
        ['start target', fmtPose(m.from)],
        ['end target', fmtPose(m.to)],
        ['back leg θ1 θ2 θ3', a(0, 3)],
        ['front leg θ1 θ2 θ3', a(3, 6)],
        ['keys back front mount', a(6, 9)],
        ['carrying', f.carrying ? 'voxel' : '—'],
      ];
      if (f.failure) rows.push(['warning', f.failure]);
      this.el['sim-outputs'].replaceChildren(...rows.map(([k, v]) => h('tr', {}, h('th', {}, k), h('td', {}, v))));
    }
    if (this.active) this.viewer.requestRender();
  }

  /**
   * Fig. 8 colours: the plan's placement order (sequence index), or the ranks of the build order it
   * was planned in (core/plan/sequence.ts; algorithm 1 has none, so its layers; a plan that names no
   * order gets algorithm 2's, and the legend says so), or none.
   */
  private colouring(): OrderColouring | null {
    const r = this.replay!, p = this.plan!;
    this.legend.hidden = this.colourMode === 'none';
    if (this.colourMode === 'sequence') {
      this.setLegend('sequence index', r.sequence.length - 1);
      return { order: r.sequenceIndex(), max: Math.max(1, r.sequence.length - 1) };
    }
    if (this.colourMode !== 'rank') return null;
    const planned = plannedOrder(p.stats), name = planned ?? 'rank';
    const pickup = p.stations[0]?.supply ?? [0, 0, 0];
    let seq;
    // The planners' own input check: a loaded plan whose target repeats a cell or overlaps the seed.
    try { seq = sequenceOf(name, { target: p.target, seed: p.seed, pickup, gravity: (p as { gravity?: boolean }).gravity ?? true }); }
    catch (e) { this.say(`cannot rank this plan: ${(e as Error).message}`, true); return null; }
    const groups = seq.rank ?? seq.layer;
    const order = new Map<number, number>();
    let max = 1;
    p.target.forEach((c, i) => { const r = Math.max(0, groups[i]); order.set(cellKey(c[0], c[1], c[2]), r); max = Math.max(max, r); });
    this.setLegend(`${seq.rank ? 'rank' : 'layer'} (${ORDER_LABELS[name]}${planned ? '' : '; the plan names no order'})`, max);
    return { order, max };
  }

  private setLegend(what: string, max: number): void {
    const swatch = (v: number) => {
      const c = orderColour(v, Math.max(1, max), new Color());
      return h('span', { style: `display:inline-block;width:12px;height:12px;margin:0 4px;vertical-align:middle;background:#${c.getHexString()}` });
    };
    const supports = this.planDoc.supports.size;
    this.legend.replaceChildren(`${what}: `, swatch(0), '0 … ', swatch(max), String(Math.max(0, max)),
      ...(supports ? [h('span', { style: `display:inline-block;width:12px;height:12px;margin:0 4px 0 10px;vertical-align:middle;background:#${SUPPORT_COLOUR.getHexString()}` }), `${supports} supports`] : []));
  }

  /** The statistics rows that follow the timeline: motions finished and voxels placed by time t. */
  private renderLive(t: number, placed: number): void {
    let done = 0;
    for (const m of this.plan!.motions) if (m.t1 <= t) done++;
    const cell = (k: string) => this.el['sim-stats'].querySelector<HTMLElement>(`td[data-stat="${k}"]`);
    const d = cell('motions done'), v = cell('voxels placed');
    if (d) d.textContent = `${done} of ${this.plan!.motions.length}`;
    if (v) v.textContent = `${placed} of ${this.replay!.sequence.length}`;
  }

  /** Table II columns (voxels, motions, build time, robots) plus makespan over the lower bound. */
  private renderStats(): void {
    const p = this.plan!, r = this.replay!;
    const lb = typeof p.stats.lower_bound_s === 'number' ? p.stats.lower_bound_s : null;
    const busy = utilisation(p).map((u) => `${u.id} ${(u.share * 100).toFixed(0)}%`).join(', ');
    const rows: [string, string][] = [
      ['voxels', String(p.target.length)],
      ['robots', String(p.robots.length)],
      ['build order', typeof p.stats.sequence === 'string' ? p.stats.sequence : 'not named by the plan'],
      ['stations', String(p.stations.length)],
      ['motions', String(p.motions.length)],
      ['build time', buildTime(r.makespan)],
      ['s per motion', p.motions.length ? (p.motions.reduce((s, m) => s + m.t1 - m.t0, 0) / p.motions.length).toFixed(2) : '—'],
      ['makespan / lower bound', lb ? `${(r.makespan / lb).toFixed(2)} (bound ${buildTime(lb)})` : 'bound not given by planner'],
      ['utilisation', busy],
      ['planning time', this.planningMs ? `${(this.planningMs / 1000).toFixed(2)} s` : '—'],
      ['motions done', ''],
      ['voxels placed', ''],
    ];
    this.el['sim-stats'].replaceChildren(...rows.map(([k, v]) => h('tr', {}, h('th', {}, k), h('td', { 'data-stat': k }, v))));
  }
}

/**
 * A build time as Table II gives it, in minutes (`6.67 min`), and from an hour in hours and minutes
 * (`76 h 50 min`, where 4609.67 min says little); seconds in, as in the plan file.
 */
export function buildTime(s: number): string {
  return s < 3600 ? `${(s / 60).toFixed(2)} min` : formatDuration(s);
}
