// Robot kinematics figures: closed-form IK solves per second (the hot-path solver, no allocation) and
// keyframes per second when sampling every primitive of the table (all reach cells for pick/place) into
// reused buffers; plus compiling and sweeping for collisions, which happen once per robot description.
import { DEFAULT_ROBOT } from '../src/core/robot/description.ts';
import { IK_SIZE, IkStatus, solveLeg } from '../src/core/robot/kinematics.ts';
import { MOTION_TYPES, REACH } from '../src/core/robot/primitives.ts';
import { sweepProgram } from '../src/core/robot/collision.ts';
import { KEYFRAME_STRIDE, Sampler, compileMotion, keyframeCount, sampleMotion, type MotionOptions, type Program } from '../src/core/robot/trajectory.ts';

function time(fn: () => number, minMs = 300): { perSec: number; units: number; ms: number } {
  fn(); // warm up
  let units = 0;
  const t0 = performance.now();
  let t = t0;
  while (t - t0 < minMs) { units += fn(); t = performance.now(); }
  return { perSec: (units * 1000) / (t - t0), units, ms: t - t0 };
}

export default async function bench(): Promise<void> {
  const d = DEFAULT_ROBOT;
  // IK: 4096 targets across the annulus, solved round-robin.
  const n = 4096, xs = new Float64Array(n), ys = new Float64Array(n);
  let seed = 12345;
  const rnd = () => ((seed = (seed * 1103515245 + 12345) >>> 0) / 2 ** 32);
  for (let i = 0; i < n; i++) {
    const r = Math.abs(d.a1_mm - d.a2_mm) + 1 + rnd() * (d.a1_mm + d.a2_mm - Math.abs(d.a1_mm - d.a2_mm) - 2), phi = rnd() * 2 * Math.PI;
    xs[i] = r * Math.cos(phi); ys[i] = r * Math.sin(phi);
  }
  const out = new Float64Array(IK_SIZE);
  let bad = 0;
  const ik = time(() => {
    for (let i = 0; i < n; i++) if (solveLeg(d.a1_mm, d.a2_mm, xs[i], ys[i], 0, out) !== IkStatus.OK) bad++;
    return n;
  });
  if (bad) throw new Error(`bench: ${bad} IK targets failed`);

  const variants: [string, MotionOptions][] = MOTION_TYPES.flatMap((t) =>
    t === 'pick' || t === 'place' ? REACH.map((_, reach) => [t, { reach }] as [string, MotionOptions]) : [[t, {}] as [string, MotionOptions]]);
  const programs: Program[] = variants.map(([t, o]) => compileMotion(d, t as (typeof MOTION_TYPES)[number], o));
  const buffers = programs.map((p) => new Float64Array(keyframeCount(d, p) * KEYFRAME_STRIDE));
  const frames = programs.reduce((s, p) => s + keyframeCount(d, p), 0);
  const sampler = new Sampler(d);
  const kf = time(() => { programs.forEach((p, i) => sampleMotion(d, p, buffers[i], sampler)); return frames; });
  const compile = time(() => { for (const [t, o] of variants) compileMotion(d, t as (typeof MOTION_TYPES)[number], o); return variants.length; });
  const sweep = time(() => { for (const p of programs) sweepProgram(d, p, sampler); return programs.length; }, 1000);

  console.log('| figure | value |');
  console.log('| --- | --- |');
  console.log(`| IK solves per second (solveLeg, reachable targets) | ${(ik.perSec / 1e6).toFixed(2)} M/s |`);
  console.log(`| keyframes per second (${programs.length} primitives, ${frames} keyframes a set, reused buffers) | ${(kf.perSec / 1e6).toFixed(2)} M/s |`);
  console.log(`| full primitive set sampled | ${((frames / kf.perSec) * 1e3).toFixed(3)} ms |`);
  console.log(`| one keyframe costs (ratio, robust to machine load) | ${(ik.perSec / kf.perSec).toFixed(1)} IK solves |`);
  console.log(`| compile a primitive | ${(1e6 / compile.perSec).toFixed(1)} µs |`);
  console.log(`| collision sweep of a primitive (once per description, cached) | ${(1e3 / sweep.perSec).toFixed(1)} ms |`);
}
