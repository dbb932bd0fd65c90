import { afterAll, describe, expect, it } from 'vitest';
import { bridgeAndApp, loadPlanFile, screenshot, type AppPage } from './harness.ts';
import { realPlan, TestClient, until } from '../bridge/harness.ts';
import { robotTracks, type ReplayPlan } from '../../src/app/sim/replay.ts';
import { footCentre } from '../../src/app/sim/robot-frames.ts';
import { cellKey } from '../../src/app/doc/document.ts';
import { FOOT_HALF, FOOT_OPEN, FOOT_SEATED, UNKNOWN_GREY } from '../../src/app/viewer/robots.ts';
import { verifyPlan } from '../../src/core/plan/verify.ts';
import type { PlanDoc } from '../../src/core/plan/planfile.ts';

/** What the page's live view shows, read in one go: its figures, the robot models and the voxels drawn. */
interface Shown {
  source: string;
  /** `moves`: the motion under way has an end pose (a step, turn or corner, not a grip, pick or place). */
  robots: { id: string; state: string; done: number; total: number; u: number; moves: boolean; from: unknown; note: string }[];
  models: { points: number[][]; body: number; glow: number; ring: boolean; feet: number[]; state: string; visible: boolean }[];
  placed: number[];
}
/**
 * Reads what the page's live view shows, in one go, once `when` holds (`moving`: some robot drawn part way
 * through a motion that moves a foot; `now`: at once), so that the figures and the models are of one moment;
 * then clicks `thenClick` (a button's selector) in that same turn of the page, when given.
 */
async function shown(app: AppPage, when: 'now' | 'moving' = 'now', timeout = 10_000, thenClick?: string): Promise<Shown> {
  const handle = await app.page.waitForFunction(([w, button]) => {
    const lw = (window as any).__latticework;
    const f = lw.live.figures;
    if (w === 'moving' && !f?.robots.some((r: any) => r.state === 'moving' && r.moment.u > 0.15 && r.moment.u < 0.85 && r.moment.motion.pose)) return null;
    if (button) (document.querySelector(button) as HTMLButtonElement).click();
    return {
      source: document.querySelector('#view-source')?.getAttribute('data-source') ?? '',
      robots: (f?.robots ?? []).map((r: any) => ({ id: r.id, state: r.state, done: r.done, total: r.total, u: r.moment.u, moves: Boolean(r.moment.motion?.pose), from: r.moment.from, note: r.note })),
      models: lw.live.layer.snapshot(),
      placed: lw.display.present ? [...lw.display.present] : [],
    };
  }, [when, thenClick ?? null] as const, { timeout });
  return (await handle.jsonValue()) as Shown;
}

const footColour = (a: boolean, b: boolean) => (a && b ? FOOT_SEATED : a || b ? FOOT_HALF : FOOT_OPEN);

/** The four foot sensors the bridge last reported for `robot` (sensor events, else its hello), or null. */
function lastSensors(c: TestClient, robot: string): boolean[] | null {
  for (let k = c.messages.length - 1; k >= 0; k--) {
    const m = c.messages[k];
    if ((m.op === 'sensor' || m.op === 'robot') && m.robot === robot && m.sensors) return m.sensors;
    if (m.op === 'hello') return m.robots.find((r) => r.robot === robot)?.sensors ?? null;
  }
  return null;
}

const near = (p: number[], q: number[]) => Math.hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]);

