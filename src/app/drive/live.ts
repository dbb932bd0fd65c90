import { cellKey } from '../doc/document.ts';
import { trackMoment, type ReplayMotion, type ReplayPose, type RobotMoment, type RobotTrack } from '../sim/replay.ts';
import { PRIMITIVES, poseAfter, reachCells, type MotionType } from '../../core/robot/primitives.ts';
import type { LinkStatus, RobotStatus, RunStatus } from '../../core/protocol/index.ts';
import type { RunMotionView } from './bridge-client.ts';

/**
 * The real robots as the bridge reports them, mapped onto a plan: progress (motions done, the motion
 * under way and when it started) → where each robot stands, how far through its motion it is, and which
 * voxels are placed. Pure: no DOM, no three.js, no clock of its own (the caller passes `now`).
 */

/**
 * `moving`: a motion under way, animated from its start; `idle`: standing at the end pose of its last
 * done motion; `halted`: stopped, failed, retrying, blocked or stalled, frozen at the start pose of the
 * motion it did not finish; `unconfirmed`: a move by hand whose end the robot's foot sensors do not
 * confirm (a foot reads no contact), that failed once under way, or that the bridge forgot, drawn where
 * the primitive table puts it but not as if it were there; `unknown`: no live report (not connected,
 * radio down, no run), drawn where it was last known, never as live.
 */
export type LiveState = 'moving' | 'idle' | 'halted' | 'unconfirmed' | 'unknown';

export interface LiveRobot {
  id: string;
  state: LiveState;
  /** What the view says about it: the motion under way, why it halted, why it is unknown. */
  note: string;
  /** Where it is (for `moving`, `u` is how far through the motion). */
  moment: RobotMoment;
  /** Motions done of its plan (as last known, for `unknown`). */
  done: number;
  total: number;
  /** The four foot sensors (back 1, back 2, front 1, front 2) while reported live, else null. */
  sensors: readonly [boolean, boolean, boolean, boolean] | null;
}

/**
 * A primitive sent to a robot by hand (a `motion` request, from any client) as the bridge told it:
 * `started` when the robot accepted it (`at`, client ms; it should take `expected_ms`), then `done` (with
 * the four foot sensors the robot reported at its end, back 1, back 2, front 1, front 2) or `failed` (why).
 * Requests the robot never accepted are not hand motions (it did not make them).
 */
export interface HandMotion {
  robot: string; type: MotionType; stage: 'started' | 'done' | 'failed'; at: number; expected_ms: number;
  sensors?: readonly [boolean, boolean, boolean, boolean]; failure?: string;
}

/** What the bridge client knows now (BridgeClient's fields). */
export interface LiveInput {
  connected: boolean;
  link: LinkStatus | null;
  /** The run being followed, or null (none, or one whose plan is not `tracks`' plan). */
  run: RunStatus | null;
  /** Per robot, the motion of `run` it last reported on. */
  motions: ReadonlyMap<string, RunMotionView>;
  robots: ReadonlyMap<string, Pick<RobotStatus, 'state' | 'sensors'>>;
  /** Why `run` is null, when the caller knows better than "no run" (e.g. another plan's run). */
  noRun?: string;
  /** Primitives sent by hand since the run followed (or since none was), in the order sent. */
  hand?: readonly HandMotion[];
  /** Per robot, how many of its first hand moves since that run the bridge has forgotten (its limit). */
  handForgotten?: ReadonlyMap<string, number>;
}

export interface LiveView {
  /** The run these figures come from: `input.run`'s id, or the previous view's while none is reported. */
  runId: string | null;
  robots: LiveRobot[];
  /** Keys (cellKey) of the target cells whose place motion is reported done. */
  placed: Set<number>;
  /** Reports that do not fit the plan (each one line; stable text, so a caller can show each once). */
  problems: string[];
  /** True while some robot is `moving` (the view must keep drawing). */
  animating: boolean;
}

/**
 * A `started` motion not reported done after twice its expected time plus this long is shown as stalled.
 * The host gives up on it later (docs/protocol.md 1.6); the view stops pretending it moves before that.
 */
export const STALL_GRACE_MS = 2000;

/**
 * Maps what the bridge reports onto the plan's robot tracks (src/app/sim/replay.ts `robotTracks`, the
 * order the bridge runs each robot's motions in). `previous` is the last view made for the same plan:
 * while it is of the same run (or no run is reported), a robot that becomes unknown stays where that
 * view had it last known (greyed), and voxels placed stay placed. Reports that cannot belong to the plan (a motion index beyond a robot's motions, a robot
 * the plan does not have, a motion count that differs) are named in `problems` and ignored.
 */
