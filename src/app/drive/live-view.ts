import { DesignDocument } from '../doc/document.ts';
import type { RequestId, RunStatus } from '../../core/protocol/index.ts';
import type { RobotDescription } from '../../core/robot/description.ts';
import { robotTracks, type RobotTrack } from '../sim/replay.ts';
import { RobotFrames } from '../sim/robot-frames.ts';
import type { LoadedPlan, SceneHooks } from '../sim/panel.ts';
import type { Viewer } from '../viewer/viewer.ts';
import { RobotLayer } from '../viewer/robots.ts';
import type { BridgeClient, RunMotionView } from './bridge-client.ts';
import { liveView, runFits, type HandMotion, type LiveView } from './live.ts';
import { decodeMotion } from '../../core/robot/motion-string.ts';
import { planIdentity } from '../../core/protocol/plan-id.ts';

const NO_MOTIONS: ReadonlyMap<string, RunMotionView> = new Map();

/** What the view-source indicator says about the live robots. */
export interface LiveSummary {
  /** The run followed and how its plan was found, or why there is none. */
  head: string;
  robots: { id: string; state: string; note: string }[];
}

/**
 * The 3D view of the real robots: the plan a bridge run executes, its robots where their reported
 * progress puts them (src/app/drive/live.ts), the motion under way animated with the core trajectories
 * (as the Simulate replay draws them), the voxels whose place is reported done, the feet coloured by their
 * tactile sensors; a robot not known live is grey, one that stopped glows red.
 *
 * The plan of a run is the one this page sent (`runSent`, bound to the run id its `ack queued` names),
 * or else the Simulate tab's plan when it is the run's (by the plan identity the bridge reports, or from
 * an older bridge by robots and motion counts); otherwise the robots are unknown. Draws only while shown, and animates only while a robot is moving.
 */
export class LiveRobots {
  readonly layer = new RobotLayer();
  /** The last figures (for tests and the indicator). */
  figures: LiveView | null = null;
  private plan: LoadedPlan | null = null;
  private tracks: RobotTrack[] = [];
  private frames: RobotFrames | null = null;
  private readonly planDoc = new DesignDocument();
  /**
   * How the plan was found for the run followed: sent from here, the Simulate tab's by the identity the
   * bridge reports (`same`), or by robots and motion counts from a bridge that reports none (`matched`).
   */
  private found: 'sent' | 'same' | 'matched' | null = null;
  private noRun: string | undefined;
  private shown = false;
  /** What the structure view shows for this: '' nothing yet, 'design', or the run and count of voxels placed. */
  private structureKey = '';
  private stopAnim: (() => void) | null = null;
  private readonly sent = new Map<RequestId, LoadedPlan>();
  private readonly runPlans = new Map<string, LoadedPlan>();
  private readonly trackCache = new WeakMap<LoadedPlan, RobotTrack[]>();
  private readonly identities = new WeakMap<LoadedPlan, string>();
  private readonly reported = new Set<string>();
  private listeners: (() => void)[] = [];
  private summaryText = '';
  /** Primitive of each motion string sent by hand (decoded once; cleared when it grows past 512). */
  private readonly handTypes = new Map<string, HandMotion['type'] | null>();

  constructor(private readonly viewer: Viewer, private readonly client: BridgeClient, private readonly scene: SceneHooks,
    private readonly description: () => RobotDescription, private readonly simPlan: () => LoadedPlan | null) {
    viewer.overlay.add(this.layer.group);
    this.layer.group.visible = false;
    client.onChange(() => this.update());
  }

  /** Calls `fn` when the summary (indicator text) changes. */
  onChange(fn: () => void): void { this.listeners.push(fn); }

  /** This page sent `plan` in the `run` request `id`: the run its `ack queued` names executes it. */
  runSent(id: RequestId, plan: LoadedPlan): void {
    this.sent.set(id, plan);
    this.update();
  }

  /** Shows the live robots in the view (true) or hands the view back (false: the design, until another source shows). */
  setShown(on: boolean): void {
    if (on === this.shown) return;
    this.shown = on;
    this.structureKey = '';
    if (!on) {
      this.stopAnim?.(); this.stopAnim = null;
      this.layer.group.visible = false;
      this.viewer.setGhost(null);
      this.scene.show(null, undefined, null);
      this.viewer.requestRender();
      return;
    }
    this.update();
  }

