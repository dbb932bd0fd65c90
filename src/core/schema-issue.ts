/**
 * One-line messages for failed zod parses, shared by every reader of untrusted input (structure and
 * plan files, robot descriptions, WebSocket and worker messages) so that all of them name the place
 * the same way: `motions[3].pose.back.face: …`.
 */
import type { z } from 'zod';

/** Formats a zod issue path as JSON-ish text (`motions[3].pose.back.face`); `top` names the empty path. */
export function formatPath(path: readonly PropertyKey[], top = '(top level)'): string {
  let s = '';
  for (const p of path) s += typeof p === 'number' ? `[${p}]` : s === '' ? String(p) : `.${String(p)}`;
  return s === '' ? top : s;
}

/**
 * `path: message` for the first issue of a failed parse, with how many more there are. `at` is the path
 * of the parsed value inside the document; `top` names the document when the issue has no path.
 */
export function firstIssue(err: z.ZodError, at: readonly PropertyKey[] = [], top?: string): string {
  const issue = err.issues[0];
  const more = err.issues.length > 1 ? ` (and ${err.issues.length - 1} more problem${err.issues.length > 2 ? 's' : ''})` : '';
  return `${formatPath([...at, ...issue.path], top)}: ${issue.message}${more}`;
}
