import { describe, expect, it } from 'vitest';
import { base64ToBytes, decodeMapGrid } from '../src/proto/map_grid';

describe('base64ToBytes', () => {
  it('decodes RFC 4648 vectors', () => {
    expect(Array.from(base64ToBytes('Zm9vYmE=') ?? [])).toEqual([...'fooba'].map((c) => c.charCodeAt(0)));
    expect(Array.from(base64ToBytes('//79') ?? [])).toEqual([0xff, 0xfe, 0xfd]);
    expect(base64ToBytes('')?.length).toBe(0);
  });
  it('rejects non-base64', () => {
    expect(base64ToBytes('ab$d')).toBeNull();
    expect(base64ToBytes('A')).toBeNull();
  });
});

describe('decodeMapGrid', () => {
  // Same grid as the server test tests/unit/http/map_grid_json_test.cpp: bytes 00 64 ff 00 00 64.
  const grid = {
    id: 'lot', width: 3, height: 2, resolution: 0.1, origin: [-1, 2.5], encoding: 'base64-u8',
    cells: 'AGT/AABk', landmarks: [[1, 2], [-3.5, 4.25], ['bad']],
  };
  it('decodes cells row-major with 255 as unknown (-1)', () => {
    const g = decodeMapGrid(grid);
    expect(g).not.toBeNull();
    if (!g) return;
    expect(g.raster.width).toBe(3);
    expect(g.raster.height).toBe(2);
    expect(g.raster.originX).toBe(-1);
    expect(g.raster.originY).toBe(2.5);
    expect(g.raster.resolution).toBe(0.1);
    expect(Array.from(g.raster.cells)).toEqual([0, 100, -1, 0, 0, 100]);
    expect(g.landmarks.map((l) => [l.x, l.y])).toEqual([[1, 2], [-3.5, 4.25]]);
  });
  it('rejects a size mismatch or wrong encoding', () => {
    expect(decodeMapGrid({ ...grid, width: 4 })).toBeNull();
    expect(decodeMapGrid({ ...grid, encoding: 'rle' })).toBeNull();
    expect(decodeMapGrid({ ...grid, origin: [1] })).toBeNull();
    expect(decodeMapGrid(null)).toBeNull();
  });
});
