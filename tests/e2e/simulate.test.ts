import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { appPerSuite, loadPreset, openApp, pixelCensus, planInPage, planInSimulate, playedToEnd, screenshot, settled } from './harness.ts';
import { planProblems } from '../plan/helpers.ts';
import { tracedAppPerSuite, tracePage } from './page-trace.ts';
import type { Page } from 'playwright-core';

/** Loads the cube preset of the given side and sets up `robots` robots on default station pads in the simulate tab. */
async function cubeWithRobots(page: Page, side: number, robots: number): Promise<void> {
  await loadPreset(page, 'cube', String(side));
  await page.click('[data-tab=simulate]');
  await page.fill('#sim-robots', String(robots));
  await page.selectOption('#sim-layout', 'default');
}

// The example plan of contracts/plan.md.
const examplePlan = readFileSync('tests/fixtures/plan-contract-example.json');

describe('simulate tab in Chromium', () => {
  const app = appPerSuite();

  it('loads a plan file, plays the timeline to the end and shows the statistics and robot outputs', async () => {
    const { page } = app;
    await page.click('[data-tab=simulate]');
    await page.setInputFiles('#sim-load', { name: 'plan.json', mimeType: 'application/json', buffer: examplePlan });
    await page.waitForSelector('#sim-stats td[data-stat=motions]');
    expect(await page.textContent('#sim-stats td[data-stat=motions]')).toBe('3');
    expect(await page.textContent('#sim-stats td[data-stat="build time"]')).toBe('0.50 min');
    await page.selectOption('#sim-speed', '60');
    // Space plays once the focus has left the form fields (the view has it after a click).
    await page.click('#canvas', { position: { x: 5, y: 5 } });
    await page.keyboard.press(' ');
    await page.waitForFunction(() => (window as any).__latticework.sim.time > 12);
    await screenshot(page, 'simulate-mid');
    await playedToEnd(page, 10_000);
    expect(await page.textContent('#sim-time')).toContain('1/1 placed');
    expect(await page.textContent('#sim-outputs')).toContain('step number3 of 3');
    expect(await page.textContent('#sim-play')).toBe('Play');
    await settled(page);
    const px = await pixelCensus(page);
    expect(px.other).toBeGreaterThan(0);
    await screenshot(page, 'simulate-end');
    expect(app.errors).toEqual([]);
  });

  it('outlines faintly the voxels a replay has still to place, from its start', async () => {
    const { page } = app;
    await page.evaluate(() => (window as any).__latticework.sim.seek(0));
    expect(await page.textContent('#sim-time')).toContain('0/1 placed');
    await screenshot(page, 'simulate-ghost');
    // Nothing placed yet: the pale blue pixels are the outline of the one target voxel (~840; ~100
    // without it, from the robot's shading and the z axis).
    expect((await pixelCensus(page)).voxel).toBeGreaterThan(400);
  });

  it('plays with Space and steps with . right after the timeline was dragged', async () => {
    const { page } = app;
    const box = (await page.locator('#sim-scrub').boundingBox())!;
    await page.mouse.click(box.x + box.width * 0.3, box.y + box.height / 2);
    const t0 = await page.evaluate(() => (window as any).__latticework.sim.time as number);
    expect(t0).toBeGreaterThan(0);
    await page.keyboard.press('.');
    expect(await page.evaluate(() => (window as any).__latticework.sim.time as number)).toBeGreaterThan(t0);
    await page.keyboard.press(' ');
    expect(await page.evaluate(() => (window as any).__latticework.sim.playing as boolean)).toBe(true);
    await page.keyboard.press(' ');
    expect(await page.evaluate(() => (window as any).__latticework.sim.playing as boolean)).toBe(false);
  });

  it('says what is wrong with a malformed plan file and keeps the loaded plan', async () => {
    const { page } = app;
    await page.setInputFiles('#sim-load', { name: 'bad.json', mimeType: 'application/json', buffer: Buffer.from('{"format":"latticework/plan","version":1,"gravity":true,"seed":[],"target":[],"stations":[],"robots":[],"motions":[{"robot":"R1","t0":"5","t1":1}],"stats":{"makespan_s":1,"motions":1}}') });
    await page.waitForFunction(() => document.querySelector('#sim-message')?.textContent?.includes('motions[0]'));
    expect(await page.getAttribute('#sim-message', 'class')).toBe('error');
    expect(await page.textContent('#sim-stats td[data-stat=motions]')).toBe('3');
  });

  it('plans a small structure in the worker and plays the build to the end with every voxel placed', async () => {
    const { page } = app;
    await loadPreset(page, 'beam', '3');
    await page.click('[data-tab=simulate]');
    expect(await page.textContent('#sim-sequence option[value=default]')).toBe('default: algorithm 1');
    expect(await planInSimulate(page)).toMatch(/^planned in/);
    expect(await page.textContent('#sim-stats td[data-stat=voxels]')).toBe('3');
    // One robot without a chosen order: algorithm 1, as `plan` without --sequence.
    expect(await page.textContent('#sim-stats td[data-stat="build order"]')).toBe('manhattan');
    expect(await page.textContent('#sim-stats td[data-stat="makespan / lower bound"]')).toMatch(/^\d+\.\d\d \(bound/);
    await page.selectOption('#sim-speed', '1000');
    await page.click('#sim-play');
    await playedToEnd(page, 20_000);
    expect(await page.textContent('#sim-time')).toContain('3/3 placed');
    const motions = await page.textContent('#sim-stats td[data-stat=motions]');
    expect(await page.textContent('#sim-stats td[data-stat="motions done"]')).toBe(`${motions} of ${motions}`);
    await screenshot(page, 'simulate-planned-end');
    await page.selectOption('#sim-colour', 'rank');
    expect(await page.textContent('#legend')).toMatch(/^layer \(algorithm 1: Manhattan\)/);
    expect(await page.isVisible('#legend')).toBe(true);
    expect(app.errors).toEqual([]);
  });

  it('shows a running plan as under way with its fraction, candidate, searches made and seconds, keeps the page free, and cancels it keeping the plan before', async () => {
    const { page } = app;
    await cubeWithRobots(page, 8, 3);
    await page.click('#sim-plan');
    await page.waitForFunction(() => /^planning 512 voxels with 3 robots… \d+ % \(candidate [12] of 2: (stepped|rank)\)(, searching)? · [\d.]+( [kMG])? searches, [1-9]\d* s \(Cancel stops it\)$/.test(document.querySelector('#sim-message')?.textContent ?? ''), null, { timeout: 10_000 });
    // The planner reports a fraction, so the bar is determinate.
    expect(await page.$eval('#sim-progress', (p) => (p as HTMLProgressElement).position)).toBeGreaterThanOrEqual(0);
    // The planner is in a worker: the page's own thread stays free (a timer fires at once).
    const lag = await page.evaluate(() => new Promise<number>((r) => { const t0 = performance.now(); setTimeout(() => r(performance.now() - t0), 0); }));
    expect(lag).toBeLessThan(250);
    await page.click('#sim-cancel');
    await page.waitForFunction(() => document.querySelector('#sim-message')?.textContent === 'planning cancelled; the plan shown is the one before');
    expect(await page.isDisabled('#sim-plan')).toBe(false);
    expect(await page.textContent('#sim-stats td[data-stat=voxels]')).toBe('3');
  });

  it('moves the progress bar and its text forward through a plan of a few seconds, to a plan the verifier accepts', async () => {
    const { page } = app;
    await cubeWithRobots(page, 7, 2);
    await page.fill('#sim-stations', '4');
    // What the bar and the message show, sampled every 50 ms in the page from the click until the plan is done.
    const seen = await page.evaluate(() => new Promise<{ value: number; position: number; text: string }[]>((resolve) => {
      const out: { value: number; position: number; text: string }[] = [];
      const bar = document.querySelector('#sim-progress') as HTMLProgressElement, msg = document.querySelector('#sim-message')!;
      (document.querySelector('#sim-plan') as HTMLButtonElement).click();
      const timer = setInterval(() => {
        const text = msg.textContent ?? '';
        if (!text.startsWith('planning 343 voxels')) { clearInterval(timer); resolve(out); } else out.push({ value: bar.value, position: bar.position, text });
      }, 50);
    }));
    await page.waitForFunction(() => document.querySelector('#sim-message')?.textContent?.startsWith('planned in'), null, { timeout: 60_000 });
    const fractions = seen.filter((x) => x.position >= 0).map((x) => x.value);
    // Several distinct fractions between 0 and 1, never going back (no retry is needed on this cube).
    expect(new Set(fractions.filter((f) => f > 0 && f < 1)).size).toBeGreaterThan(2);
    for (let i = 1; i < fractions.length; i++) expect(fractions[i]).toBeGreaterThanOrEqual(fractions[i - 1]);
    // Stations on four sides: the stepped front, algorithm 2 and the pyramid in lanes and without, each named in turn.
    const candidates = [...new Set(seen.map((x) => /candidate (\d) of 4: ([\w ]+)\)/.exec(x.text)?.slice(1, 3).join(' ')).filter(Boolean))];
    expect(candidates).toEqual(['1 stepped', '2 rank', '3 pyramid', '4 pyramid without lanes']);
    expect(seen.some((x) => /… \d+ % \(candidate \d of 4: [\w ]+\)(, searching)? · [\d.]+( [kMG])? searches, \d+ s \(Cancel stops it\)$/.test(x.text))).toBe(true);
    // The heartbeat: the searches made only grow while it plans.
    const beats = seen.map((x) => Number(/· (\d+) searches/.exec(x.text)?.[1] ?? -1)).filter((n) => n >= 0);
    expect(beats.length).toBeGreaterThan(2);
    for (let i = 1; i < beats.length; i++) expect(beats[i]).toBeGreaterThanOrEqual(beats[i - 1]);
    expect(await page.$eval('#sim-progress', (p) => (p as HTMLProgressElement).value)).toBe(1);
    const plan = (await planInPage(page))!;
    expect(plan.target).toHaveLength(343);
    expect(planProblems(plan)).toEqual([]);
    expect(app.errors).toEqual([]);
  });

  it('plans a 3×3×3 cube with two robots in the stepped front, into a plan the verifier accepts, and names that order', async () => {
    const { page } = app;
    await cubeWithRobots(page, 3, 2);
    expect(await page.textContent('#sim-sequence option[value=default]')).toBe('default: best of stepped, rank');
    await page.selectOption('#sim-sequence', 'stepped');
    expect(await planInSimulate(page)).toMatch(/^planned in/);
    expect(await page.textContent('#sim-stats td[data-stat=robots]')).toBe('2');
    // Left to choose, the planner keeps algorithm 2 on this cube (1250 s against 1290 s), so this
    // shows the selection reached it.
    expect(await page.textContent('#sim-stats td[data-stat="build order"]')).toBe('stepped');
    const plan = (await planInPage(page))!;
    expect(plan.target).toHaveLength(27);
    expect(planProblems(plan)).toEqual([]);
    await page.selectOption('#sim-colour', 'rank');
    expect(await page.textContent('#legend')).toMatch(/^rank \(stepped front\)/);
    await screenshot(page, 'simulate-stepped-two-robots');
    expect(app.errors).toEqual([]);
  });

  it('lists why a design cannot be built one problem a line, within the panel, and outlines the cells it names in red', async () => {
    // A page of its own: no plan from the tests above in the view (a robot's red would count).
    const fresh = await openApp();
    const { page } = fresh;
    // A beam and four voxels in the air, each with nothing below.
    const floating = { format: 'latticework/structure', version: 1, pitch_mm: 101.6, voxels: [[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 0, 2], [5, 0, 3], [7, 0, 3], [9, 0, 3]] };
    await page.click('[data-tab=design]');
    await page.setInputFiles('#import', { name: 'floating.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(floating)) });
    await page.waitForFunction(() => (window as any).__latticework.doc.count === 7);
    await page.click('[data-tab=simulate]');
    await page.fill('#sim-robots', '1');
    await page.fill('#sim-stations', '1');
    const red = async () => (await pixelCensus(page)).red;
    const base = await red(); // the x axis
    const msg = await planInSimulate(page);
    const lines = msg!.split('\n');
    expect(lines[0]).toBe('the structure cannot be built: 4 problems, their 4 cells outlined in red');
    expect(lines.slice(1, 4)).toEqual([expect.stringMatching(/^• .*\[1,0,2\]$/), expect.stringMatching(/^• .*\[5,0,3\]$/), expect.stringMatching(/^• .*\[7,0,3\]$/)]);
    expect(lines[4]).toBe('… and 1 more');
    // Every line fits the panel: nothing is cut off at its edge.
    expect(await page.$eval('#sim-message', (e) => e.scrollWidth <= e.clientWidth)).toBe(true);
    await screenshot(page, 'simulate-unbuildable');
    expect(await red()).toBeGreaterThan(base + 50);
    // The outlines belong to this tab and this design.
    await page.click('[data-tab=design]');
    expect(await red()).toBe(base);
    await page.click('[data-tab=simulate]');
    expect(await red()).toBeGreaterThan(base + 50);
    await page.click('[data-tab=design]');
    await page.keyboard.press('Control+z');
    await page.click('[data-tab=simulate]');
    expect(await red()).toBe(base);
    expect(fresh.errors).toEqual([]);
    await page.context().close();
  });

  it('refuses two towers apart for one robot at four stations at once, with the start rule\'s line, and outlines the far tower in red', async () => {
    const fresh = await openApp();
    const { page } = fresh;
    const voxels: number[][] = [];
    for (const x0 of [0, 8]) for (let z = 0; z < 3; z++) for (let y = 0; y < 2; y++) for (let x = x0; x < x0 + 2; x++) voxels.push([x, y, z]);
    await page.click('[data-tab=design]');
    await page.setInputFiles('#import', { name: 'towers.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify({ format: 'latticework/structure', version: 1, pitch_mm: 101.6, voxels })) });
    await page.waitForFunction(() => (window as any).__latticework.doc.count === 24);
    await page.click('[data-tab=simulate]');
    await page.fill('#sim-robots', '1');
    await page.fill('#sim-stations', '4');
    const base = (await pixelCensus(page)).red;
    const lines = (await planInSimulate(page))!.split('\n');
    expect(lines[0]).toBe('the structure cannot be built: 1 problem, their 12 cells outlined in red');
    expect(lines[1]).toMatch(/^• 12 of 24 cells can be placed by no plan: no pose that places them can be reached from where the robot starts, .*: \[8,0,0\] \[9,0,0\] \[8,1,0\] \[9,1,0\] \[8,0,1\] and 7 more; join them with supports \(--supports, the app's Add supports\), add robots or put a station nearer$/);
    expect(lines).toHaveLength(2);
    expect((await pixelCensus(page)).red).toBeGreaterThan(base + 50);
    await screenshot(page, 'simulate-towers-apart');
    expect(fresh.errors).toEqual([]);
    await page.context().close();
  });

  it('clears the plan in view when the next plan fails: no robots, timeline or statistics of the old plan, the design with its problems shown', async () => {
    const { page } = app;
    await loadPreset(page, 'beam', '3');
    await page.click('[data-tab=simulate]');
    await page.fill('#sim-robots', '1');
    await page.fill('#sim-stations', '1');
    expect(await planInSimulate(page)).toMatch(/^planned in/);
    expect(await page.isDisabled('#sim-play')).toBe(false);
    const floating = { format: 'latticework/structure', version: 1, pitch_mm: 101.6, voxels: [[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 0, 2]] };
    await page.click('[data-tab=design]');
    await page.setInputFiles('#import', { name: 'floating.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(floating)) });
    await page.waitForFunction(() => (window as any).__latticework.doc.count === 4);
    await page.click('[data-tab=simulate]');
    // The old plan is still there until the new one fails.
    expect(await page.textContent('#sim-stats td[data-stat=voxels]')).toBe('3');
    expect(await planInSimulate(page)).toMatch(/^the structure cannot be built: 1 problem, its cell outlined in red/);
    expect(await planInPage(page)).toBe(null);
    expect(await page.textContent('#sim-stats')).toBe('no plan: the last planning failed (the plan before it was cleared)');
    for (const id of ['#sim-play', '#sim-back', '#sim-fwd', '#sim-export']) expect(await page.isDisabled(id)).toBe(true);
    expect(await page.textContent('#sim-time')).toBe('');
    expect(await page.$eval('#sim-robot', (s) => (s as HTMLSelectElement).options.length)).toBe(0);
    expect(await page.isVisible('#legend')).toBe(false);
    // Space plays nothing.
    await page.click('#canvas', { position: { x: 5, y: 5 } });
    await page.keyboard.press(' ');
    expect(await page.evaluate(() => (window as any).__latticework.sim.playing)).toBe(false);
    // The view shows the design the failure is about, with its problem outlined in red, and no robot.
    const shown = () => page.evaluate(() => { const lw = (window as any).__latticework; return { design: lw.display.doc === lw.doc, robots: lw.sim.robots.group.visible as boolean }; });
    expect(await shown()).toEqual({ design: true, robots: false });
    await screenshot(page, 'simulate-failed-cleared');
    const red = (await pixelCensus(page)).red;
    await page.click('[data-tab=design]');
    expect(red).toBeGreaterThan((await pixelCensus(page)).red + 50);
    await page.click('[data-tab=simulate]');
    expect(await shown()).toEqual({ design: true, robots: false });
    expect(app.errors).toEqual([]);
  });

  it('refuses leg links too short for the primitives with the reason inline and keeps the last good robot', async () => {
    const { page } = app;
    await page.fill('#sim-a1', '30');
    await page.waitForSelector('#sim-geometry.error');
    expect(await page.textContent('#sim-geometry')).toMatch(/^robot geometry refused: \w+ cannot be done: .*out of reach/);
    await page.fill('#sim-a1', '72');
    await page.waitForFunction(() => document.querySelector('#sim-geometry')?.className === 'note');
    expect(await page.textContent('#sim-geometry')).toBe('');
  });
});

describe('a long plan in the simulate tab', () => {
  const app = tracedAppPerSuite();

  it("scrubs a 10³ cube's one-robot plan (over 20 000 motions) in well under a frame a step, and plays all of it at 100 000× in seconds", async () => {
    const { page } = app;
    await cubeWithRobots(page, 10, 1);
    await page.fill('#sim-stations', '1');
    expect(await planInSimulate(page)).toMatch(/^planned in/);
    expect(Number(await page.textContent('#sim-stats td[data-stat=motions]'))).toBeGreaterThan(20_000);
    // A build of days reads in hours and minutes (4609.67 min tells a person little), its bound too.
    const hours = await page.textContent('#sim-stats td[data-stat="build time"]');
    expect(hours).toMatch(/^\d{2,} h( [1-5]?\d min)?$/);
    expect(await page.textContent('#sim-stats td[data-stat="makespan / lower bound"]')).toMatch(/^\d+\.\d\d \(bound \d+ h( \d+ min)?\)$/);
    expect(await page.textContent('#sim-time')).toBe(`t = 0 s / ${hours} · 0/1000 placed`);
    const plan = (await planInPage(page))!;
    expect(planProblems(plan)).toEqual([]);
    // Each step of a drag along the timeline: the CPU time of its input handler (Chromium's trace of the
    // page's thread, page-trace.ts), as the user's scrub drives it.
    const trace = await tracePage(app.browser, page, () => page.evaluate(() => {
      const scrub = document.querySelector('#sim-scrub') as HTMLInputElement, max = Number(scrub.max);
      for (let i = 1; i <= 30; i++) {
        scrub.value = String((max * i) / 31);
        scrub.dispatchEvent(new Event('input'));
      }
    }));
    const steps = trace.dispatches.filter((d) => d.type === 'input').map((d) => d.cpu).sort((a, b) => a - b);
    expect(steps).toHaveLength(30);
    // The lower quartile: steps that place no voxel cost only the timeline. Their wall time was 7 ms at load
    // 13 and up to 15 ms at load 20 on 2 cores; ≥ 30 ms when every step redrew all the bars. (Steps that
    // place voxels also rebuild the view: median 11 ms wall at load 13, 45 ms at load 20.)
    expect(steps[7], `steps' CPU (ms): ${steps.map((t) => t.toFixed(1)).join(' ')}`).toBeLessThan(15);
    await page.selectOption('#sim-speed', '100000');
    await page.click('#sim-play');
    await playedToEnd(page, 15_000);
    expect(await page.textContent('#sim-time')).toBe(`t = ${hours} / ${hours} · 1000/1000 placed · done`);
    await screenshot(page, 'simulate-cube10-end');
    expect(app.errors).toEqual([]);
    // Measured alone at load 14 on 2 cores: 17 s (the cube 4 s, planning 6 s, the plan's text 3 s, the
    // scrub, the play and the screenshot 3 s). The default 30 s was hit at load 10-14 in full runs while
    // the plan came over as an object (12.8 s of it alone: planInPage); 60 s leaves 3.5× that baseline.
  }, 60_000);
});
