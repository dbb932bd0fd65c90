/**
 * The identity of a plan as a run executes it: a hash of its robots (id and start pose) and its motions
 * (robot, type, times, end pose, station, cell, in plan order), so that a client can tell whether the run
 * a bridge reports is the plan it holds (docs/protocol.md, `run.plan`). Fields a run does not execute
 * (stats, pitch, extra fields) are left out: a plan exported and loaded again keeps its identity.
 */

/** What planIdentity reads of a plan file (a PlanDoc or the app's LoadedPlan satisfies it). */
export interface IdentifiedPlan {
  robots: readonly { id: string; start: PoseLike }[];
  motions: readonly { robot: string; t0: number; t1: number; type: string; pose?: PoseLike; station?: string; cell?: readonly number[] }[];
}
interface PoseLike { back: { cell: readonly number[]; face: string }; front: { cell: readonly number[]; face: string } }

const poseText = (p: PoseLike | undefined): string => (p ? `${p.back.cell.join(',')}${p.back.face}${p.front.cell.join(',')}${p.front.face}` : '');

/**
 * 16 lowercase hex digits: two 32-bit FNV-1a hashes (different offsets) of the plan's canonical text, so
 * that two different plans share an identity with odds of about 2⁻⁶⁴. Deterministic across engines
 * (numbers as JavaScript writes them). Linear in the motions: ~10 ms for 20 000 (measured in the app).
 */
export function planIdentity(plan: IdentifiedPlan): string {
  let a = 0x811c9dc5, b = 0x2f1d3a7b;
  const add = (s: string): void => {
    for (let i = 0; i < s.length; i++) {
      const c = s.charCodeAt(i);
      a = Math.imul(a ^ c, 0x01000193);
      b = Math.imul(b ^ c, 0x01000193);
    }
    // A separator after each field, so that "ab"+"c" and "a"+"bc" differ.
    a = Math.imul(a ^ 0x1f, 0x01000193);
    b = Math.imul(b ^ 0x1e, 0x01000193);
  };
  for (const r of plan.robots) { add(r.id); add(poseText(r.start)); }
  add('|');
  for (const m of plan.motions) {
    add(m.robot); add(m.type); add(String(m.t0)); add(String(m.t1));
    add(poseText(m.pose)); add(m.station ?? ''); add(m.cell ? m.cell.join(',') : '');
  }
  const hex = (x: number) => (x >>> 0).toString(16).padStart(8, '0');
  return hex(a) + hex(b);
}
