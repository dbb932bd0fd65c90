// Pause, resume and emergency stop of a run, and the `serve` command as a real process.
import { spawn } from 'node:child_process';
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it, vi } from 'vitest';
import { run } from '../../src/cli/main.ts';
import { Bridge } from '../../server/bridge.ts';
import { memoryLinkPair } from '../../server/link.ts';
import { defaultMotionModel } from '../../server/motion-model.ts';
import { VirtualRadio, type ExecutedMotion } from '../../server/virtual-robot.ts';
import { motionsOf, mv, realPlan, robotsKnown, tempDir, until, type TestClient } from './harness.ts';
import { client, deferrals, expectExactlyOnce } from './rig.ts';
import { planIdentity } from '../../src/core/protocol/plan-id.ts';

const defer = deferrals();

/** Two in-process virtual robots whose 10 s motions take 20 ms (10 s × `timeScale`), and a greeted client. */
async function setup(timeScale = 0.002): Promise<{ bridge: Bridge; c: TestClient; executed: ExecutedMotion[] }> {
  const executed: ExecutedMotion[] = [];
  const pair = memoryLinkPair();
  const radio = new VirtualRadio(pair.robots, ['R1', 'R2'], { model: defaultMotionModel, timeScale, onExecuted: (e) => executed.push(e) });
  const bridge = new Bridge({ link: pair.host, radio: { ackTimeoutMs: 40, expectedMs: (m) => defaultMotionModel.durationS(m) * 1000 * timeScale } });
  await bridge.start();
  defer(async () => { radio.dispose(); await bridge.close(); });
  await robotsKnown(bridge, ['R1', 'R2']);
  const c = await client(defer, bridge.urls.ws);
  return { bridge, c, executed };
}

const progress = (c: TestClient, stage: string) => c.messages.filter((m) => m.op === 'progress' && m.stage === stage);

/** A two-robot beam:3 run on the in-memory rig, a few motions done. */
async function runUnderway() {
  const { c, executed } = await setup();
  const plan = realPlan('beam:3', 2);
  const runId = c.post({ op: 'run', plan });
  await c.waitFor('a few motions', () => progress(c, 'done').length >= 4);
  return { c, executed, plan, runId };
}

