// Composition root: one document, one history, one viewer; the tabs only talk to these.
import * as THREE from 'three';
import { DesignDocument, keyCell } from './doc/document.ts';
import { History } from './doc/commands.ts';
import { DesignJobs, type DesignWorkerLike } from './doc/design-jobs.ts';
import { attachAutosave } from './doc/autosave.ts';
import { Viewer } from './viewer/viewer.ts';
import { ToolController, type Tool } from './design/tools.ts';
import { structureView, type OrderColouring } from './structure-view.ts';
import { installShortcuts } from './shortcuts.ts';
import { PlanClient, type WorkerLike } from './sim/worker-protocol.ts';
import { SimPanel } from './sim/panel.ts';
import { indexedDbPlanStore } from './sim/plan-store.ts';
import { DesignPanel } from './design/panel.ts';
import { BridgeClient, type SocketLike } from './drive/bridge-client.ts';
import { DrivePanel } from './drive/panel.ts';
import { LiveRobots } from './drive/live-view.ts';

const $ = <T extends HTMLElement>(sel: string): T => {
  const el = document.querySelector<T>(sel);
  if (!el) throw new Error(`page is missing ${sel}`);
  return el;
};

const doc = new DesignDocument();
const history = new History(doc);
const viewer = new Viewer($<HTMLCanvasElement>('#canvas'));
const statusEl = $('#status');
let message = '';
let messageBad = false;

/** One line under the view: counts, tool and the last message (errors in red). */
function say(msg: string, bad = false): void {
  message = msg; messageBad = bad;
  renderStatus();
}
function renderStatus(): void {
  statusEl.innerHTML = '';
  const base = document.createElement('span');
  // The tools act only in the design tab, so elsewhere the line does not name one.
  base.textContent = `${onScreen()} · ${viewer.drawnFaces} faces drawn${tools.enabled ? ` · tool: ${tools.tool}` : ''}`;
  statusEl.append(base);
  if (message) {
    const m = document.createElement('span');
    m.textContent = ` · ${message}`;
    m.style.color = messageBad ? 'var(--bad)' : '';
    statusEl.append(m);
  }
}

/**
 * What the view shows, counted: the design's (or its preview's) voxels, or of a plan's target the voxels
 * placed so far, at the replay's time or as the robots reported them.
 */
function onScreen(): string {
  const d = display.doc, supports = (n: number) => (n ? ` (${n} supports)` : '');
  if (d === doc || d === previewDoc || !display.present) return `${d.count} voxels${supports(d.supports.size)} · ${d.seed.size} seed`;
  let placedSupports = 0;
  const c: [number, number, number] = [0, 0, 0];
  if (d.supports.size) for (const k of display.present) { keyCell(k, c); if (d.supports.has(c[0], c[1], c[2])) placedSupports++; }
  const what = source === 'live' ? 'live: placed so far' : "replay: placed at the timeline's time";
  return `${what} ${display.present.size} of ${d.count} voxels${supports(placedSupports)} · ${d.seed.size} seed`;
}

// Layer slicer: shows layers 0..value; the top position means all layers.
const slice = $<HTMLInputElement>('#slice');
const sliceOut = $('#slice-out');
function sliceTop(): number {
  return Number(slice.value) >= Number(slice.max) ? Infinity : Number(slice.value);
}
function updateSliceRange(): void {
  const top = Math.max(0, doc.voxels.bounds()?.max[2] ?? 0);
  const wasAll = Number(slice.value) >= Number(slice.max);
  slice.max = String(top + 1);
  if (wasAll) slice.value = slice.max;
  sliceOut.textContent = sliceTop() === Infinity ? 'all' : String(sliceTop());
}

const tools = new ToolController(viewer, history, say, sliceTop);

/** What the view shows: the design, or (simulate tab) a plan's seed with the voxels placed so far. */
const display: { doc: DesignDocument; colouring: OrderColouring | null; present: Set<number> | undefined } = { doc, colouring: null, present: undefined };

const stationMarkers = new THREE.Group();
viewer.overlay.add(stationMarkers);
const stationGeometry = new THREE.ConeGeometry(0.35, 0.8, 4);
const stationMaterial = new THREE.MeshLambertMaterial({ color: 0xff9f1c });

/** Redraws the structure from the document (called on every document change and display change). */
function refresh(): void {
  const { view, extent, solid } = structureView(display.doc, display.doc === doc ? sliceTop() : Infinity, display.colouring, display.present);
  viewer.setStructure(view, solid, extent);
  stationMarkers.clear();
  for (const s of display.doc.stations) {
    const m = new THREE.Mesh(stationGeometry, stationMaterial);
    m.rotation.x = Math.PI / 2;
    m.position.set(s.supply[0], s.supply[1], s.supply[2]);
    stationMarkers.add(m);
  }
  renderStatus();
}

