//! A sparse grid of voxels over a point cloud: each occupied cell keeps the tight box of its
//! points (their exact per-axis bounds) and their count; built in one pass, O(n).
//!
//! Cells are grouped in blocks of 8 x 8 x 8: a small hash table maps a block to its 512
//! cell slots in a pool, and a slot holds its voxel's index. A point costs one probe of a
//! table that stays in the first-level cache (a camera's cloud occupies a few hundred
//! blocks), one slot load and the voxel's update, with no branch that depends on where the
//! point falls beyond "is this a new cell": a table of cells, probed per point, branches
//! unpredictably on every change of cell, and its size leaves it in the second-level cache.
//!
//! A sparse cloud (points scattered over a room, a block each) would make the pool 2 KiB a
//! point: past [`CELL_BUDGET`] slots the binning starts again with blocks half as wide, down
//! to blocks of one cell (a slot a voxel), so the grid never holds more than that budget
//! beyond one slot per voxel.

use glam::{DMat3, DVec3};

/// Cell indices are kept within this many cells of the grid's origin (21 bits per axis in
/// the packed key, less a guard band for neighbour offsets).
pub(super) const MAX_CELL_INDEX: i64 = (1 << 20) - 16;

const BIAS: i64 = 1 << 20;
const EMPTY: u64 = u64::MAX;

/// Bits of the widest block's edge (8 cells).
const MAX_BLOCK_BITS: u32 = 3;

/// Most cell slots (4 bytes each) the blocks may take before the binning narrows them.
const CELL_BUDGET: usize = 1 << 22;

/// Blocks of `2^bits` cells a side: their slot count and the masks of a packed key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Blocking {
    bits: u32,
    /// The low `bits` of one key component.
    low: u64,
    /// A packed key with each component's low `bits` cleared: its block's key.
    block_mask: u64,
    cells: usize,
}

impl Blocking {
    const fn new(bits: u32) -> Self {
        let low = (1 << bits) - 1;
        Self {
            bits,
            low,
            block_mask: !((low << 42) | (low << 21) | low),
            cells: 1 << (3 * bits),
        }
    }

    /// A key's slot within its block (the bias is a multiple of the block edge, so these
    /// are the cell indices' own low bits).
    fn in_block(self, key: u64) -> usize {
        let (b, low) = (self.bits, self.low);
        ((((key >> 42) & low) << (2 * b)) | (((key >> 21) & low) << b) | (key & low)) as usize
    }
}

impl Default for Blocking {
    fn default() -> Self {
        Self::new(MAX_BLOCK_BITS)
    }
}

/// Packs three cell indices (each within [`MAX_CELL_INDEX`]) into one key.
fn pack(i: i64, j: i64, k: i64) -> u64 {
    (((i + BIAS) as u64) << 42) | (((j + BIAS) as u64) << 21) | ((k + BIAS) as u64)
}

/// `x.floor()` as an integer, for `|x|` within [`MAX_CELL_INDEX`], without a branch or a
/// library call: adding 1.5 * 2^52 rounds `x` to the nearest integer, which the low bits of
/// the sum then hold, and one compare steps it down where it rounded up. (`f64::floor` is a
/// library call on targets without SSE4.1, and the saturating `as i64` a compare and a
/// branch per axis: either was half the cost of the whole binning.)
fn floor(x: f64) -> i64 {
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let y = x + ROUND;
    let nearest = y.to_bits() as i64 - ROUND.to_bits() as i64;
    nearest - i64::from(y - ROUND > x)
}

/// The key offset of a neighbour `(di, dj, dk)` cells away (added with wrapping arithmetic:
/// the guard band keeps every component inside its 21 bits).
pub(super) fn key_offset(di: i64, dj: i64, dk: i64) -> u64 {
    ((di << 42) + (dj << 21) + dk) as u64
}

/// One occupied cell: the bounds of its points (in the grid's frame) and how many.
#[derive(Debug, Clone, Copy)]
pub(super) struct Voxel {
    /// Packed cell key.
    pub key: u64,
    /// Smallest coordinate of its points per axis (grid frame, m).
    pub lo: DVec3,
    /// Largest coordinate of its points per axis (grid frame, m).
    pub hi: DVec3,
    /// Points in it.
    pub count: u32,
}

/// The grid: a rotation into its frame, a cell size, an origin, the occupied cells, and
/// the blocks that index them (an open-addressing table, linear probing, a power-of-two
/// size at most half full, of block keys and their first slot in `cells`).
#[derive(Debug, Default, Clone)]
pub(super) struct VoxelGrid {
    /// Rows: the grid frame's axes in the cloud's frame.
    pub rotation: DMat3,
    pub origin: DVec3,
    pub voxel_m: f64,
    pub voxels: Vec<Voxel>,
    blocks: Vec<(u64, u32)>,
    blocking: Blocking,
    /// Per cell of every block in use: its voxel's index + 1, or 0 while empty.
    cells: Vec<u32>,
    mask: usize,
    shift: u32,
}

