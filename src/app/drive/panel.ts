import { MOTION_TYPES, PRIMITIVES, type MotionType } from '../../core/robot/primitives.ts';
import { encodeMotion, nominalDuration_s } from '../../core/robot/motion-string.ts';
import { fieldset, h, row } from '../ui.ts';
import type { RequestId } from '../../core/protocol/index.ts';
import type { LoadedPlan } from '../sim/panel.ts';
import { handMovesNote, motionName, type BridgeClient } from './bridge-client.ts';

const AUTOCONNECT_KEY = 'latticework.bridge';
const SENSOR_NAMES = ['back 1', 'back 2', 'front 1', 'front 2'];

/**
 * Drive tab: connect to the bridge, see its robots with link state and live foot sensors, send one
 * primitive or the simulated plan, pause/resume/release, and a log of commands with their
 * acknowledgement stage. The emergency stop lives in the top bar so it is visible from every tab.
 */
export class DrivePanel {
  readonly el: Record<string, HTMLElement> = {};

  /** `ranPlan` hears of each run request sent, with the plan it carries, `sentMotion` of each primitive sent (the view then shows the live robots; it follows every client's hand moves as the bridge tells them). */
  constructor(host: HTMLElement, private readonly client: BridgeClient, private readonly currentPlan: () => LoadedPlan | null,
    private readonly badge: HTMLElement, private readonly ranPlan: (id: RequestId, plan: LoadedPlan) => void = () => undefined,
    private readonly sentMotion: () => void = () => undefined) {
    const keep = <T extends HTMLElement>(id: string, e: T): T => { e.id = id; this.el[id] = e; return e; };
    const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
    const url = keep('drive-url', h('input', { type: 'text', value: `${scheme}://${location.host}/ws`, size: 28, 'aria-label': 'bridge URL' }));
    host.append(
      fieldset('Bridge',
        row('server', url),
        h('div', { class: 'row' }, keep('drive-connect', h('button', {}, 'Connect')), keep('drive-disconnect', h('button', {}, 'Disconnect'))),
        keep('drive-status', h('div', { class: 'note', role: 'status' }, 'not connected')),
        keep('drive-link', h('div', { class: 'note' })),
      ),
      fieldset('Robots', keep('drive-robots', h('table', { class: 'stats' }))),
      fieldset('Run', keep('drive-run-state', h('div', { class: 'note', role: 'status' }, 'no run')),
        keep('drive-run-robots', h('table', { class: 'stats' }))),
      fieldset('Command',
        row('robot', keep('drive-robot', h('select', {}))),
        row('primitive', keep('drive-motion', h('select', {}, ...MOTION_TYPES.map((m) => h('option', { value: m }, m)))),
          keep('drive-send', h('button', {}, 'Send'))),
        h('div', { class: 'row' }, keep('drive-run', h('button', { title: 'Execute the plan from the Simulate tab' }, 'Run simulated plan')),
          keep('drive-pause', h('button', {}, 'Pause')), keep('drive-resume', h('button', {}, 'Resume')),
          keep('drive-release', h('button', { title: 'Release the emergency stop' }, 'Release stop'))),
      ),
      fieldset('Log', keep('drive-log', h('div', { class: 'log', 'aria-live': 'polite' })),
        keep('drive-problems', h('div', { class: 'error', hidden: true }))),
    );
    this.el['drive-connect'].addEventListener('click', () => this.connect());
    this.el['drive-disconnect'].addEventListener('click', () => { localStorage.removeItem(AUTOCONNECT_KEY); client.disconnect(); });
    this.el['drive-send'].addEventListener('click', () => {
      const robot = (this.el['drive-robot'] as HTMLSelectElement).value;
      const type = (this.el['drive-motion'] as HTMLSelectElement).value as MotionType;
      const motion = manualMotion(type);
      if (!robot) { client.request({ op: 'motion', robot: '-', motion }, 'no robot selected'); return; }
      const id = client.request({ op: 'motion', robot, motion }, `${robot} ${type}`);
      if (id !== null) this.sentMotion();
    });
    this.el['drive-run'].addEventListener('click', () => {
      const plan = this.currentPlan();
      if (!plan) { this.el['drive-status'].textContent = 'no plan: plan or load one in the Simulate tab first'; return; }
      const id = client.request({ op: 'run', plan }, 'run simulated plan');
      if (id !== null) this.ranPlan(id, plan);
    });
    this.el['drive-pause'].addEventListener('click', () => client.request({ op: 'pause' }));
    this.el['drive-resume'].addEventListener('click', () => client.request({ op: 'resume' }));
    this.el['drive-release'].addEventListener('click', () => client.request({ op: 'release' }));
    client.onChange(() => this.render());
    this.render();
    const remembered = localStorage.getItem(AUTOCONNECT_KEY);
    if (remembered) { (url as HTMLInputElement).value = remembered; this.connect(); }
  }

  private connect(): void {
    const url = (this.el['drive-url'] as HTMLInputElement).value.trim();
    this.client.connect(url);
  }

