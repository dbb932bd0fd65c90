/**
 * Per-connection rate limits of the bridge: two token buckets, one of frames and one of bytes. A bucket
 * holds at most `burst` tokens, refills at `perS` tokens a second, and each frame takes one frame token
 * and its length in byte tokens; a frame that finds either bucket short is over the limit. The figures
 * and why: docs/protocol.md 2.1.
 */

export interface RateLimits {
  /** Frames a second a client may send, sustained. */
  framesPerS: number;
  /** Frames a client may send back to back (the bucket's size). */
  framesBurst: number;
  /** Frame bytes a second, sustained. */
  bytesPerS: number;
  /** Frame bytes back to back; at least one frame of the largest size answered (maxMessageBytes). */
  bytesBurst: number;
}

/**
 * The defaults. 200 frames/s: the radio (115 200 baud, about 300 lines/s for every robot together)
 * cannot take more motions than that, a status or ping is useful at most at a screen's 60 Hz, and the app
 * sends a few a second; 400 back to back lets a script queue 64 motions for each of 6 robots at once.
 * 4 MiB/s: the plan check (one thread, one plan at a time) takes longer than that for a plan (2 MB:
 * 0.3 s quiet, 8 MiB: 6 s at load 11), so more only fills its queue; a burst of 16 MiB is two frames of
 * the largest size (8 MiB) answered.
 */
export const RATE_LIMITS: RateLimits = { framesPerS: 200, framesBurst: 400, bytesPerS: 4 << 20, bytesBurst: 16 << 20 };

/** Two token buckets (frames, bytes) of one connection. */
export class RateLimiter {
  private frames: number;
  private bytes: number;
  private last: number;

  constructor(private readonly limits: RateLimits, now = performance.now()) {
    this.frames = limits.framesBurst;
    this.bytes = limits.bytesBurst;
    this.last = now;
  }

  /**
   * Takes one frame of `length` bytes; returns null when both buckets had room, else which limit it broke
   * (one line, for the error reply and the close reason).
   */
  take(length: number, now = performance.now()): string | null {
    const s = Math.max(0, now - this.last) / 1000;
    this.last = now;
    const l = this.limits;
    this.frames = Math.min(l.framesBurst, this.frames + s * l.framesPerS);
    this.bytes = Math.min(l.bytesBurst, this.bytes + s * l.bytesPerS);
    if (this.frames < 1) return `more than ${l.framesPerS} frames a second (${l.framesBurst} back to back)`;
    if (this.bytes < length) return `more than ${mib(l.bytesPerS)} a second (${mib(l.bytesBurst)} back to back)`;
    this.frames -= 1;
    this.bytes -= length;
    return null;
  }
}

const mib = (n: number) => (n % (1 << 20) === 0 ? `${n >> 20} MiB` : `${n} bytes`);
