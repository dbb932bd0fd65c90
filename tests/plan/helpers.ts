import type { Cell, Station } from '../../src/core/plan/planfile.ts';
import type { BuildSpec } from '../../src/core/plan/spec.ts';

/** Cells of a w × d × h box at the origin, filtered by `keep`. */
export function box(w: number, d: number, h: number, keep: (x: number, y: number, z: number) => boolean = () => true): Cell[] {
  const out: Cell[] = [];
  for (let z = 0; z < h; z++) for (let y = 0; y < d; y++) for (let x = 0; x < w; x++) if (keep(x, y, z)) out.push([x, y, z]);
  return out;
}

/** The paper's setup: a seed row of three on the table against [0,0,0] along −x, the station beyond it. */
export const SEED: Cell[] = [[-3, 0, 0], [-2, 0, 0], [-1, 0, 0]];
export const STATIONS: Station[] = [{ id: 'S1', supply: [-4, 0, 0] }];

export function spec(target: Cell[], gravity = true): BuildSpec {
  return { pitch_mm: 101.6, gravity, target, seed: SEED, stations: STATIONS };
}

export const key = (c: readonly number[]): string => c.join(',');
