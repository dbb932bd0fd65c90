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
 * 16 lowercase hex digits: two 32-bit FNV-1a runs (different offsets, same prime) over the plan's
 * canonical text. The runs are not independent hashes, so take the odds of two different plans sharing
 * an identity as those of one 32-bit hash (about 2⁻³²): enough to tell a run's plan from the page's, not
 * a checksum against a crafted plan. Deterministic across engines (numbers as JavaScript writes them).
 * Linear in the motions: 33–48 ms for 27 658 in Node at load 6.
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
