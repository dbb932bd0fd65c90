/**
 * What the bridge and the virtual robots need to know about a motion string, behind one small
 * interface. The motion string itself is opaque (src/core/protocol/radio.ts `MOTION`); only its
 * leading mnemonic is read here.
 *
 * Until src/core/robot/motion-string.ts lands, `defaultMotionModel` uses a nominal table (Table II of
 * the paper: about 10 s a motion). Point `durationS` at that module's decoder (nominal duration per
 * primitive) and `placedFoot` at its primitive table; nothing else in server/ reads motion strings.
 */
import type { Foot } from '../src/core/protocol/radio.ts';

export interface MotionModel {
  /** Nominal duration of a motion in seconds (before any time scaling); > 0. */
  durationS(motion: string): number;
  /** The foot a motion puts down last (whose two tactile sensors must engage), or `-` for none. */
  placedFoot(motion: string): Foot;
}

/** The mnemonic: the leading letters, digits and `_` of a motion string. */
export function mnemonic(motion: string): string {
  return /^[A-Za-z0-9_]*/.exec(motion)?.[0] ?? '';
}

// Nominal seconds and landing foot per primitive (plan `type` names, contracts/plan.md). A step moves
// the front foot and then the back one, so the back foot lands last; a turn pivots on the back foot.
const TABLE: Record<string, { s: number; foot: Foot }> = {
  grip: { s: 2, foot: '-' }, ungrip: { s: 2, foot: '-' },
  pick: { s: 10, foot: '-' }, place: { s: 10, foot: '-' },
  step: { s: 10, foot: 'B' }, step_forward: { s: 10, foot: 'B' }, step_back: { s: 10, foot: 'B' },
  step_up: { s: 10, foot: 'B' }, step_down: { s: 10, foot: 'B' },
  turn_90: { s: 10, foot: 'F' }, turn_180: { s: 10, foot: 'F' }, turn_270: { s: 10, foot: 'F' },
  concave: { s: 10, foot: 'B' }, convex: { s: 10, foot: 'B' },
  concave_corner: { s: 10, foot: 'B' }, convex_corner: { s: 10, foot: 'B' },
};

/** The stand-in model: the table above; an unknown mnemonic is still executed as a 10 s step. */
export const defaultMotionModel: MotionModel = {
  durationS: (m) => TABLE[mnemonic(m)]?.s ?? 10,
  placedFoot: (m) => TABLE[mnemonic(m)]?.foot ?? 'B',
};
