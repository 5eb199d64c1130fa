//! The lattice domain and the structure-of-arrays fields that live on it.
//!
//! A [`Grid`] has `n[a]` nodes per axis. A periodic axis of length `L` has `L` nodes at
//! `0..L`; a walled axis of length `L` has `L + 1` nodes, the two end nodes being wall nodes
//! at coordinates `0` and `L`, so the distance between the walls is exactly `L`.
//!
//! Every field is padded by one halo node on each side of each axis, so that the 15-point
//! stencils of the kernels use constant offsets with no modulo and no branches. The halo is
//! refreshed by [`Field::fill_halo`] (periodic copy, or a zero-gradient copy behind a wall).
//!
//! Layout: a [`Field`] with `ncomp` components stores, for each padded `z` plane, its
//! components one after another, each a contiguous `ny_p × nx_p` block with `x` fastest.
//! A plane of the field is therefore one contiguous chunk, which is what the kernels hand
//! to rayon: one task per `z` plane, independent of the thread count.

use crate::real::Real;
use serde::{Deserialize, Serialize};

/// What happens at both ends of one axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Boundary {
    /// The axis wraps around.
    Periodic,
    /// No-slip wall nodes at both ends (coordinates `0` and `L`).
    Wall,
}

/// Sizes of the domain and of its padded storage.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// Domain lengths `[Lx, Ly, Lz]` in lattice units.
    pub length: [usize; 3],
    /// Boundary kind of each axis.
    pub boundary: [Boundary; 3],
    /// Nodes per axis (`L` periodic, `L + 1` walled).
    pub n: [usize; 3],
    /// Padded nodes per axis (`n + 2`).
    pub np: [usize; 3],
}

impl Grid {
    /// A grid of the given lengths and boundaries.
    pub fn new(length: [usize; 3], boundary: [Boundary; 3]) -> Self {
        let n: [usize; 3] = std::array::from_fn(|a| match boundary[a] {
            Boundary::Periodic => length[a],
            Boundary::Wall => length[a] + 1,
        });
        let np = n.map(|k| k + 2);
        Grid { length, boundary, n, np }
    }

    /// Number of real (non-halo) nodes, wall nodes included.
    pub fn nodes(&self) -> usize {
        self.n.iter().product()
    }

    /// Number of nodes the fluid update computes (wall nodes excluded).
    pub fn fluid_nodes(&self) -> usize {
        (0..3)
            .map(|a| match self.boundary[a] {
                Boundary::Periodic => self.n[a],
                Boundary::Wall => self.n[a] - 2,
            })
            .product()
    }

    /// Nodes in one padded `x–y` block.
    pub fn plane(&self) -> usize {
        self.np[0] * self.np[1]
    }

    /// Offset of padded node `(x, y)` inside a component block of a plane.
    #[inline(always)]
    pub fn in_plane(&self, x: usize, y: usize) -> usize {
        y * self.np[0] + x
    }

    /// Whether real node coordinate `i` (0-based, unpadded) on `axis` is a wall node.
    #[inline(always)]
    pub fn is_wall(&self, axis: usize, i: usize) -> bool {
        self.boundary[axis] == Boundary::Wall && (i == 0 || i + 1 == self.n[axis])
    }

    /// Range of padded indices on `axis` that the fluid update computes.
    pub fn fluid_range(&self, axis: usize) -> std::ops::Range<usize> {
        match self.boundary[axis] {
            Boundary::Periodic => 1..self.n[axis] + 1,
            Boundary::Wall => 2..self.n[axis],
        }
    }

    /// Range of padded indices of all real nodes on `axis`.
    pub fn real_range(&self, axis: usize) -> std::ops::Range<usize> {
        1..self.n[axis] + 1
    }
}

/// A field of `ncomp` real components per node, padded, in the plane-major layout above.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Field<R> {
    /// Number of components per node.
    pub ncomp: usize,
    /// Padded sizes, copied from the grid.
    pub np: [usize; 3],
    /// The values.
    pub data: Vec<R>,
}

