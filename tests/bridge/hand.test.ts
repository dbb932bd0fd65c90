// Primitives sent by hand, as every client hears of them: `hand` events and the hand moves a status
// gives (docs/protocol.md 2.4), on the real serial path (socat PTY pair, the virtual robot process).
import { describe, expect, it } from 'vitest';
import type { ServerMessage } from '../../src/core/protocol/messages.ts';
import { defaultMotionModel } from '../../server/motion-model.ts';
import { mv, realPlan, TIME_SCALE, type TestClient } from './harness.ts';
import { client, deferrals, rig } from './rig.ts';

const defer = deferrals();
type Hand = Extract<ServerMessage, { op: 'hand' }>;
const handEvents = (c: TestClient): Hand[] => c.messages.filter((m): m is Hand => m.op === 'hand');
const ALL = [true, true, true, true];

describe('primitives sent by hand, told to every client', () => {
  it('tells every client, not only the sender, once the robot accepts a primitive (how long it should take) and when it is done (with the four foot sensors it reported)', async () => {
    const { bridge } = await rig(defer, []);
    const sender = await client(defer, bridge.urls.ws), other = await client(defer, bridge.urls.ws);
    const motion = mv('step_forward');
    expect(await sender.request({ op: 'motion', robot: 'R1', motion })).toMatchObject({ op: 'ack', stage: 'done' });
    await other.waitFor('the done event', (m) => m.op === 'hand' && m.stage === 'done');
    const expected_ms = defaultMotionModel.durationS(motion) * 1000 * TIME_SCALE;
    for (const c of [sender, other]) {
      expect(handEvents(c).map(({ seq: _s, ...e }) => e)).toEqual([
        { op: 'hand', robot: 'R1', after: null, index: 0, motion, stage: 'accepted', expected_ms },
        { op: 'hand', robot: 'R1', after: null, index: 0, motion, stage: 'done', expected_ms, sensors: ALL },
      ]);
    }
    // A request the bridge refuses, and one for a robot that never answered, move nothing: no event.
    expect(await sender.request({ op: 'motion', robot: 'R9', motion })).toMatchObject({ op: 'error', code: 'unknown_robot' });
    expect(await sender.request({ op: 'motion', robot: 'R1', motion: 'Q' })).toMatchObject({ op: 'error', code: 'bad_message' });
    expect(handEvents(other)).toHaveLength(2);
    // The bridge says it sends them.
    expect(sender.messages.find((m) => m.op === 'hello')).toMatchObject({ capabilities: expect.arrayContaining(['hand']) });
  });

  it('tells them of a hand move that failed once under way, with its code, and of one whose foot reads no contact at its end, with the sensors the robot reported', async () => {
    // R1's first motion never seats; R2's first ends with the foot that stayed put reading no contact.
    const { bridge } = await rig(defer, ['--seat-fail', 'R1:0', '--foot-off', 'R2:0']);
    const c = await client(defer, bridge.urls.ws);
    const step = mv('step_forward');
    expect(await c.request({ op: 'motion', robot: 'R1', motion: step })).toMatchObject({ op: 'error', code: 'seat' });
    expect(await c.request({ op: 'motion', robot: 'R2', motion: step })).toMatchObject({ op: 'ack', stage: 'done' });
    await c.waitFor('R2 done', (m) => m.op === 'hand' && m.robot === 'R2' && m.stage === 'done');
    const [r1, r2] = ['R1', 'R2'].map((r) => handEvents(c).filter((e) => e.robot === r).at(-1)!);
    expect(r1).toMatchObject({ stage: 'failed', code: 'seat', message: expect.stringMatching(/did not seat/) });
    // step_forward puts the back foot down last (front foot first): the front one, which stayed, reads none.
    expect(defaultMotionModel.placedFoot(step)).toBe('B');
    expect(r2).toMatchObject({ stage: 'done', sensors: [true, true, false, false] });
  });

  it('answers a status with each robot\'s hand moves since its last run, at most its limit (the oldest forgotten, and counted), and a run starts its robots\' lists afresh', async () => {
    const { bridge } = await rig(defer, [], ['R1', 'R2'], { handMovesKept: 3 });
    const c = await client(defer, bridge.urls.ws);
    const turns = ['turn_90', 'turn_270', 'turn_90', 'turn_270', 'turn_90'] as const;
    for (const t of turns) expect(await c.request({ op: 'motion', robot: 'R1', motion: mv(t) })).toMatchObject({ op: 'ack', stage: 'done' });
    const status = await c.request({ op: 'status' });
    expect(status.op === 'status' && status.hand).toEqual([{
      robot: 'R1', after: null, dropped: 2,
      moves: [2, 3, 4].map((index) => ({ index, motion: mv(turns[index]), stage: 'done', expected_ms: expect.any(Number), sensors: ALL, elapsed_ms: expect.any(Number) })),
    }]);
    // A run of R1 (its plan's motions already done: it ends at once) starts its list again, after that run.
    const plan = realPlan('beam:3', 1);
    const run = await c.request({ op: 'run', plan, start: { R1: plan.motions.length } });
    expect(run).toMatchObject({ op: 'ack', stage: 'done', run: 'run-1' });
    expect(await c.request({ op: 'motion', robot: 'R1', motion: mv('turn_90') })).toMatchObject({ op: 'ack', stage: 'done' });
    const again = await c.request({ op: 'status' });
    expect(again.op === 'status' && again.hand).toEqual([{ robot: 'R1', after: 'run-1', dropped: 0, moves: [expect.objectContaining({ index: 0, stage: 'done' })] }]);
  });
});
