// End to end through a real PTY pair: in-process bridge on one end, the standalone virtual robot
// process on the other, real WebSocket clients.
import { spawn } from 'node:child_process';
import { afterEach, describe, expect, it } from 'vitest';
import type { Bridge } from '../../server/bridge.ts';
import { readPlanMotions } from '../../server/plan-motions.ts';
import type { ServerMessage } from '../../src/core/protocol/messages.ts';
import type { ExecutedMotion } from '../../server/virtual-robot.ts';
import { robotsKnown, stagger, startBridge, startRobots, startSocat, tempDir, TestClient, TIME_SCALE, until, type RobotProcess, type Socat } from './harness.ts';

const cleanups: (() => Promise<void> | void)[] = [];
afterEach(async () => {
  for (const c of cleanups.splice(0).reverse()) await c();
});

async function rig(robotArgs: string[], robots = ['R1', 'R2']): Promise<{ socat: Socat; robots: RobotProcess; bridge: Bridge; dir: string }> {
  const t = tempDir();
  cleanups.push(t.cleanup);
  const socat = await startSocat(t.dir);
  cleanups.push(() => socat.stop());
  const proc = await startRobots(socat.robot, t.dir, ['--robots', String(robots.length), ...robotArgs]);
  cleanups.push(() => proc.stop());
  const bridge = await startBridge(socat.host);
  cleanups.push(() => bridge.close());
  await robotsKnown(bridge, robots);
  return { socat, robots: proc, bridge, dir: t.dir };
}

async function client(bridge: Bridge): Promise<TestClient> {
  const c = await TestClient.connect(bridge.urls.ws);
  cleanups.push(() => c.close());
  return c;
}

/** Asserts that each robot executed exactly its plan motions, once each, in order. */
function expectExactlyOnce(executed: ExecutedMotion[], plan: unknown): void {
  const read = readPlanMotions(plan);
  if (!read.ok) throw new Error(read.message);
  for (const [robot, motions] of read.robots) {
    const done = executed.filter((e) => e.robot === robot && e.outcome === 'done');
    expect(done.map((e) => e.motion)).toEqual(motions.map((m) => m.motion));
    const seqs = done.map((e) => e.seq);
    expect(seqs.every((s, i) => i === 0 || s > seqs[i - 1])).toBe(true);
  }
}

