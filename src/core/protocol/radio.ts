/**
 * The server ↔ radio line protocol (docs/protocol.md, "Radio lines"): one ASCII line per packet,
 * `$TYPE field field ...*hh\n`, where `hh` is the CRC-8 (polynomial 0x07, init 0, no reflection,
 * no final XOR: CRC-8/SMBUS) of every byte between `$` and `*`, as two uppercase hex digits.
 * Pure code: the host (server/), the virtual robot and tests share it.
 */

/** Radio protocol version a robot reports in its `H` line. */
export const RADIO_VERSION = 1;
/** Longest motion string (the radio payload). */
export const MAX_MOTION_CHARS = 240;
/** Longest line either side accepts, without the newline; longer lines are garbage. */
export const MAX_LINE_CHARS = 300;
/** A robot address: 1–8 letters, digits or `_`, starting with a letter or digit. */
export const ROBOT_ID = /^[A-Za-z0-9][A-Za-z0-9_]{0,7}$/;
/** The address of every robot, allowed only in X, R and Q (`*` is taken by the checksum). */
export const BROADCAST = '_';
/**
 * A motion string: 1–240 chars of letters, digits and `_ . , : ; + - =`, starting with a letter
 * (the primitive mnemonic). Opaque to the bridge.
 */
export const MOTION = /^[A-Za-z][A-Za-z0-9_.,:;+\-=]{0,239}$/;
/** Largest sequence number (unsigned 32-bit); 0 means "nothing yet". */
export const MAX_SEQ = 0xffff_ffff;

/** Robot state in an `H` line. */
export type RobotState = 'READY' | 'BUSY' | 'STOPPED';
/** Error codes a robot sends in an `E` line (closed list). */
export const RADIO_ERRORS = ['SEAT', 'MOTION', 'STOPPED', 'BUSY'] as const;
export type RadioError = (typeof RADIO_ERRORS)[number];
/** Which foot a motion placed last: back, front, or none (grip, pick, place). */
export type Foot = 'B' | 'F' | '-';
/** Four tactile sensors: back foot corner 1 and 2, front foot corner 1 and 2; true when engaged. */
export type Sensors = [boolean, boolean, boolean, boolean];

/** Every packet type, host → robot (M X R Q) and robot → host (H A D E S). */
export type RadioPacket =
  | { t: 'M'; robot: string; seq: number; motion: string }
  | { t: 'X'; robot: string }
  | { t: 'R'; robot: string }
  | { t: 'Q'; robot: string }
  | { t: 'H'; robot: string; version: number; state: RobotState; last: number }
  | { t: 'A'; robot: string; seq: number }
  | { t: 'D'; robot: string; seq: number; foot: Foot; sensors: Sensors }
  | { t: 'E'; robot: string; seq: number; code: RadioError }
  | { t: 'S'; robot: string; n: number; sensors: Sensors };

const CRC8_TABLE = (() => {
  const table = new Uint8Array(256);
  for (let i = 0; i < 256; i++) {
    let c = i;
    for (let b = 0; b < 8; b++) c = c & 0x80 ? ((c << 1) ^ 0x07) & 0xff : (c << 1) & 0xff;
    table[i] = c;
  }
  return table;
})();

/** CRC-8/SMBUS of the char codes of `text` (ASCII expected; higher codes are taken mod 256). */
export function crc8(text: string): number {
  let c = 0;
  for (let i = 0; i < text.length; i++) c = CRC8_TABLE[(c ^ text.charCodeAt(i)) & 0xff];
  return c;
}

function hex2(n: number): string {
  return n.toString(16).toUpperCase().padStart(2, '0');
}

function sensorBits(s: Sensors): string {
  return s.map((on) => (on ? '1' : '0')).join('');
}

/** The body (between `$` and `*`) of a packet. Fields are not validated here; see `isValidPacket`. */
function body(p: RadioPacket): string {
  switch (p.t) {
    case 'M': return `M ${p.robot} ${p.seq} ${p.motion}`;
    case 'X': case 'R': case 'Q': return `${p.t} ${p.robot}`;
    case 'H': return `H ${p.robot} ${p.version} ${p.state} ${p.last}`;
    case 'A': return `A ${p.robot} ${p.seq}`;
    case 'D': return `D ${p.robot} ${p.seq} ${p.foot} ${sensorBits(p.sensors)}`;
    case 'E': return `E ${p.robot} ${p.seq} ${p.code}`;
    case 'S': return `S ${p.robot} ${p.n} ${sensorBits(p.sensors)}`;
  }
}

/**
 * Encodes a packet as one line without the trailing newline, e.g. `$A R1 7*5C`.
 * Throws a one-line Error when a field is out of range (bad robot id, motion, seq).
 */
