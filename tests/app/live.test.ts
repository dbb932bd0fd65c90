import { describe, expect, it } from 'vitest';
import { liveView, runFits, STALL_GRACE_MS, type HandMotion, type LiveInput } from '../../src/app/drive/live.ts';
import { poseAfter, reachCells, type MotionType } from '../../src/core/robot/primitives.ts';
import type { ReplayPose } from '../../src/app/sim/replay.ts';
import { BridgeClient, type RunMotionView, type SocketLike } from '../../src/app/drive/bridge-client.ts';
import { Replay, robotTracks } from '../../src/app/sim/replay.ts';
import { cellKey } from '../../src/app/doc/document.ts';
import { BRIDGE_PROTOCOL, BRIDGE_VERSION, type RunStatus } from '../../src/core/protocol/index.ts';
import { verifyPlan } from '../../src/core/plan/verify.ts';
import { realPlan } from '../bridge/harness.ts';

// A real two-robot plan (beam:3 from default pads), checked by the verifier.
const plan = realPlan('beam:3', 2);
const tracks = robotTracks(plan);
const [R1, R2] = tracks;

const run = (done: [number, number], extra: Partial<RunStatus> = {}, robots: Partial<RunStatus['robots'][number]>[] = []): RunStatus => ({
  run: 'run-1', state: 'running', ...extra,
  robots: tracks.map((t, i) => ({ robot: t.id, done: done[i], total: t.motions.length, state: 'waiting' as const, ...robots[i] })),
});
const input = (r: RunStatus | null, motions: [string, RunMotionView][] = [], over: Partial<LiveInput> = {}): LiveInput => ({
  connected: true, link: { state: 'open', path: 'virtual:2' }, run: r, motions: new Map(motions),
  robots: new Map([['R1', { state: 'READY' as const, sensors: [true, true, false, true] as [boolean, boolean, boolean, boolean] }], ['R2', { state: 'READY' as const }]]),
  ...over,
});
const started = (index: number, at: number, expected_ms = 1000): RunMotionView => ({ index, motion: 'x', stage: 'started', at, expected_ms });
/** Keys of the cells R's first `done` motions place. */
const placedBy = (t: typeof R1, done: number) => t.motions.slice(0, done).filter(({ m }) => m.type === 'place').map(({ m }) => cellKey(m.cell![0], m.cell![1], m.cell![2]));