export function liveView(tracks: readonly RobotTrack[], input: LiveInput, now: number, previous: LiveView | null = null): LiveView {
  const problems: string[] = [];
  const run = input.run;
  // Another run starts from its own figures (a fresh run of the same plan places its voxels again).
  if (run && previous && previous.runId !== run.run) previous = null;
  const byId = new Map(tracks.map((t) => [t.id, t]));
  if (run) {
    for (const r of run.robots) if (!byId.has(r.robot)) problems.push(`${run.run} reports robot ${r.robot}, which the plan in view does not have: ignored`);
  }
  for (const id of input.motions.keys()) if (!byId.has(id)) problems.push(`progress for robot ${id}, which the plan in view does not have: ignored`);
  const common = !input.connected ? 'not connected to the bridge'
    : input.link?.state !== 'open' ? `radio link ${input.link?.state ?? 'state not known yet'}`
      : !run ? input.noRun ?? 'no run reported by the bridge' : '';

  const robots = tracks.map((t, i): LiveRobot => {
    const total = t.motions.length;
    const last = previous?.robots[i]?.id === t.id ? previous.robots[i] : null;
    const unknown = (note: string): LiveRobot => {
      const done = last?.done ?? 0;
      return { id: t.id, state: 'unknown', note, moment: trackMoment(t, done, null), done, total, sensors: null };
    };
    if (common) return unknown(common);
    const rr = run!.robots.find((r) => r.robot === t.id);
    if (!rr) return unknown(`not in ${run!.run}`);
    if (rr.total !== total) {
      problems.push(`${run!.run}: ${t.id} has ${rr.total} motions on the bridge, ${total} in the plan in view: its progress is ignored`);
      return unknown(`${run!.run} is not this plan for ${t.id}`);
    }
    const own = input.robots.get(t.id);
    const sensors = own?.sensors ?? null;
    let done = Math.min(rr.done, total);
    if (rr.done > total) problems.push(`${run!.run}: ${t.id} reports ${rr.done} motions done of ${total}: counted as all`);
    let mv = input.motions.get(t.id) ?? null;
    if (mv && mv.index >= total) {
      problems.push(`${run!.run}: progress for ${t.id} motion ${mv.index}, but it has ${total} motions (0–${total - 1}): ignored`);
      mv = null;
    }
    // Motions run in order, one at a time: a report on motion k means the k before it are done.
    if (mv) done = Math.max(done, mv.stage === 'done' ? mv.index + 1 : mv.index);
    const at = (d: number, state: LiveState, note: string, u: number | null = null): LiveRobot =>
      ({ id: t.id, state, note, moment: trackMoment(t, d, u), done: d, total, sensors });
    const name = (k: number) => `motion ${k} ${t.motions[k]?.m.type ?? ''}`.trim();
    if (own?.state === 'unknown') return { ...unknown('the robot has not answered the bridge since it reconnected'), done, moment: trackMoment(t, done, null) };
    if (rr.stoppedAt) return at(done, 'halted', `stopped at ${name(done)}: ${rr.stoppedAt.message}`);
    if (rr.state === 'stopped' || rr.state === 'blocked') return at(done, 'halted', rr.state);
    if (own?.state === 'STOPPED') return at(done, 'halted', 'emergency-stopped');
    if (mv && mv.index === done && mv.stage === 'failed') return at(done, 'halted', `${name(done)} failed`);
    if (mv && mv.index === done && mv.stage === 'retry') return at(done, 'halted', `${name(done)} failed; retrying`);
    if (mv && mv.index === done && mv.stage === 'started' && done < total) {
      const m = t.motions[done].m;
      // The bridge's expected time (scaled as the robots are); the plan's duration from an older bridge.
      const expected = mv.expected_ms ?? (m.t1 - m.t0) * 1000;
      const elapsed = Math.max(0, now - mv.at);
      if (elapsed > 2 * expected + STALL_GRACE_MS) return at(done, 'halted', `stalled: ${name(done)} not done after ${Math.round(elapsed / 1000)} s (expected ${(expected / 1000).toFixed(1)} s)`);
      return at(done, 'moving', `${name(done)}`, expected > 0 ? Math.min(1, elapsed / expected) : 1);
    }
    return at(done, 'idle', done >= total ? 'all motions done' : run!.state === 'paused' ? 'waiting (run paused)' : 'waiting');
  });

  const placed = new Set(previous?.placed ?? []);
  robots.forEach((r, i) => {
    const t = tracks[i];
    for (let k = 0; k < r.done; k++) {
      const m = t.motions[k].m;
      if (m.type === 'place' && m.cell) placed.add(cellKey(m.cell[0], m.cell[1], m.cell[2]));
    }
  });
  // Hand-sent primitives go on from where the run (or the view) left each robot.
  const live = input.connected && input.link?.state === 'open';
  if (input.hand?.length) {
    robots.forEach((r, i) => {
      const mine = input.hand!.filter((h) => h.robot === r.id);
      if (mine.length && r.state !== 'moving') robots[i] = byHand(r, mine, input.handForgotten?.get(r.id) ?? 0, live, now, placed, problems);
    });
  }
  return { runId: run?.run ?? previous?.runId ?? null, robots, placed, problems, animating: robots.some((r) => r.state === 'moving') };
}