  render(): void {
    const c = this.client;
    const status = c.state === 'connected' ? `connected to ${c.server || 'bridge'}` : c.state === 'connecting' ? 'connecting…' : c.reason || 'not connected';
    this.el['drive-status'].textContent = status;
    this.el['drive-status'].className = c.state === 'offline' && c.reason ? 'error' : 'note';
    if (c.state === 'connected') localStorage.setItem(AUTOCONNECT_KEY, (this.el['drive-url'] as HTMLInputElement).value.trim());
    this.el['drive-link'].textContent = c.link ? `radio ${c.link.path}: ${c.link.state}${c.link.message ? ` (${c.link.message})` : ''}` : '';
    this.el['drive-link'].dataset.state = c.link?.state ?? '';
    this.badge.textContent = c.state === 'connected' ? `bridge: ${c.link?.state === 'open' ? 'linked' : `radio ${c.link?.state ?? '?'}`}` : `bridge: ${c.state}`;
    this.badge.className = `badge ${c.state === 'connected' && c.link?.state === 'open' ? 'on' : 'off'}`;
    for (const id of ['drive-send', 'drive-run', 'drive-pause', 'drive-resume', 'drive-release', 'drive-disconnect']) {
      (this.el[id] as HTMLButtonElement).disabled = c.state !== 'connected';
    }

    const robots = [...c.robots.values()];
    const sel = this.el['drive-robot'] as HTMLSelectElement;
    const ids = robots.map((r) => r.robot).join();
    if (sel.dataset.ids !== ids) {
      const was = sel.value;
      sel.replaceChildren(...robots.map((r) => h('option', { value: r.robot }, r.robot)));
      if (robots.some((r) => r.robot === was)) sel.value = was;
      sel.dataset.ids = ids;
    }
    this.el['drive-robots'].replaceChildren(
      h('tr', {}, h('th', {}, 'robot'), h('th', {}, 'state'), h('th', {}, 'by hand since its last run'), h('th', {}, 'feet B1 B2 F1 F2'), h('th', {}, 'frames')),
      ...robots.map((r) => h('tr', { 'data-robot': r.robot },
        h('td', {}, r.robot), h('td', { 'data-field': 'state' }, r.state),
        h('td', { 'data-field': 'hand' }, handMovesNote(c.hand.get(r.robot), c.run?.robots.some((x) => x.robot === r.robot) ? c.run.run : null)),
        // Sensors of a robot whose state is unknown are the last ones heard, not live: muted, and the title says so.
        h('td', { 'data-field': 'sensors' }, ...(r.sensors ?? []).map((on, i) => h('span', {
          title: `${SENSOR_NAMES[i]}: ${on ? 'engaged' : 'open'}${r.state === 'unknown' ? ' (last reported; state unknown now)' : ''}`,
          style: `color:${r.state === 'unknown' ? 'var(--muted)' : on ? 'var(--ok)' : 'var(--bad)'}`,
        }, on ? '● ' : '○ '))),
        h('td', { 'data-field': 'frames' }, String(r.sensorFrames)))),
    );
    this.renderRun();
    const log = this.el['drive-log'];
    log.replaceChildren(...c.log.slice(-60).map((e) => h('div', { 'data-stage': e.stage, 'data-op': e.op },
      `#${e.id} ${e.summary} — ${e.stage}${e.error ? ` (${e.error})` : ''}`)));
    log.scrollTop = log.scrollHeight;
    this.el['drive-problems'].hidden = c.problems.length === 0;
    // The latest three, one a line (a bad frame, or a report the live view cannot fit to the plan).
    this.el['drive-problems'].textContent = c.problems.slice(-3).join('\n');
  }

  /**
   * The run the bridge reports (its `run` and `progress` events): its state and why, and per robot how
   * many of its motions are done, the motion under way, or where and why it stopped.
   */
  private renderRun(): void {
    const run = this.client.run, state = this.el['drive-run-state'];
    state.textContent = run ? `${run.run}: ${run.state}${run.reason ? ` (${run.reason})` : ''}` : 'no run';
    state.className = run && (run.state === 'failed' || run.state === 'stopped') ? 'error' : 'note';
    state.dataset.state = run?.state ?? '';
    this.el['drive-run-robots'].replaceChildren(...(run ? [
      h('tr', {}, h('th', {}, 'robot'), h('th', {}, 'state'), h('th', {}, 'motions done'), h('th', {}, 'now')),
      ...run.robots.map((r) => {
        const m = this.client.runMotions.get(r.robot);
        const now = r.stoppedAt ? `stopped at motion ${r.stoppedAt.index}: ${r.stoppedAt.message}`
          : m && r.state !== 'done' ? `motion ${m.index} ${motionName(m.motion)} ${m.stage}` : '';
        // The bridge sends a run status when a motion ends, not when the next starts: its progress says so first.
        const state = r.state === 'waiting' && m?.stage === 'started' && m.index === r.done ? 'running' : r.state;
        return h('tr', { 'data-robot': r.robot },
          h('td', {}, r.robot), h('td', { 'data-field': 'state' }, state),
          h('td', { 'data-field': 'done' }, h('progress', { max: Math.max(1, r.total), value: r.done }), ` ${r.done} / ${r.total}`),
          h('td', { 'data-field': 'now', style: 'text-align:left' }, now));
      }),
    ] : []));
  }
}

/**
 * The motion string of a primitive sent by hand: its nominal duration; grip/ungrip turn the front foot's
 * key, pick/place use the reach cell ahead on plane (REACH[0]).
 */
function manualMotion(type: MotionType): string {
  const kind = PRIMITIVES[type].kind;
  return encodeMotion({
    type, duration_ms: Math.round(nominalDuration_s(type) * 1000),
    ...(kind === 'grip' ? { foot: 'front' as const } : {}), ...(kind === 'pick' || kind === 'place' ? { reach: 0 } : {}),
  });
}