function renderUndoButtons(): void {
  $<HTMLButtonElement>('#undo').disabled = !history.canUndo;
  $<HTMLButtonElement>('#redo').disabled = !history.canRedo;
  $('#undo').title = history.undoLabel ? `Undo ${history.undoLabel} (Ctrl+Z)` : 'Nothing to undo';
  $('#redo').title = history.redoLabel ? `Redo ${history.redoLabel} (Ctrl+Shift+Z)` : 'Nothing to redo';
}
history.onChange(renderUndoButtons);
renderUndoButtons();

const jobs = new DesignJobs(() => new Worker(new URL('./doc/design.worker.ts', import.meta.url), { type: 'module' }) as unknown as DesignWorkerLike);
const previewDoc = new DesignDocument();
const design = new DesignPanel($('#tab-design'), history, {
  preview(s) {
    if (s) previewDoc.restore(s);
    display.doc = s ? previewDoc : doc;
    // Edits act on the design, which the preview hides, so the tools pause while it is shown.
    tools.enabled = s === null;
    refresh();
  },
  say,
  frame: () => viewer.frameAll(),
}, jobs);

// Ending a preview shows the design (one rebuild); otherwise rebuild here.
doc.onChange(() => { updateSliceRange(); if (!design.endPreview()) refresh(); });
slice.addEventListener('input', () => { sliceOut.textContent = sliceTop() === Infinity ? 'all' : String(sliceTop()); refresh(); });

function undo(): void { const c = history.undo(); say(c ? `undid ${c.label}` : 'nothing to undo'); }
function redo(): void { const c = history.redo(); say(c ? `redid ${c.label}` : 'nothing to redo'); }
$('#undo').addEventListener('click', undo);
$('#redo').addEventListener('click', redo);
$('#frame').addEventListener('click', () => viewer.frameAll());

const toolButtons = document.querySelectorAll<HTMLButtonElement>('[data-tool]');
tools.onToolChange = (t) => {
  toolButtons.forEach((b) => b.classList.toggle('active', b.dataset.tool === t));
  renderStatus();
};
toolButtons.forEach((b) => b.addEventListener('click', () => tools.setTool(b.dataset.tool as Tool)));

// Tabs
const planClient = new PlanClient(() => new Worker(new URL('./sim/plan.worker.ts', import.meta.url), { type: 'module' }) as unknown as WorkerLike);
function show(d: DesignDocument | null, present: Set<number> | undefined, colouring: OrderColouring | null): void {
  display.doc = d ?? doc; display.present = d ? present : undefined; display.colouring = colouring;
  refresh();
}
const sim = new SimPanel($('#tab-simulate'), viewer, doc, planClient, { show, replayWanted: () => setSource('replay') }, $('#legend'),
  { read: (text) => jobs.plan(text), store: typeof indexedDB === 'undefined' ? null : indexedDbPlanStore() });

const bridge = new BridgeClient((url) => new WebSocket(url) as unknown as SocketLike);
const live = new LiveRobots(viewer, bridge, { show }, () => sim.robotDescription, () => sim.plan);
sim.onPlan(() => live.refresh());
new DrivePanel($('#tab-drive'), bridge, () => sim.plan, $('#link-badge'), (id, plan) => { live.runSent(id, plan); setSource('live'); },
  () => setSource('live'));

