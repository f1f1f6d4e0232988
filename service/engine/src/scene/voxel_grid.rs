//! A hash grid of voxels over a point cloud: each occupied cell keeps the tight box of its
//! points (their exact per-axis bounds) and their count; built in one pass, O(n).

use glam::{DMat3, DVec3};

/// Cell indices are kept within this many cells of the grid's origin (21 bits per axis in
/// the packed key, less a guard band for neighbour offsets).
pub(super) const MAX_CELL_INDEX: i64 = (1 << 20) - 16;

const BIAS: i64 = 1 << 20;
const EMPTY: u64 = u64::MAX;

/// Entries of the cache of recent cells (a power of two), 16 KiB.
const RECENT_BITS: u32 = 10;

/// Packs three cell indices (each within [`MAX_CELL_INDEX`]) into one key.
fn pack(i: i64, j: i64, k: i64) -> u64 {
    (((i + BIAS) as u64) << 42) | (((j + BIAS) as u64) << 21) | ((k + BIAS) as u64)
}

/// `x.floor()` as an integer, for `|x|` within [`MAX_CELL_INDEX`]: a truncation and a
/// compare (`f64::floor` is a library call on targets without SSE4.1, the cost of the
/// whole binning).
fn floor(x: f64) -> i64 {
    let t = x as i64;
    t - i64::from((t as f64) > x)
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

/// The grid: a rotation into its frame, a cell size, an origin, and the occupied cells in an
/// open-addressing table (linear probing, a power-of-two size at most half full).
#[derive(Debug, Default, Clone)]
pub(super) struct VoxelGrid {
    /// Rows: the grid frame's axes in the cloud's frame.
    pub rotation: DMat3,
    pub origin: DVec3,
    pub voxel_m: f64,
    pub voxels: Vec<Voxel>,
    slots: Vec<(u64, u32)>,
    mask: usize,
    shift: u32,
}

/// Why the grid could not hold a cloud: a point beyond its reach, or not finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct TooLarge;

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
        self.voxels.clear();
        if self.slots.len() < 1 << 12 {
            self.resize(1 << 12);
        } else {
            self.slots.fill((EMPTY, 0));
        }
        let inv = 1.0 / voxel_m;
        let limit = MAX_CELL_INDEX as f64;
        let mut recent = [(EMPTY, 0u32); 1 << RECENT_BITS];
        for &p in points {
            let g = rotation * p.into();
            let c = (g - origin) * inv;
            // Written so that NaN fails it too: the caller finds out which point and why.
            if !(c.x.abs() <= limit && c.y.abs() <= limit && c.z.abs() <= limit) {
                return Err(TooLarge);
            }
            let key = pack(floor(c.x), floor(c.y), floor(c.z));
            // A small direct-mapped cache of recent cells in front of the table: a camera's
            // rows revisit the cells of the rows just before, and the table is too large for
            // the first-level cache.
            let r = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - RECENT_BITS)) as usize;
            let index = if recent[r].0 == key {
                recent[r].1
            } else {
                let index = self.insert(key, g);
                recent[r] = (key, index);
                index
            };
            let v = &mut self.voxels[index as usize];
            v.lo = v.lo.min(g);
            v.hi = v.hi.max(g);
            v.count += 1;
        }
        Ok(())
    }

    /// The cell of `key`, a new empty one if absent.
    fn insert(&mut self, key: u64, g: DVec3) -> u32 {
        let mut s = self.slot_of(key);
        loop {
            let (k, v) = self.slots[s];
            if k == key {
                return v;
            }
            if k == EMPTY {
                break;
            }
            s = (s + 1) & self.mask;
        }
        let index = self.voxels.len() as u32;
        self.voxels.push(Voxel {
            key,
            lo: g,
            hi: g,
            count: 0,
        });
        self.slots[s] = (key, index);
        if self.voxels.len() * 2 > self.slots.len() {
            self.resize(self.slots.len() * 2);
        }
        index
    }

    fn slot_of(&self, key: u64) -> usize {
        (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> self.shift) as usize
    }

    fn resize(&mut self, slots: usize) {
        self.slots.clear();
        self.slots.resize(slots, (EMPTY, 0));
        self.mask = slots - 1;
        self.shift = 64 - slots.trailing_zeros();
        for (index, v) in self.voxels.iter().enumerate() {
            let mut s = self.slot_of(v.key);
            while self.slots[s].0 != EMPTY {
                s = (s + 1) & self.mask;
            }
            self.slots[s] = (v.key, index as u32);
        }
    }

    /// The index of the occupied cell with this key.
    pub fn find(&self, key: u64) -> Option<u32> {
        let mut s = self.slot_of(key);
        loop {
            let (k, v) = self.slots[s];
            if k == key {
                return Some(v);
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

    #[test]
    fn each_cell_holds_the_exact_bounds_and_count_of_its_points() {
        let points: Vec<DVec3> = (0..1000)
            .map(|i| {
                let t = f64::from(i);
                DVec3::new((t * 0.37).sin(), (t * 0.11).cos(), (t * 0.05).sin()) * 0.3
            })
            .collect();
        let mut grid = VoxelGrid::default();
        grid.rebuild(&points, DMat3::IDENTITY, DVec3::ZERO, 0.05)
            .expect("fits");
        assert_eq!(
            grid.voxels.iter().map(|v| v.count as usize).sum::<usize>(),
            points.len()
        );
        for v in &grid.voxels {
            let mine: Vec<DVec3> = points
                .iter()
                .copied()
                .filter(|p| {
                    let c = *p * (1.0 / 0.05);
                    pack(floor(c.x), floor(c.y), floor(c.z)) == v.key
                })
                .collect();
            assert_eq!(mine.len(), v.count as usize);
            let lo = mine.iter().copied().fold(DVec3::INFINITY, DVec3::min);
            let hi = mine.iter().copied().fold(DVec3::NEG_INFINITY, DVec3::max);
            assert_eq!((lo, hi), (v.lo, v.hi));
            assert_eq!(
                grid.find(v.key).map(|i| grid.voxels[i as usize].key),
                Some(v.key)
            );
        }
        for x in [-2.5, -2.0, -0.5, -0.0, 0.0, 0.3, 1.0, 7.9] {
            assert_eq!(floor(x), x.floor() as i64, "{x}");
        }
        let far = pack(100, 100, 100);
        assert_eq!(grid.find(far), None);
        assert_eq!(far.wrapping_add(key_offset(-1, 2, -3)), pack(99, 102, 97));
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
