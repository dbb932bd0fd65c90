import { afterAll, describe, expect, it } from 'vitest';
import type { Page } from 'playwright-core';
import { bridgeAndApp, loadPlanFile, openApp, screenshot, waitReady, type AppPage } from './harness.ts';
import { mv, realPlan, TestClient } from '../bridge/harness.ts';
import { footCentre } from '../../src/app/sim/robot-frames.ts';
import { FOOT_OPEN, FOOT_SEATED, UNCONFIRMED_AMBER } from '../../src/app/viewer/robots.ts';
import { poseAfter } from '../../src/core/robot/primitives.ts';
import { verifyPlan } from '../../src/core/plan/verify.ts';
import type { Pose } from '../../src/core/plan/planfile.ts';

/** One robot as the live view has it (by id), and its model. */
interface Drawn { state: string; note: string; from: Pose; to: Pose; u: number; model: { points: number[][]; body: number; ring: boolean; ringColour: number; feet: number[] } }

function drawn(page: Page, id: string, pred: string): Promise<Drawn> {
  // `pred` is the body of a test on `r` (the robot's figures), run in the page.
  return page.waitForFunction(([robot, test]) => {
    const live = (window as any).__latticework.live;
    const i = live.figures?.robots.findIndex((x: any) => x.id === robot) ?? -1;
    const r = i >= 0 ? live.figures.robots[i] : null;
    return r && new Function('r', `return ${test}`)(r) ? { state: r.state, note: r.note, from: r.moment.from, to: r.moment.to, u: r.moment.u, model: live.layer.snapshot()[i] } : null;
  }, [id, pred] as const, { timeout: 20_000 }).then((h) => h.jsonValue() as Promise<Drawn>);
}

const near = (p: number[], q: number[]) => Math.hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
/** True when the model's soles stand on the pose's two foot faces. */
const standsOn = (d: Drawn, pose: Pose) => near(d.model.points[0], footCentre(pose.back)) < 0.05 && near(d.model.points[6], footCentre(pose.front)) < 0.05;

/** Loads the plan into the Simulate tab, connects from the Drive tab and shows the live robots. */
async function follow(page: Page, plan: ReturnType<typeof realPlan>): Promise<void> {
  await loadPlanFile(page, plan, 'beam3-2robots.json');
  await page.click('[data-tab=drive]');
  await page.click('#drive-connect');
  await page.waitForFunction(() => document.querySelector('#drive-status')?.textContent?.startsWith('connected'), null, { timeout: 15_000 });
  await page.click('#view-live');
}

