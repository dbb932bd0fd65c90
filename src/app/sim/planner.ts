import { planDocOf } from '../../core/plan/planfile.ts';
import { simulateSingle, type TimingTable } from '../../core/plan/simulate.ts';
import { defaultLayout } from '../../core/plan/multi/layout.ts';
import { planMulti } from '../../core/plan/multi/plan.ts';
import type { BuildProblem } from '../../core/plan/buildability.ts';
import { ownLayout, PlanFailure, plansSingle, type Planner } from './worker-protocol.ts';

const UNBUILDABLE = 'the structure cannot be built';

/**
 * Adapts a PlanRequest to the core planners, the same code as the CLI: one robot and one station →
 * the single-robot simulation; otherwise planMulti (build groups from the order's ranks, space-time
 * scheduling). The request's sequence goes to either (absent: each one's default, as on the command
 * line), and the plan's `stats.sequence` names the order used (the planners write it). The design's own seed and stations are used when asked and it has
 * both; otherwise the core's default layout. An unbuildable structure or a stuck build throws a PlanFailure with the
 * problems and their cells; an unfinished schedule throws one line naming why. The planners' progress
 * goes to `hooks.progress` as they report it (core/plan/progress.ts). The request's supports are
 * written into the plan's `supports` field.
 */
export const planForRequest: Planner = (req, hooks) => {
  const plan = planOf(req, hooks);
  // The supports are target cells like the others; the plan names them so that views can tell them apart.
  return req.supports?.length ? { ...plan, supports: req.supports } : plan;
};

const planOf: Planner = (req, hooks) => {
  const s = req.structure;
  const target = s.voxels;
  if (target.length === 0) throw new Error('the design is empty');
  const timing = req.timing as TimingTable;
  const own = ownLayout(req.layout, s.seed.length, s.stations.length);
  if (plansSingle(req, s.seed.length, s.stations.length)) {
    const layout = own ? { seed: s.seed, stations: s.stations } : defaultLayout(target, 1, 1, req.gravity);
    const r = simulateSingle({ pitch_mm: s.pitch_mm, gravity: req.gravity, target, seed: layout.seed, stations: layout.stations }, { sequence: req.sequence, timing, onProgress: hooks.progress });
    if (r.status !== 'ok') throw new PlanFailure(r.status === 'stuck' ? `stuck after ${r.report.placed}/${target.length} voxels` : r.status === 'unbuildable' ? UNBUILDABLE : r.status, r.problems);
    return planDocOf(r.header, r.log);
  }
  let m;
  try {
    m = planMulti(
      { pitch_mm: s.pitch_mm, gravity: req.gravity, target, seed: own ? s.seed : [], stations: own ? s.stations : [] },
      // A design seed without room for every robot gets default pads, as on the command line.
      { robots: req.robots, ...(own ? {} : { stations: req.stations }), sequence: req.sequence, timing, padsWhenSeedTooSmall: true, onProgress: hooks.progress },
    );
  } catch (e) {
    // An unbuildable structure: the core's error carries the problems with their cells.
    const problems = (e as { problems?: BuildProblem[] }).problems;
    throw problems ? new PlanFailure(UNBUILDABLE, problems) : e;
  }
  if (m.report.status !== 'complete') throw new Error(`schedule ${m.report.status} after ${m.report.placed}/${target.length} voxels: ${m.report.reason}`);
  return planDocOf(m.header, m.log);
};