describe('live view of the robots (progress → poses and voxels)', () => {
  it('is made from a plan the verifier accepts, with motions for both robots and places among them', () => {
    expect(verifyPlan(plan).ok).toBe(true);
    expect(R1.motions.some(({ m }) => m.type === 'place') && R2.motions.some(({ m }) => m.type === 'place')).toBe(true);
  });

  it('stands each waiting robot at the end pose of its last done motion and shows the voxels its done place motions put down', () => {
    const k1 = R1.motions.findIndex(({ m }) => m.type === 'place') + 1, k2 = 3;
    const v = liveView(tracks, input(run([k1, k2])), 0);
    expect(v.robots.map((r) => r.state)).toEqual(['idle', 'idle']);
    expect(v.robots[0].moment.from).toEqual(R1.poseAfter[k1 - 1]);
    expect(v.robots[0].moment.motion).toBeNull();
    expect(v.robots[1].moment.from).toEqual(R2.poseAfter[k2 - 1]);
    expect([...v.placed].sort()).toEqual([...new Set([...placedBy(R1, k1), ...placedBy(R2, k2)])].sort());
    expect(v.placed.size).toBeGreaterThan(0);
    expect(v.problems).toEqual([]);
    expect(v.animating).toBe(false);
  });

  it('puts a robot with no motion done at its start pose, and one with all done at its final pose', () => {
    const v = liveView(tracks, input(run([0, R2.motions.length])), 0);
    expect(v.robots[0].moment.from).toEqual(plan.robots[0].start);
    expect(v.robots[1].moment.from).toEqual(R2.poseAfter.at(-1));
    expect(v.robots[1].note).toBe('all motions done');
  });

  it('animates the motion under way from its reported start time over the time the bridge expects it to take', () => {
    const k = R1.motions.findIndex(({ m }) => m.pose) ;
    const v = liveView(tracks, input(run([k, 0]), [['R1', started(k, 10_000, 2000)]]), 10_500);
    const r = v.robots[0];
    expect(r.state).toBe('moving');
    expect(r.moment.u).toBeCloseTo(0.25);
    expect(r.moment.motion).toBe(R1.motions[k].m);
    expect(r.moment.from).toEqual(k > 0 ? R1.poseAfter[k - 1] : plan.robots[0].start);
    expect(r.moment.to).toEqual(R1.motions[k].m.pose);
    expect(v.animating).toBe(true);
    // Past its expected end and not reported done, it waits at the end of the motion, still under way.
    expect(liveView(tracks, input(run([k, 0]), [['R1', started(k, 10_000, 2000)]]), 13_000).robots[0]).toMatchObject({ state: 'moving', moment: { u: 1 } });
  });

  it('counts a robot as having done every motion before the one it reports on, before the run status says so', () => {
    const v = liveView(tracks, input(run([0, 0]), [['R1', started(4, 0)], ['R2', { index: 2, motion: 'x', stage: 'done', at: 0 }]]), 100);
    expect(v.robots[0].done).toBe(4);
    expect(v.robots[1]).toMatchObject({ state: 'idle', done: 3 });
    expect(v.robots[1].moment.from).toEqual(R2.poseAfter[2]);
  });

  it('matches the replay: k motions done and motion k some way through puts the robot where the replay has it at that moment of motion k', () => {
    const replay = new Replay(plan);
    for (const [i, t] of tracks.entries()) {
      for (let k = 0; k < t.motions.length; k++) {
        const m = t.motions[k].m;
        if (m.t1 <= m.t0) continue;
        const v = liveView(tracks, input(run(i === 0 ? [k, 0] : [0, k]), [[t.id, started(k, 0, 1000)]]), 300);
        const atT = replay.robotsAt(m.t0 + 0.3 * (m.t1 - m.t0))[i];
        expect(v.robots[i].moment).toEqual({ ...atT, u: expect.closeTo(atT.u, 9) });
      }
    }
  });

  it('freezes a robot that stopped at the start pose of the motion it did not finish, and says where and why', () => {
    const r = run([5, 2], { state: 'stopped', reason: 'emergency stop' }, [{ state: 'stopped', stoppedAt: { index: 5, code: 'stopped', message: 'emergency stop' } }, { state: 'stopped', stoppedAt: { index: 2, code: 'stopped', message: 'emergency stop' } }]);
    const v = liveView(tracks, input(r, [['R1', started(5, 0)]]), 200);
    expect(v.robots[0]).toMatchObject({ state: 'halted', done: 5, note: `stopped at motion 5 ${R1.motions[5].m.type}: emergency stop` });
    expect(v.robots[0].moment.motion).toBeNull();
    expect(v.robots[0].moment.from).toEqual(R1.poseAfter[4]);
    expect(v.animating).toBe(false);
  });

  it('freezes a robot whose motion failed or is being retried, and one blocked by another robot', () => {
    const failed = liveView(tracks, input(run([3, 1], {}, [{}, { state: 'blocked' }]), [['R1', { index: 3, motion: 'x', stage: 'retry', at: 0 }]]), 0);
    expect(failed.robots[0]).toMatchObject({ state: 'halted', note: expect.stringMatching(/^motion 3 \w+ failed; retrying$/) });
    expect(failed.robots[0].moment.from).toEqual(R1.poseAfter[2]);
    expect(failed.robots[1]).toMatchObject({ state: 'halted', note: 'blocked' });
  });

  it('shows a started motion not reported done after twice its expected time and the grace as stalled, frozen at its start pose', () => {
    const at = (now: number) => liveView(tracks, input(run([2, 0]), [['R1', started(2, 0, 1000)]]), now).robots[0];
    expect(at(2000 + STALL_GRACE_MS - 1).state).toBe('moving');
    const r = at(2000 + STALL_GRACE_MS + 1);
    expect(r).toMatchObject({ state: 'halted', note: expect.stringMatching(/^stalled: motion 2 \w+ not done after 4 s \(expected 1\.0 s\)$/) });
    expect(r.moment.motion).toBeNull();
    expect(r.moment.from).toEqual(R1.poseAfter[1]);
  });

  it('shows a robot that reports itself emergency-stopped as halted even while the run status has not caught up', () => {
    const i = input(run([2, 0]));
    (i.robots as Map<string, { state: 'STOPPED' }>).set('R2', { state: 'STOPPED' });
    expect(liveView(tracks, i, 0).robots[1]).toMatchObject({ state: 'halted', note: 'emergency-stopped' });
  });

  it('makes every robot unknown when the connection is lost, the radio is down or no run is reported, where it was last known and with the voxels it placed', () => {
    const k1 = R1.motions.findIndex(({ m }) => m.type === 'place') + 1;
    const before = liveView(tracks, input(run([k1, 4]), [['R2', started(4, 0)]]), 100);
    expect(before.robots[1].state).toBe('moving');
    const cases: [Partial<LiveInput>, string][] = [
      [{ connected: false, run: null, motions: new Map() }, 'not connected to the bridge'],
      [{ link: { state: 'reconnecting', path: '/dev/ttyUSB0' } }, 'radio link reconnecting'],
      [{ link: null }, 'radio link state not known yet'],
      [{ run: null, motions: new Map() }, 'no run reported by the bridge'],
    ];
    for (const [over, note] of cases) {
      const v = liveView(tracks, { ...input(run([k1, 4])), ...over }, 200, before);
      expect(v.robots.map((r) => r.state)).toEqual(['unknown', 'unknown']);
      expect(v.robots.every((r) => r.note === note && r.sensors === null)).toBe(true);
      // R2 was moving: it is shown at the start pose of that motion, not half way as if live.
      expect(v.robots[1].moment).toMatchObject({ motion: null, from: R2.poseAfter[3] });
      expect(v.robots[0].moment.from).toEqual(R1.poseAfter[k1 - 1]);
      expect([...v.placed]).toEqual([...before.placed]);
      expect(v.runId).toBe('run-1');
      expect(v.animating).toBe(false);
    }
  });

  it('reports the four foot sensors of a robot while it is live', () => {
    const v = liveView(tracks, input(run([0, 0])), 0);
    expect(v.robots[0].sensors).toEqual([true, true, false, true]);
    expect(v.robots[1].sensors).toBeNull();
  });

  it('names a progress index beyond a robot\'s motions, a robot the plan lacks and a done count beyond the total as problems, and ignores them', () => {
    const total = R1.motions.length;
    const r = run([2, 0]);
    r.robots.push({ robot: 'R9', done: 0, total: 3, state: 'waiting' });
    r.robots[1].done = R2.motions.length + 5;
    const v = liveView(tracks, input(r, [['R1', started(total + 3, 0)], ['R7', started(0, 0)]]), 100);
    expect(v.problems).toEqual([
      'run-1 reports robot R9, which the plan in view does not have: ignored',
      'progress for robot R7, which the plan in view does not have: ignored',
      `run-1: progress for R1 motion ${total + 3}, but it has ${total} motions (0–${total - 1}): ignored`,
      `run-1: R2 reports ${R2.motions.length + 5} motions done of ${R2.motions.length}: counted as all`,
    ]);
    expect(v.robots[0]).toMatchObject({ state: 'idle', done: 2 });
    expect(v.robots[1]).toMatchObject({ done: R2.motions.length });
  });

  it('makes a robot whose motion count on the bridge differs from the plan\'s unknown, naming it as a problem', () => {
    const r = run([1, 1]);
    r.robots[0].total += 1;
    const v = liveView(tracks, input(r), 0);
    expect(v.robots[0].state).toBe('unknown');
    expect(v.robots[1].state).toBe('idle');
    expect(v.problems).toEqual([`run-1: R1 has ${R1.motions.length + 1} motions on the bridge, ${R1.motions.length} in the plan in view: its progress is ignored`]);
  });

  it('starts a fresh run of the same plan from its own figures: the voxels of the run before are not kept', () => {
    const first = liveView(tracks, input(run([R1.motions.length, R2.motions.length])), 0);
    expect(first.placed.size).toBe(plan.target.length);
    const again = liveView(tracks, input({ ...run([0, 0]), run: 'run-2' }), 0, first);
    expect(again.placed.size).toBe(0);
    expect(again.runId).toBe('run-2');
  });

  it('takes a run as this plan\'s only when its robots and their motion counts are the plan\'s', () => {
    expect(runFits(tracks, run([0, 0]))).toBe(true);
    const other = run([0, 0]);
    other.robots[1].total -= 1;
    expect(runFits(tracks, other)).toBe(false);
    expect(runFits(tracks, { ...run([0, 0]), robots: run([0, 0]).robots.slice(0, 1) })).toBe(false);
    expect(runFits(tracks, { ...run([0, 0]), robots: [] })).toBe(false);
  });
});