describe('the bridge over a real serial line', () => {
  it('delivers single motions once each and in order, with staged acknowledgements', async () => {
    const { socat, robots, bridge } = await rig([]);
    expect(socat.ptys).toHaveLength(2);
    for (const p of socat.ptys) expect(p).toMatch(/^\/dev\/pts\/\d+$/);
    const c = await client(bridge);
    const motions = Array.from({ length: 20 }, (_, i) => `step:${i},0,0`);
    const ids = motions.map((motion) => c.post({ op: 'motion', robot: 'R1', motion }));
    const finals = await Promise.all(ids.map((id) => c.waitFor(`done ${id}`, (m) => m.op === 'ack' && m.id === id && m.stage === 'done')));
    expect(finals).toHaveLength(20);
    for (const id of ids) {
      expect(c.repliesTo(id).map((m) => (m.op === 'ack' ? m.stage : m.op))).toEqual(['queued', 'written', 'accepted', 'done']);
    }
    const done = robots.executed().filter((e) => e.outcome === 'done');
    expect(done.map((e) => e.motion)).toEqual(motions);
  });

  it('sends feedback to every connected client', async () => {
    const { bridge } = await rig([]);
    const clients = await Promise.all([client(bridge), client(bridge), client(bridge)]);
    const reply = await clients[0].request({ op: 'motion', robot: 'R2', motion: 'turn_90' });
    expect(reply).toMatchObject({ op: 'ack', stage: 'done', robot: 'R2' });
    for (const c of clients) {
      // The front foot lifts (two frames) and lands (two frames): all seen, numbered in order.
      const frames = await until('four sensor frames', 5000, () => {
        const f = c.messages.filter((m): m is Extract<ServerMessage, { op: 'sensor' }> => m.op === 'sensor' && m.robot === 'R2');
        return f.length >= 4 ? f : undefined;
      });
      expect(frames.at(-1)!.sensors).toEqual([true, true, true, true]);
      expect(frames.some((f) => !f.sensors[2] && !f.sensors[3])).toBe(true);
      const seqs = frames.map((f) => f.seq);
      expect(seqs.every((s, i) => i === 0 || s > seqs[i - 1])).toBe(true);
    }
  });

  it('completes a 200-motion plan with 10% of packets lost and 5% duplicated, every motion executed exactly once', async () => {
    const { robots, bridge } = await rig(['--drop', '0.1', '--dup', '0.05', '--seed', '7']);
    const c = await client(bridge);
    const plan = stagger(['R1', 'R2'], 100);
    const reply = await c.request({ op: 'run', plan }, 50_000);
    expect(reply).toMatchObject({ op: 'ack', stage: 'done' });
    const executed = robots.executed();
    expectExactlyOnce(executed, plan);
    expect(executed.filter((e) => e.outcome === 'done')).toHaveLength(200);
    // Dependencies: R2 motion i (t0 = 10i + 5) starts only after R1 motion i-1 (t1 = 10i) is done... and
    // R1 motion i (t0 = 10i) only after R2 motion i-2 (t1 = 10i - 5).
    const at = (robot: string, i: number) => executed.filter((e) => e.robot === robot && e.outcome === 'done')[i];
    for (let i = 1; i < 100; i++) {
      expect(at('R2', i).started).toBeGreaterThanOrEqual(at('R1', i - 1).t);
      if (i >= 2) expect(at('R1', i).started).toBeGreaterThanOrEqual(at('R2', i - 2).t);
    }
  }, 60_000);

  it('reports a vanished serial device and resumes the run afterwards without losing or repeating a motion', async () => {
    const { socat, robots, bridge, dir } = await rig(['--drop', '0.05', '--seed', '3']);
    const c = await client(bridge);
    const plan = stagger(['R1', 'R2'], 40);
    const runId = c.post({ op: 'run', plan });
    await c.waitFor('20 motions done', () => c.messages.filter((m) => m.op === 'progress' && m.stage === 'done').length >= 20);
    await socat.stop();
    await c.waitFor('link lost', (m) => m.op === 'link' && m.state === 'reconnecting');
    await c.waitFor('run paused', (m) => m.op === 'run' && m.state === 'paused');
    const refused = await c.request({ op: 'resume' });
    expect(refused).toMatchObject({ op: 'error', code: 'link_down' });
    const again = await startSocat(dir);
    cleanups.push(() => again.stop());
    const linkEvents = () => c.messages.filter((m) => m.op === 'link');
    await until('link open again', 10_000, () => linkEvents().at(-1)?.op === 'link' && (linkEvents().at(-1) as { state: string }).state === 'open');
    expect(await c.request({ op: 'resume' })).toMatchObject({ op: 'ack', stage: 'done' });
    const final = await c.waitFor('run done', (m) => 'id' in m && m.id === runId && (m.op === 'error' || (m.op === 'ack' && m.stage === 'done')), 30_000);
    expect(final).toMatchObject({ op: 'ack', stage: 'done' });
    expectExactlyOnce(robots.executed(), plan);
  }, 60_000);

  it('executes each motion once when replies are slower than the retransmission timeout', async () => {
    // Replies take 60 ms, the bridge retransmits after 40: the robot sees every motion more than once.
    const { robots, bridge } = await rig(['--slow', '60']);
    const c = await client(bridge);
    const plan = stagger(['R1', 'R2'], 6);
    expect(await c.request({ op: 'run', plan })).toMatchObject({ op: 'ack', stage: 'done' });
    expectExactlyOnce(robots.executed(), plan);
  });

  it('is what `latticework serve --serial` runs', async () => {
    const t = tempDir();
    cleanups.push(t.cleanup);
    const socat = await startSocat(t.dir);
    cleanups.push(() => socat.stop());
    const proc = await startRobots(socat.robot, t.dir, ['--robots', '1']);
    cleanups.push(() => proc.stop());
    const serve = spawn(process.execPath, ['--import', 'tsx', 'src/cli/main.ts', 'serve', '--serial', socat.host, '--port', '0', '--time-scale', String(TIME_SCALE), '--ack-timeout', '40'], { stdio: ['ignore', 'pipe', 'pipe'] });
    cleanups.push(() => new Promise<void>((r) => { if (serve.exitCode !== null) r(); else { serve.once('exit', () => r()); serve.kill('SIGTERM'); } }));
    let out = '';
    serve.stdout.on('data', (d: Buffer) => { out += d.toString(); });
    const url = await until('the ws URL', 15_000, () => /^ws:\S+/m.exec(out)?.[0]);
    const c = await TestClient.connect(url);
    cleanups.push(() => c.close());
    await c.waitFor('R1 introduced', (m) => m.op === 'robot' && m.robot === 'R1');
    expect(await c.request({ op: 'motion', robot: 'R1', motion: 'step_up' })).toMatchObject({ op: 'ack', stage: 'done', robot: 'R1' });
    expect(proc.executed().map((e) => [e.motion, e.outcome])).toEqual([['step_up', 'done']]);
  });

  it('stops a robot whose foot fails to seat, with the reason, and the robot that waits for it', async () => {
    const { robots, bridge } = await rig(['--seat-fail', 'R1:4']);
    const c = await client(bridge);
    const reply = await c.request({ op: 'run', plan: stagger(['R1', 'R2'], 8), retries: 1 });
    expect(reply).toMatchObject({ op: 'error', code: 'seat' });
    const status = await c.request({ op: 'status' });
    if (status.op !== 'status' || !status.run) throw new Error('no run status');
    expect(status.run.state).toBe('failed');
    const r1 = status.run.robots.find((r) => r.robot === 'R1')!;
    // R1's motion 4 is a step up: its back foot lands and one of its sensors stays open.
    expect(r1).toMatchObject({ state: 'stopped', done: 4, stoppedAt: { index: 4, code: 'seat' } });
    expect(r1.stoppedAt!.message).toMatch(/did not seat/);
    const r2 = status.run.robots.find((r) => r.robot === 'R2')!;
    expect(r2.state).toBe('blocked');
    expect(r2.stoppedAt!.message).toMatch(/waits for R1 motion 4/);
    // One attempt and one retry of the failing motion, nothing after it.
    expect(robots.executed().filter((e) => e.robot === 'R1').map((e) => e.outcome)).toEqual(['done', 'done', 'done', 'done', 'seat', 'seat']);
  });
});