  /** Maps the reports again (the Simulate tab's plan changed: a run may now be found to be its plan). */
  refresh(): void { this.update(); }

  private update(): void {
    this.bindRuns();
    const run = this.client.run;
    let plan = this.plan, follow = null;
    this.noRun = undefined;
    const sim = this.simPlan();
    if (run && this.runPlans.has(run.run)) { plan = this.runPlans.get(run.run)!; follow = run; this.found = 'sent'; }
    else if (run && sim && this.isPlanOf(sim, run)) { plan = sim; follow = run; this.found = run.plan ? 'same' : 'matched'; }
    else {
      // No run of a known plan: the plan last followed stays (its robots grey where last known); a page
      // that followed none shows the Simulate tab's plan's robots, unknown.
      if (!this.figures?.runId) plan = sim ?? plan;
      this.found = null;
      if (run) {
        this.noRun = run.plan && sim ? `${run.run} runs another plan (identity ${run.plan}) than the Simulate tab's (${this.identityOf(sim)}): not shown`
          : `${run.run} runs a plan this page did not send and that is not the Simulate tab's`;
      }
    }
    if (plan !== this.plan) this.setPlan(plan);
    if (!this.plan) { this.figures = null; this.draw(); this.summarise(); return; }
    const connected = this.client.state === 'connected';
    const { hand, forgotten } = this.handMotions(follow?.run ?? this.figures?.runId ?? null);
    this.figures = liveView(this.tracks, {
      connected, link: this.client.link, run: follow, motions: follow ? this.client.runMotions : NO_MOTIONS, robots: this.client.robots,
      ...(this.noRun ? { noRun: this.noRun } : {}), ...(hand.length ? { hand, handForgotten: forgotten } : {}),
    }, this.client.now(), this.figures);
    // A run of another plan is said once under the Drive log too (the indicator keeps saying it).
    const fresh = (run?.plan && this.noRun ? [...this.figures.problems, this.noRun] : this.figures.problems).filter((p) => !this.reported.has(p));
    for (const p of fresh) this.reported.add(p);
    this.draw();
    this.summarise();
    // Last: a note changes the client, which updates this again (finding nothing new).
    for (const p of fresh) this.client.note(p);
  }

  /**
   * The primitives sent by hand (by any client, as the bridge tells them) that go on from run `runId`:
   * each robot's moves since its last run, when that run is `runId` (null: none since the bridge started,
   * and none followed here); a robot's moves since another run are not this view's. Also how many of
   * each robot's first moves the bridge forgot.
   */
  private handMotions(runId: string | null): { hand: HandMotion[]; forgotten: Map<string, number> } {
    const hand: HandMotion[] = [], forgotten = new Map<string, number>();
    for (const [robot, log] of this.client.hand) {
      if (log.after !== runId) continue;
      if (log.dropped) forgotten.set(robot, log.dropped);
      for (const h of log.moves) {
        const type = this.handType(h.motion);
        if (!type) continue;
        hand.push({
          robot, type, stage: h.stage === 'accepted' ? 'started' : h.stage, at: h.at, expected_ms: h.expected_ms,
          ...(h.sensors ? { sensors: h.sensors } : {}), ...(h.code ? { failure: `${h.code}: ${h.message ?? ''}` } : {}),
        });
      }
    }
    return { hand, forgotten };
  }

  private handType(motion: string): HandMotion['type'] | null {
    let type = this.handTypes.get(motion);
    if (type !== undefined) return type;
    // The bridge decoded it before sending it; one this page cannot decode (a newer bridge's primitive) is not drawn.
    try { type = decodeMotion(motion).type; } catch { type = null; }
    if (this.handTypes.size >= 512) this.handTypes.clear();
    this.handTypes.set(motion, type);
    return type;
  }

  /** Runs this page started: the run id of each `run` request, once its `ack queued` named it. */
  private bindRuns(): void {
    if (this.sent.size === 0) return;
    for (const e of this.client.log) {
      const plan = this.sent.get(e.id);
      if (!plan) continue;
      if (e.run) { this.runPlans.set(e.run, plan); this.sent.delete(e.id); } else if (e.stage === 'error') this.sent.delete(e.id);
    }
  }