/**
 * A robot after the primitives sent to it by hand: its moves applied to its pose by the primitive table
 * (src/core/robot/primitives.ts `poseAfter`, no world checked: what the robot was told to do), a place
 * putting a voxel into the reach cell ahead on plane (what the Drive tab's place asks for), a pick loading
 * the mount; the one under way animated from when the robot accepted it over the bridge's expected time
 * while the bridge and radio are up. Its state stays the one its reports gave (an unknown robot stays
 * unknown: its pose was never reported, only assumed), except that it is `unconfirmed` from the first move
 * whose end its sensors do not confirm (both feet engaged: all four sensors), that failed under way (it
 * stopped somewhere between; drawn at that move's start), or when the bridge forgot its first moves.
 */
function byHand(r: LiveRobot, hand: readonly HandMotion[], forgotten: number, live: boolean, now: number, placed: Set<number>, problems: string[]): LiveRobot {
  let pose: ReplayPose = r.moment.from, carrying = r.moment.carrying, moved = 0;
  let doubt = forgotten > 0 ? `the bridge forgot its first ${forgotten} hand move${forgotten === 1 ? '' : 's'} (it keeps the latest ones), so where it is is not known` : '';
  for (const h of hand) {
    const kind = PRIMITIVES[h.type].kind;
    const after = kind === 'move' ? poseAfter(pose, h.type) : pose;
    if (typeof after === 'string') { problems.push(`${r.id} ${h.type} by hand: ${after}; not drawn`); continue; }
    const ahead = kind === 'pick' || kind === 'place' ? reachCells(pose)[0] : undefined;
    if (h.stage === 'failed') {
      doubt ||= `${h.type} by hand failed once under way (${h.failure ?? 'no reason given'}): where it stopped is not known`;
      continue;
    }
    if (h.stage === 'started') {
      const elapsed = Math.max(0, now - h.at);
      if (!live) break;
      if (elapsed > 2 * h.expected_ms + STALL_GRACE_MS) {
        return { ...r, state: 'halted', note: `stalled: ${h.type} by hand not done after ${Math.round(elapsed / 1000)} s (expected ${(h.expected_ms / 1000).toFixed(1)} s)`, moment: standing(r, pose, carrying) };
      }
      const motion: ReplayMotion = { robot: r.id, t0: 0, t1: h.expected_ms / 1000, type: h.type, ...(kind === 'move' ? { pose: after } : {}), ...(ahead ? { cell: ahead } : {}) };
      const u = h.expected_ms > 0 ? Math.min(1, elapsed / h.expected_ms) : 1;
      return { ...r, state: 'moving', note: `${h.type} by hand${doubt ? ` (from a pose not confirmed: ${doubt})` : ''}`, moment: { id: r.id, from: pose, to: after, u, motion, index: -1, step: r.done, carrying: carrying || (kind === 'pick' && u >= 0.5) } };
    }
    pose = after; moved++;
    if (kind === 'pick') carrying = true;
    if (kind === 'place' && ahead) { carrying = false; placed.add(cellKey(ahead[0], ahead[1], ahead[2])); }
    const feet = h.sensors ? unseated(h.sensors) : '';
    if (feet) doubt ||= `${h.type} by hand done, but ${feet} (sensors ${h.sensors!.map(Number).join('')}): its end pose is not confirmed`;
  }
  // An unknown robot stays unknown (grey): its pose was assumed before these moves, and says so first.
  if (doubt) return { ...r, ...(r.state === 'unknown' ? { note: `${r.note}; ${doubt}` } : { state: 'unconfirmed', note: doubt }), moment: standing(r, pose, carrying) };
  return moved ? { ...r, note: `${r.note}; then ${moved} primitive${moved === 1 ? '' : 's'} by hand`, moment: standing(r, pose, carrying) } : r;
}

/** What the four foot sensors (back 1, back 2, front 1, front 2) say against both feet engaged, '' when they agree. */
function unseated(s: readonly boolean[]): string {
  return [['back', s[0], s[1]], ['front', s[2], s[3]] as const]
    .filter(([, a, b]) => !(a && b))
    .map(([foot, a, b]) => `its ${foot} foot reads ${a || b ? 'one of its two sensors' : 'no contact'}`)
    .join(' and ');
}

const standing = (r: LiveRobot, pose: ReplayPose, carrying: boolean): RobotMoment =>
  ({ id: r.id, from: pose, to: pose, u: 1, motion: null, index: -1, step: r.done, carrying });

/**
 * Whether a run can be this plan's: the same robots with the same motion counts. Used to follow a run
 * this page did not start (another client's, or one from before a reload) with the plan in view.
 */
export function runFits(tracks: readonly RobotTrack[], run: RunStatus): boolean {
  const counts = new Map(tracks.map((t) => [t.id, t.motions.length]));
  return run.robots.length > 0 && run.robots.every((r) => counts.get(r.robot) === r.total)
    && tracks.every((t) => t.motions.length === 0 || run.robots.some((r) => r.robot === t.id));
}
