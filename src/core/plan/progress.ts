/**
 * How far a planner is, as plain data for a progress bar (the app's worker, `latticework plan` on a
 * terminal). The unit of work is one voxel placement by one schedule: a planner often makes several
 * schedules of the same build (the multi-robot portfolio plans each candidate build order; a schedule
 * that gets stuck is made again with another candidate count, with fewer robots building, or, with one
 * robot, in another mode), and each can place every voxel. So the fraction is
 *
 *   done / total = voxels placed by the schedules made so far / (voxels × schedules known so far),
 *
 * where a schedule that stops short counts as all its voxels once it ends (its share is used up), and a
 * schedule that only turns out to be needed (a retry) adds its voxels to `total` when it starts: the
 * fraction then drops, honestly, because more work was found. `done` and `total` never decrease. A
 * split build's regions (planned one after another, or at once on worker threads) are summed.
 *
 * Long stretches place nothing (a stuck schedule's deadlock checks, the first legs of a 50³ build, the
 * lower bound's pose searches, region threads starting): there the phase says what is going on and
 * `searches` / `expansions`, the heartbeat, keep counting, so a report never repeats itself for long.
 */

/**
 * What the planner is doing: a split build's region threads starting (no region has reported yet);
 * placing voxels; searching paths with no voxel placed for SEARCHING_AFTER_MS; the lower bound's pose
 * searches after the placements; or done.
 */
export const PLAN_PHASES = ['starting', 'placing', 'searching', 'bound', 'done'] as const;
export type PlanPhase = (typeof PLAN_PHASES)[number];

export interface PlanProgress {
  phase: PlanPhase;
  /** Voxel placements made by every schedule so far (a finished schedule counts all its voxels); never decreases. */
  done: number;
  /** Voxels × schedules known so far (grows when a retry starts); never decreases, ≥ done. */
  total: number;
  /** The schedule under way, from 1 (0 before the first), and the schedules known so far. Regions: those finished, and the regions. */
  schedule: number;
  schedules: number;
  /** Build order of the schedule under way ('' for a split build as a whole or before the first). */
  sequence: string;
  /** Voxels placed by the schedule under way (a split build: by its regions), and the voxels of the build. */
  placed: number;
  voxels: number;
  /** Regions of a split build planned separately; 0 when the build is planned whole. */
  regions: number;
  /** Path searches made so far, by every schedule and region; never decreases. */
  searches: number;
  /** Search nodes expanded so far: the path searches' and the lower bound's pose searches'; never decreases. */
  expansions: number;
}

/** Called by a planner with its progress; optional everywhere. A hook that throws stops the planner with that error. */
export type ProgressHook = (p: PlanProgress) => void;

/** Least time between two reports while voxels are placed or searched, ms (phase changes and schedule starts are reported at once). */
export const PROGRESS_INTERVAL_MS = 100;

/** A schedule that has placed nothing for this long (ms) is reported as 'searching'. */
export const SEARCHING_AFTER_MS = 1000;

/**
 * Counts placements over a planner's schedules, and searches as a heartbeat, and reports them to a
 * hook, at most once every `intervalMs` of `now`'s clock while placing or searching (plus once per
 * schedule start, phase change and at the end, so a plan of k schedules lasting T ms reports at most
 * T / intervalMs + k + 3 times). With a hook it reads `now` once per placement, per path search and per
 * batch of the bound's expansions (the planner's clock: a test clock that moves when read moves more, so
 * its deadlines come sooner); without one every method returns at once and reads nothing: the planners
 * always have a meter, and it costs one branch.
 */
export class ProgressMeter {
  private done = 0;
  private total = 0;
  /** Placements of the schedules finished, and the size of the one under way. */
  private base = 0;
  private size = 0;
  private schedule = 0;
  private schedules = 0;
  private sequence = '';
  private current = 0;
  private phaseNow: PlanPhase = 'placing';
  private last = -Infinity;
  /** When the schedule under way started or last placed a voxel (the clock's ms). */
  private placedAt = 0;
  private searchCount = 0;
  private expansionCount = 0;
  /** A split build's regions: each one's latest report. */
  private parts: PlanProgress[] = [];

  constructor(private readonly hook: ProgressHook | undefined, private readonly voxels: number,
    private readonly now: () => number = () => performance.now(), private readonly intervalMs = PROGRESS_INTERVAL_MS) {}

  /** `schedules` schedules of `voxels` voxels each will be made for certain (their placements join `total`). */
  expect(voxels: number, schedules = 1): void {
    if (!this.hook) return;
    this.total += voxels * schedules;
    this.schedules += schedules;
  }

  /** A schedule of `voxels` voxels in build order `sequence` starts (one not expected adds to `total`). Reported. */
  begin(sequence: string, voxels: number): void {
    if (!this.hook) return;
    if (++this.schedule > this.schedules) this.expect(voxels);
    this.size = voxels; this.sequence = sequence; this.current = 0; this.phaseNow = 'placing';
    this.placedAt = this.now();
    this.emit(this.placedAt);
  }

  /** The schedule under way has placed `n` voxels (never fewer than before). Reported when the interval has passed. */
  placed(n: number): void {
    if (!this.hook) return;
    const t = this.now();
    if (n > this.current) this.placedAt = t;
    this.current = n;
    this.done = this.base + n;
    if (t - this.last >= this.intervalMs) this.emit(t);
  }

  /** A path search ended after `expansions` expansions (whatever its result). Reported when the interval has passed. */
  searched(expansions: number): void {
    if (!this.hook) return;
    this.searchCount++;
    this.expanded(expansions);
  }

