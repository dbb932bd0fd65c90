import { afterAll, describe, expect, it } from 'vitest';
import type { Page } from 'playwright-core';
import { bridgeAndApp, loadPlanFile, planInPage, screenshot, waitReady } from './harness.ts';
import { realPlan, TestClient, until } from '../bridge/harness.ts';
import { footCentre } from '../../src/app/sim/robot-frames.ts';
import { poseAfter } from '../../src/core/robot/primitives.ts';
import { planIdentity } from '../../src/core/protocol/plan-id.ts';
import { verifyPlan } from '../../src/core/plan/verify.ts';
import type { PlanDoc, Pose } from '../../src/core/plan/planfile.ts';

/** The name of the plan the page keeps in IndexedDB for the next visit, or null. */
function keptPlan(page: Page): Promise<string | null> {
  return page.evaluate(() => new Promise<string | null>((resolve) => {
    const q = indexedDB.open('latticework', 1);
    q.onsuccess = () => {
      const db = q.result;
      if (!db.objectStoreNames.contains('plans')) { resolve(null); return; }
      const g = db.transaction('plans').objectStore('plans').get('last');
      g.onsuccess = () => resolve(g.result?.name ?? null);
      g.onerror = () => resolve(null);
    };
    q.onerror = () => resolve(null);
  }));
}

/** One robot as the live view has it, and its model. */
interface Drawn { note: string; from: Pose; to: Pose; model: { points: number[][] } }

const near = (p: number[], q: number[]) => Math.hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
const headOf = (page: Page) => page.textContent('#view-source-run');