export function encodeRadio(p: RadioPacket): string {
  const problem = packetProblem(p);
  if (problem) throw new Error(`cannot encode radio packet ${p.t}: ${problem}`);
  const b = body(p);
  return `$${b}*${hex2(crc8(b))}`;
}

function isSeq(n: number, allowZero: boolean): boolean {
  return Number.isInteger(n) && n <= MAX_SEQ && (allowZero ? n >= 0 : n >= 1);
}

function packetProblem(p: RadioPacket): string | null {
  const broadcastOk = p.t === 'X' || p.t === 'R' || p.t === 'Q';
  if (!(ROBOT_ID.test(p.robot) || (broadcastOk && p.robot === BROADCAST))) return `bad robot id ${JSON.stringify(p.robot)}`;
  switch (p.t) {
    case 'M':
      if (!isSeq(p.seq, false)) return `bad seq ${p.seq}`;
      return MOTION.test(p.motion) ? null : `bad motion string ${JSON.stringify(p.motion.slice(0, 40))}`;
    case 'H': return isSeq(p.last, true) && isSeq(p.version, true) ? null : 'bad version or last seq';
    case 'A': case 'D': case 'E': return isSeq(p.seq, false) ? null : `bad seq ${p.seq}`;
    case 'S': return isSeq(p.n, true) ? null : `bad sensor frame number ${p.n}`;
    default: return null;
  }
}

/** Result of decoding one received line. */
export type RadioDecode = { ok: true; packet: RadioPacket } | { ok: false; error: string };

const SEQ_FIELD = /^(0|[1-9][0-9]{0,9})$/;
const BITS_FIELD = /^[01]{4}$/;

function parseBits(s: string): Sensors {
  return [s[0] === '1', s[1] === '1', s[2] === '1', s[3] === '1'];
}

/**
 * Decodes one line (without its newline; a trailing `\r` is ignored). Never throws: garbage, a bad
 * checksum, an unknown type or a bad field gives `{ ok: false, error }` with a one-line reason.
 */
export function decodeRadio(line: string): RadioDecode {
  const text = line.endsWith('\r') ? line.slice(0, -1) : line;
  if (text.length > MAX_LINE_CHARS) return { ok: false, error: `line longer than ${MAX_LINE_CHARS} chars` };
  const m = /^\$([^$*]*)\*([0-9A-F]{2})$/.exec(text);
  if (!m) return { ok: false, error: 'not a $...*hh line' };
  const [, b, sum] = m;
  if (crc8(b) !== parseInt(sum, 16)) return { ok: false, error: `bad checksum ${sum}, expected ${hex2(crc8(b))}` };
  const f = b.split(' ');
  const seqOf = (s: string | undefined): number => (s !== undefined && SEQ_FIELD.test(s) ? Number(s) : -1);
  let p: RadioPacket | null = null;
  switch (f[0]) {
    case 'M': if (f.length === 4) p = { t: 'M', robot: f[1], seq: seqOf(f[2]), motion: f[3] }; break;
    case 'X': case 'R': case 'Q': if (f.length === 2) p = { t: f[0], robot: f[1] }; break;
    case 'H':
      if (f.length === 5 && (f[3] === 'READY' || f[3] === 'BUSY' || f[3] === 'STOPPED')) {
        p = { t: 'H', robot: f[1], version: seqOf(f[2]), state: f[3], last: seqOf(f[4]) };
      }
      break;
    case 'A': if (f.length === 3) p = { t: 'A', robot: f[1], seq: seqOf(f[2]) }; break;
    case 'D':
      if (f.length === 5 && (f[3] === 'B' || f[3] === 'F' || f[3] === '-') && BITS_FIELD.test(f[4])) {
        p = { t: 'D', robot: f[1], seq: seqOf(f[2]), foot: f[3], sensors: parseBits(f[4]) };
      }
      break;
    case 'E':
      if (f.length === 4 && (RADIO_ERRORS as readonly string[]).includes(f[3])) {
        p = { t: 'E', robot: f[1], seq: seqOf(f[2]), code: f[3] as RadioError };
      }
      break;
    case 'S': if (f.length === 4 && BITS_FIELD.test(f[3])) p = { t: 'S', robot: f[1], n: seqOf(f[2]), sensors: parseBits(f[3]) }; break;
  }
  if (!p) return { ok: false, error: `malformed ${JSON.stringify(f[0].slice(0, 8))} packet` };
  const problem = packetProblem(p);
  return problem ? { ok: false, error: problem } : { ok: true, packet: p };
}

/** True when the foot a `D` line names has both its tactile sensors engaged (III.I); `-` needs none. */
export function footSeated(foot: Foot, s: Sensors): boolean {
  if (foot === 'B') return s[0] && s[1];
  if (foot === 'F') return s[2] && s[3];
  return true;
}
