// SerialLink's device watch on real PTY pairs: a port whose path comes to name another device (a USB
// radio re-enumerated, a PTY pair replaced) is reopened even when the old descriptor never reports a
// hang-up — the case that left an idle virtual robot deaf after its socat pair was replaced.
import { createReadStream, createWriteStream, symlinkSync, unlinkSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { SerialLink } from '../../server/link.ts';
import { startSocat, tempDir, until } from './harness.ts';
import { deferrals } from './rig.ts';

const defer = deferrals();

describe('SerialLink device watch', () => {
  it('reopens when its path comes to name another device, and then reads lines from the new one', async () => {
    const t = tempDir();
    defer(t.cleanup);
    const a = await startSocat(t.dir);
    defer(() => a.stop());
    const bDir = tempDir();
    defer(bDir.cleanup);
    const b = await startSocat(bDir.dir);
    defer(() => b.stop());
    // The link opens a symlink of ours, first to pair a's robot end, later to pair b's: pair a stays
    // alive, so the old descriptor never sees a hang-up and only the watch can notice.
    const dev = join(t.dir, 'radio');
    symlinkSync(a.robot, dev);
    const link = new SerialLink({ path: dev, watchMs: 20, backoffMs: 10, maxBackoffMs: 20 });
    const states: string[] = [], lines: string[] = [];
    link.on('status', (s) => states.push(s.state));
    link.on('line', (l) => lines.push(l));
    defer(() => link.close());
    await link.start();
    expect(link.status().state).toBe('open');
    unlinkSync(dev);
    symlinkSync(b.robot, dev);
    await until('the link to reopen', 5000, () => states.slice(1).includes('reconnecting') && link.status().state === 'open' || undefined);
    const host = createWriteStream(b.host);
    host.on('error', () => undefined);
    defer(() => { host.destroy(); });
    const hostIn = createReadStream(b.host);
    hostIn.on('error', () => undefined); // EIO once pair b is stopped at the end
    defer(() => { hostIn.destroy(); });
    let echoed = '';
    hostIn.on('data', (d) => { echoed += d.toString(); });
    host.write('hello from b\n');
    await until('the line from pair b', 5000, () => lines.includes('hello from b') || undefined);
    expect(link.write('to b')).toBe(true);
    await until('the write to reach pair b', 5000, () => echoed.includes('to b\n') || undefined);
  });
});