describe('the view follows what the robots really do: primitives sent by hand, and runs found by their plan after a reload', () => {
  // 10 s motions take 2 s on the virtual robots: long enough to see one under way on a loaded page.
  const both = bridgeAndApp(0.2);
  let other: TestClient | undefined;
  afterAll(() => other?.close());
  // A real two-robot plan (beam:3 from default pads, verified), and the same plan one second later: the
  // same robots and motion counts, so only its identity tells it apart.
  const plan = realPlan('beam:3', 2);
  const later: PlanDoc = { ...plan, motions: plan.motions.map((m) => ({ ...m, t0: m.t0 + 1, t1: m.t1 + 1 })), stats: { ...plan.stats, makespan_s: plan.stats.makespan_s + 1 } };

  it('moves a robot in the 3D view when a primitive is sent to it by hand: under way once the robot accepts it, then at the end pose the primitive table gives', async () => {
    const { app } = both;
    const { page } = app;
    expect(verifyPlan(plan).ok && verifyPlan(later).ok).toBe(true);
    await loadPlanFile(page, plan, 'beam3-2robots.json');

    await page.click('[data-tab=drive]');
    await page.click('#drive-connect');
    await page.waitForFunction(() => document.querySelector('#drive-status')?.textContent?.startsWith('connected'));
    await page.selectOption('#drive-robot', 'R1');
    await page.selectOption('#drive-motion', 'step_forward');
    await page.click('#drive-send');
    const start = plan.robots[0].start;
    const end = poseAfter(start, 'step_forward') as Pose;
    // Under way: drawn part way through, from where the view had R1 (the plan's start) towards the step's end.
    const moving = await (await page.waitForFunction(() => {
      const r = (window as any).__latticework.live.figures?.robots[0];
      return r?.state === 'moving' && r.moment.u > 0.3 && r.moment.u < 0.7 ? { note: r.note, from: r.moment.from, to: r.moment.to, model: (window as any).__latticework.live.layer.snapshot()[0] } : null;
    }, null, { timeout: 15_000 })).jsonValue() as Drawn;
    expect(await page.getAttribute('#view-source', 'data-source')).toBe('live');
    expect(moving.note).toBe('step_forward by hand');
    expect(moving.from).toEqual(start);
    expect(moving.to).toEqual(end);
    const soles = [moving.model.points[0], moving.model.points[6]];
    expect(Math.max(near(soles[0], footCentre(start.back)), near(soles[1], footCentre(start.front)))).toBeGreaterThan(0.05);
    // Done: standing at the end pose, its feet on the end pose's faces.
    await page.waitForSelector('#drive-log [data-op=motion][data-stage=done]', { timeout: 15_000 });
    const after = await (await page.waitForFunction(() => {
      const r = (window as any).__latticework.live.figures?.robots[0];
      return r && r.state !== 'moving' ? { from: r.moment.from, to: r.moment.to, note: r.note, model: (window as any).__latticework.live.layer.snapshot()[0] } : null;
    })).jsonValue() as Drawn;
    expect(after.from).toEqual(end);
    expect(after.note).toMatch(/then 1 primitive by hand$/);
    expect(near(after.model.points[0], footCentre(end.back))).toBeLessThan(0.05);
    expect(near(after.model.points[6], footCentre(end.front))).toBeLessThan(0.05);
    expect(app.errors).toEqual([]);
  }, 60_000);

  it('brings the Simulate tab\'s plan back after a reload, says so, follows a run of it started elsewhere by its identity, and says that a run of another plan with the same counts is not it', async () => {
    const { app, bridge } = both;
    const { page } = app;
    // Kept in the background: wait until IndexedDB has it.
    for (let k = 0; (await keptPlan(page)) !== 'beam3-2robots.json'; k++) {
      if (k > 100) throw new Error('the plan was not kept in IndexedDB');
      await new Promise((r) => setTimeout(r, 100));
    }
    await page.reload();
    await waitReady(page);
    await page.waitForFunction(() => document.querySelector('#sim-message')?.textContent?.startsWith('restored the plan from the last visit'), null, { timeout: 15_000 });
    expect(await page.textContent('#sim-message')).toMatch(new RegExp(`^restored the plan from the last visit: beam3-2robots\\.json, kept .+ \\(${plan.motions.length} motions\\)$`));
    const restored = await planInPage(page);
    expect(planIdentity(restored!)).toBe(planIdentity(plan));
    // The status line counts what the replay shows: none placed at its start, all at its end.
    await page.click('[data-tab=simulate]');
    expect(await page.textContent('#status')).toMatch(new RegExp(`^replay: placed at the timeline's time 0 of ${plan.target.length} voxels`));
    await page.evaluate(() => { const sim = (window as any).__latticework.sim; sim.seek(sim.replay.makespan); });
    await page.waitForFunction((n) => document.querySelector('#status')?.textContent?.startsWith(`replay: placed at the timeline's time ${n} of ${n} voxels`), plan.target.length);

    // The page reconnects by itself; a run of the plan started by another client is followed, found by identity.
    await page.click('[data-tab=drive]');
    await page.waitForFunction(() => document.querySelector('#drive-status')?.textContent?.startsWith('connected'), null, { timeout: 15_000 });
    other = await TestClient.connect(bridge.ws);
    other.post({ op: 'run', plan });
    await other.waitFor('its first motion', (m) => m.op === 'progress' && m.stage === 'started');
    await page.click('#view-live');
    await page.waitForFunction(() => document.querySelector('#view-source-run')?.textContent?.includes('by its identity'), null, { timeout: 15_000 });
    expect(await headOf(page)).toMatch(/^run-\d+ (running|paused) \(started elsewhere; the Simulate tab's plan, by its identity\)$/);
    await page.waitForFunction(() => (window as any).__latticework.live.figures?.robots.some((r: any) => r.state !== 'unknown'));
    expect(await page.textContent('#status')).toMatch(new RegExp(`^live: placed so far \\d+ of ${plan.target.length} voxels`));
    await screenshot(page, 'follow-identity');

    // Stopped, released, and a run of the later plan: its counts fit the Simulate tab's plan, its identity does not.
    expect(await other.request({ op: 'estop' })).toMatchObject({ op: 'ack', stage: 'done' });
    expect(await other.request({ op: 'release' })).toMatchObject({ op: 'ack', stage: 'done' });
    other.post({ op: 'run', plan: later });
    const run2 = await other.waitFor('the second run', (m) => m.op === 'run' && m.plan === planIdentity(later));
    const runId = run2.op === 'run' ? run2.run : '';
    const line = `${runId} runs another plan (identity ${planIdentity(later)}) than the Simulate tab's (${planIdentity(plan)}): not shown`;
    await page.waitForFunction((l) => document.querySelector('#view-source-run')?.textContent === l, line, { timeout: 15_000 });
    expect((await page.textContent('#drive-problems'))!.split('\n')).toContain(line);
    // None of its robots is drawn as live: no animation of a plan the page does not hold.
    await until('the second run under way', 10_000, () => other!.messages.some((m) => m.op === 'progress' && m.run === runId && m.stage === 'started'));
    expect(await page.evaluate(() => (window as any).__latticework.live.figures.robots.map((r: any) => r.state))).toEqual(['unknown', 'unknown']);
    expect(await other.request({ op: 'estop' })).toMatchObject({ op: 'ack', stage: 'done' });
    expect(app.errors.filter((e) => !/WebSocket|ERR_CONNECTION_REFUSED/.test(e))).toEqual([]);
  }, 90_000);
});
