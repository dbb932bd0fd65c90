import cliProgress from 'cli-progress';
import { formatDuration, progressText, type PlanProgress, type ProgressHook } from '../core/plan/progress.ts';

/**
 * Whether `plan` shows its progress on this stream: only on a terminal. Pipes, files and tests (whose
 * stderr is a pipe) stay quiet; stdout is never used (the plan or the stats go there).
 */
export function showsProgress(stream: { isTTY?: boolean }): boolean {
  return stream.isTTY === true;
}

/** The text after the bar: the planner's progress (core/plan/progress.ts) and the time planning has taken. */
export function progressLine(what: string, p: PlanProgress, elapsedMs: number): string {
  return `${what} ${progressText(p)}, ${formatDuration(elapsedMs / 1000)}`;
}

/**
 * A cli-progress bar on `stream` fed by a planner's progress hook, as `study` shows its runs; null when
 * the stream is not a terminal (showsProgress). The planners are synchronous, so the bar is drawn from
 * the hook (at most every PROGRESS_INTERVAL_MS while placing, cli-progress's own throttle on top) and at
 * once when the schedule or phase changes. `stop()` draws it a last time and ends its line.
 */
export function planProgressBar(what: string, stream: NodeJS.WriteStream = process.stderr): { hook: ProgressHook; stop(): void } | null {
  if (!showsProgress(stream)) return null;
  const bar = new cliProgress.SingleBar({ format: 'plan |{bar}| {line}', stream, hideCursor: true }, cliProgress.Presets.shades_classic);
  const t0 = performance.now();
  let started = false, shown = '';
  return {
    hook: (p) => {
      const line = progressLine(what, p, performance.now() - t0);
      if (!started) { bar.start(Math.max(1, p.total), p.done, { line }); started = true; return; }
      bar.setTotal(Math.max(1, p.total));
      bar.update(p.done, { line });
      const stage = `${p.phase} ${p.schedule} ${p.schedules}`;
      if (stage !== shown) { shown = stage; bar.render(); }
    },
    stop: () => { if (started) bar.stop(); },
  };
}