describe('primitives sent by hand in the live view', () => {
  const hand = (over: Partial<HandMotion>[]): HandMotion[] => over.map((o) => ({ robot: 'R1', type: 'step_forward', stage: 'done', at: 0, expected_ms: 1000, ...o }));
  // R1 standing where the run left it: all its motions done.
  const end = R1.poseAfter.at(-1)!;
  const all = run([R1.motions.length, R2.motions.length]);

  it('moves a robot by the primitive table from where the run left it: under way from when the robot accepted it, then standing at its end pose', () => {
    const after = poseAfter(end, 'turn_90') as ReplayPose;
    expect(typeof after).toBe('object');
    const moving = liveView(tracks, input(all, [], { hand: hand([{ type: 'turn_90', stage: 'started', at: 10_000, expected_ms: 2000 }]) }), 10_500);
    expect(moving.robots[0]).toMatchObject({ state: 'moving', note: 'turn_90 by hand', moment: { from: end, to: after, u: 0.25 } });
    expect(moving.robots[0].moment.motion).toMatchObject({ type: 'turn_90', pose: after });
    expect(moving.animating).toBe(true);
    // R2 got nothing by hand: as the run left it.
    expect(moving.robots[1].moment.from).toEqual(R2.poseAfter.at(-1));
    const done = liveView(tracks, input(all, [], { hand: hand([{ type: 'turn_90' }]) }), 20_000);
    expect(done.robots[0]).toMatchObject({ state: 'idle', moment: { from: after, to: after, motion: null } });
    expect(done.robots[0].note).toBe('all motions done; then 1 primitive by hand');
    expect(done.animating).toBe(false);
  });

  it('applies hand moves one after the other, as the planner\'s own moves do (each plan move from the pose before ends where the plan says)', () => {
    // The table is the planner's: every move of the real plan, applied by hand to its pose before, lands on the plan's pose after.
    for (const t of tracks) {
      t.motions.forEach(({ m }, k) => {
        if (!m.pose) return;
        expect(poseAfter(k > 0 ? t.poseAfter[k - 1] : t.start, m.type as MotionType)).toEqual(m.pose);
      });
    }
    const two = liveView(tracks, input(all, [], { hand: hand([{ type: 'turn_90' }, { type: 'turn_270' }]) }), 0);
    expect(two.robots[0].moment.from).toEqual(end);
  });

  it('puts down the voxel of a place by hand in the reach cell ahead on plane, and carries the voxel of a pick', () => {
    // Before the run's first motion: nothing is placed yet.
    const none = run([0, 0]);
    const ahead = reachCells(R1.start)[0];
    const carried = liveView(tracks, input(none, [], { hand: hand([{ type: 'pick' }]) }), 0);
    expect(carried.robots[0].moment.carrying).toBe(true);
    const placing = liveView(tracks, input(none, [], { hand: hand([{ type: 'pick' }, { type: 'place', stage: 'started', at: 0 }]) }), 500);
    expect(placing.robots[0].moment.motion).toMatchObject({ type: 'place', cell: ahead });
    expect(placing.placed.size).toBe(0);
    const placed = liveView(tracks, input(none, [], { hand: hand([{ type: 'pick' }, { type: 'place' }]) }), 0);
    expect([...placed.placed]).toEqual([cellKey(...ahead)]);
    expect(placed.robots[0].moment.carrying).toBe(false);
  });

  it('does not animate a hand motion while the bridge or the radio is down, but keeps the robot where its done hand moves took it, unknown', () => {
    const after = poseAfter(end, 'turn_90') as ReplayPose;
    const list = hand([{ type: 'turn_90' }, { type: 'turn_270', stage: 'started', at: 0 }]);
    const previous = liveView(tracks, input(all), 0);
    for (const over of [{ connected: false }, { link: { state: 'reconnecting' as const, path: 'v' } }]) {
      const v = liveView(tracks, input(null, [], { ...over, hand: list }), 100, previous);
      expect(v.robots[0].state).toBe('unknown');
      expect(v.robots[0].moment).toMatchObject({ from: after, motion: null });
      expect(v.animating).toBe(false);
    }
  });

  it('draws a robot whose hand move ends with a foot reading no contact as unconfirmed at the end pose, naming the foot, and keeps it so through later moves', () => {
    const turned = poseAfter(end, 'turn_90') as ReplayPose;
    const off = [true, true, false, false] as const;
    const v = liveView(tracks, input(all, [], { hand: hand([{ type: 'turn_90', sensors: off }]) }), 0);
    expect(v.robots[0]).toMatchObject({ state: 'unconfirmed', moment: { from: turned, to: turned, motion: null } });
    expect(v.robots[0].note).toBe('turn_90 by hand done, but its front foot reads no contact (sensors 1100): its end pose is not confirmed');
    // One sensor of two is not both feet engaged either; all four engaged is confirmed.
    const half = liveView(tracks, input(all, [], { hand: hand([{ type: 'turn_90', sensors: [false, true, true, true] }]) }), 0);
    expect(half.robots[0].note).toMatch(/^turn_90 by hand done, but its back foot reads one of its two sensors \(sensors 0111\)/);
    const good = liveView(tracks, input(all, [], { hand: hand([{ type: 'turn_90', sensors: [true, true, true, true] }]) }), 0);
    expect(good.robots[0]).toMatchObject({ state: 'idle', note: 'all motions done; then 1 primitive by hand' });
    // A later good move does not make the pose confirmed again: it started from one that was not.
    const later = liveView(tracks, input(all, [], { hand: hand([{ type: 'turn_90', sensors: off }, { type: 'turn_270', sensors: [true, true, true, true] }]) }), 0);
    expect(later.robots[0]).toMatchObject({ state: 'unconfirmed', moment: { from: end } });
    expect(later.robots[0].note).toMatch(/^turn_90 by hand done, but its front foot reads no contact/);
    // R2, told nothing, is as the run left it.
    expect(later.robots[1].state).toBe('idle');
  });

  it('draws a robot whose hand move failed once under way as unconfirmed at that move\'s start, and one whose first moves the bridge forgot as unconfirmed', () => {
    const v = liveView(tracks, input(all, [], { hand: hand([{ type: 'step_forward', stage: 'failed', failure: 'seat: a foot did not seat' }]) }), 0);
    expect(v.robots[0]).toMatchObject({ state: 'unconfirmed', moment: { from: end, to: end } });
    expect(v.robots[0].note).toBe('step_forward by hand failed once under way (seat: a foot did not seat): where it stopped is not known');
    const forgot = liveView(tracks, input(all, [], { hand: hand([{ type: 'turn_90' }]), handForgotten: new Map([['R1', 3]]) }), 0);
    expect(forgot.robots[0]).toMatchObject({ state: 'unconfirmed', note: 'the bridge forgot its first 3 hand moves (it keeps the latest ones), so where it is is not known' });
    // A robot that is unknown anyway stays unknown (grey), the doubt said after why.
    const unknown = liveView(tracks, input(null, [], { hand: hand([{ type: 'turn_90', sensors: [true, true, false, false] }]) }), 0);
    expect(unknown.robots[0].state).toBe('unknown');
    expect(unknown.robots[0].note).toMatch(/^no run reported by the bridge; turn_90 by hand done, but its front foot reads no contact/);
  });

  it('shows a hand motion not done after twice its expected time and the grace as stalled, at its start pose', () => {
    const v = liveView(tracks, input(all, [], { hand: hand([{ type: 'turn_90', stage: 'started', at: 0, expected_ms: 1000 }]) }), 2000 + STALL_GRACE_MS + 1);
    expect(v.robots[0]).toMatchObject({ state: 'halted', moment: { from: end, motion: null } });
    expect(v.robots[0].note).toMatch(/^stalled: turn_90 by hand not done after \d+ s \(expected 1.0 s\)$/);
  });
});

