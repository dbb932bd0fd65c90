import { planDocOf } from '../../core/plan/planfile.ts';
import { simulateSingle, type TimingTable } from '../../core/plan/simulate.ts';
import { defaultLayout } from '../../core/plan/multi/layout.ts';
import { planMulti } from '../../core/plan/multi/plan.ts';
import { ownLayout, plansSingle, type Planner } from './worker-protocol.ts';

/**
 * Adapts a PlanRequest to the core planners, the same code as the CLI: one robot and one station →
 * the single-robot simulation; otherwise planMulti (build groups from the order's ranks, space-time
 * scheduling). The request's sequence goes to either (absent: each one's default, as on the command
 * line), and the plan's `stats.sequence` names the order used (the planners write it). The design's own seed and stations are used when asked and it has
 * both; otherwise the core's default layout. An unbuildable structure or an unfinished schedule throws one
 * line naming why.
 */
export const planForRequest: Planner = (req, hooks) => {
  const s = req.structure;
  const target = s.voxels;
  if (target.length === 0) throw new Error('the design is empty');
  const timing = req.timing as TimingTable;
  const own = ownLayout(req.layout, s.seed.length, s.stations.length);
  hooks.progress(0, target.length, 'planning');
  if (plansSingle(req, s.seed.length, s.stations.length)) {
    const layout = own ? { seed: s.seed, stations: s.stations } : defaultLayout(target, 1, 1);
    const r = simulateSingle({ pitch_mm: s.pitch_mm, gravity: req.gravity, target, seed: layout.seed, stations: layout.stations }, { sequence: req.sequence, timing });
    if (r.status !== 'ok') throw new Error(`${r.status === 'stuck' ? `stuck after ${r.report.placed}/${target.length} voxels: ` : ''}${r.problems.map((p) => p.message).join('; ') || r.status}`);
    return planDocOf(r.header, r.log);
  }
  const m = planMulti(
    { pitch_mm: s.pitch_mm, gravity: req.gravity, target, seed: own ? s.seed : [], stations: own ? s.stations : [] },
    // A design seed without room for every robot gets default pads, as on the command line.
    { robots: req.robots, ...(own ? {} : { stations: req.stations }), sequence: req.sequence, timing, padsWhenSeedTooSmall: true },
  );
  if (m.report.status !== 'complete') throw new Error(`schedule ${m.report.status} after ${m.report.placed}/${target.length} voxels: ${m.report.reason}`);
  return planDocOf(m.header, m.log);
};