impl<R: Real> Field<R> {
    /// A field of zeros; panics when it cannot be allocated (see [`Field::try_zeros`]).
    pub fn zeros(grid: &Grid, ncomp: usize) -> Self {
        Self::try_zeros(grid, ncomp, "a field").unwrap_or_else(|e| panic!("{e}"))
    }

    /// A field of zeros, or an out-of-memory error naming `what`.
    pub fn try_zeros(grid: &Grid, ncomp: usize, what: &str) -> crate::error::Result<Self> {
        let len = grid.np[2] * ncomp * grid.plane();
        Ok(Field { ncomp, np: grid.np, data: crate::error::try_filled(len, R::zero(), what)? })
    }

    /// Size of one padded component block (`nx_p × ny_p`).
    #[inline(always)]
    pub fn plane(&self) -> usize {
        self.np[0] * self.np[1]
    }

    /// Size of one padded `z` plane, all components (the rayon chunk).
    #[inline(always)]
    pub fn plane_stride(&self) -> usize {
        self.ncomp * self.plane()
    }

    /// Flat index of component 0 of padded node `(x, y, z)`.
    #[inline(always)]
    pub fn index(&self, x: usize, y: usize, z: usize) -> usize {
        z * self.plane_stride() + y * self.np[0] + x
    }

    /// Value of component `c` at padded node `(x, y, z)`.
    pub fn get(&self, x: usize, y: usize, z: usize, c: usize) -> R {
        self.data[self.index(x, y, z) + c * self.plane()]
    }

    /// Sets component `c` at padded node `(x, y, z)`.
    pub fn set(&mut self, x: usize, y: usize, z: usize, c: usize, v: R) {
        let i = self.index(x, y, z) + c * self.plane();
        self.data[i] = v;
    }

    /// Unchecked read of component `c` at flat node index `at` (component 0 base).
    ///
    /// # Safety
    /// `at + c * plane` must be inside `data`; kernels guarantee it by visiting only real
    /// nodes, whose neighbours are at most one halo node away.
    #[inline(always)]
    pub unsafe fn read(&self, at: usize, c: usize) -> R {
        debug_assert!(at + c * self.plane() < self.data.len());
        unsafe { *self.data.get_unchecked(at + c * self.plane()) }
    }

    /// Refreshes the halo: periodic axes copy the opposite real layer, walled axes copy
    /// their own wall layer (zero gradient), so every halo value is finite and defined.
    /// The `x` and `y` halos are filled plane by plane in parallel, then the `z` halo planes
    /// are copied whole.
    pub fn fill_halo(&mut self, grid: &Grid) {
        use rayon::prelude::*;
        let (stride, ncomp) = (self.plane_stride(), self.ncomp);
        self.data.par_chunks_mut(stride).for_each(|plane| fill_plane_halo(grid, plane, ncomp));
        let n = grid.n[2];
        let (lo_src, hi_src) = halo_sources(grid, 2);
        self.data.copy_within(lo_src * stride..(lo_src + 1) * stride, 0);
        self.data.copy_within(hi_src * stride..(hi_src + 1) * stride, (n + 1) * stride);
    }
}

/// The real layers that the low and high halo layers of `axis` copy: the opposite ones on a
/// periodic axis, the wall layers themselves on a walled one.
fn halo_sources(grid: &Grid, axis: usize) -> (usize, usize) {
    let n = grid.n[axis];
    match grid.boundary[axis] {
        Boundary::Periodic => (n, 1),
        Boundary::Wall => (1, n),
    }
}