describe('run control', () => {
  it('pause lets motions in flight finish and starts no new one until resume', async () => {
    const { c, executed, plan, runId } = await runUnderway();
    expect(await c.request({ op: 'pause' })).toMatchObject({ op: 'ack', stage: 'done' });
    // Every 'started' sent before the pause arrived before its ack (one socket, in order).
    const startedAtPause = progress(c, 'started').length;
    await until('motions in flight to finish', 5000, () => progress(c, 'done').length === startedAtPause);
    const paused = await c.request({ op: 'status' });
    expect(paused.op === 'status' && paused.run?.state).toBe('paused');
    // A motion wrongly started now would show within a few of the robots' 20 ms motions.
    await new Promise((r) => setTimeout(r, 150));
    expect(progress(c, 'started').length).toBe(startedAtPause);
    expect(await c.request({ op: 'resume' })).toMatchObject({ op: 'ack', stage: 'done' });
    expect(await c.waitFor('run done', (m) => 'id' in m && m.id === runId && m.op === 'ack' && m.stage === 'done')).toBeTruthy();
    expectExactlyOnce(executed, plan);
  });

  it('emergency stop aborts motions in flight, refuses motions until release, and a run can continue where it stopped', async () => {
    const { c, executed, plan, runId } = await runUnderway();
    expect(await c.request({ op: 'estop' })).toMatchObject({ op: 'ack', stage: 'done' });
    const final = await c.waitFor('run reply', (m) => 'id' in m && m.id === runId && m.op === 'error');
    expect(final).toMatchObject({ code: 'stopped' });
    const status = await c.request({ op: 'status' });
    if (status.op !== 'status' || !status.run) throw new Error('no status');
    expect(status.run.state).toBe('stopped');
    expect(await c.request({ op: 'motion', robot: 'R1', motion: mv('step_forward') })).toMatchObject({ op: 'error', code: 'stopped' });
    await until('robots report STOPPED', 2000, () => c.messages.filter((m) => m.op === 'robot' && m.state === 'STOPPED').length >= 2);
    // Each robot's event names its own last sequence number, as the status does, besides the stream's seq.
    const stopped = await c.request({ op: 'status' });
    if (stopped.op !== 'status') throw new Error('no status');
    for (const r of stopped.robots) {
      const ev = c.messages.filter((m) => m.op === 'robot' && m.robot === r.robot && m.state === 'STOPPED').at(-1);
      expect(ev && ev.op === 'robot' ? ev.motion_seq : undefined).toBe(r.seq);
      expect(r.seq).toBeGreaterThan(0);
    }
    expect(await c.request({ op: 'release' })).toMatchObject({ op: 'ack', stage: 'done' });
    const start = Object.fromEntries(status.run.robots.map((r) => [r.robot, r.done]));
    expect(await c.request({ op: 'run', plan, start })).toMatchObject({ op: 'ack', stage: 'done' });
    // Each plan motion completed exactly once across both runs; an aborted one was redone.
    expectExactlyOnce(executed, plan);
    expect(executed.filter((e) => e.outcome === 'done')).toHaveLength(plan.motions.length);
  });

  it('says how long each started motion is expected to take, and a status asked mid-motion names the motion in flight and how long it has run', async () => {
    // 10 s motions take 300 ms here, so a status asked just after a start finds the motion in flight.
    const { c } = await setup(0.03);
    const plan = realPlan('beam:3', 2);
    c.post({ op: 'run', plan });
    const started = await c.waitFor('a started motion', (m) => m.op === 'progress' && m.stage === 'started');
    if (started.op !== 'progress') throw new Error('not progress');
    const expected = defaultMotionModel.durationS(started.motion) * 1000 * 0.03;
    expect(started.expected_ms).toBeCloseTo(expected, 6);
    // Asked while motions of 300 ms run (a loaded machine may answer between two of them: ask again).
    let robot;
    for (let k = 0; k < 20 && !robot; k++) {
      const status = await c.request({ op: 'status' });
      if (status.op !== 'status' || !status.run) throw new Error('no run in status');
      robot = status.run.robots.find((r) => r.current);
    }
    const current = robot!.current!;
    expect(current.index).toBe(robot!.done);
    expect(current.expected_ms).toBeGreaterThan(0);
    expect(current.elapsed_ms).toBeGreaterThanOrEqual(0);
    expect(current.elapsed_ms).toBeLessThan(5000);
    const inPlan = motionsOf(plan, robot!.robot)[current.index];
    expect(defaultMotionModel.durationS(current.motion)).toBeCloseTo(inPlan.t1 - inPlan.t0, 3);
    // Waiting robots and finished runs name no motion in flight.
    expect(await c.request({ op: 'pause' })).toMatchObject({ op: 'ack', stage: 'done' });
    await until('motions in flight to finish', 5000, () => {
      const s = c.messages.filter((m) => m.op === 'progress');
      return s.filter((m) => m.op === 'progress' && m.stage === 'done').length === s.filter((m) => m.op === 'progress' && m.stage === 'started').length;
    });
    const paused = await c.request({ op: 'status' });
    expect(paused.op === 'status' && paused.run?.robots.every((r) => r.current === undefined)).toBe(true);
  });

  it('names the identity of the plan a run executes in its run events and status, the same the client computes from the plan it holds', async () => {
    const { c } = await setup();
    const plan = realPlan('beam:3', 2);
    c.post({ op: 'run', plan });
    const first = await c.waitFor('a run event', (m) => m.op === 'run');
    expect(first.op === 'run' && first.plan).toBe(planIdentity(plan));
    const status = await c.request({ op: 'status' });
    expect(status.op === 'status' && status.run?.plan).toBe(planIdentity(plan));
    // Another plan, another identity.
    expect(planIdentity(realPlan('beam:4', 1))).not.toBe(planIdentity(plan));
  });

  it('says in a hand-sent motion\'s accepted ack how long the robot should take, as it says of a run\'s started motion', async () => {
    const { c } = await setup(0.03);
    const motion = mv('step_forward');
    const id = c.post({ op: 'motion', robot: 'R1', motion });
    const accepted = await c.waitFor('accepted', (m) => m.op === 'ack' && m.id === id && m.stage === 'accepted');
    expect(accepted.op === 'ack' && accepted.expected_ms).toBeCloseTo(defaultMotionModel.durationS(motion) * 1000 * 0.03, 6);
    const written = c.messages.find((m) => m.op === 'ack' && m.id === id && m.stage === 'written');
    expect(written && 'expected_ms' in written).toBe(false);
  });

  it('refuses a second run while one is active and single motions for its robots', async () => {
    const { c } = await setup();
    c.post({ op: 'run', plan: realPlan('beam:4', 1) });
    await c.waitFor('run started', (m) => m.op === 'progress');
    expect(await c.request({ op: 'run', plan: realPlan('beam:3', 2) })).toMatchObject({ op: 'error', code: 'run_active' });
    expect(await c.request({ op: 'motion', robot: 'R1', motion: mv('step_forward') })).toMatchObject({ op: 'error', code: 'run_active' });
    expect(await c.request({ op: 'motion', robot: 'R2', motion: mv('step_forward') })).toMatchObject({ op: 'ack', stage: 'done' });
  });
  it('refuses a plan the verifier rejects, naming the rule, and moves no robot', async () => {
    const { c, executed } = await setup();
    const base = realPlan('beam:3', 2);
    const lastPlace = base.motions.map((m) => m.type).lastIndexOf('place');
    const broken = { ...base, motions: base.motions.filter((_, i) => i !== lastPlace) };
    expect(await c.request({ op: 'run', plan: broken })).toMatchObject({ op: 'error', code: 'bad_plan', message: expect.stringMatching(/^plan is not valid: rule 6 at start or end: target cell/) });
    expect(executed).toEqual([]);
  });
});

