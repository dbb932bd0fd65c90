import { describe, it } from 'vitest';
import { buildsFf1WithSupports } from './ff1.ts';

describe('ff1.vox with supports', () => {
  it('one robot builds ff1.vox once supports give a way up past its one-voxel posts, and the plan verifies', () => buildsFf1WithSupports(1), 1_500_000);
});
