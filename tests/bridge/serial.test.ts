// End to end through a real PTY pair: in-process bridge on one end, the standalone virtual robot
// process on the other, real WebSocket clients. Fault injection is in serial-faults.test.ts.
import { spawn } from 'node:child_process';
import { describe, expect, it } from 'vitest';
import type { ServerMessage } from '../../src/core/protocol/messages.ts';
import { PRIMITIVES, isMotionType } from '../../src/core/robot/primitives.ts';
import { motionsOf, mv, realPlan, startRobots, startSocat, tempDir, TIME_SCALE, until } from './harness.ts';
import { client, deferrals, rig } from './rig.ts';

const defer = deferrals();

describe('the bridge over a real serial line', () => {
  it('delivers single motions once each and in order, with staged acknowledgements', async () => {
    const { socat, robots, bridge } = await rig(defer, []);
    expect(socat.ptys).toHaveLength(2);
    for (const p of socat.ptys) expect(p).toMatch(/^\/dev\/pts\/\d+$/);
    const c = await client(defer, bridge.urls.ws);
    // Distinct durations make every motion string distinct, so order is visible.
    const motions = Array.from({ length: 20 }, (_, i) => mv('step_forward', { duration_ms: 1000 + i }));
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
    const { bridge } = await rig(defer, []);
    const clients = await Promise.all([0, 1, 2].map(() => client(defer, bridge.urls.ws)));
    const reply = await clients[0].request({ op: 'motion', robot: 'R2', motion: mv('turn_90') });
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


  it('is what `latticework serve --serial` runs', async () => {
    const t = tempDir();
    defer(t.cleanup);
    const socat = await startSocat(t.dir);
    defer(() => socat.stop());
    const proc = await startRobots(socat.robot, t.dir, ['--robots', '1']);
    defer(() => proc.stop());
    const serve = spawn(process.execPath, ['--import', 'tsx', 'src/cli/main.ts', 'serve', '--serial', socat.host, '--port', '0', '--time-scale', String(TIME_SCALE), '--ack-timeout', '40'], { stdio: ['ignore', 'pipe', 'pipe'] });
    defer(() => new Promise<void>((r) => { if (serve.exitCode !== null) r(); else { serve.once('exit', () => r()); serve.kill('SIGTERM'); } }));
    let out = '';
    serve.stdout.on('data', (d: Buffer) => { out += d.toString(); });
    const url = await until('the ws URL', 15_000, () => /^ws:\S+/m.exec(out)?.[0]);
    const c = await client(defer, url);
    await c.waitFor('R1 introduced', (m) => m.op === 'robot' && m.robot === 'R1');
    expect(await c.request({ op: 'motion', robot: 'R1', motion: mv('step_up') })).toMatchObject({ op: 'ack', stage: 'done', robot: 'R1' });
    expect(proc.executed().map((e) => [e.motion, e.outcome])).toEqual([[mv('step_up'), 'done']]);
  });


  it('stops a robot whose foot fails to seat, with the reason, and the robot that waits for it', async () => {
    // R1's first move from its fifth motion on puts a foot down; make that foot fail to seat.
    const plan = realPlan('beam:3', 2);
    const k = motionsOf(plan, 'R1').findIndex((m, i) => i >= 4 && isMotionType(m.type) && PRIMITIVES[m.type].kind === 'move');
    const { robots, bridge } = await rig(defer, ['--seat-fail', `R1:${k}`]);
    const c = await client(defer, bridge.urls.ws);
    const reply = await c.request({ op: 'run', plan, retries: 1 });
    expect(reply).toMatchObject({ op: 'error', code: 'seat' });
    const status = await c.request({ op: 'status' });
    if (status.op !== 'status' || !status.run) throw new Error('no run status');
    expect(status.run.state).toBe('failed');
    const r1 = status.run.robots.find((r) => r.robot === 'R1')!;
    // The move's foot lands and one of its sensors stays open.
    expect(r1).toMatchObject({ state: 'stopped', done: k, stoppedAt: { index: k, code: 'seat' } });
    expect(r1.stoppedAt!.message).toMatch(/did not seat/);
    const r2 = status.run.robots.find((r) => r.robot === 'R2')!;
    expect(r2.state).toBe('blocked');
    const waited = /waits for R1 motion (\d+)/.exec(r2.stoppedAt!.message);
    expect(Number(waited?.[1])).toBeGreaterThanOrEqual(k);
    // One attempt and one retry of the failing motion, nothing after it.
    expect(robots.executed().filter((e) => e.robot === 'R1').map((e) => e.outcome)).toEqual([...Array(k).fill('done'), 'seat', 'seat']);
  });
});
