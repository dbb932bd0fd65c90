/**
 * Buildability (DESIGN §2.3, paper Fig. 7): before planning, name every target cell that cannot be
 * built under the current gravity, and why.
 *
 * Static rules, checked here on the cells alone:
 * - with gravity, nothing goes below the table (`below-ground`);
 * - with gravity, each connected area of a layer needs at least one voxel over the layer below or
 *   beside a seed voxel (in layer 0 that is the only way, since the robot only places next to what it
 *   stands on). An area that fails and touches the layer above hangs from it (`under-hang`); one that
 *   does not is `unsupported` (an unconnected area with nothing below);
 * - with gravity, no target cell lies right under a seed voxel (`under-hang`: nothing is placed under
 *   a voxel already there), and every seed voxel stands on the table or on a seed voxel (`unsupported`:
 *   the seed is there before anything is built);
 * - without gravity, every cell must be face-connected to the seed (`not-connected`);
 * - cells that clash with the seed or a station supply cell (`overlap`).
 * The reach rule (`reachProblems`, `unreachable`): cells that no pose reachable from a station can place
 * in the relaxed world of the lower bound (bounds.ts: every cell that ever may hold a voxel or be empty
 * is taken as either, as each move needs; with gravity, without the moves no complete plan makes), so
 * that no plan of the robot's primitives, in any order and with any number of robots, places them.
 * The growth rule (`growthProblems`, `unreachable` too): cells that no pose can place when a voxel counts
 * only once it can be placed (bounds.ts `growthUnplaceable`). The reach rule's world has every voxel
 * there, so it lets the robot climb on what cannot be built before the climb (a lattice of one-wide rods
 * on one-voxel posts: nothing above the posts). Given where the robots start (the planners, before any
 * search), it also names the cells no robot can get to from there, e.g. a piece of the design that no
 * robot's pad touches, which a robot, walking only on voxels, never reaches.
 * These rules are proofs: a build they pass may still defeat a planner's order, which the planner then
 * reports as stuck (simulate.ts, with the same `BuildProblem` shape: `no-place-pose`, `unreachable` as
 * the structure stood when it stopped), never as unbuildable.
 */
import { growthUnplaceable, lowerBound } from './bounds.ts';
import type { Cell, Pose, Station } from './planfile.ts';
import { CellSpace } from './spec.ts';

export type BuildRule = 'below-ground' | 'under-hang' | 'unsupported' | 'not-connected' | 'overlap' | 'no-place-pose' | 'unreachable';

export interface BuildProblem { rule: BuildRule; cells: Cell[]; message: string }

export interface BuildabilityInput { target: readonly Cell[]; seed: readonly Cell[]; stations: readonly Station[]; gravity: boolean }

/** Sacrificial supports that fix the problems found here: supports.ts. */
export interface Buildability { ok: boolean; problems: BuildProblem[] }

/** Cells as `[x,y,z] [x,y,z] …`, at most `most` of them and a count of the rest. */
export const fmtCells = (cells: readonly Cell[], most = 40): string =>
  cells.slice(0, most).map((c) => `[${c.join(',')}]`).join(' ') + (cells.length > most ? ` and ${cells.length - most} more` : '');

/**
 * The reach rule's problem for the target indices `unplaceable` (Bound.unplaceable of bounds.ts, which
 * makes the searches): none when the list is empty.
 */
export function reachProblems(target: readonly Cell[], unplaceable: readonly number[]): BuildProblem[] {
  if (unplaceable.length === 0) return [];
  const cells = unplaceable.map((t) => target[t]);
  return [{ rule: 'unreachable', cells, message: `${cells.length} cells can be placed by no plan: no pose that places them can be reached from a station, whatever is built when: ${fmtCells(cells)}` }];
}

/** Cells a planner's refusal (growthProblems with starts) lists before "and N more": the reason is one line. */
const START_CELLS_SHOWN = 5;

/**
 * The growth rule (module comment): one `unreachable` problem naming the cells no plan can place, none
 * when every cell can be; null when `stop` (a time budget, asked every FLOOD_BATCH poses) ended the
 * search first. With `starts`, where a planner's robots start, the line says so and, unless `advise` is
 * false (supports.ts, whose own line says that supports did not help), what to do; without (a design
 * whose robots are not placed yet), the robots may pick at any station. Throws nothing for bad
 * geometry: run the static rules first.
 */
export function growthProblems(input: BuildabilityInput, starts?: readonly Pose[], stop?: () => boolean, advise = true): BuildProblem[] | null {
  const { target, seed, gravity } = input;
  const never = growthUnplaceable({ target, seed, supplies: input.stations.map((s) => s.supply), gravity }, starts, stop);
  if (never === null) return null;
  if (never.length === 0) return [];
  const cells = never.map((t) => target[t]);
  if (!starts) return [{ rule: 'unreachable', cells, message: `${cells.length} cells can be placed by no plan: the robot cannot climb to a pose that places them on what can be built before them (supports can give it a way up): ${fmtCells(cells)}` }];
  const who = starts.length === 1 ? 'the robot starts' : `the ${starts.length} robots start`;
  return [{
    rule: 'unreachable', cells,
    message: `${cells.length} of ${target.length} cells can be placed by no plan: no pose that places them can be reached from where ${who}, walking on what can be built before them (robots walk only on voxels): ${fmtCells(cells, START_CELLS_SHOWN)}${advise ? "; join them with supports (--supports, the app's Add supports), add robots or put a station nearer" : ''}`,
  }];
}

/**
 * Every rule above but the growth rule: the static ones and, when they all hold, the reach rule (one
 * lower bound's searches: 0.2 s of CPU at 25³). Empty when both hold. Throws RangeError without a station.
 */
