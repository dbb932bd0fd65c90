// Bridge figures through a real PTY pair (socat) and the standalone virtual robot process, with motions
// scaled to ~0 ms so the figures are the bridge's and the line's, not the servos'. The same measured
// over the in-memory link gives the ratio PTY / in-process.
import { Bridge } from '../server/bridge.ts';
import { memoryLinkPair } from '../server/link.ts';
import { defaultMotionModel } from '../server/motion-model.ts';
import { VirtualRadio } from '../server/virtual-robot.ts';
import { robotsKnown, startBridge, startRobots, startSocat, tempDir, TestClient } from '../tests/bridge/harness.ts';

const SCALE = 1e-6;

function quantile(sorted: number[], q: number): number {
  return sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))];
}

async function measure(bridge: Bridge, label: string): Promise<{ motionMedianMs: number; perS: number }> {
  const c = await TestClient.connect(bridge.urls.ws);
  const ping: number[] = [];
  for (let i = 0; i < 300; i++) {
    const t = performance.now();
    await c.request({ op: 'ping' });
    ping.push(performance.now() - t);
  }
  const rtt: number[] = [];
  for (let i = 0; i < 300; i++) {
    const t = performance.now();
    await c.request({ op: 'motion', robot: 'R1', motion: 'grip' });
    rtt.push(performance.now() - t);
  }
  // Sustained: both robots kept busy for 2 s, one motion in flight each (the protocol's window).
  const until = performance.now() + 2000;
  let count = 0;
  await Promise.all(['R1', 'R2'].map(async (robot) => {
    while (performance.now() < until) {
      await c.request({ op: 'motion', robot, motion: 'grip' });
      count++;
    }
  }));
  c.close();
  ping.sort((a, b) => a - b);
  rtt.sort((a, b) => a - b);
  const perS = count / 2;
  console.log(`${label}: ws ping median ${quantile(ping, 0.5).toFixed(3)} ms; motion round trip (ws → bridge → robot → done) median ${quantile(rtt, 0.5).toFixed(3)} ms, p95 ${quantile(rtt, 0.95).toFixed(3)} ms; sustained ${perS.toFixed(0)} motions/s with 2 robots`);
  return { motionMedianMs: quantile(rtt, 0.5), perS };
}

async function overPty(label: string, robotArgs: string[], ackTimeoutMs: number): Promise<{ motionMedianMs: number; perS: number }> {
  const t = tempDir();
  const socat = await startSocat(t.dir);
  const robots = await startRobots(socat.robot, t.dir, ['--robots', '2', '--time-scale', String(SCALE), ...robotArgs]);
  const pty = await startBridge(socat.host, { radio: { ackTimeoutMs, expectedMs: () => 0 } });
  await robotsKnown(pty, ['R1', 'R2']);
  const figures = await measure(pty, label);
  await pty.close();
  await robots.stop();
  await socat.stop();
  t.cleanup();
  return figures;
}

export default async function bench(): Promise<void> {
  const viaPty = await overPty('PTY + robot process', [], 200);
  await overPty('PTY, 10% lost / 5% duplicated lines, 20 ms ack timeout', ['--drop', '0.1', '--dup', '0.05'], 20);

  const pair = memoryLinkPair();
  const radio = new VirtualRadio(pair.robots, ['R1', 'R2'], { model: defaultMotionModel, timeScale: SCALE });
  const mem = new Bridge({ link: pair.host, radio: { ackTimeoutMs: 200, expectedMs: () => 0 } });
  await mem.start();
  await robotsKnown(mem, ['R1', 'R2']);
  const inProcess = await measure(mem, 'in-process virtual robots');
  radio.dispose();
  await mem.close();
  console.log(`ratio PTY / in-process: round trip ${(viaPty.motionMedianMs / inProcess.motionMedianMs).toFixed(2)}×, throughput ${(viaPty.perS / inProcess.perS).toFixed(2)}×`);
}
