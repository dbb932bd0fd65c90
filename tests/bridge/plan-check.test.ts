// The bridge checks run plans in a worker thread: while a large plan (2 MB, 14 000 motions) is being read
// and verified, other requests and other clients are answered at once.
import { statSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { Bridge, type BridgeOptions } from '../../server/bridge.ts';
import { memoryLinkPair } from '../../server/link.ts';
import { defaultMotionModel } from '../../server/motion-model.ts';
import { readPlanMotions } from '../../server/plan-motions.ts';
import { VirtualRadio, type ExecutedMotion } from '../../server/virtual-robot.ts';
import type { ServerMessage } from '../../src/core/protocol/messages.ts';
import { paddedPlan, realPlan, robotsKnown, sendFrameFrom, tempDir, threadTimes, until, writeRunFrame, type TestClient } from './harness.ts';
import { client, deferrals, expectExactlyOnce, rig } from './rig.ts';

const defer = deferrals();

/**
 * A reply to another client's request during a check must come within this bound, ms, not counting the
 * time this thread (bridge and clients both) waited for a core (`timed`). Measured at load 11-19 on 2
 * cores: replies took 2-66 ms of wall time, of which 0-52 ms waiting for a core and at most 7.6 ms on
 * it (the check thread's start, `new Worker`, runs on this thread first); one at 105 ms failed a
 * wall-time bound at load 10-14 with no work of ours behind it. A reply that waited for the verifier
 * would be idle here, not waiting for a core, and still counted, as `checker.pending` also shows.
 */
const PROMPT_MS = 100;

/** Two in-process virtual robots whose 10 s motions take 20 ms, and two greeted clients. */
async function setup(extra: Partial<BridgeOptions> = {}): Promise<{ bridge: Bridge; a: TestClient; b: TestClient; executed: ExecutedMotion[] }> {
  const executed: ExecutedMotion[] = [];
  const pair = memoryLinkPair();
  const radio = new VirtualRadio(pair.robots, ['R1', 'R2'], { model: defaultMotionModel, timeScale: 0.002, onExecuted: (e) => executed.push(e) });
  const bridge = new Bridge({ link: pair.host, radio: { ackTimeoutMs: 40, expectedMs: (m) => defaultMotionModel.durationS(m) * 2 }, ...extra });
  await bridge.start();
  defer(async () => { radio.dispose(); await bridge.close(); });
  await robotsKnown(bridge, ['R1', 'R2']);
  return { bridge, a: await client(defer, bridge.urls.ws), b: await client(defer, bridge.urls.ws), executed };
}

/**
 * Sends a request and resolves with its final reply and how long it took, ms, less the time this thread
 * spent waiting for a core meanwhile (the machine's load, not our code; wall time where
 * /proc/thread-self/schedstat is not there).
 */
async function timed(c: TestClient, msg: Record<string, unknown>): Promise<{ reply: ServerMessage; ms: number }> {
  const t = performance.now(), before = threadTimes();
  const reply = await c.request(msg);
  const after = threadTimes();
  return { reply, ms: performance.now() - t - (before && after ? after.waitMs - before.waitMs : 0) };
}

/** Posts a run of `plan` from `c` and waits until the bridge has handed it to the checker. */
async function checking(bridge: Bridge, c: TestClient, plan: unknown): Promise<string> {
  const id = c.post({ op: 'run', plan });
  await until('the plan check to start', 10_000, () => bridge.checker.pending === 1);
  return id;
}

// A padded plan, not cube:9 (15 000 motions too): planning that took 12-40 s of a 30 s test's time.
const big = () => paddedPlan(2_000_000);

/** A plan frame just under the bridge's default limit (8 MiB), in bytes. */
const LIMIT_BYTES = 8 << 20;

describe('plan checks off the event loop', () => {
  it('answers another client\'s status, ping and emergency stop at once while a large plan is checked, and the stop keeps the run from starting', async () => {
    const { bridge, a, b, executed } = await setup();
    const runId = await checking(bridge, a, big());
    const status = await timed(b, { op: 'status' });
    const ping = await timed(b, { op: 'ping' });
    // Still checking when the replies arrived: they did not wait for the verifier.
    expect(bridge.checker.pending).toBe(1);
    expect(status.reply).toMatchObject({ op: 'status', run: null });
    expect(status.ms).toBeLessThan(PROMPT_MS);
    expect(ping.ms).toBeLessThan(PROMPT_MS);
    const stop = await timed(b, { op: 'estop' });
    expect(stop.reply).toMatchObject({ op: 'ack', stage: 'done' });
    expect(stop.ms).toBeLessThan(PROMPT_MS);
    await a.waitFor('the run\'s reply', (m) => 'id' in m && m.id === runId);
    expect(a.repliesTo(runId)).toEqual([{ op: 'error', id: runId, code: 'stopped', message: expect.stringMatching(/being checked; the run will not start/) }]);
    // The dropped check's thread is ended, not left verifying.
    await until('the check thread to end', 5000, () => bridge.checker.threads === 0);
    expect(a.messages.filter((m) => m.op === 'progress')).toEqual([]);
    expect(executed).toEqual([]);
    expect(await a.request({ op: 'status' })).toMatchObject({ op: 'status', run: null });
  });

  it('drops a small plan\'s check at once on an emergency stop, before any of its motions is sent', async () => {
    const { bridge, a, b, executed } = await setup();
    // A small frame is parsed on the event loop, so its request id is known and its check can be ended now.
    const runId = await checking(bridge, a, realPlan('beam:3', 2));
    expect(await b.request({ op: 'estop' })).toMatchObject({ op: 'ack', stage: 'done' });
    expect(a.repliesTo(runId)).toEqual([{ op: 'error', id: runId, code: 'stopped', message: expect.stringMatching(/being checked/) }]);
    expect(bridge.checker.pending).toBe(0);
    await until('the check thread to end', 5000, () => bridge.checker.threads === 0);
    expect(executed).toEqual([]);
  });

  it('answers a large frame that is not a valid request with its error and request id', async () => {
    const { a } = await setup();
    const reply = await a.request({ op: 'status', pad: 'x'.repeat(200_000) });
    expect(reply).toMatchObject({ op: 'error', code: 'bad_message', message: expect.stringMatching(/^status: /) });
    expect(await a.request({ op: 'ping' })).toMatchObject({ op: 'pong' });
  });

  it('keeps one client\'s replies in order: a pause sent during its check pauses the run, its status is answered at once, a second run is refused', async () => {
    const { bridge, a } = await setup();
    const runId = await checking(bridge, a, big());
    const pauseId = a.post({ op: 'pause' });
    expect(await a.request({ op: 'run', plan: realPlan('beam:3', 2) })).toMatchObject({ op: 'error', code: 'run_active', message: expect.stringMatching(/still being checked/) });
    expect(await a.request({ op: 'status' })).toMatchObject({ op: 'status', run: null });
    expect(bridge.checker.pending).toBe(1);
    await a.waitFor('the pause ack', (m) => 'id' in m && m.id === pauseId);
    const order = a.messages.flatMap((m) => ('id' in m && (m.id === runId || m.id === pauseId) ? [[m.id === runId ? 'run' : 'pause', m.op === 'ack' ? m.stage : m.op]] : []));
    expect(order).toEqual([['run', 'queued'], ['pause', 'done']]);
    const status = await a.request({ op: 'status' });
    expect(status.op === 'status' && status.run?.state).toBe('paused');
  });

  it('refuses a large plan the verifier rejects with the same one-line error, answering another client meanwhile', async () => {
    const { bridge, a, b, executed } = await setup();
    const base = big();
    const lastPlace = base.motions.map((m) => m.type).lastIndexOf('place');
    const broken = { ...base, motions: base.motions.filter((_, i) => i !== lastPlace) };
    const direct = readPlanMotions(broken);
    if (direct.ok) throw new Error('the broken plan passed');
    const runId = await checking(bridge, a, broken);
    const status = await timed(b, { op: 'status' });
    expect(bridge.checker.pending).toBe(1);
    expect(status.ms).toBeLessThan(PROMPT_MS);
    await a.waitFor('the run\'s reply', (m) => 'id' in m && m.id === runId);
    expect(a.repliesTo(runId)).toEqual([{ op: 'error', id: runId, code: 'bad_plan', message: direct.message }]);
    expect(direct.message).toMatch(/^plan is not valid: rule 6/);
    expect(executed).toEqual([]);
  });

  it('drops the check of a client that disconnects, ends idle threads, and checks the next plan in a fresh thread', async () => {
    const { bridge, a, b, executed } = await setup({ planCheck: { idleMs: 100 } });
    await checking(bridge, a, big());
    expect(bridge.checker.threads).toBe(1);
    a.close();
    await until('the dropped check and its thread to go', 5000, () => bridge.checker.pending === 0 && bridge.checker.threads === 0);
    const plan = realPlan('beam:3', 2);
    expect(await b.request({ op: 'run', plan })).toMatchObject({ op: 'ack', stage: 'done' });
    expectExactlyOnce(executed, plan);
    await until('the idle thread to end', 5000, () => bridge.checker.threads === 0);
  });

  it('fails the run whose check thread dies (out of memory) with one line, and checks the next plan in a fresh thread', async () => {
    const { bridge, a, executed } = await setup({ planCheck: { memoryMb: 16, idleMs: 100 } });
    expect(await a.request({ op: 'run', plan: big() })).toEqual({ op: 'error', id: expect.anything(), code: 'internal', message: expect.stringMatching(/^the plan check's worker thread crashed: .*memory limit/) });
    const plan = realPlan('beam:3', 2);
    expect(await a.request({ op: 'run', plan })).toMatchObject({ op: 'ack', stage: 'done' });
    expectExactlyOnce(executed, plan);
    await until('the idle thread to end', 5000, () => bridge.checker.threads === 0);
  });

  it('over the serial line, sends the robot process no motion of a plan stopped during its check, then runs the next plan', async () => {
    const { bridge, robots } = await rig(defer, []);
    const a = await client(defer, bridge.urls.ws);
    const b = await client(defer, bridge.urls.ws);
    const runId = await checking(bridge, a, big());
    expect(await b.request({ op: 'estop' })).toMatchObject({ op: 'ack', stage: 'done' });
    expect(await a.waitFor('the run\'s reply', (m) => 'id' in m && m.id === runId)).toMatchObject({ op: 'error', code: 'stopped' });
    expect(await b.request({ op: 'release' })).toMatchObject({ op: 'ack', stage: 'done' });
    const plan = realPlan('beam:3', 2);
    expect(await b.request({ op: 'run', plan })).toMatchObject({ op: 'ack', stage: 'done' });
    // The robots executed the second plan exactly, and nothing of the first.
    expectExactlyOnce(robots.executed(), plan);
    expect(robots.executed().filter((e) => e.outcome === 'done')).toHaveLength(plan.motions.length);
  });

  it('keeps answering another client while an 8 MiB plan is taken, checked and started: no turn of its loop takes more than ws needs to reassemble the frame', async () => {
    const { bridge, b } = await setup();
    const t = tempDir();
    defer(t.cleanup);
    const file = join(t.dir, 'run.json');
    writeRunFrame(file, 'big', paddedPlan(LIMIT_BYTES - 200_000));
    expect(statSync(file).size).toBeGreaterThan(LIMIT_BYTES - 400_000);
    expect(statSync(file).size).toBeLessThanOrEqual(LIMIT_BYTES);
    // The loop's longest turn: this thread's time on a core between two ticks of a 1 ms timer. On a loaded
    // machine a stall's wall time is mostly the thread waiting for a core; its time on a core is the work
    // the loop was held by (wall time where /proc/thread-self/schedstat is not there).
    let last = threadTimes();
    let lastAt = performance.now();
    let longestMs = 0;
    const ticker = setInterval(() => {
      const now = threadTimes();
      const at = performance.now();
      longestMs = Math.max(longestMs, now && last ? now.cpuMs - last.cpuMs : at - lastAt);
      last = now;
      lastAt = at;
    }, 1);
    defer(() => clearInterval(ticker));
    // What no bridge on ws avoids: ws copies a frame that came in many reads into one new buffer, and a new
    // 8 MiB buffer's first touch costs this machine 20-35 ms in page faults (a few ms elsewhere).
    const before = threadTimes();
    const freshAt = performance.now();
    Buffer.allocUnsafeSlow(LIMIT_BYTES).fill(1);
    const freshMs = before ? threadTimes()!.cpuMs - before.cpuMs : performance.now() - freshAt;
    const sender = sendFrameFrom(bridge.urls.ws, file);
    defer(() => sender.stop());
    let answered = 0;
    const deadline = Date.now() + 60_000;
    while (sender.running() && Date.now() < deadline) {
      expect(await b.request({ op: 'status' })).toMatchObject({ op: 'status' });
      answered++;
      await new Promise((r) => setTimeout(r, 10));
    }
    expect(sender.error()).toBe('');
    expect(sender.reply()).toMatchObject({ op: 'ack', id: 'big', stage: 'queued', run: expect.any(String) });
    expect(await b.request({ op: 'estop' })).toMatchObject({ op: 'ack', stage: 'done' });
    // The take-and-check lasted long enough for the other client to be answered many times meanwhile.
    expect(answered).toBeGreaterThan(20);
    // Before the worker took the frame's own bytes and gave back packed motions, the loop copied the frame,
    // unmasked it in JavaScript and cloned 56 000 motion strings: turns of 75-100 ms here, fresh 25-30.
    // Since then 38-54 ms in full-suite runs (a garbage collection can land in the turn), so the margin
    // is 35 ms: it still fails the old loop's 75 ms and more.
    expect(longestMs).toBeLessThan(freshMs + 35);
  });

  it('refuses a run with busy when the checks waiting are at their limit', async () => {
    const { bridge, a, b } = await setup({ planCheck: { maxPending: 1 } });
    await checking(bridge, a, big());
    expect(await b.request({ op: 'run', plan: realPlan('beam:3', 2) })).toMatchObject({ op: 'error', code: 'busy', message: expect.stringMatching(/being checked; try again/) });
    expect(bridge.checker.pending).toBe(1);
  });
});
