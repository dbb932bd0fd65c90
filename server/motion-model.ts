/**
 * What the bridge and the virtual robots read from a motion string, behind one small interface so
 * tests can inject slower or faster robots. The default reads the string exactly as firmware would:
 * its duration field and, from the primitive table, which foot a move puts down last (the foot whose
 * two tactile sensors must engage before the next motion).
 */
import type { Foot } from '../src/core/protocol/radio.ts';
import { decodeMotion } from '../src/core/robot/motion-string.ts';
import { PRIMITIVES } from '../src/core/robot/primitives.ts';

export interface MotionModel {
  /** Nominal duration of a motion in seconds (before any time scaling); > 0. Throws for a malformed string. */
  durationS(motion: string): number;
  /** The foot a motion puts down last, or `-` for none. Throws for a malformed string. */
  placedFoot(motion: string): Foot;
}

/** The firmware's reading of a motion string (docs/motion-strings.md); throws MotionStringError when malformed. */
export const defaultMotionModel: MotionModel = {
  durationS: (m) => decodeMotion(m).duration_ms / 1000,
  placedFoot: (m) => {
    const order = PRIMITIVES[decodeMotion(m).type].moveOrder;
    const last = order[order.length - 1];
    return last === 'back' ? 'B' : last === 'front' ? 'F' : '-';
  },
};