describe('the view knows every robot\'s hand moves: another client\'s, those from before the page opened, and those its sensors do not confirm', () => {
  // 10 s primitives take 2 s on the virtual robots; R1's second motion ends with its front foot reading no contact.
  const both = bridgeAndApp(0.2, ['--foot-off', 'R1:1']);
  const plan = realPlan('beam:3', 2);
  const [R1, R2] = plan.robots.map((r) => r.id);
  const finalPose = (id: string) => plan.motions.filter((m) => m.robot === id && m.pose).at(-1)!.pose!;
  const stepped = poseAfter(finalPose(R1), 'step_forward') as Pose;
  const twice = poseAfter(stepped, 'step_forward') as Pose;
  let other: TestClient | undefined;
  let late: AppPage | undefined;
  afterAll(async () => { other?.close(); await late?.page.context().close(); });

  it('moves a robot in this page\'s view when another client sends it a primitive by hand: under way from where the run left it, then at the end pose', async () => {
    const { app, bridge } = both;
    const { page } = app;
    expect(verifyPlan(plan).ok).toBe(true);
    expect(typeof stepped === 'object' && typeof twice === 'object').toBe(true);
    await follow(page, plan);
    // Another client runs the plan with every motion already done: the robots stand at its end.
    other = await TestClient.connect(bridge.ws);
    const counts = Object.fromEntries(plan.robots.map((r) => [r.id, plan.motions.filter((m) => m.robot === r.id).length]));
    expect(await other.request({ op: 'run', plan, start: counts })).toMatchObject({ op: 'ack', stage: 'done' });
    const idle = await drawn(page, R1, "r.state === 'idle' && r.note === 'all motions done'");
    expect(idle.from).toEqual(finalPose(R1));

    other.post({ op: 'motion', robot: R1, motion: mv('step_forward') });
    const moving = await drawn(page, R1, "r.state === 'moving' && r.moment.u > 0.3 && r.moment.u < 0.7");
    expect(moving.note).toBe('step_forward by hand');
    expect(moving.from).toEqual(finalPose(R1));
    expect(moving.to).toEqual(stepped);
    expect(standsOn(moving, finalPose(R1))).toBe(false);
    const after = await drawn(page, R1, "r.state === 'idle' && r.note.endsWith('then 1 primitive by hand')");
    expect(after.from).toEqual(stepped);
    expect(standsOn(after, stepped)).toBe(true);
    expect(after.model.ring).toBe(false);
    // The page sent nothing itself: its log has no motion; its robot table says what R1 was told since the run.
    expect(await page.locator('#drive-log [data-op=motion]').count()).toBe(0);
    const handCell = (id: string) => `#drive-robots tr[data-robot=${id}] td[data-field=hand]`;
    await page.waitForFunction((sel) => document.querySelector(sel)?.textContent?.endsWith('done'), handCell(R1));
    expect(await page.textContent(handCell(R1))).toMatch(/^1 since run-\d+: last step_forward done$/);
    expect(await page.textContent(handCell(R2))).toMatch(/^none since run-\d+$/);
    expect(app.errors).toEqual([]);
  }, 90_000);

  it('draws a robot amber, with the reason beside its name, when its foot sensors do not confirm where a hand move put it', async () => {
    const { page } = both.app;
    expect(await other!.request({ op: 'motion', robot: R1, motion: mv('step_forward') })).toMatchObject({ op: 'ack', stage: 'done' });
    const doubt = await drawn(page, R1, "r.state === 'unconfirmed'");
    expect(doubt.note).toBe('step_forward by hand done, but its front foot reads no contact (sensors 1100): its end pose is not confirmed');
    expect(doubt.from).toEqual(twice);
    expect(doubt.model).toMatchObject({ body: UNCONFIRMED_AMBER, ring: true, ringColour: UNCONFIRMED_AMBER, feet: [FOOT_SEATED, FOOT_OPEN] });
    expect(await page.textContent(`#view-source-note [data-robot=${R1}][data-state=unconfirmed]`)).toBe(`${R1}: unconfirmed · ${doubt.note} · ${counts(plan, R1)}/${counts(plan, R1)}`);
    expect(await page.textContent(`#drive-robots tr[data-robot=${R1}] td[data-field=hand]`)).toMatch(/^2 since run-\d+: last step_forward done$/);
    // R2, told nothing, stands where the run left it.
    expect((await drawn(page, R2, "r.state === 'idle'")).from).toEqual(finalPose(R2));
    await screenshot(page, 'hand-unconfirmed');
    expect(both.app.errors).toEqual([]);
  }, 60_000);

  it('draws the robots where their hand moves took them on a page opened after the moves, and on the first page reloaded, from what the bridge keeps', async () => {
    late = await openApp(both.bridge.http);
    await follow(late.page, plan);
    // The reloaded page gets its plan back (IndexedDB) and reconnects by itself.
    const { page } = both.app;
    await page.reload();
    await waitReady(page);
    await page.waitForFunction(() => document.querySelector('#sim-message')?.textContent?.startsWith('restored the plan from the last visit'), null, { timeout: 15_000 });
    await page.click('[data-tab=drive]');
    await page.waitForFunction(() => document.querySelector('#drive-status')?.textContent?.startsWith('connected'), null, { timeout: 15_000 });
    await page.click('#view-live');
    for (const p of [late.page, page]) {
      const r1 = await drawn(p, R1, "r.state !== 'unknown'");
      expect(r1).toMatchObject({ state: 'unconfirmed', from: twice, note: 'step_forward by hand done, but its front foot reads no contact (sensors 1100): its end pose is not confirmed' });
      expect(standsOn(r1, twice)).toBe(true);
      expect(await drawn(p, R2, "r.state === 'idle'")).toMatchObject({ from: finalPose(R2), note: 'all motions done' });
    }
    expect(late.errors).toEqual([]);
    expect(both.app.errors).toEqual([]);
  }, 60_000);
});

const counts = (plan: ReturnType<typeof realPlan>, id: string) => plan.motions.filter((m) => m.robot === id).length;