describe('run scheduling', () => {
  it('finishes a plan whose robots have zero-length motions at the same instant', async () => {
    const { c, executed } = await setup();
    // A real plan whose first motion of each robot is made instantaneous (still a valid plan).
    const base = realPlan('beam:3', 2);
    const first = new Set(['R1', 'R2'].map((r) => base.motions.findIndex((m) => m.robot === r)));
    const plan = { ...base, motions: base.motions.map((m, i) => (first.has(i) ? { ...m, t0: 0, t1: 0 } : m)) };
    expect(plan.motions.filter((m) => m.t0 === 0 && m.t1 === 0)).toHaveLength(2);
    expect(await c.request({ op: 'run', plan }, 10_000)).toMatchObject({ op: 'ack', stage: 'done' });
    expectExactlyOnce(executed, plan);
  });

  it('refuses motions beyond the per-robot queue with busy and runs the rest in order', async () => {
    const { c, executed } = await setup();
    // Distinct durations make each motion string distinct, so the order is visible.
    const grip = (i: number) => mv('grip', { foot: 'front', duration_ms: 1 + i });
    const ids = Array.from({ length: 70 }, (_, i) => c.post({ op: 'motion', robot: 'R1', motion: grip(i) }));
    const finals = await Promise.all(ids.map((id) => c.waitFor(id, (m) => 'id' in m && m.id === id && (m.op === 'error' || (m.op === 'ack' && m.stage === 'done')))));
    const busy = finals.filter((m) => m.op === 'error' && m.code === 'busy').length;
    expect(busy).toBe(70 - 65); // 64 waiting + 1 in flight
    expect(executed.map((e) => e.motion)).toEqual(Array.from({ length: 65 }, (_, i) => grip(i)));
  });
});

