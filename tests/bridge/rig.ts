// Test-only helpers on top of harness.ts (which the benchmarks share): cleanup after each test, the
// standard rig (PTY pair + robot process + bridge), and the exactly-once assertion.
import { afterEach, expect } from 'vitest';
import type WebSocket from 'ws';
import { Bridge, type BridgeOptions } from '../../server/bridge.ts';
import { memoryLinkPair } from '../../server/link.ts';
import { defaultMotionModel } from '../../server/motion-model.ts';
import { VirtualRadio } from '../../server/virtual-robot.ts';
import { motionAt, readPlanMotions } from '../../server/plan-motions.ts';
import type { ExecutedMotion } from '../../server/virtual-robot.ts';
import { robotsKnown, startBridge, startRobots, startSocat, tempDir, TestClient, TIME_SCALE, type RobotProcess, type Socat } from './harness.ts';

export type Defer = (fn: () => Promise<void> | void) => void;

/** Registers an afterEach that undoes, last first, everything deferred during the test. */
export function deferrals(): Defer {
  const list: (() => Promise<void> | void)[] = [];
  afterEach(async () => {
    // Undo everything even when one step fails (a failed check must not leak processes), then report.
    const failures: unknown[] = [];
    for (const fn of list.splice(0).reverse()) {
      try { await fn(); } catch (err) { failures.push(err); }
    }
    if (failures.length) throw failures[0];
  });
  return (fn) => { list.push(fn); };
}

/** socat PTY pair, the virtual robot process (R1..RN) on one end, an in-process bridge (with `options`) on the other. */
export async function rig(defer: Defer, robotArgs: string[], robots = ['R1', 'R2'], options: Partial<BridgeOptions> = {}): Promise<{ socat: Socat; robots: RobotProcess; bridge: Bridge; dir: string }> {
  const t = tempDir();
  defer(t.cleanup);
  const socat = await startSocat(t.dir);
  defer(() => socat.stop());
  const proc = await startRobots(socat.robot, t.dir, ['--robots', String(robots.length), ...robotArgs]);
  defer(() => proc.stop());
  const bridge = await startBridge(socat.host, options);
  defer(() => bridge.close());
  await robotsKnown(bridge, robots);
  return { socat, robots: proc, bridge, dir: t.dir };
}

/** A bridge (with `extra` options) on an in-memory link to two in-process virtual robots, R1 and R2. */
export async function inProcessBridge(defer: Defer, extra: Partial<BridgeOptions> = {}): Promise<Bridge> {
  const pair = memoryLinkPair();
  const radio = new VirtualRadio(pair.robots, ['R1', 'R2'], { model: defaultMotionModel, timeScale: TIME_SCALE });
  const bridge = new Bridge({ link: pair.host, radio: { ackTimeoutMs: 40, expectedMs: () => 5 }, ...extra });
  await bridge.start();
  defer(async () => { radio.dispose(); await bridge.close(); });
  await robotsKnown(bridge, ['R1', 'R2']);
  return bridge;
}

/** A greeted client, closed after the test, which then fails if any server message broke the schema. */
export async function client(defer: Defer, url: string, opts: WebSocket.ClientOptions = {}, greet = true): Promise<TestClient> {
  const c = await TestClient.connect(url, opts, greet);
  defer(() => {
    c.close();
    expect(c.invalid).toEqual([]);
  });
  return c;
}

/** Asserts that each robot executed exactly its plan motions, once each, in order. */
export function expectExactlyOnce(executed: ExecutedMotion[], plan: unknown): void {
  const read = readPlanMotions(plan);
  if (!read.ok) throw new Error(read.message);
  for (const [robot, motions] of read.robots) {
    const done = executed.filter((e) => e.robot === robot && e.outcome === 'done');
    expect(done.map((e) => e.motion)).toEqual(Array.from(motions.ends, (_, i) => motionAt(motions, i)));
    const seqs = done.map((e) => e.seq);
    expect(seqs.every((s, i) => i === 0 || s > seqs[i - 1])).toBe(true);
  }
}