/// Refreshes the `x` and `y` halo of one padded `z` plane of `ncomp` components (`plane` is
/// the plane's chunk, in the layout of [`Field`]), `x` first so that the `y` copy carries
/// the corners.
pub fn fill_plane_halo<R: Copy>(grid: &Grid, plane: &mut [R], ncomp: usize) {
    let (nxp, block) = (grid.np[0], grid.plane());
    let (x_lo, x_hi) = halo_sources(grid, 0);
    let (y_lo, y_hi) = halo_sources(grid, 1);
    let (x_end, y_end) = (grid.n[0] + 1, grid.n[1] + 1);
    for comp in plane[..ncomp * block].chunks_exact_mut(block) {
        for row in comp.chunks_exact_mut(nxp) {
            row[0] = row[x_lo];
            row[x_end] = row[x_hi];
        }
        comp.copy_within(y_lo * nxp..(y_lo + 1) * nxp, 0);
        comp.copy_within(y_hi * nxp..(y_hi + 1) * nxp, y_end * nxp);
    }
}

/// Items grouped by the padded `z` plane they lie in: `plane(z)` is the slice of plane `z`,
/// in the order the items were given (a stable counting sort). The fused flow pass reads
/// the wall nodes and the node forces of one plane at a time through it.
#[derive(Clone, Debug)]
pub struct ByPlane<T> {
    items: Vec<T>,
    /// `items[start[z]..start[z + 1]]` lie in plane `z`.
    start: Vec<usize>,
    /// Scratch of [`Self::regroup`]: where the next item of each plane goes.
    cursor: Vec<usize>,
}

impl<T> Default for ByPlane<T> {
    fn default() -> Self {
        ByPlane { items: Vec::new(), start: Vec::new(), cursor: Vec::new() }
    }
}

impl<T: Copy> ByPlane<T> {
    /// Reserves room to regroup `items` items over `planes` planes without allocating.
    pub fn try_reserve(&mut self, planes: usize, items: usize, what: &str) -> crate::error::Result<()> {
        use crate::error::try_reserve;
        try_reserve(&mut self.start, planes + 1, what)?;
        try_reserve(&mut self.cursor, planes + 1, what)?;
        try_reserve(&mut self.items, items, what)
    }

    /// Regroups `items` over `planes` padded planes, with `z_of` giving each item's plane.
    /// Reuses the buffers, so a steady stream of calls does not allocate.
    pub fn regroup(&mut self, planes: usize, items: &[T], z_of: impl Fn(&T) -> usize) {
        self.start.clear();
        self.start.resize(planes + 1, 0);
        for it in items {
            self.start[z_of(it) + 1] += 1;
        }
        for z in 0..planes {
            self.start[z + 1] += self.start[z];
        }
        self.items.clear();
        let Some(&first) = items.first() else { return };
        self.items.resize(items.len(), first);
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.start);
        for it in items {
            let z = z_of(it);
            self.items[self.cursor[z]] = *it;
            self.cursor[z] += 1;
        }
    }

    /// The items of padded plane `z` (empty outside the planes given to [`Self::regroup`]).
    pub fn plane(&self, z: usize) -> &[T] {
        match (self.start.get(z), self.start.get(z + 1)) {
            (Some(&a), Some(&b)) => &self.items[a..b],
            _ => &[],
        }
    }

    /// All items, plane by plane.
    pub fn all(&self) -> &[T] {
        &self.items
    }
}

#[cfg(test)]
mod tests {
    use super::ByPlane;

    #[test]
    fn by_plane_groups_stably_and_reuses_its_buffers() {
        let mut g = ByPlane::default();
        let items = [(2, 'a'), (0, 'b'), (2, 'c'), (1, 'd'), (0, 'e')];
        g.regroup(4, &items, |it| it.0);
        assert_eq!(g.plane(0), &[(0, 'b'), (0, 'e')]);
        assert_eq!(g.plane(1), &[(1, 'd')]);
        assert_eq!(g.plane(2), &[(2, 'a'), (2, 'c')]);
        assert!(g.plane(3).is_empty() && g.plane(9).is_empty());
        assert_eq!(g.all().len(), 5);
        g.regroup(4, &[], |it: &(usize, char)| it.0);
        assert!(g.all().is_empty() && g.plane(2).is_empty());
    }
}
