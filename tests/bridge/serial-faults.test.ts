// End to end through a real PTY pair with faults: lost and duplicated lines, slow replies, and the
// serial device vanishing mid-plan (socat killed and restarted at the same symlinks).
import { describe, expect, it } from 'vitest';
import { motionsOf, realPlan, startSocat, until } from './harness.ts';
import { client, deferrals, expectExactlyOnce, rig } from './rig.ts';

const defer = deferrals();

describe('the bridge over a faulty serial line', () => {
  it('completes a two-robot plan of over 200 motions with 10% of packets lost and 5% duplicated, every motion executed exactly once', async () => {
    const { robots, bridge } = await rig(defer, ['--drop', '0.1', '--dup', '0.05', '--seed', '7']);
    const c = await client(defer, bridge.urls.ws);
    const plan = realPlan('plate:7x6', 2);
    expect(plan.motions.length).toBeGreaterThanOrEqual(200);
    const reply = await c.request({ op: 'run', plan }, 50_000);
    expect(reply).toMatchObject({ op: 'ack', stage: 'done' });
    const executed = robots.executed();
    expectExactlyOnce(executed, plan);
    expect(executed.filter((e) => e.outcome === 'done')).toHaveLength(plan.motions.length);
    // The plan's timing holds: a motion starts only after every motion of the other robot that ends
    // (in the plan) by its start is done.
    const done = (robot: string) => executed.filter((e) => e.robot === robot && e.outcome === 'done');
    for (const [a, b] of [['R1', 'R2'], ['R2', 'R1']]) {
      const ma = motionsOf(plan, a), mb = motionsOf(plan, b), ea = done(a), eb = done(b);
      let j = -1; // last motion of b that ends by ma[i].t0
      for (let i = 0; i < ma.length; i++) {
        while (j + 1 < mb.length && mb[j + 1].t1 <= ma[i].t0) j++;
        if (j >= 0) expect(ea[i].started).toBeGreaterThanOrEqual(eb[j].t);
      }
    }
  }, 60_000);


  it('reports a vanished serial device and resumes the run afterwards without losing or repeating a motion', async () => {
    const { socat, robots, bridge, dir } = await rig(defer, ['--drop', '0.05', '--seed', '3']);
    const c = await client(defer, bridge.urls.ws);
    const plan = realPlan('beam:8', 2);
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
    const plan = realPlan('beam:3', 2);
    expect(await c.request({ op: 'run', plan })).toMatchObject({ op: 'ack', stage: 'done' });
    expectExactlyOnce(robots.executed(), plan);
  });

});
