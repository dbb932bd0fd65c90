import { planDocOf } from '../../core/plan/planfile.ts';
import { simulateSingle, type TimingTable } from '../../core/plan/simulate.ts';
import { defaultSeedsAndStations } from '../../core/plan/spec.ts';
import { lowerBound } from '../../core/plan/bounds.ts';
import { scheduleMulti } from '../../core/plan/multi/scheduler.ts';
import { defaultLayout, placeRobots } from '../../core/plan/multi/layout.ts';
import { buildGroups } from '../../core/plan/multi/groups.ts';
import type { Planner } from './worker-protocol.ts';

/**
 * Adapts a PlanRequest to the core planners, the same code as the CLI: one robot and one station →
 * the single-robot simulation (algorithm 1 or 2 ordering); otherwise the multi-robot scheduler with
 * build groups by rank. The design's own seed and stations are used when it has both; otherwise the
 * core's default layout. Unbuildable structures and incomplete schedules throw one line naming why.
 */
export const planForRequest: Planner = (req, hooks) => {
  const s = req.structure;
  const target = s.voxels;
  if (target.length === 0) throw new Error('the design is empty');
  const timing = req.timing as TimingTable;
  const own = s.seed.length > 0 && s.stations.length > 0;
  hooks.progress(0, target.length, 'layout');
  if (req.robots === 1 && (own ? s.stations.length === 1 : req.stations === 1)) {
    const layout = own ? { seed: s.seed, stations: s.stations } : defaultSeedsAndStations(target, 1);
    hooks.progress(0, target.length, 'paths');
    const r = simulateSingle({ pitch_mm: s.pitch_mm, gravity: req.gravity, target, seed: layout.seed, stations: layout.stations }, { sequence: req.sequence, timing });
    if (r.status !== 'ok') throw new Error(r.problems.map((p) => p.message).join('; ') || 'unbuildable');
    const plan = planDocOf(r.header, r.log);
    plan.stats = { ...plan.stats, lower_bound_s: r.report.lower_bound_s, expansions: r.report.expansions };
    return plan;
  }
  let seed, stations, robots;
  if (own) {
    const placed = placeRobots(s.seed, target, s.stations, req.robots, req.gravity);
    if (typeof placed === 'string') throw new Error(placed);
    ({ seed, stations, robots } = { seed: s.seed, stations: s.stations, robots: placed });
  } else {
    ({ seed, stations, robots } = defaultLayout(target, req.stations, req.robots));
  }
  hooks.progress(0, target.length, 'schedule');
  const m = scheduleMulti({ target, seed, stations, robots, gravity: req.gravity, groups: buildGroups(target, seed), pitch_mm: s.pitch_mm, timing });
  if (m.status !== 'complete') throw new Error(`schedule ${m.status} after ${m.placed}/${target.length} voxels: ${m.reason}`);
  const plan = planDocOf(m.header, m.log);
  const move = Math.min(...Object.entries(timing).filter(([k]) => k !== 'pick' && k !== 'place').map(([, v]) => v), 10);
  const bound = lowerBound({ target, supplies: stations.map((st) => st.supply), robots: robots.length, moveS: move, pickS: timing.pick ?? 10, placeS: timing.place ?? 10 });
  plan.stats = { ...plan.stats, lower_bound_s: bound.bound_s, expansions: m.expansions };
  return plan;
};
