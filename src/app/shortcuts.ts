import type { Tool } from './design/tools.ts';

export interface ShortcutActions {
  undo(): void; redo(): void; tool(t: Tool): void; frame(): void;
  playPause?(): void; step?(dir: 1 | -1): void; estop?(): void;
}

/**
 * Whether a key pressed on this element belongs to it: text fields, selects, checkboxes and file
 * pickers use their keys; a slider (the timeline, the layer slicer) takes only arrows, so after a drag
 * Space still plays and `,` `.` still step.
 */
function ownsKeys(t: HTMLElement | null): boolean {
  if (!t) return false;
  if (t.tagName === 'INPUT') return (t as HTMLInputElement).type !== 'range';
  return t.tagName === 'TEXTAREA' || t.tagName === 'SELECT' || t.isContentEditable;
}

/** Keys for the common actions. Typing in a field never triggers a shortcut (except Esc = e-stop). */
export function installShortcuts(a: ShortcutActions): (extra: Partial<ShortcutActions>) => void {
  const actions: ShortcutActions = { ...a };
  window.addEventListener('keydown', (e: KeyboardEvent) => {
    if (e.key === 'Escape' && actions.estop) { actions.estop(); e.preventDefault(); return; }
    if (ownsKeys(e.target as HTMLElement | null)) return;
    const mod = e.ctrlKey || e.metaKey;
    const k = e.key.toLowerCase();
    if (mod && k === 'z') { (e.shiftKey ? actions.redo : actions.undo)(); e.preventDefault(); return; }
    if (mod && k === 'y') { actions.redo(); e.preventDefault(); return; }
    if (mod || e.altKey) return;
    const tools: Record<string, Tool> = { a: 'add', r: 'remove', b: 'box', s: 'support', o: 'orbit' };
    if (tools[k]) { actions.tool(tools[k]); return; }
    if (k === 'f') { actions.frame(); return; }
    if (k === ' ' && actions.playPause) { actions.playPause(); e.preventDefault(); return; }
    if ((k === '.' || k === ',') && actions.step) actions.step(k === '.' ? 1 : -1);
  });
  return (extra) => Object.assign(actions, extra);
}
