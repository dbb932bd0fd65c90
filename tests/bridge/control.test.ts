// Pause, resume and emergency stop of a run, and the `serve` command as a real process.
import { spawn } from 'node:child_process';
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { Bridge } from '../../server/bridge.ts';
import { memoryLinkPair } from '../../server/link.ts';
import { defaultMotionModel } from '../../server/motion-model.ts';
import { VirtualRadio, type ExecutedMotion } from '../../server/virtual-robot.ts';
import { robotsKnown, stagger, tempDir, until, type TestClient } from './harness.ts';
import { client, deferrals } from './rig.ts';

const defer = deferrals();

/** Two in-process virtual robots whose 10 s motions take 20 ms, and a greeted client. */
async function setup(): Promise<{ bridge: Bridge; c: TestClient; executed: ExecutedMotion[] }> {
  const executed: ExecutedMotion[] = [];
  const pair = memoryLinkPair();
  const radio = new VirtualRadio(pair.robots, ['R1', 'R2'], { model: defaultMotionModel, timeScale: 0.002, onExecuted: (e) => executed.push(e) });
  const bridge = new Bridge({ link: pair.host, radio: { ackTimeoutMs: 40, expectedMs: (m) => defaultMotionModel.durationS(m) * 2 } });
  await bridge.start();
  defer(async () => { radio.dispose(); await bridge.close(); });
  await robotsKnown(bridge, ['R1', 'R2']);
  const c = await client(defer, bridge.urls.ws);
  return { bridge, c, executed };
}

const progress = (c: TestClient, stage: string) => c.messages.filter((m) => m.op === 'progress' && m.stage === stage);

describe('run control', () => {
  it('pause lets motions in flight finish and starts no new one until resume', async () => {
    const { c, executed } = await setup();
    const runId = c.post({ op: 'run', plan: stagger(['R1', 'R2'], 10) });
    await c.waitFor('a few motions', () => progress(c, 'done').length >= 4);
    expect(await c.request({ op: 'pause' })).toMatchObject({ op: 'ack', stage: 'done' });
    const startedAtPause = progress(c, 'started').length;
    await new Promise((r) => setTimeout(r, 200));
    expect(progress(c, 'started').length).toBe(startedAtPause);
    expect(progress(c, 'done').length).toBe(startedAtPause);
    expect(await c.request({ op: 'resume' })).toMatchObject({ op: 'ack', stage: 'done' });
    expect(await c.waitFor('run done', (m) => 'id' in m && m.id === runId && m.op === 'ack' && m.stage === 'done')).toBeTruthy();
    expect(executed.filter((e) => e.outcome === 'done')).toHaveLength(20);
  });

  it('emergency stop aborts motions in flight, refuses motions until release, and a run can continue where it stopped', async () => {
    const { c, executed } = await setup();
    const plan = stagger(['R1', 'R2'], 10);
    const runId = c.post({ op: 'run', plan });
    await c.waitFor('a few motions', () => progress(c, 'done').length >= 4);
    expect(await c.request({ op: 'estop' })).toMatchObject({ op: 'ack', stage: 'done' });
    const final = await c.waitFor('run reply', (m) => 'id' in m && m.id === runId && m.op === 'error');
    expect(final).toMatchObject({ code: 'stopped' });
    const status = await c.request({ op: 'status' });
    if (status.op !== 'status' || !status.run) throw new Error('no status');
    expect(status.run.state).toBe('stopped');
    expect(await c.request({ op: 'motion', robot: 'R1', motion: 'step' })).toMatchObject({ op: 'error', code: 'stopped' });
    await until('robots report STOPPED', 2000, () => c.messages.filter((m) => m.op === 'robot' && m.state === 'STOPPED').length >= 2);
    expect(await c.request({ op: 'release' })).toMatchObject({ op: 'ack', stage: 'done' });
    const start = Object.fromEntries(status.run.robots.map((r) => [r.robot, r.done]));
    expect(await c.request({ op: 'run', plan, start })).toMatchObject({ op: 'ack', stage: 'done' });
    // Each plan motion completed exactly once across both runs; an aborted one was redone.
    const done = executed.filter((e) => e.outcome === 'done');
    for (const robot of ['R1', 'R2']) expect(new Set(done.filter((e) => e.robot === robot).map((e) => e.motion)).size).toBe(10);
    expect(done).toHaveLength(20);
  });

  it('refuses a second run while one is active and single motions for its robots', async () => {
    const { c } = await setup();
    c.post({ op: 'run', plan: stagger(['R1'], 20) });
    await c.waitFor('run started', (m) => m.op === 'progress');
    expect(await c.request({ op: 'run', plan: stagger(['R2'], 1) })).toMatchObject({ op: 'error', code: 'run_active' });
    expect(await c.request({ op: 'motion', robot: 'R1', motion: 'step' })).toMatchObject({ op: 'error', code: 'run_active' });
    expect(await c.request({ op: 'motion', robot: 'R2', motion: 'step' })).toMatchObject({ op: 'ack', stage: 'done' });
  });
});

