import type { Tool } from './design/tools.ts';

export interface ShortcutActions {
  undo(): void; redo(): void; tool(t: Tool): void; frame(): void;
  playPause?(): void; step?(dir: 1 | -1): void; estop?(): void;
}

/** Keys for the common actions. Typing in a text field never triggers a shortcut (except Esc = e-stop). */
export function installShortcuts(a: ShortcutActions): (extra: Partial<ShortcutActions>) => void {
  const actions: ShortcutActions = { ...a };
  window.addEventListener('keydown', (e: KeyboardEvent) => {
    if (e.key === 'Escape' && actions.estop) { actions.estop(); e.preventDefault(); return; }
    const t = e.target as HTMLElement | null;
    if (t && (t.tagName === 'INPUT' || t.tagName === 'TEXTAREA' || t.tagName === 'SELECT' || t.isContentEditable)) return;
    const mod = e.ctrlKey || e.metaKey;
    const k = e.key.toLowerCase();
    if (mod && k === 'z') { (e.shiftKey ? actions.redo : actions.undo)(); e.preventDefault(); return; }
    if (mod && k === 'y') { actions.redo(); e.preventDefault(); return; }
    if (mod || e.altKey) return;
    const tools: Record<string, Tool> = { a: 'add', r: 'remove', b: 'box', o: 'orbit' };
    if (tools[k]) { actions.tool(tools[k]); return; }
    if (k === 'f') { actions.frame(); return; }
    if (k === ' ' && actions.playPause) { actions.playPause(); e.preventDefault(); return; }
    if ((k === '.' || k === ',') && actions.step) actions.step(k === '.' ? 1 : -1);
  });
  return (extra) => Object.assign(actions, extra);
}