/// Why the grid could not hold a cloud: a point beyond its reach, or not finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct TooLarge;

/// Why one binning pass stopped.
enum Stop {
    TooLarge,
    /// The blocks would pass [`CELL_BUDGET`].
    Sparse,
}

impl VoxelGrid {
    /// Empties the grid and bins `points` (cloud frame) into cells of `voxel_m`, in the frame
    /// whose axes are the rows of `rotation`, anchored at `origin` (grid frame). A point more
    /// than [`MAX_CELL_INDEX`] cells from the origin, or not finite, stops it.
    pub fn rebuild<P: Copy + Into<DVec3>>(
        &mut self,
        points: &[P],
        rotation: DMat3,
        origin: DVec3,
        voxel_m: f64,
    ) -> Result<(), TooLarge> {
        self.rotation = rotation;
        self.origin = origin;
        self.voxel_m = voxel_m;
        let mut bits = MAX_BLOCK_BITS;
        loop {
            match self.bin(points, Blocking::new(bits)) {
                Ok(()) => return Ok(()),
                Err(Stop::TooLarge) => return Err(TooLarge),
                Err(Stop::Sparse) => bits -= 1,
            }
        }
    }

    /// One binning pass with blocks of `blocking`; at one cell a block it never runs out of
    /// budget (a slot a voxel).
    fn bin<P: Copy + Into<DVec3>>(&mut self, points: &[P], blocking: Blocking) -> Result<(), Stop> {
        let (rotation, origin) = (self.rotation, self.origin);
        self.blocking = blocking;
        self.voxels.clear();
        self.cells.clear();
        if self.blocks.len() < 1 << 10 {
            self.resize(1 << 10);
        } else {
            self.blocks.fill((EMPTY, 0));
        }
        let inv = 1.0 / self.voxel_m;
        let limit = MAX_CELL_INDEX as f64;
        for &p in points {
            let g = rotation * p.into();
            let c = (g - origin) * inv;
            // Written so that NaN fails it too: the caller finds out which point and why.
            if !(c.x.abs() <= limit && c.y.abs() <= limit && c.z.abs() <= limit) {
                return Err(Stop::TooLarge);
            }
            let key = pack(floor(c.x), floor(c.y), floor(c.z));
            let first = self.block(key & blocking.block_mask).ok_or(Stop::Sparse)?;
            let cell = first + blocking.in_block(key);
            let index = match self.cells[cell] {
                0 => {
                    self.voxels.push(Voxel {
                        key,
                        lo: g,
                        hi: g,
                        count: 0,
                    });
                    self.cells[cell] = self.voxels.len() as u32;
                    self.voxels.len() - 1
                }
                n => n as usize - 1,
            };
            let v = &mut self.voxels[index];
            v.lo = v.lo.min(g);
            v.hi = v.hi.max(g);
            v.count += 1;
        }
        Ok(())
    }

    /// The first cell slot of the block of `block_key`, a new empty block if absent, or
    /// `None` if a new one would pass [`CELL_BUDGET`] (never at one cell a block).
    fn block(&mut self, block_key: u64) -> Option<usize> {
        let mut s = self.slot_of(block_key);
        loop {
            let (k, first) = self.blocks[s];
            if k == block_key {
                return Some(first as usize);
            }
            if k == EMPTY {
                break;
            }
            s = (s + 1) & self.mask;
        }
        let first = self.cells.len();
        let cells = self.blocking.cells;
        if cells > 1 && first + cells > CELL_BUDGET {
            return None;
        }
        self.cells.resize(first + cells, 0);
        self.blocks[s] = (block_key, first as u32);
        // Blocks in use: the pool holds `cells` slots for each.
        if (self.cells.len() / cells) * 2 > self.blocks.len() {
            self.resize(self.blocks.len() * 2);
        }
        Some(first)
    }

    fn slot_of(&self, block_key: u64) -> usize {
        (block_key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> self.shift) as usize
    }

    /// Grows the block table to `slots` (a power of two), keeping its blocks.
    fn resize(&mut self, slots: usize) {
        let old = std::mem::replace(&mut self.blocks, vec![(EMPTY, 0); slots]);
        self.mask = slots - 1;
        self.shift = 64 - slots.trailing_zeros();
        for (key, first) in old.into_iter().filter(|(k, _)| *k != EMPTY) {
            let mut s = self.slot_of(key);
            while self.blocks[s].0 != EMPTY {
                s = (s + 1) & self.mask;
            }
            self.blocks[s] = (key, first);
        }
    }