// What the view shows outside the design tab: the Simulate tab's replay, or the robots as the bridge
// reports them; the indicator over the view says which and switches.
let tab = 'design';
let source: 'replay' | 'live' = 'replay';
const sourceBox = $('#view-source'), sourceNote = $('#view-source-note');
function setSource(s: 'replay' | 'live'): void {
  if (s === source) return;
  source = s;
  applyView();
}
function applyView(): void {
  const planView = tab !== 'design';
  if (planView && source === 'live') { sim.setActive(false); live.setShown(true); } else { live.setShown(false); sim.setActive(planView); }
  renderSource();
}
function renderSource(): void {
  sourceBox.hidden = tab === 'design';
  sourceBox.dataset.source = source;
  const s = live.summary();
  // Green while some robot is reported live, grey when none is (not connected, no run, radio down).
  sourceBox.dataset.known = String(s.robots.some((r) => r.state !== 'unknown'));
  $('#view-replay').setAttribute('aria-pressed', String(source === 'replay'));
  $('#view-live').setAttribute('aria-pressed', String(source === 'live'));
  if (source === 'replay') { sourceNote.textContent = "the Simulate tab's plan at its timeline's time"; return; }
  const head = document.createElement('div');
  head.textContent = s.head;
  head.id = 'view-source-run';
  sourceNote.replaceChildren(head, ...s.robots.map((r) => {
    const line = document.createElement('div');
    line.dataset.robot = r.id; line.dataset.state = r.state;
    line.textContent = `${r.id}: ${r.state} · ${r.note}`;
    return line;
  }));
}
$('#view-replay').addEventListener('click', () => setSource('replay'));
$('#view-live').addEventListener('click', () => setSource('live'));
live.onChange(renderSource);
function estop(): void {
  const id = bridge.estop();
  say(id === null ? 'emergency stop: not connected to the bridge, no robot to stop' : 'EMERGENCY STOP sent', id === null);
}
$('#estop').addEventListener('click', estop);

const tabButtons = document.querySelectorAll<HTMLButtonElement>('[data-tab]');
function showTab(name: string): void {
  tabButtons.forEach((b) => b.setAttribute('aria-selected', String(b.dataset.tab === name)));
  for (const t of ['design', 'simulate', 'drive']) $(`#tab-${t}`).hidden = t !== name;
  if (name !== 'design') design.endPreview();
  tab = name;
  // Opening the Drive tab during a run the view can follow shows the robots (the indicator switches back).
  if (name === 'drive' && live.following) source = 'live';
  applyView();
  // Editing acts on the design, so the design tools only work (and look usable) while it is shown.
  tools.enabled = name === 'design';
  toolButtons.forEach((b) => { b.disabled = !tools.enabled; });
  renderStatus();
}
tabButtons.forEach((b) => b.addEventListener('click', () => showTab(b.dataset.tab!)));

// A file dropped anywhere on the page is imported (without this the browser would open it in place of
// the app): a .vox or structure file into the design, a plan file into the simulate tab, which it names.
window.addEventListener('dragover', (e) => { e.preventDefault(); if (e.dataTransfer) e.dataTransfer.dropEffect = 'copy'; });
window.addEventListener('drop', (e) => {
  e.preventDefault();
  const files = e.dataTransfer?.files;
  if (!files || files.length === 0) { say('drop a file: a .json structure or plan, or a .vox model', true); return; }
  void dropped(files[0], files.length);
});
async function dropped(file: File, count: number): Promise<void> {
  const name = file.name.toLowerCase();
  if (!name.endsWith('.json') && !name.endsWith('.vox')) { say(`${file.name}: drop a .json structure or plan, or a .vox model`, true); return; }
  // Plan files (ours, at least) name their format first; anything else is read as a structure.
  const head = name.endsWith('.json') ? await file.slice(0, 4096).text().catch(() => '') : '';
  const plan = /"format"\s*:\s*"latticework\/plan"/.test(head);
  showTab(plan ? 'simulate' : 'design');
  await (plan ? sim.loadFile(file) : design.importFile(file));
  if (count > 1) say(`read ${file.name}; drop one file at a time (${count - 1} more ignored)`, true);
}

const autosave = attachAutosave(doc, localStorage, (m) => say(m, true), 200, (s) => jobs.autosaveText(s));
window.addEventListener('pagehide', () => autosave.flush());
if (!autosave.restored) {
  // First visit: a small plate on the table so there is something to look at.
  doc.load({ pitch_mm: 101.6, voxels: [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [2, 1, 0], [1, 1, 1]], seed: [], stations: [] });
  doc.changed();
}

installShortcuts({
  undo, redo,
  tool: (t) => tools.setTool(t),
  frame: () => viewer.frameAll(),
  playPause: () => sim.togglePlay(),
  step: (d) => sim.stepEvent(d),
  estop,
});

tools.setTool('add');
updateSliceRange();
refresh();
viewer.frameAll();
// The Simulate tab's plan from the last visit, so that a run under way can be followed after a reload.
void sim.restore();

/** Test and debugging handle: tests wait for `ready` and read counters; nothing in the app uses it. */
const handle = { ready: false, readyAt: 0, doc, history, viewer, tools, refresh, say, display, sim, design, bridge, live, showTab, setSource };
(window as unknown as { __latticework: typeof handle }).__latticework = handle;
// Ready once the first frame with the structure has been drawn (two animation frames from now).
requestAnimationFrame(() => requestAnimationFrame(() => { handle.ready = true; handle.readyAt = performance.now(); }));