describe('the bridge client keeps what the live view needs', () => {
  class FakeSocket implements SocketLike {
    readyState = 1;
    sent: { op: string; id: number }[] = [];
    onopen: (() => void) | null = null;
    onclose: ((e: { code: number; reason: string }) => void) | null = null;
    onerror: (() => void) | null = null;
    onmessage: ((e: { data: unknown }) => void) | null = null;
    send(text: string) { this.sent.push(JSON.parse(text)); }
    close() {}
    serve(m: unknown) { this.onmessage?.({ data: JSON.stringify(m) }); }
  }
  function connected(clock: { t: number }) {
    const sock = new FakeSocket();
    const c = new BridgeClient(() => sock, () => clock.t);
    c.connect('ws://127.0.0.1:1/ws');
    sock.onopen?.();
    sock.serve({ op: 'hello', protocol: BRIDGE_PROTOCOL, version: BRIDGE_VERSION, server: 't', capabilities: [], limits: { maxMessageBytes: 1 << 20, maxQueue: 64 }, link: { state: 'open', path: 'v' }, robots: [{ robot: 'R1', state: 'READY', seq: 0 }, { robot: 'R2', state: 'READY', seq: 0 }] });
    sock.serve({ op: 'ack', id: sock.sent[0].id, stage: 'done' });
    return { c, sock };
  }

  it('takes the motion in flight a status names as started elapsed_ms before it came, and keeps its own start of a motion it saw start', () => {
    const clock = { t: 50_000 };
    const { c, sock } = connected(clock);
    const status = run([3, 1], {}, [{ state: 'running', current: { index: 3, motion: 'SF:d=10000', elapsed_ms: 400, expected_ms: 1000 } }]);
    sock.serve({ op: 'status', id: 99, link: { state: 'open', path: 'v' }, robots: [], run: status });
    expect(c.runMotions.get('R1')).toEqual({ index: 3, motion: 'SF:d=10000', stage: 'started', at: 49_600, expected_ms: 1000 });
    const v = liveView(tracks, { connected: true, link: c.link, run: c.run, motions: c.runMotions, robots: c.robots }, clock.t);
    expect(v.robots[0]).toMatchObject({ state: 'moving', done: 3, moment: { u: expect.closeTo(0.4, 9) } });
    // A later run event naming the same motion (elapsed counted from the bridge's own clock) keeps the start already known.
    clock.t = 50_300;
    sock.serve({ op: 'run', seq: 1, ...run([3, 1], {}, [{ state: 'running', current: { index: 3, motion: 'SF:d=10000', elapsed_ms: 900, expected_ms: 1000 } }]) });
    expect(c.runMotions.get('R1')!.at).toBe(49_600);
    // A progress event stamps the client's time and the bridge's expectation.
    sock.serve({ op: 'progress', seq: 1, run: 'run-1', robot: 'R2', index: 1, motion: 'TL:d=10000', stage: 'started', expected_ms: 500 });
    expect(c.runMotions.get('R2')).toEqual({ index: 1, motion: 'TL:d=10000', stage: 'started', at: 50_300, expected_ms: 500 });
    c.disconnect();
  });

  it('keeps every client\'s hand moves as the bridge tells them: accepted by the client\'s clock, then done with the sensors; a status replaces them, a move in flight accepted elapsed_ms before it came', () => {
    const clock = { t: 1000 };
    const { c, sock } = connected(clock);
    const move = { robot: 'R1', after: 'run-1', index: 0, motion: 'SF:d=10000', expected_ms: 500 };
    sock.serve({ op: 'hand', seq: 1, ...move, stage: 'accepted' });
    clock.t = 1700;
    sock.serve({ op: 'hand', seq: 2, ...move, stage: 'done', sensors: [true, true, false, false] });
    expect(c.hand.get('R1')).toEqual({ after: 'run-1', dropped: 0, moves: [{ index: 0, motion: 'SF:d=10000', stage: 'done', at: 1000, expected_ms: 500, sensors: [true, true, false, false] }] });
    // A late outcome of a move from before another run does not start a list; the first move since that run does.
    sock.serve({ op: 'hand', seq: 3, ...move, after: 'run-0', stage: 'failed', code: 'seat', message: 'x' });
    expect(c.hand.get('R1')!.after).toBe('run-1');
    sock.serve({ op: 'hand', seq: 4, ...move, after: 'run-2', stage: 'accepted' });
    expect(c.hand.get('R1')).toMatchObject({ after: 'run-2', moves: [{ index: 0, stage: 'accepted', at: 1700 }] });
    // A status (a reconnect, a reload) gives each robot's list as the bridge keeps it.
    sock.serve({
      op: 'status', id: 98, link: { state: 'open', path: 'v' }, robots: [], run: null,
      hand: [{ robot: 'R2', after: null, dropped: 4, moves: [{ index: 4, motion: 'TL:d=10000', stage: 'accepted', expected_ms: 900, elapsed_ms: 300 }] }],
    });
    expect([...c.hand.keys()]).toEqual(['R2']);
    expect(c.hand.get('R2')).toEqual({ after: null, dropped: 4, moves: [{ index: 4, motion: 'TL:d=10000', stage: 'accepted', expected_ms: 900, at: 1400 }] });
    expect(c.problems).toEqual([]);
    c.disconnect();
  });

  it('ignores a message whose op it does not know (a newer bridge\'s event) without a problem line, and still names a malformed known one', () => {
    const { c, sock } = connected({ t: 0 });
    sock.serve({ op: 'weather', seq: 1, rain: true });
    expect(c.problems).toEqual([]);
    sock.serve({ op: 'hand', seq: 1, robot: 'R1' });
    expect(c.problems).toEqual([expect.stringMatching(/^bad message from the server \(bad_message\)/)]);
    c.disconnect();
  });

  it('notes the run id a run request started in its log entry', () => {
    const { c, sock } = connected({ t: 0 });
    const id = c.request({ op: 'run', plan: {} }, 'run');
    sock.serve({ op: 'ack', id, stage: 'queued', run: 'run-7' });
    expect(c.log.at(-1)).toMatchObject({ id, stage: 'queued', run: 'run-7' });
    c.disconnect();
  });
});