    /// The index of the occupied cell with this key.
    pub fn find(&self, key: u64) -> Option<u32> {
        let block_key = key & self.blocking.block_mask;
        let mut s = self.slot_of(block_key);
        loop {
            let (k, first) = self.blocks[s];
            if k == block_key {
                return self.cells[first as usize + self.blocking.in_block(key)].checked_sub(1);
            }
            if k == EMPTY {
                return None;
            }
            s = (s + 1) & self.mask;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every cell of `grid` against the points grouped by `f64::floor` of their cell
    /// coordinates: the same cells, counts and exact bounds, and each found by its key.
    fn check_against_floor(grid: &VoxelGrid, points: &[DVec3], voxel_m: f64) {
        let mut expected: std::collections::HashMap<u64, (DVec3, DVec3, u32)> =
            std::collections::HashMap::new();
        for p in points {
            let c = *p * (1.0 / voxel_m);
            let key = pack(c.x.floor() as i64, c.y.floor() as i64, c.z.floor() as i64);
            let e = expected.entry(key).or_insert((*p, *p, 0));
            e.0 = e.0.min(*p);
            e.1 = e.1.max(*p);
            e.2 += 1;
        }
        assert_eq!(grid.voxels.len(), expected.len());
        for v in &grid.voxels {
            assert_eq!(expected.get(&v.key), Some(&(v.lo, v.hi, v.count)));
            assert_eq!(
                grid.find(v.key).map(|i| grid.voxels[i as usize].key),
                Some(v.key)
            );
        }
    }

    #[test]
    fn each_cell_holds_the_exact_bounds_and_count_of_its_points() {
        let cloud = |n: u32, scale: f64| -> Vec<DVec3> {
            (0..n)
                .map(|i| {
                    let t = f64::from(i);
                    DVec3::new((t * 0.37).sin(), (t * 0.11).cos(), (t * 0.05).sin()) * scale
                })
                .collect()
        };
        // A small cloud (a few blocks, cells either side of zero), then a wide one (thousands
        // of blocks: the block table grows), then the small one again into the same grid.
        let small = cloud(1000, 0.3);
        let wide = cloud(20_000, 3.0);
        let mut grid = VoxelGrid::default();
        for (points, voxel_m) in [(&small, 0.05), (&wide, 0.01), (&small, 0.05)] {
            grid.rebuild(points, DMat3::IDENTITY, DVec3::ZERO, voxel_m)
                .expect("fits");
            check_against_floor(&grid, points, voxel_m);
        }
        assert!(grid.blocks.len() > 1 << 10, "{}", grid.blocks.len());
        let edge = MAX_CELL_INDEX as f64;
        for x in [
            -2.5,
            -2.0,
            -1.5,
            -0.5,
            -0.0,
            0.0,
            0.3,
            0.5,
            1.0,
            1.5,
            2.5,
            3.0,
            7.9,
            -edge,
            edge,
            edge - 0.5,
            0.5 - edge,
            1e-300,
            -1e-300,
            0.999_999_999_999_9,
        ] {
            assert_eq!(floor(x), x.floor() as i64, "{x}");
        }
        let far = pack(100, 100, 100);
        assert_eq!(grid.find(far), None);
        assert_eq!(far.wrapping_add(key_offset(-1, 2, -3)), pack(99, 102, 97));
    }

    #[test]
    fn a_sparse_cloud_narrows_the_blocks_and_stays_within_the_budget() {
        // 100,000 points 5 cells apart on a lattice: a block each at 8 and at 4 cells a side
        // (51 and 6.4 million slots), so the grid settles on blocks of 2 cells a side.
        let voxel_m = 0.01;
        let points: Vec<DVec3> = (0..100_000)
            .map(|i| {
                let (x, y, z) = (i % 50, (i / 50) % 50, i / 2500);
                DVec3::new(f64::from(x), f64::from(y), f64::from(z)) * (5.0 * voxel_m)
                    + DVec3::splat(0.3 * voxel_m)
            })
            .collect();
        let mut grid = VoxelGrid::default();
        grid.rebuild(&points, DMat3::IDENTITY, DVec3::ZERO, voxel_m)
            .expect("fits");
        assert_eq!(grid.blocking.bits, 1);
        assert!(grid.cells.len() <= CELL_BUDGET);
        check_against_floor(&grid, &points, voxel_m);
        // A dense cloud into the same grid goes back to the widest blocks.
        let dense: Vec<DVec3> = points.iter().map(|p| *p * 0.01).collect();
        grid.rebuild(&dense, DMat3::IDENTITY, DVec3::ZERO, voxel_m)
            .expect("fits");
        assert_eq!(grid.blocking.bits, MAX_BLOCK_BITS);
        check_against_floor(&grid, &dense, voxel_m);
    }

    #[test]
    fn a_cloud_wider_than_the_packed_key_or_not_finite_is_refused() {
        let mut points = [DVec3::ZERO, DVec3::new(1.0e5, 0.0, 0.0)];
        let mut grid = VoxelGrid::default();
        assert_eq!(
            grid.rebuild(&points, DMat3::IDENTITY, DVec3::ZERO, 0.01),
            Err(TooLarge)
        );
        points[1] = DVec3::new(0.0, f64::NAN, 0.0);
        assert_eq!(
            grid.rebuild(&points, DMat3::IDENTITY, DVec3::ZERO, 0.01),
            Err(TooLarge)
        );
    }
}
