import type { Vec3 } from '../../core/lattice/faces.ts';
import { boxCells, EditVoxels, ToggleSupport, type History } from '../doc/commands.ts';
import { SUPPORT_COLOUR } from '../structure-view.ts';
import type { Viewer } from '../viewer/viewer.ts';
import type { RayHit } from '../viewer/raywalk.ts';

export type Tool = 'add' | 'remove' | 'box' | 'support' | 'orbit';

/** Box fill/delete refuses boxes larger than this, so a stray click cannot freeze the page. */
export const MAX_BOX_CELLS = 1_000_000;

/**
 * Turns clicks on the canvas into commands. A press that moves more than a few pixels is an
 * orbit/pan drag (OrbitControls handles it) and edits nothing.
 */
export class ToolController {
  tool: Tool = 'add';
  /** Off while another tab shows something other than the design. */
  enabled = true;
  private down: { x: number; y: number } | null = null;
  private corner: Vec3 | null = null;
  onToolChange: (t: Tool) => void = () => {};

  constructor(
    private readonly viewer: Viewer,
    private readonly history: History,
    private readonly say: (msg: string, bad?: boolean) => void,
    private readonly visibleLayerMax: () => number,
  ) {
    const c = viewer.canvas;
    c.addEventListener('pointerdown', (e) => { if (e.button === 0) this.down = { x: e.offsetX, y: e.offsetY }; });
    c.addEventListener('pointerup', (e) => {
      const d = this.down;
      this.down = null;
      if (e.button === 0 && d && Math.hypot(e.offsetX - d.x, e.offsetY - d.y) < 5) this.click(e.offsetX, e.offsetY, e.shiftKey || e.altKey);
    });
    c.addEventListener('pointermove', (e) => { if (!this.down) this.hover(e.offsetX, e.offsetY, e.shiftKey || e.altKey); });
    c.addEventListener('pointerleave', () => viewer.setCursor(null));
  }

  setTool(t: Tool): void {
    this.tool = t;
    this.corner = null;
    this.viewer.setBoxPreview(null, null);
    this.viewer.setCursor(null);
    this.onToolChange(t);
  }

  /** The cell an add would fill for this hit: across the clicked face, or on the table. */
  private addTarget(hit: RayHit): Vec3 {
    return hit.kind === 'table' ? hit.cell : [hit.cell[0] + hit.normal[0], hit.cell[1] + hit.normal[1], hit.cell[2] + hit.normal[2]];
  }

  private erasing(shift: boolean): boolean { return this.tool === 'remove' || shift; }

  private hover(x: number, y: number, shift: boolean): void {
    if (this.tool === 'orbit' || !this.enabled) return;
    const hit = this.viewer.pick(x, y);
    if (!hit) { this.viewer.setCursor(null); return; }
    if (this.tool === 'support') { this.viewer.setCursor(hit.kind === 'voxel' ? hit.cell : null, SUPPORT_COLOUR.getHex()); return; }
    const erase = this.erasing(shift);
    const cell = erase ? (hit.kind === 'voxel' ? hit.cell : null) : this.addTarget(hit);
    this.viewer.setCursor(cell, erase ? 0xff6b6b : 0xffffff);
    if (this.tool === 'box' && this.corner && cell) this.viewer.setBoxPreview(this.corner, cell);
  }

  click(x: number, y: number, shift: boolean): void {
    if (this.tool === 'orbit' || !this.enabled) return;
    const hit = this.viewer.pick(x, y);
    if (!hit) return;
    if (this.tool === 'support') { if (hit.kind === 'voxel') this.toggleSupport(hit.cell); return; }
    const erase = this.erasing(shift);
    if (erase && hit.kind !== 'voxel') return;
    const cell = erase ? hit.cell : this.addTarget(hit);
    if (!erase && cell[2] < 0) { this.say('nothing goes below the table (z < 0)', true); return; }
    if (!erase && cell[2] > this.visibleLayerMax()) { this.say(`layer ${cell[2]} is hidden by the layer slicer`, true); return; }
    if (this.tool !== 'box') {
      const cmd = erase ? new EditVoxels(`remove voxel ${cell.join(',')}`, [], [cell]) : new EditVoxels(`add voxel ${cell.join(',')}`, [cell]);
      if (cmd.isNoop(this.history.doc)) { this.say(erase ? 'seed voxels are not removed by the remove tool' : 'that cell is already filled'); return; }
      this.execute(cmd);
      return;
    }
    if (!this.corner) {
      this.corner = cell;
      this.viewer.setBoxPreview(cell, cell);
      this.say(`box from ${cell.join(',')}: click the opposite corner${erase ? ' (delete)' : ''}`);
      return;
    }
    const a = this.corner;
    this.corner = null;
    this.viewer.setBoxPreview(null, null);
    this.applyBox(a, cell, erase);
  }

  /** Marks the voxel at `cell` as a support, or unmarks it (one undoable command; autosaved like every edit). */
  toggleSupport(cell: Vec3): void {
    const cmd = ToggleSupport.of(this.history.doc, cell);
    if (typeof cmd === 'string') { this.say(cmd, true); return; }
    this.history.execute(cmd);
    this.say(cmd.marks ? `marked ${cell.join(',')} as a support (orange; Ctrl+Z undoes)` : `${cell.join(',')} is no longer a support (Ctrl+Z undoes)`);
  }

  /** Fills (or with erase, empties) the inclusive box between two corners as one command. */
  applyBox(a: Vec3, b: Vec3, erase: boolean): void {
    const n = (Math.abs(a[0] - b[0]) + 1) * (Math.abs(a[1] - b[1]) + 1) * (Math.abs(a[2] - b[2]) + 1);
    if (n > MAX_BOX_CELLS) { this.say(`box of ${n} cells is larger than ${MAX_BOX_CELLS}`, true); return; }
    const lo: Vec3 = [a[0], a[1], Math.max(0, Math.min(a[2], b[2]))];
    const hi: Vec3 = [b[0], b[1], Math.max(a[2], b[2])];
    const cells = boxCells(lo, hi);
    const label = `${erase ? 'delete' : 'fill'} box ${a.join(',')} – ${b.join(',')}`;
    const cmd = erase ? new EditVoxels(label, [], cells) : new EditVoxels(label, cells);
    if (cmd.isNoop(this.history.doc)) { this.say('the box changes nothing'); return; }
    if (this.execute(cmd)) this.say(label);
  }

  /** Runs an edit; one that would spread the design over too large a box is refused in the status line. */
  private execute(cmd: EditVoxels): boolean {
    try { this.history.execute(cmd); return true; } catch (e) {
      if (!(e instanceof RangeError)) throw e;
      this.say(e.message, true);
      return false;
    }
  }
}
