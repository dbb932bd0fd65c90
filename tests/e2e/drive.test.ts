import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { loadPreset, openApp, planInSimulate, screenshot, startBridge, type AppPage } from './harness.ts';

describe('drive tab against a running bridge with virtual robots', () => {
  let bridge: Awaited<ReturnType<typeof startBridge>>;
  let app: AppPage;
  beforeAll(async () => {
    bridge = await startBridge();
    app = await openApp(bridge.http);
  });
  afterAll(async () => {
    await app?.page.context().close();
    bridge?.proc.kill('SIGTERM');
  });

  it('connects over the same origin, lists the robots and shows sensor updates while a primitive runs, and what each robot was told by hand', async () => {
    const { page } = app;
    await page.click('[data-tab=drive]');
    await page.click('#drive-connect');
    await page.waitForFunction(() => document.querySelector('#drive-status')?.textContent?.startsWith('connected'));
    expect(await page.textContent('#link-badge')).toBe('bridge: linked');
    expect(await page.locator('#drive-robots tr[data-robot]').count()).toBe(2);
    await page.selectOption('#drive-robot', 'R1');
    await page.selectOption('#drive-motion', 'step_forward');
    await page.click('#drive-send');
    await page.waitForSelector('#drive-log [data-op=motion][data-stage=done]', { timeout: 15_000 });
    // What R1 was told by hand, not a sequence number that stays 0.
    // (The bridge's hand event and its ack to this page may come in either order.)
    await page.waitForFunction(() => document.querySelector('#drive-robots tr[data-robot=R1] td[data-field=hand]')?.textContent?.endsWith('done'));
    expect(await page.textContent('#drive-robots tr[data-robot=R1] td[data-field=hand]')).toBe('1 since the bridge started: last step_forward done');
    expect(await page.textContent('#drive-robots tr[data-robot=R2] td[data-field=hand]')).toBe('none since the bridge started');
    const frames = Number(await page.textContent('#drive-robots tr[data-robot=R1] td[data-field=frames]'));
    expect(frames).toBeGreaterThan(0);
    expect(await page.locator('#drive-robots tr[data-robot=R1] td[data-field=sensors] span').count()).toBe(4);
    await screenshot(page, 'drive');
    expect(app.errors).toEqual([]);
  });

  it('sends the emergency stop from the top bar and the bridge acknowledges it', async () => {
    const { page } = app;
    await page.click('#estop');
    await page.waitForSelector('#drive-log [data-op=estop][data-stage=done]', { timeout: 10_000 });
    // The stop holds: a new primitive is refused until it is released.
    await page.click('#drive-send');
    await page.waitForSelector('#drive-log [data-op=motion][data-stage=error]', { timeout: 10_000 });
    expect(await page.locator('#drive-log [data-op=motion][data-stage=error]').last().textContent()).toMatch(/stopped/);
    await page.click('#drive-release');
    await page.waitForSelector('#drive-log [data-op=release][data-stage=done]');
  });

  it('runs the plan of the simulate tab on the virtual robots and can pause it', async () => {
    const { page } = app;
    // A plan planned here, not the contract's 3-motion example: that one ran in 1.5 s at the bridge's
    // time scale, and a page slowed by load sent its pause after the run had ended ('no run to pause').
    await loadPreset(page, 'beam', '3');
    await page.click('[data-tab=simulate]');
    expect(await planInSimulate(page)).toMatch(/^planned in/);
    const seconds = await page.evaluate(() => (window as any).__latticework.sim.plan.stats.makespan_s as number);
    expect(seconds * 0.05).toBeGreaterThan(5);
    await page.click('[data-tab=drive]');
    await page.click('#drive-run');
    await page.waitForSelector('#drive-log [data-op=run][data-stage=queued]', { timeout: 10_000 });
    await page.click('#drive-pause');
    await page.waitForSelector('#drive-log [data-op=pause][data-stage=done]', { timeout: 10_000 });
    await page.click('#drive-resume');
    await page.waitForSelector('#drive-log [data-op=run][data-stage=done]', { timeout: 20_000 });
    await screenshot(page, 'drive-run');
    expect(app.errors).toEqual([]);
  });

  it('shows how many motions each robot of a run has done and, after an emergency stop, the motion it stopped at', async () => {
    const { page } = app;
    await loadPreset(page, 'beam', '3');
    await page.click('[data-tab=simulate]');
    expect(await planInSimulate(page)).toMatch(/^planned in/);
    const total = await page.evaluate(() => (window as any).__latticework.sim.plan.motions.length as number);
    await page.click('[data-tab=drive]');
    // Connected by the first test; connect here when run alone.
    if (await page.isEnabled('#drive-connect') && !(await page.textContent('#drive-status'))!.startsWith('connected')) await page.click('#drive-connect');
    await page.waitForFunction(() => document.querySelector('#drive-status')?.textContent?.startsWith('connected'));
    // The tab shows the last run (the test above's) until the bridge has checked this plan and started it.
    const earlier = await page.textContent('#drive-run-state');
    await page.click('#drive-run');
    await page.waitForFunction((was) => { const s = document.querySelector('#drive-run-state')?.textContent ?? ''; return s !== was && /^run-\d+: running$/.test(s); }, earlier, { timeout: 15_000 });
    const done = () => page.textContent('#drive-run-robots tr[data-robot=R1] td[data-field=done]');
    await page.waitForFunction(() => /^ [1-9]\d* \//.test(document.querySelector('#drive-run-robots tr[data-robot=R1] td[data-field=done]')?.textContent ?? ''), null, { timeout: 15_000 });
    expect(await done()).toMatch(new RegExp(` / ${total}$`));
    expect(await page.textContent('#drive-run-robots tr[data-robot=R1] td[data-field=now]')).toMatch(/^motion \d+ \w+ (started|done)$/);
    await screenshot(page, 'drive-run-progress');
    await page.click('#estop');
    await page.waitForSelector('#drive-run-state[data-state=stopped]', { timeout: 10_000 });
    // A motion that finished just as the stop arrived moves both figures on by one: wait until they agree.
    const row = '#drive-run-robots tr[data-robot=R1]';
    await page.waitForFunction((sel) => {
      const done = document.querySelector(`${sel} td[data-field=done]`)?.textContent?.match(/(\d+) \//)?.[1];
      return document.querySelector(`${sel} td[data-field=now]`)?.textContent === `stopped at motion ${done}: emergency stop`;
    }, row, { timeout: 5000 });
    expect(Number((await done())!.match(/(\d+) \//)![1])).toBeLessThan(total);
    await screenshot(page, 'drive-run-stopped');
    await page.click('#drive-release');
    await page.waitForSelector('#drive-log [data-op=release][data-stage=done]');
    expect(app.errors).toEqual([]);
  });
});

describe('drive tab without a bridge', () => {
  it('says the bridge is not reachable and keeps the design editable', async () => {
    const app = await openApp();
    const { page } = app;
    await page.click('[data-tab=drive]');
    await page.fill('#drive-url', 'ws://127.0.0.1:9/ws');
    await page.click('#drive-connect');
    await page.waitForFunction(() => document.querySelector('#drive-status')?.textContent?.startsWith('bridge not reachable'));
    await page.click('#estop');
    expect(await page.textContent('#status')).toContain('not connected to the bridge');
    await page.click('[data-tab=design]');
    await page.click('#preset-load');
    expect(await page.evaluate(() => (window as any).__latticework.doc.count)).toBe(6);
    await page.context().close();
  });
});