describe('run scheduling', () => {
  it('finishes a plan whose robots have zero-length motions at the same instant', async () => {
    const { c, executed } = await setup();
    const motions = ['R1', 'R2'].flatMap((robot) => [
      { robot, type: 'grip', t0: 0, t1: 0 }, { robot, type: 'ungrip', t0: 0, t1: 0 }, { robot, type: 'step', t0: 0, t1: 10 },
    ]);
    expect(await c.request({ op: 'run', plan: { format: 'latticework/plan', version: 1, motions } }, 5000)).toMatchObject({ op: 'ack', stage: 'done' });
    expect(executed.filter((e) => e.outcome === 'done').map((e) => e.motion).sort()).toEqual(['grip', 'grip', 'step', 'step', 'ungrip', 'ungrip']);
  });

  it('refuses motions beyond the per-robot queue with busy and runs the rest in order', async () => {
    const { c, executed } = await setup();
    const ids = Array.from({ length: 70 }, (_, i) => c.post({ op: 'motion', robot: 'R1', motion: `grip:${i}` }));
    const finals = await Promise.all(ids.map((id) => c.waitFor(id, (m) => 'id' in m && m.id === id && (m.op === 'error' || (m.op === 'ack' && m.stage === 'done')))));
    const busy = finals.filter((m) => m.op === 'error' && m.code === 'busy').length;
    expect(busy).toBe(70 - 65); // 64 waiting + 1 in flight
    expect(executed.map((e) => e.motion)).toEqual(Array.from({ length: 65 }, (_, i) => `grip:${i}`));
  });
});

describe('latticework serve', () => {
  it('serves the app and the WebSocket on one free port, drives virtual robots, and exits cleanly on SIGTERM', async () => {
    const t = tempDir();
    defer(t.cleanup);
    writeFileSync(join(t.dir, 'index.html'), '<!doctype html><title>latticework</title>');
    const proc = spawn(process.execPath, ['--import', 'tsx', 'src/cli/main.ts', 'serve', '--port', '0', '--virtual', '2', '--app', t.dir, '--time-scale', '0.001'], { stdio: ['ignore', 'pipe', 'pipe'] });
    defer(() => { if (proc.exitCode === null) proc.kill('SIGKILL'); });
    let out = '';
    proc.stdout.on('data', (d: Buffer) => { out += d.toString(); });
    const [ws, http] = await until('two URLs', 15_000, () => { const l = out.trim().split('\n'); return l.length >= 2 ? l : undefined; });
    expect(ws).toMatch(/^ws:\/\/127\.0\.0\.1:\d+\/ws$/);
    expect(http).toBe(ws.replace('ws://', 'http://').replace(/\/ws$/, '/'));
    const page = await fetch(http);
    expect(page.headers.get('content-type')).toMatch(/text\/html/);
    expect(await page.text()).toContain('<title>latticework</title>');
    expect((await fetch(`${http}../../etc/passwd`)).status).toBe(404);
    expect((await fetch(`${http}%2e%2e/%2e%2e/etc/passwd`)).status).toBe(404);
    const c = await client(defer, ws);
    expect(await c.request({ op: 'motion', robot: 'R2', motion: 'turn_90' })).toMatchObject({ op: 'ack', stage: 'done' });
    const exited = new Promise<number | null>((r) => proc.once('exit', (code) => r(code)));
    proc.kill('SIGTERM');
    expect(await exited).toBe(0);
  });

  async function serveFails(args: string[]): Promise<{ code: number | null; lines: string[] }> {
    const proc = spawn(process.execPath, ['--import', 'tsx', 'src/cli/main.ts', 'serve', ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
    let err = '';
    proc.stderr.on('data', (d: Buffer) => { err += d.toString(); });
    const code = await new Promise<number | null>((r) => proc.once('exit', (c) => r(c)));
    return { code, lines: err.trim().split('\n') };
  }

  it('refuses a non-loopback host without a token as a usage error, and a missing app directory, in one line each', async () => {
    const [host, app] = await Promise.all([serveFails(['--host', '0.0.0.0']), serveFails(['--app', '/nonexistent/dist'])]);
    expect(host).toEqual({ code: 2, lines: [expect.stringMatching(/needs --token/)] });
    expect(app).toEqual({ code: 1, lines: [expect.stringMatching(/--app \/nonexistent\/dist is not a directory/)] });
  });
});