describe('the 3D view follows the robots as the bridge reports them', () => {
  // 10 s motions take 200 ms on the virtual robots.
  const both = bridgeAndApp(0.02);
  let observer: TestClient | undefined;
  afterAll(() => observer?.close());

  it('shows each robot at the pose its reported progress implies, animates the motion under way, places voxels as their place is done, freezes stopped robots in red, and greys every robot when the connection goes', async () => {
    const { app, bridge } = both;
    const { page } = app;
    // A real two-robot plan (beam:3 from default pads, verified), loaded into the Simulate tab as a user would.
    const plan = realPlan('beam:3', 2) as PlanDoc & ReplayPlan;
    expect(verifyPlan(plan).ok).toBe(true);
    await loadPlanFile(page, plan, 'beam3-2robots.json');
    const tracks = robotTracks(plan);
    expect(tracks.filter((t) => t.motions.length > 0).length).toBe(2);

    await page.click('[data-tab=drive]');
    await page.click('#drive-connect');
    await page.waitForFunction(() => document.querySelector('#drive-status')?.textContent?.startsWith('connected'));
    // A second client of the bridge records what it reports, independently of the page.
    observer = await TestClient.connect(bridge.ws);
    await page.click('#drive-run');
    await page.waitForSelector('#view-source[data-source=live]');
    const runAck = await observer.waitFor('the run', (m) => m.op === 'run');
    const runId = runAck.op === 'run' ? runAck.run : '';

    // Under way: some robot drawn part way through a motion that moves a foot, off its start pose. Pause is
    // clicked in the same turn of the page (a click from here came after the run's end at load 15: 25
    // motions of 200 ms).
    const moving = await shown(app, 'moving', 10_000, '#drive-pause');
    const i = moving.robots.findIndex((r) => r.state === 'moving' && r.u > 0.15 && r.u < 0.85 && r.moves);
    expect(i).toBeGreaterThanOrEqual(0);
    const m = tracks[i].motions[moving.robots[i].done].m;
    const from = moving.robots[i].done > 0 ? tracks[i].poseAfter[moving.robots[i].done - 1] : tracks[i].start;
    expect(moving.robots[i].from).toEqual(from);
    // The bridge really reported that motion started (and not yet done when it was sent).
    expect(observer.messages.some((e) => e.op === 'progress' && e.run === runId && e.robot === tracks[i].id && e.index === moving.robots[i].done && e.stage === 'started')).toBe(true);
    // The model is drawn mid-motion: a sole is off both foot positions of its start pose.
    const soles = [moving.models[i].points[0], moving.models[i].points[6]];
    const startFeet = [footCentre(from.back), footCentre(from.front)];
    expect(Math.max(near(soles[0], startFeet[0]), near(soles[1], startFeet[1]))).toBeGreaterThan(0.05);
    expect(m.pose).toBeDefined();

    // Paused and settled: every robot stands at the end pose of the motions the bridge reported done.
    const doneOf = (robot: string) => observer!.messages.filter((e) => e.op === 'progress' && e.run === runId && e.robot === robot && e.stage === 'done').length;
    const startedOf = (robot: string) => observer!.messages.filter((e) => e.op === 'progress' && e.run === runId && e.robot === robot && e.stage === 'started').length;
    await until('the motions in flight to end', 10_000, () => tracks.every((t) => doneOf(t.id) === startedOf(t.id)));
    const reported = tracks.map((t) => doneOf(t.id));
    await page.waitForFunction((want) => {
      const f = (window as any).__latticework.live.figures;
      return f && f.robots.every((r: any, k: number) => r.done === want[k] && r.state === 'idle');
    }, reported, { timeout: 10_000 });
    const still = await shown(app);
    tracks.forEach((t, k) => {
      const pose = reported[k] > 0 ? t.poseAfter[reported[k] - 1] : t.start;
      expect(still.robots[k].from).toEqual(pose);
      expect(near(still.models[k].points[0], footCentre(pose.back))).toBeLessThan(0.05);
      expect(near(still.models[k].points[6], footCentre(pose.front))).toBeLessThan(0.05);
      expect(still.models[k].state).toBe('plain');
      // Each foot coloured by its two tactile sensors as last reported (a robot that has sent none: like its body).
      const sensors = lastSensors(observer!, t.id);
      expect(still.models[k].feet).toEqual(sensors ? [footColour(sensors[0], sensors[1]), footColour(sensors[2], sensors[3])] : [still.models[k].body, still.models[k].body]);
    });
    const placedNow = new Set(tracks.flatMap((t, k) => t.motions.slice(0, reported[k]).filter(({ m: x }) => x.type === 'place').map(({ m: x }) => cellKey(x.cell![0], x.cell![1], x.cell![2]))));
    expect(new Set(still.placed)).toEqual(placedNow);
    expect(placedNow.size).toBeLessThan(plan.target.length);
    await screenshot(page, 'live-paused');

    // Resumed to the end: every voxel placed, every robot at its final pose.
    await page.click('#drive-resume');
    await page.waitForFunction((n) => { const f = (window as any).__latticework.live.figures; return f && f.placed.size === n && f.robots.every((r: any) => r.done === r.total && r.state === 'idle'); }, plan.target.length, { timeout: 15_000 });
    const end = await shown(app);
    expect(new Set(end.placed)).toEqual(new Set(plan.target.map((c) => cellKey(c[0], c[1], c[2]))));
    tracks.forEach((t, k) => expect(end.robots[k].from).toEqual(t.poseAfter.at(-1) ?? t.start));

    // An emergency stop: each robot reports itself stopped and is drawn frozen where it stands, glowing red.
    await page.click('#estop');
    await page.waitForFunction(() => (window as any).__latticework.live.figures?.robots.every((r: any) => r.state === 'halted'), null, { timeout: 10_000 });
    const stopped = await shown(app);
    expect(stopped.robots.map((r) => r.note)).toEqual(tracks.map(() => 'emergency-stopped'));
    expect(stopped.models.every((md) => md.state === 'halted' && md.glow !== 0 && md.ring)).toBe(true);
    tracks.forEach((t, k) => expect(stopped.robots[k].from).toEqual(end.robots[k].from));
    await page.click('#drive-release');
    await page.waitForFunction(() => (window as any).__latticework.live.figures?.robots.every((r: any) => r.state === 'idle'), null, { timeout: 10_000 });

    // Reports that cannot belong to the plan, as from a faulty bridge, through the page's client: one line
    // each under the Drive log, and the view keeps what the bridge really reported.
    await page.evaluate(() => {
      const b = (window as any).__latticework.bridge;
      const run = b.run.run;
      b.receive(JSON.stringify({ op: 'progress', seq: 9001, run, robot: 'R1', index: 999, motion: 'SF:d=1', stage: 'started', expected_ms: 5 }));
      b.receive(JSON.stringify({ op: 'progress', seq: 9002, run, robot: 'R9', index: 0, motion: 'SF:d=1', stage: 'done' }));
    });
    const lines = (await page.textContent('#drive-problems'))!.split('\n');
    expect(lines.slice(-2)).toEqual([
      `${runId}: progress for R1 motion 999, but it has ${tracks[0].motions.length} motions (0–${tracks[0].motions.length - 1}): ignored`,
      'progress for robot R9, which the plan in view does not have: ignored',
    ]);
    const after = await shown(app);
    expect(after.robots.map((r) => [r.state, r.done])).toEqual(tracks.map((t) => ['idle', t.motions.length]));

    // Disconnected by hand: unknown; connected again: the bridge's status puts them back where the run left them.
    await page.click('#drive-disconnect');
    await page.waitForFunction(() => (window as any).__latticework.live.figures?.robots.every((r: any) => r.state === 'unknown'));
    expect(await page.getAttribute('#view-source', 'data-known')).toBe('false');
    await page.click('#drive-connect');
    await page.waitForFunction(() => (window as any).__latticework.live.figures?.robots.every((r: any) => r.state === 'idle' && r.done === r.total));
    expect(await page.getAttribute('#view-source', 'data-known')).toBe('true');

    // The bridge goes away: every robot is unknown (grey), none drawn as live.
    bridge.proc.kill('SIGTERM');
    await page.waitForFunction(() => (window as any).__latticework.live.figures?.robots.every((r: any) => r.state === 'unknown'), null, { timeout: 10_000 });
    const gone = await shown(app);
    expect(gone.models.every((md) => md.body === UNKNOWN_GREY && md.state === 'unknown' && md.visible)).toBe(true);
    expect(gone.robots.every((r) => r.note === 'not connected to the bridge')).toBe(true);
    expect(await page.textContent('#view-source-note')).toContain('unknown');
    // The voxels really placed stay; the robots stay where they were last known.
    expect(new Set(gone.placed)).toEqual(new Set(end.placed));

    // Back to the replay from the indicator.
    await page.click('#view-replay');
    expect(await page.getAttribute('#view-source', 'data-source')).toBe('replay');
    expect(await page.evaluate(() => (window as any).__latticework.live.layer.snapshot().every((md: any) => !md.visible))).toBe(true);
    expect(app.errors.filter((e) => !/WebSocket|ERR_CONNECTION_REFUSED/.test(e))).toEqual([]);
  });
});
