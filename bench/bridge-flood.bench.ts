// A well-behaved client beside a flooder: its round trips (ping, and a motion to a virtual robot) while
// another process floods the bridge with status requests and reconnects whenever it is closed; without
// the rate limit (as before it) and with the default limits (server/rate-limit.ts).
import { spawn } from 'node:child_process';
import { loadavg } from 'node:os';
import { Bridge, type BridgeOptions } from '../server/bridge.ts';
import { memoryLinkPair } from '../server/link.ts';
import { defaultMotionModel } from '../server/motion-model.ts';
import { VirtualRadio } from '../server/virtual-robot.ts';
import { robotsKnown, TestClient } from '../tests/bridge/harness.ts';

const SECONDS = 6;

function quantile(sorted: number[], q: number): string {
  return sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))].toFixed(2);
}

async function phase(label: string, options: Partial<BridgeOptions>, flood: boolean): Promise<void> {
  const pair = memoryLinkPair();
  const radio = new VirtualRadio(pair.robots, ['R1', 'R2'], { model: defaultMotionModel, timeScale: 1e-6 });
  const bridge = new Bridge({ link: pair.host, radio: { ackTimeoutMs: 200, expectedMs: () => 0 }, ...options });
  await bridge.start();
  await robotsKnown(bridge, ['R1', 'R2']);
  const c = await TestClient.connect(bridge.urls.ws);
  const flooder = flood ? spawn(process.execPath, ['bench/flood-client.mjs', bridge.urls.ws], { stdio: ['ignore', 'pipe', 'inherit'] }) : null;
  let last = '';
  flooder?.stdout!.on('data', (d: Buffer) => { last = d.toString().trim().split('\n').pop() ?? last; });
  await new Promise((r) => setTimeout(r, 500));
  const ping: number[] = [];
  const motion: number[] = [];
  // A request every 10 ms (a ping, then a motion), as an app would at most, each timed from when it was
  // due on that fixed schedule: a loop held by the flood delays the timer too, and that counts.
  const start = performance.now();
  const end = start + SECONDS * 1000;
  for (let i = 0; performance.now() < end; i++) {
    const due = start + 10 * i;
    await new Promise((r) => setTimeout(r, Math.max(0, due - performance.now())));
    await c.request(i % 2 ? { op: 'ping' } : { op: 'motion', robot: 'R1', motion: 'grip' }, 30_000);
    (i % 2 ? ping : motion).push(performance.now() - due);
  }
  flooder?.kill();
  c.close();
  radio.dispose();
  await bridge.close();
  ping.sort((a, b) => a - b);
  motion.sort((a, b) => a - b);
  const f = last ? JSON.parse(last) as { frames: number; replies: number; connections: number; refused: number } : null;
  console.log(`${label}: ${ping.length + motion.length} of ${SECONDS * 100} requests due made; ping (${ping.length}) p50 ${quantile(ping, 0.5)} ms, p99 ${quantile(ping, 0.99)} ms, max ${quantile(ping, 1)} ms; motion (${motion.length}) p50 ${quantile(motion, 0.5)} ms, p99 ${quantile(motion, 0.99)} ms, max ${quantile(motion, 1)} ms${f ? `; flooder: ${f.frames} frames sent, ${f.replies} replies, ${f.connections} connections` : ''}; load ${loadavg().map((l) => l.toFixed(2)).join(' ')}`);
}

export default async function bench(): Promise<void> {
  await phase('quiet', {}, false);
  await phase('flooded, no rate limit (before)', { rateLimit: null }, true);
  await phase('flooded, default limits (after)', {}, true);
}
