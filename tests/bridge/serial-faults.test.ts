// End to end through a real PTY pair with faults: lost and duplicated lines, slow replies, and the
// serial device vanishing mid-plan (socat killed and restarted at the same symlinks).
import { describe, expect, it } from 'vitest';
import { stagger, startSocat, until } from './harness.ts';
import { client, deferrals, expectExactlyOnce, rig } from './rig.ts';

const defer = deferrals();

describe('the bridge over a faulty serial line', () => {
  it('completes a 200-motion plan with 10% of packets lost and 5% duplicated, every motion executed exactly once', async () => {
    const { robots, bridge } = await rig(defer, ['--drop', '0.1', '--dup', '0.05', '--seed', '7']);
    const c = await client(defer, bridge.urls.ws);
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
    const { socat, robots, bridge, dir } = await rig(defer, ['--drop', '0.05', '--seed', '3']);
    const c = await client(defer, bridge.urls.ws);
    const plan = stagger(['R1', 'R2'], 40);
    const runId = c.post({ op: 'run', plan });
    await c.waitFor('20 motions done', () => c.messages.filter((m) => m.op === 'progress' && m.stage === 'done').length >= 20);
    await socat.stop();
    await c.waitFor('link lost', (m) => m.op === 'link' && m.state === 'reconnecting');
    await c.waitFor('run paused', (m) => m.op === 'run' && m.state === 'paused');
    const refused = await c.request({ op: 'resume' });
    expect(refused).toMatchObject({ op: 'error', code: 'link_down' });
    const again = await startSocat(dir);
    defer(() => again.stop());
    const linkEvents = () => c.messages.filter((m) => m.op === 'link');
    await until('link open again', 10_000, () => linkEvents().at(-1)?.op === 'link' && (linkEvents().at(-1) as { state: string }).state === 'open');
    expect(await c.request({ op: 'resume' })).toMatchObject({ op: 'ack', stage: 'done' });
    const final = await c.waitFor('run done', (m) => 'id' in m && m.id === runId && (m.op === 'error' || (m.op === 'ack' && m.stage === 'done')), 30_000);
    expect(final).toMatchObject({ op: 'ack', stage: 'done' });
    expectExactlyOnce(robots.executed(), plan);
  }, 60_000);


  it('executes each motion once when replies are slower than the retransmission timeout', async () => {
    // Replies take 60 ms, the bridge retransmits after 40: the robot sees every motion more than once.
    const { robots, bridge } = await rig(defer, ['--slow', '60']);
    const c = await client(defer, bridge.urls.ws);
    const plan = stagger(['R1', 'R2'], 6);
    expect(await c.request({ op: 'run', plan })).toMatchObject({ op: 'ack', stage: 'done' });
    expectExactlyOnce(robots.executed(), plan);
  });

});
