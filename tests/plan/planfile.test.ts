import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { ArgKind, MotionLog, parsePlan, planDocOf, PlanFileError, writePlan, writePlanStream, type PlanHeader } from '../../src/core/plan/planfile.ts';

const text = readFileSync('tests/fixtures/plan-contract-example.json', 'utf8');

describe('plan file', () => {
  it('round-trips the contract example through write and parse', () => {
    const doc = parsePlan(text);
    expect(parsePlan(writePlan(doc))).toEqual(doc);
    expect(doc.motions[1].pose?.front.cell).toEqual([2, 0, 0]);
  });

  it.each([
    ['not JSON', '{oops', /^plan file is not JSON/],
    ['another format', JSON.stringify({ ...JSON.parse(text), format: 'latticework/structure' }), /format is "latticework\/structure"/],
    ['a newer version', JSON.stringify({ ...JSON.parse(text), version: 2 }), /version 2 is not supported/],
    ['a fractional cell', text.replace('[3,0,0]]', '[3,0.5,0]]'), /^plan file: target\[0\]\[1\]: .*int/],
    ['a bad face', text.replace('"face": "+z" },\n                          "front"', '"face": "up" },\n                          "front"'), /robots\[0\]\.start\.back\.face/],
  ])('rejects %s with one line naming where', (_what, input, pattern) => {
    let err: unknown;
    try { parsePlan(input); } catch (e) { err = e; }
    expect(err).toBeInstanceOf(PlanFileError);
    expect((err as Error).message).toMatch(pattern);
    expect((err as Error).message).not.toContain('\n');
  });

  it('streams a packed motion log to the same document as materializing it', async () => {
    const doc = parsePlan(text);
    const { motions, ...header } = doc;
    const log = new MotionLog({ ox: -2, oy: -2, oz: -2, nx: 8, ny: 5, nz: 5 }, 1);
    for (const m of motions) {
      const t = log.typeId(m.type);
      if (m.pose) log.push(0, t, m.t0, m.t1 - m.t0, ArgKind.Pose, log.packPose(m.pose));
      else if (m.cell) log.push(0, t, m.t0, m.t1 - m.t0, ArgKind.Cell, log.cellIndex(m.cell));
      else log.push(0, t, m.t0, m.t1 - m.t0, ArgKind.Station, 0);
    }
    const chunks: string[] = [];
    await writePlanStream(header as PlanHeader, log, (c) => { chunks.push(c); }, 16);
    expect(chunks.length).toBeGreaterThan(2);
    expect(parsePlan(chunks.join(''))).toEqual(doc);
    expect(planDocOf(header as PlanHeader, log)).toEqual(doc);
  });

  it('refuses to pack a pose whose feet are not side by side on one face', () => {
    const log = new MotionLog({ ox: 0, oy: 0, oz: 0, nx: 4, ny: 4, nz: 4 });
    expect(() => log.packPose({ back: { cell: [0, 0, 0], face: '+z' }, front: { cell: [2, 0, 0], face: '+z' } })).toThrow(/flat/);
  });
});
