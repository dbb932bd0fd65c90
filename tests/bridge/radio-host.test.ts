// The radio host's watchdog for a robot that stays busy, against a scripted robot on an in-memory link.
import { describe, expect, it } from 'vitest';
import { memoryLinkPair } from '../../server/link.ts';
import { RadioHost } from '../../server/radio-host.ts';
import { decodeRadio, encodeRadio, RADIO_VERSION } from '../../src/core/protocol/radio.ts';
import { mv, until } from './harness.ts';

/** ack timeout 20 ms, 2 retries, 10 ms motions: the host gives up on a busy robot after 3·10 + 3·20 = 90 ms. */
const OPTS = { ackTimeoutMs: 20, maxRetries: 2, expectedMs: () => 10 };

/**
 * A host and one scripted robot R1 that introduces itself and answers the n-th transmission (1 = first)
 * of a motion with `answer(n)`: `A` only (still running), or `A` then `D` (it finishes just after).
 */
async function scripted(answer: (n: number) => 'busy' | 'done') {
  const pair = memoryLinkPair();
  const sent = new Map<number, number>();
  pair.robots.on('line', (line: string) => {
    const d = decodeRadio(line);
    if (!d.ok) return;
    const p = d.packet;
    const say = (x: Parameters<typeof encodeRadio>[0]) => pair.robots.write(encodeRadio(x));
    if (p.t === 'Q') say({ t: 'H', robot: 'R1', version: RADIO_VERSION, state: 'READY', last: 0 });
    if (p.t !== 'M') return;
    const n = (sent.get(p.seq) ?? 0) + 1;
    sent.set(p.seq, n);
    say({ t: 'A', robot: 'R1', seq: p.seq });
    if (answer(n) === 'done') say({ t: 'D', robot: 'R1', seq: p.seq, foot: 'F', sensors: [true, true, true, true] });
  });
  const host = new RadioHost(pair.host, OPTS);
  await until('R1 to introduce itself', 2000, () => host.robots().some((r) => r.robot === 'R1'));
  return { host, sent };
}

describe('the radio host and a robot that stays busy', () => {
  it('gives up with no_reply once the robot has answered busy for longer than the limit', async () => {
    const { host } = await scripted(() => 'busy');
    const t0 = Date.now();
    const res = await host.send('R1', mv('step_forward'));
    expect(res).toMatchObject({ ok: false, code: 'no_reply', message: expect.stringMatching(/^robot R1 still busy with motion 1 after \d+ ms$/) });
    expect(Date.now() - t0).toBeGreaterThanOrEqual(90);
    host.dispose();
  });

  it('does not give up on a robot that finishes right after the host itself was not scheduled for longer than the limit', async () => {
    // The robot finishes on the host's first re-ask; the host is stalled (a loaded machine) before it.
    const { host, sent } = await scripted((n) => (n >= 2 ? 'done' : 'busy'));
    const res = host.send('R1', mv('step_forward'), (stage) => {
      if (stage !== 'accepted') return;
      // Once the host has taken the robot's first A: its process gets no CPU for 300 ms.
      setImmediate(() => { const end = Date.now() + 300; while (Date.now() < end); });
    });
    expect(await res).toEqual({ ok: true, robot: 'R1', seq: 1, sensors: [true, true, true, true] });
    expect(sent.get(1)).toBe(2);
    host.dispose();
  });
});

describe('the radio host and a radio that babbles hellos', () => {
  it('knows at most maxRobots robots: an H from one more is reported as garbage and ignored, one already known still answers', async () => {
    const pair = memoryLinkPair();
    const host = new RadioHost(pair.host, { ...OPTS, maxRobots: 3 });
    const garbage: string[] = [];
    host.on('garbage', (g: { error: string }) => garbage.push(g.error));
    const hello = (robot: string, state: 'READY' | 'BUSY') => pair.robots.write(encodeRadio({ t: 'H', robot, version: RADIO_VERSION, state, last: 0 }));
    for (let i = 0; i < 50; i++) hello(`r${i}`, 'READY');
    hello('r1', 'BUSY');
    await until('the hellos to be read', 2000, () => garbage.length === 47 && host.robots().find((r) => r.robot === 'r1')?.state === 'BUSY');
    expect(host.robots().map((r) => r.robot)).toEqual(['r0', 'r1', 'r2']);
    expect(garbage[0]).toBe('robot r3 ignored: the bridge already knows 3 robots');
    host.dispose();
  });
});
