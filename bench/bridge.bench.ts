// Bridge figures through a real PTY pair (socat) and the standalone virtual robot process, with motions
// scaled to ~0 ms so the figures are the bridge's and the line's, not the servos'. The same measured
// over the in-memory link gives the ratio PTY / in-process. Last, the bridge's event loop while an 8 MiB
// plan is taken, checked and started.
import { join } from 'node:path';
import { loadavg } from 'node:os';
import { monitorEventLoopDelay } from 'node:perf_hooks';
import { Bridge } from '../server/bridge.ts';
import { memoryLinkPair } from '../server/link.ts';
import { defaultMotionModel } from '../server/motion-model.ts';
import { VirtualRadio } from '../server/virtual-robot.ts';
import { paddedPlan, robotsKnown, sendFrameFrom, startBridge, startRobots, startSocat, tempDir, TestClient, threadTimes, writeRunFrame } from '../tests/bridge/harness.ts';

const SCALE = 1e-6;

function quantile(sorted: number[], q: number): number {
  return sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))];
}

/** Requests back to back, thousands a second: the bridges measured so run without the rate limit (rate-limit.ts). */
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
  const pty = await startBridge(socat.host, { radio: { ackTimeoutMs, expectedMs: () => 0 }, rateLimit: null });
  await robotsKnown(pty, ['R1', 'R2']);
  const figures = await measure(pty, label);
  await pty.close();
  await robots.stop();
  await socat.stop();
  t.cleanup();
  return figures;
}

/**
 * The loop of an in-process bridge while a plan frame of just under 8 MiB (a verified padded beam:3 plan,
 * 56 000 motions) comes from another process (masked, as from a browser), is checked and its run started;
 * twice, since the second frame may find the allocator's memory warm. Meanwhile another client asks for
 * status every 10 ms. Figures: the loop's delay (p99, max: wall, what the other client feels), its longest
 * turn on a core (this thread's CPU between two 1 ms ticks: what the bridge itself holds the loop for,
 * without the waits for a core a loaded machine adds), and the status round trips counted from when each
 * was due.
 */
async function planStall(): Promise<void> {
  const t = tempDir();
  const pair = memoryLinkPair();
  const radio = new VirtualRadio(pair.robots, ['R1'], { model: defaultMotionModel, timeScale: 1 });
  const bridge = new Bridge({ link: pair.host, radio: { expectedMs: (m) => defaultMotionModel.durationS(m) * 1000 } });
  await bridge.start();
  await robotsKnown(bridge, ['R1']);
  const file = join(t.dir, 'run.json');
  const bytes = writeRunFrame(file, 'big', paddedPlan((8 << 20) - 200_000));
  const probe = await TestClient.connect(bridge.urls.ws);
  const delay = monitorEventLoopDelay({ resolution: 1 });
  for (const round of [1, 2]) {
    let last = threadTimes();
    let longestMs = 0;
    const ticker = setInterval(() => {
      const now = threadTimes();
      if (now && last) longestMs = Math.max(longestMs, now.cpuMs - last.cpuMs);
      last = now;
    }, 1);
    delay.reset();
    delay.enable();
    const started = performance.now();
    const cpu = process.cpuUsage();
    const sender = sendFrameFrom(bridge.urls.ws, file);
    const trips: number[] = [];
    let due = performance.now();
    while (sender.running()) {
      await probe.request({ op: 'status' });
      trips.push(performance.now() - due);
      due = Math.max(due + 10, performance.now());
      await new Promise((r) => setTimeout(r, Math.max(0, due - performance.now())));
    }
    delay.disable();
    clearInterval(ticker);
    const tookMs = performance.now() - started;
    const used = process.cpuUsage(cpu);
    const reply = sender.reply() as { stage?: string; code?: string } | undefined;
    trips.sort((x, y) => x - y);
    const ms = (ns: number) => (ns / 1e6).toFixed(1);
    console.log(`8 MiB plan, round ${round}: ${(bytes / 2 ** 20).toFixed(2)} MiB frame, ${reply?.stage ?? reply?.code ?? sender.error()} after ${tookMs.toFixed(0)} ms (process CPU ${((used.user + used.system) / 1000).toFixed(0)} ms, both threads); loop delay p99 ${ms(delay.percentile(99))} ms, max ${ms(delay.max)} ms; longest turn on a core ${threadTimes() ? `${longestMs.toFixed(1)} ms` : 'n/a (no /proc/thread-self/schedstat)'}; another client's status (${trips.length}) p50 ${quantile(trips, 0.5).toFixed(1)} ms, p99 ${quantile(trips, 0.99).toFixed(1)} ms, max ${trips[trips.length - 1].toFixed(1)} ms; load ${loadavg().map((l) => l.toFixed(2)).join(' ')}`);
    await probe.request({ op: 'estop' });
    await probe.request({ op: 'release' });
  }
  probe.close();
  radio.dispose();
  await bridge.close();
  t.cleanup();
}

export default async function bench(): Promise<void> {
  const viaPty = await overPty('PTY + robot process', [], 200);
  await overPty('PTY, 10% lost / 5% duplicated lines, 20 ms ack timeout', ['--drop', '0.1', '--dup', '0.05'], 20);

  const pair = memoryLinkPair();
  const radio = new VirtualRadio(pair.robots, ['R1', 'R2'], { model: defaultMotionModel, timeScale: SCALE });
  const mem = new Bridge({ link: pair.host, radio: { ackTimeoutMs: 200, expectedMs: () => 0 }, rateLimit: null });
  await mem.start();
  await robotsKnown(mem, ['R1', 'R2']);
  const inProcess = await measure(mem, 'in-process virtual robots');
  radio.dispose();
  await mem.close();
  console.log(`ratio PTY / in-process: round trip ${(viaPty.motionMedianMs / inProcess.motionMedianMs).toFixed(2)}×, throughput ${(viaPty.perS / inProcess.perS).toFixed(2)}×`);

  await planStall();
}