describe('the robot models of the live view', () => {
  it('draw an unknown robot grey, a halted one in its colour with a red glow and a red ring, and each foot by its two tactile sensors', async () => {
    const { RobotLayer, FOOT_HALF, FOOT_OPEN, FOOT_SEATED, UNKNOWN_GREY } = await import('../../src/app/viewer/robots.ts');
    const layer = new RobotLayer();
    layer.setRobots(3);
    layer.setLooks([
      { state: 'plain', feet: [true, true, true, false] },
      { state: 'halted', feet: [false, false, true, true] },
      { state: 'unknown', feet: [true, true, true, true] },
    ]);
    const [a, b, c] = layer.snapshot();
    expect(a.feet).toEqual([FOOT_SEATED, FOOT_HALF]);
    expect(b).toMatchObject({ state: 'halted', feet: [FOOT_OPEN, FOOT_SEATED] });
    expect(b.body).not.toBe(a.body); // each robot keeps its own colour
    expect(b.glow).not.toBe(0);
    expect(b.ring).toBe(true);
    expect([a.glow, c.glow, a.ring, c.ring]).toEqual([0, 0, false, false]);
    // Unknown: grey body, and feet like it (sensors heard before are not live).
    expect(c).toMatchObject({ state: 'unknown', body: UNKNOWN_GREY, feet: [UNKNOWN_GREY, UNKNOWN_GREY] });
    // Without sensors (the replay) the feet are the body's colour.
    layer.setLooks([{ state: 'plain', feet: null }]);
    expect(layer.snapshot()[0].feet).toEqual([a.body, a.body]);
  });

  it('draw a robot whose hand move its sensors do not confirm amber with an amber ring, its feet by their sensors, and a halted one after it with a red ring again', async () => {
    const { RobotLayer, FOOT_OPEN, FOOT_SEATED, UNCONFIRMED_AMBER } = await import('../../src/app/viewer/robots.ts');
    const layer = new RobotLayer();
    layer.setRobots(2);
    layer.setLooks([{ state: 'unconfirmed', feet: [true, true, false, false] }, { state: 'plain', feet: null }]);
    const [a, b] = layer.snapshot();
    expect(a).toMatchObject({ state: 'unconfirmed', body: UNCONFIRMED_AMBER, ring: true, ringColour: UNCONFIRMED_AMBER, glow: 0, feet: [FOOT_SEATED, FOOT_OPEN] });
    expect(b.body).not.toBe(UNCONFIRMED_AMBER);
    layer.setLooks([{ state: 'halted', feet: null }]);
    expect(layer.snapshot()[0]).toMatchObject({ ring: true, ringColour: FOOT_OPEN });
  });
});