export function staticAndReachProblems(input: BuildabilityInput): BuildProblem[] {
  const stat = checkBuildability(input).problems;
  if (stat.length || input.target.length === 0) return stat;
  const { target, seed, gravity } = input;
  const supplies = input.stations.map((s) => s.supply);
  return reachProblems(target, lowerBound({ target, seed, supplies, gravity, robots: 1, moveS: 1, pickS: 1, placeS: 1 }).unplaceable);
}

/**
 * Every rule above: staticAndReachProblems, then the growth rule from the stations (0.15 s of CPU at
 * 25³). Empty when the design is buildable. Throws RangeError without a station.
 */
export function buildabilityProblems(input: BuildabilityInput): BuildProblem[] {
  const p = staticAndReachProblems(input);
  return p.length || input.target.length === 0 ? p : growthProblems(input)!;
}

/** Checks the static buildability rules above; never throws on bad geometry, reports it. */
export function checkBuildability(input: BuildabilityInput): Buildability {
  const problems: BuildProblem[] = [];
  const { gravity } = input;
  const below = gravity ? [...input.target, ...input.seed].filter((c) => c[2] < 0) : [];
  if (below.length) problems.push({ rule: 'below-ground', cells: below, message: `${below.length} cell${below.length === 1 ? '' : 's'} below the table: ${fmtCells(below)}` });
  const target = gravity ? input.target.filter((c) => c[2] >= 0) : input.target.slice();
  const space = CellSpace.around([target, input.seed, input.stations.map((s) => s.supply)], 1);
  const off = space.offsets();
  // 0 empty, 1 seed, 2 target.
  const kind = new Uint8Array(space.size);
  for (const c of input.seed) kind[space.indexOf(c)] = 1;
  const clash: Cell[] = [];
  const supply = new Set(input.stations.map((s) => space.indexOf(s.supply)));
  for (const c of target) {
    const i = space.indexOf(c);
    if (kind[i] !== 0 || supply.has(i)) clash.push(c); else kind[i] = 2;
  }
  if (clash.length) problems.push({ rule: 'overlap', cells: clash, message: `${clash.length} target cells are seed or station supply cells: ${fmtCells(clash)}` });

  if (!gravity) {
    const seen = new Uint8Array(space.size);
    const stack: number[] = [];
    for (const c of input.seed) { const i = space.indexOf(c); seen[i] = 1; stack.push(i); }
    while (stack.length) {
      const i = stack.pop()!;
      for (let f = 0; f < 6; f++) { const j = i + off[f]; if (kind[j] === 2 && !seen[j]) { seen[j] = 1; stack.push(j); } }
    }
    const lost = target.filter((c) => { const i = space.indexOf(c); return kind[i] === 2 && !seen[i]; });
    if (lost.length) problems.push({ rule: 'not-connected', cells: lost, message: `${lost.length} cells are not face-connected to the seed: ${fmtCells(lost)}` });
    return { ok: problems.length === 0, problems };
  }

  // The seed is there before anything is built, so with gravity it stands on the table or on seed voxels.
  // (One over a target cell is the under-hang below.)
  const floating = input.seed.filter((c) => c[2] > 0 && kind[space.indexOf(c) - space.nxy] === 0);
  if (floating.length) problems.push({ rule: 'unsupported', cells: floating, message: `${floating.length} seed voxel${floating.length === 1 ? ' stands' : 's stand'} in the air, on neither the table nor another seed voxel: ${fmtCells(floating)}` });
  const underSeed = target.filter((c) => { const i = space.indexOf(c); return kind[i] === 2 && kind[i + space.nxy] === 1; });
  if (underSeed.length) problems.push({ rule: 'under-hang', cells: underSeed, message: `${underSeed.length} target cells lie right under a seed voxel, where nothing can be placed: ${fmtCells(underSeed)}` });
  // Gravity: flood each layer's areas (4-neighbourhood in the layer).
  const area = new Int32Array(space.size).fill(-1);
  let areas = 0;
  for (const c of target) {
    const i0 = space.indexOf(c);
    if (kind[i0] !== 2 || area[i0] >= 0) continue;
    const members = [i0]; area[i0] = areas;
    let supported = false, hangs = false;
    for (let k = 0; k < members.length; k++) {
      const i = members[k];
      const z = space.z(i);
      for (let f = 0; f < 4; f++) if (kind[i + off[f]] === 1) supported = true;
      if (z > 0 && kind[i - space.nxy] !== 0) supported = true;
      if (kind[i + space.nxy] === 2) hangs = true;
      for (let f = 0; f < 4; f++) {
        const j = i + off[f];
        if (kind[j] === 2 && area[j] < 0) { area[j] = areas; members.push(j); }
      }
    }
    areas++;
    if (supported) continue;
    const cells = members.map((i) => space.cell(i)).sort((a, b) => a[0] - b[0] || a[1] - b[1] || a[2] - b[2]);
    const z = cells[0][2];
    if (z === 0) {
      problems.push({ rule: 'unsupported', cells, message: `an area of ${cells.length} cells in layer 0 touches neither the seed nor a layer-0 area that does: ${fmtCells(cells)}` });
      continue;
    }
    problems.push(hangs
      ? { rule: 'under-hang', cells, message: `an area of ${cells.length} cells in layer ${z} has nothing below and hangs from the layer above (an under-hang): ${fmtCells(cells)}` }
      : { rule: 'unsupported', cells, message: `an unconnected area of ${cells.length} cells in layer ${z} has nothing below: ${fmtCells(cells)}` });
  }
  return { ok: problems.length === 0, problems };
}