describe('latticework serve', () => {
  it('serves the app and the WebSocket on one free port, drives virtual robots with injected faults, and exits cleanly on SIGTERM', async () => {
    const t = tempDir();
    defer(t.cleanup);
    writeFileSync(join(t.dir, 'index.html'), '<!doctype html><title>latticework</title>');
    const proc = spawn(process.execPath, ['--import', 'tsx', 'src/cli/main.ts', 'serve', '--port', '0', '--virtual', '2', '--app', t.dir, '--time-scale', '0.001', '--seat-fail', 'R1:0', '--retries', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
    defer(() => { if (proc.exitCode === null) proc.kill('SIGKILL'); });
    let out = '';
    proc.stdout.on('data', (d: Buffer) => { out += d.toString(); });
    // `serve` loads only its own command now (src/cli/main.ts): 1.2 s of CPU to print its URLs, 2.3-3.0 s
    // wall at load 14-17, where loading every command (the planners, vega) took 2.1 s of CPU, 3.2-4.7 s
    // wall, and over 15 s in a full run at load 10-14. 30 s is 10× the loaded baseline.
    const [ws, http] = await until('two URLs', 30_000, () => { const l = out.trim().split('\n'); return l.length >= 2 ? l : undefined; });
    expect(ws).toMatch(/^ws:\/\/127\.0\.0\.1:\d+\/ws$/);
    expect(http).toBe(ws.replace('ws://', 'http://').replace(/\/ws$/, '/'));
    const page = await fetch(http);
    expect(page.headers.get('content-type')).toMatch(/text\/html/);
    expect(await page.text()).toContain('<title>latticework</title>');
    expect((await fetch(`${http}../../etc/passwd`)).status).toBe(404);
    expect((await fetch(`${http}%2e%2e/%2e%2e/etc/passwd`)).status).toBe(404);
    const c = await client(defer, ws);
    expect(await c.request({ op: 'motion', robot: 'R2', motion: mv('turn_90') })).toMatchObject({ op: 'ack', stage: 'done' });
    expect(await c.request({ op: 'motion', robot: 'R1', motion: mv('turn_90') })).toMatchObject({ op: 'error', code: 'seat' });
    const exited = new Promise<number | null>((r) => proc.once('exit', (code) => r(code)));
    proc.kill('SIGTERM');
    expect(await exited).toBe(0);
  }, 60_000);

  /** Runs the CLI in this process (it fails before listening) and collects its stderr. */
  async function serveFails(args: string[]): Promise<{ code: number; lines: string[] }> {
    let err = '';
    const spy = vi.spyOn(process.stderr, 'write').mockImplementation((chunk) => { err += String(chunk); return true; });
    try {
      const code = await run(['serve', ...args]);
      return { code, lines: err.trim().split('\n') };
    } finally {
      spy.mockRestore();
    }
  }

  it('refuses a non-loopback host without a token, bad fault flags and a missing app directory, in one line each', async () => {
    const host = await serveFails(['--host', '0.0.0.0']);
    const seat = await serveFails(['--seat-fail', 'R1']);
    const drop = await serveFails(['--drop', '2']);
    const app = await serveFails(['--app', '/nonexistent/dist']);
    expect(host).toEqual({ code: 2, lines: [expect.stringMatching(/needs --token/)] });
    expect(seat).toEqual({ code: 2, lines: [expect.stringMatching(/--seat-fail wants ROBOT:COUNT/)] });
    expect(drop).toEqual({ code: 2, lines: [expect.stringMatching(/--drop must be a number from 0 to 0.9 \(a probability\)/)] });
    expect(app).toEqual({ code: 1, lines: [expect.stringMatching(/--app \/nonexistent\/dist is not a directory/)] });
  });

  it('refuses a baud rate that is not one even without --serial, and a seat or foot fault for a virtual robot that does not exist', async () => {
    expect(await serveFails(['--baud', 'abc', '--port', '70000'])).toEqual({ code: 2, lines: ['latticework: serve: --baud must be a whole number from 50 to 4000000, got "abc"'] });
    expect(await serveFails(['--seat-fail', 'R3:2', '--port', '70000'])).toEqual({ code: 2, lines: ['latticework: serve: --seat-fail names R3, but the virtual robots are R1 to R2'] });
    expect(await serveFails(['--virtual', '4', '--seat-fail', 'R4:1', '--seat-fail', 'X1:1', '--port', '70000'])).toEqual({ code: 2, lines: ['latticework: serve: --seat-fail names X1, but the virtual robots are R1 to R4'] });
    expect(await serveFails(['--foot-off', 'R3:0', '--port', '70000'])).toEqual({ code: 2, lines: ['latticework: serve: --foot-off names R3, but the virtual robots are R1 to R2'] });
    expect(await serveFails(['--serial', '/dev/null', '--foot-off', 'R1:0'])).toEqual({ code: 2, lines: ['latticework: serve: --drop, --dup, --seat-fail and --foot-off apply to virtual robots, not to --serial'] });
  });
});