  /** `n` more search nodes were expanded (the lower bound's pose searches report in batches). Reported when the interval has passed. */
  expanded(n: number): void {
    if (!this.hook) return;
    this.expansionCount += n;
    const t = this.now();
    if (t - this.last >= this.intervalMs) this.emit(t);
  }

  /** The schedule under way ended, complete or not: its share is used up. */
  end(): void {
    if (!this.hook) return;
    this.base += this.size;
    this.done = this.base;
    this.size = 0;
  }

  /** The planner moves to another phase (the lower bound's searches). Reported. */
  phase(phase: PlanPhase): void {
    if (!this.hook) return;
    this.phaseNow = phase;
    this.emit();
  }

  /** Planning ended (whatever its status): done = total, phase 'done'. Reported. */
  finish(): void {
    if (!this.hook) return;
    this.total = Math.max(this.total, this.done);
    this.done = this.total;
    this.phaseNow = 'done';
    this.emit();
  }

  /** A split build: its regions of these sizes (voxels) are planned separately and report through `part`. Reported ('starting'). */
  split(regionVoxels: readonly number[]): void {
    if (!this.hook) return;
    this.parts = regionVoxels.map((v) => ({ phase: 'starting', done: 0, total: v, schedule: 0, schedules: 1, sequence: '', placed: 0, voxels: v, regions: 0, searches: 0, expansions: 0 }));
    this.emit();
  }

  /** Region k's own report (from its own meter). Reported when the interval has passed or the region is done. */
  part(k: number, p: PlanProgress): void {
    if (!this.hook || !this.parts[k]) return;
    this.parts[k] = p;
    if (p.phase === 'done' || this.now() - this.last >= this.intervalMs) this.emit();
  }

  /** The regions are finished (or failed): their shares are used up, and what follows counts on from them. */
  merge(): void {
    if (!this.hook) return;
    for (const p of this.parts) {
      this.base += p.total; this.total += p.total;
      this.searchCount += p.searches; this.expansionCount += p.expansions;
    }
    this.done = this.base;
    this.parts = [];
  }

  private emit(t = this.now()): void {
    this.last = t;
    let done = this.done, total = this.total, finished = 0, searches = this.searchCount, expansions = this.expansionCount, heard = 0, placing = 0;
    for (const p of this.parts) {
      done += p.done; total += p.total; searches += p.searches; expansions += p.expansions;
      if (p.phase === 'done') finished++;
      if (p.phase !== 'starting') heard++;
      if (p.phase === 'placing') placing++;
    }
    const split = this.parts.length > 0;
    // A split build is 'starting' until a region reports, then 'searching' while no region places, else 'placing'.
    const phase = split ? (heard === 0 ? 'starting' : placing === 0 && finished < heard ? 'searching' : 'placing')
      : this.phaseNow === 'placing' && t - this.placedAt >= SEARCHING_AFTER_MS ? 'searching' : this.phaseNow;
    this.hook!({
      phase, done, total: Math.max(total, done),
      schedule: split ? finished : this.schedule, schedules: split ? this.parts.length : this.schedules,
      sequence: split ? '' : this.sequence, placed: split ? done : this.current, voxels: this.voxels, regions: this.parts.length,
      searches, expansions,
    });
  }
}

/**
 * One line for a progress report: `41 % (candidate 2 of 3: rank) · 1234 searches`, `41 % (stepped)` when
 * one schedule is known, `41 % (4 regions, 1 done)`, `0 % (4 regions starting)`, with `, searching` when
 * nothing has been placed for a while, and `100 %, lower bound · 3.2 M poses searched` while the bound
 * is computed. The percentage is rounded down (100 % only when done); the heartbeat after `·` (searches,
 * or the bound's expansions) is left out while it is 0 and at the end.
 */
export function progressText(p: PlanProgress): string {
  const pct = `${p.total > 0 ? Math.floor((100 * p.done) / p.total) : 0} %`;
  if (p.phase === 'done') return pct;
  if (p.phase === 'bound') return `${pct}, lower bound${p.expansions > 0 ? ` · ${formatCount(p.expansions)} poses searched` : ''}`;
  if (p.phase === 'starting') return `${pct} (${p.regions} regions starting)`;
  const what = p.regions > 0 ? `${pct} (${p.regions} regions, ${p.schedule} done)` : p.schedule === 0 ? pct
    : p.schedules > 1 ? `${pct} (candidate ${p.schedule} of ${p.schedules}: ${p.sequence})` : `${pct} (${p.sequence})`;
  return `${what}${p.phase === 'searching' ? ', searching' : ''}${p.searches > 0 ? ` · ${formatCount(p.searches)} searches` : ''}`;
}

/** A count for people: `950`, `12345`, `123 k`, `5.6 M`, `1.2 G` (three significant figures from 100 000). */
export function formatCount(n: number): string {
  if (n < 100_000) return String(n);
  for (const [unit, d] of [['G', 1e9], ['M', 1e6], ['k', 1e3]] as const) {
    if (n >= d) { const v = n / d; return `${v >= 100 ? Math.round(v) : v.toPrecision(3)} ${unit}`; }
  }
  return String(n);
}

/**
 * A duration for people: `45 s`, `12 min 5 s`, `76 h 50 min` (from an hour, to the nearest minute).
 * Zero parts are left out (`12 min`, `3 h`); a negative or non-finite value gives `—`.
 */
export function formatDuration(seconds: number): string {
  if (!Number.isFinite(seconds) || seconds < 0) return '—';
  const s = Math.round(seconds);
  if (s < 60) return `${s} s`;
  if (s < 3600) return `${Math.floor(s / 60)} min${s % 60 ? ` ${s % 60} s` : ''}`;
  const m = Math.round(seconds / 60);
  return `${Math.floor(m / 60)} h${m % 60 ? ` ${m % 60} min` : ''}`;
}