  /**
   * Whether `run` executes `plan`: by the plan identity the bridge reports (planIdentity of the plan it
   * read); from a bridge that reports none, by robots and motion counts (runFits).
   */
  private isPlanOf(plan: LoadedPlan, run: RunStatus): boolean {
    return run.plan ? this.identityOf(plan) === run.plan : runFits(this.tracksOf(plan), run);
  }

  private identityOf(plan: LoadedPlan): string {
    let id = this.identities.get(plan);
    if (id === undefined) { id = planIdentity(plan); this.identities.set(plan, id); }
    return id;
  }

  private tracksOf(plan: LoadedPlan): RobotTrack[] {
    let t = this.trackCache.get(plan);
    if (!t) { t = robotTracks(plan); this.trackCache.set(plan, t); }
    return t;
  }

  private setPlan(plan: LoadedPlan | null): void {
    this.plan = plan;
    this.figures = null;
    this.structureKey = '';
    this.reported.clear();
    this.tracks = plan ? this.tracksOf(plan) : [];
    this.frames = plan ? new RobotFrames(this.description(), plan) : null;
    if (plan) this.planDoc.load({ pitch_mm: plan.pitch_mm ?? 101.6, voxels: plan.target, seed: plan.seed, stations: plan.stations, ...(plan.supports ? { supports: plan.supports } : {}) });
    this.layer.setRobots(plan ? plan.robots.length : 0);
  }

  private draw(): void {
    if (!this.shown) return;
    const f = this.figures, frames = this.frames;
    this.layer.group.visible = f !== null;
    this.animate(f?.animating ?? false);
    this.showStructure(f);
    if (f && frames) {
      this.layer.update(f.robots.map((r) => frames.frame(r.moment)), -1);
      this.layer.setLooks(f.robots.map((r) => ({ state: r.state === 'unknown' || r.state === 'halted' || r.state === 'unconfirmed' ? r.state : 'plain', feet: r.sensors })));
    }
    this.viewer.requestRender();
  }

  /**
   * The plan's seed and the voxels placed, the rest of its target outlined, or without figures the design;
   * rebuilt only when that changes (a rebuild of a large structure costs the page tens of ms).
   */
  private showStructure(f: LiveView | null): void {
    const key = f ? `${f.runId}:${f.placed.size}` : 'design';
    if (key === this.structureKey) return;
    if (!f || this.structureKey === '' || this.structureKey === 'design') this.viewer.setGhost(f ? this.plan!.target : null);
    this.structureKey = key;
    this.scene.show(f ? this.planDoc : null, f?.placed, null);
  }

  /** Keeps drawing every frame while a robot moves (each frame places it at the time now). */
  private animate(on: boolean): void {
    if (on && !this.stopAnim) this.stopAnim = this.viewer.animate(() => this.update());
    else if (!on && this.stopAnim) { this.stopAnim(); this.stopAnim = null; }
  }

  /** True while a run whose plan is known (sent from here or fitting the Simulate tab's) is running or paused. */
  get following(): boolean {
    const s = this.client.run?.state;
    return this.found !== null && (s === 'running' || s === 'paused');
  }

  summary(): LiveSummary {
    const f = this.figures;
    if (!this.plan || !f) return { head: 'no plan to follow: plan or load one in the Simulate tab, then run it from the Drive tab', robots: [] };
    const how = this.found === 'matched' ? ' (started elsewhere; its robots and motion counts fit the Simulate tab\'s plan)'
      : this.found === 'same' ? ' (started elsewhere; the Simulate tab\'s plan, by its identity)' : '';
    const run = this.client.run;
    const head = this.found && run ? `${run.run} ${run.state}${how}` : this.noRun ?? (f.runId ? `${f.runId}: no longer reported` : 'no run');
    return { head, robots: f.robots.map((r) => ({ id: r.id, state: r.state, note: `${r.note} · ${r.done}/${r.total}` })) };
  }

  private summarise(): void {
    const s = this.summary();
    const text = JSON.stringify(s);
    if (text === this.summaryText) return;
    this.summaryText = text;
    for (const l of this.listeners) l();
  }
}
