//! The lattice kinetic scheme's step for pressure and velocity, Eqs. (2.11), (2.13), (2.14).
//!
//! No distribution function is stored: the post-collision function `g_i^c` is fixed at each
//! node by ten moments ([`super::moments`]), and streaming (2.11) followed by (2.13)–(2.14)
//! is a gather of them: `p(x, t+1) = (1/3) Σ_i g_i^c(x − c_i, t)`,
//! `u(x, t+1) = Σ_i c_i g_i^c(x − c_i, t)`.
//!
//! With the 3/4 coefficient of `C` the scheme has no viscosity of its own: the kinematic
//! viscosity is the explicit term's μ (lattice units, ρ = 1). A step is one pass over the
//! domain, [`step_flow`], one rayon task per slab of `z` planes: plane by plane it computes
//! the strain rate into a ring of five planes, the moments turned into `g_i^c` into a ring of
//! three, and gathers the plane below the newest from that ring. The rings stay in cache; only
//! `p` and `u` go through memory. Wall nodes are handled by [`super::boundary`], the SIMD
//! plumbing by `super::simd`.

use super::NodeForce;
use super::boundary::{self, wall_row_moments, wall_row_strain};
use super::gradient::{DivergenceRows, StrainRows};
use super::moments::{Uniform, Viscosity, flow, local_moments, moment, post_collision, strain, viscous_lanes};
use super::simd::{LANES, Planes, lanes_over, simd, store};
use crate::error::{Result, try_filled, try_reserve};
use crate::grid::{Boundary, ByPlane, Field, Grid, fill_plane_halo};
use crate::lattice::{CF, E, GRAD_SCALE, Q};
use crate::pack::Pack;
use crate::real::Real;
use rayon::prelude::*;

/// `|u|²` at the fluid nodes of row `y` of a finished plane, handed to `f` in `x` order:
/// `u_x² + u_y² + u_z²` in the field's precision, as [`stream_plane`] forms it.
#[inline(always)]
pub(crate) fn row_speeds<R: Real>(grid: &Grid, plane: usize, chunk: &[R], y: usize, mut f: impl FnMut(usize, f64)) {
    let xs = grid.fluid_range(0);
    let row = |a: usize| {
        let start = (flow::U + a) * plane + grid.in_plane(xs.start, y);
        &chunk[start..start + xs.len()]
    };
    let (ux, uy, uz) = (row(0), row(1), row(2));
    for (i, x) in xs.enumerate() {
        let (a, b, c) = (ux[i], uy[i], uz[i]);
        f(x, (a * a + b * b + c * c).wide());
    }
}

/// Padded `(x, y)` of the first fluid node of a plane whose `|u|²` is `target` (or NaN when
/// `target` is NaN): where [`stream_plane`] found its value.
pub(crate) fn locate_speed<R: Real>(grid: &Grid, plane: usize, chunk: &[R], target: f64) -> [usize; 2] {
    for y in grid.fluid_range(1) {
        let mut found = None;
        row_speeds(grid, plane, chunk, y, |x, u2| {
            if found.is_none() && (u2 == target || (target.is_nan() && u2.is_nan())) {
                found = Some(x);
            }
        });
        if let Some(x) = found {
            return [x, y];
        }
    }
    [grid.fluid_range(0).start, grid.fluid_range(1).start]
}

/// What the flow step reads: the flow at time `t` (halo filled), the viscosity, the uniform
/// body force, and the wall nodes and node forces of each plane.
pub struct StepInputs<'a, R, V> {
    /// The lattice.
    pub grid: &'a Grid,
    /// Pressure and velocity.
    pub flow: &'a Field<R>,
    /// The viscosity μ.
    pub mu: &'a V,
    /// Uniform body force density (e.g. Δp/L_x).
    pub body_force: [R; 3],
    /// Wall nodes, padded coordinates, grouped by padded plane.
    pub walls: &'a ByPlane<[usize; 3]>,
    /// Node forces spread from the membrane, grouped by padded plane.
    pub forces: &'a ByPlane<NodeForce>,
    /// Per padded plane, whether μ is `mu_a` on it and on its two neighbours, so that the
    /// bulk's viscous term may take the shared differences of a uniform μ (the same stencil,
    /// Eq. 2.20, with μ factored out); empty to use `mu` everywhere.
    pub uniform_planes: &'a [bool],
    /// The viscosity of those planes.
    pub mu_a: R,
}

/// A few consecutive padded `z` planes of one field, each in the layout of a [`Field`]
/// plane. Plane `v` lives in slot `v mod slots`, so the ring never moves data. `v` may run
/// past the padded planes (below 0 or above `n + 1`): such a plane holds its periodic image
/// (behind a wall it is left unfilled, as nothing reads it).
#[derive(Clone, Debug, Default)]
pub struct PlaneRing<R> {
    data: Vec<R>,
    slot: usize,
    slots: usize,
}

impl<R: Real> PlaneRing<R> {
    /// `slots` planes of `comps` components of `grid`.
    fn new(grid: &Grid, comps: usize, slots: usize) -> Result<Self> {
        let slot = comps * grid.plane();
        Ok(PlaneRing { data: try_filled(slots * slot, R::zero(), "the sweep's plane rings")?, slot, slots })
    }

    /// Where plane `v` starts in `data`.
    fn start(&self, v: isize) -> usize {
        v.rem_euclid(self.slots as isize) as usize * self.slot
    }

    /// Plane `v`.
    fn plane(&self, v: isize) -> &[R] {
        let s = self.start(v);
        &self.data[s..s + self.slot]
    }

    /// Plane `v`, to fill.
    fn plane_mut(&mut self, v: isize) -> &mut [R] {
        let s = self.start(v);
        &mut self.data[s..s + self.slot]
    }

    /// Planes `v − 1`, `v`, `v + 1`.
    fn around(&self, v: isize) -> [&[R]; 3] {
        [self.plane(v - 1), self.plane(v), self.plane(v + 1)]
    }
}

/// The scratch of one slab of [`step_flow`]: five planes of the strain rate (the wall
/// treatment reaches two planes inward), three of `g_i^c`, and the rows of the shared
/// differences ([`super::gradient`]).
#[derive(Clone, Debug, Default)]
pub struct SlabRings<R> {
    strain: PlaneRing<R>,
    post: PlaneRing<R>,
    strain_rows: StrainRows<R>,
    div_rows: DivergenceRows<R>,
}

impl<R: Real> SlabRings<R> {
    /// Rings for planes of `grid`, or an out-of-memory error (the rows of the shared
    /// differences, a few rows of a plane, are allocated as usual).
    pub fn new(grid: &Grid) -> Result<Self> {
        Ok(SlabRings {
            strain: PlaneRing::new(grid, strain::N, 5)?,
            post: PlaneRing::new(grid, Q, 3)?,
            strain_rows: StrainRows::new(grid),
            div_rows: DivergenceRows::new(grid),
        })
    }

    /// Values one slab's scratch holds for planes of `nx × ny` padded nodes.
    pub const fn values(nx: usize, ny: usize) -> usize {
        (5 * strain::N + 3 * Q) * nx * ny + StrainRows::<R>::values(nx) + DivergenceRows::<R>::values(nx)
    }
}

/// Slabs of [`step_flow`] over `planes` padded `z` planes with `threads` workers: one per
/// thread (each slab computes a few planes beyond its own), fewer when there are fewer
/// planes.
pub fn slab_count(planes: usize, threads: usize) -> usize {
    planes.div_ceil(slab_planes(planes, threads))
}

/// Planes per slab of [`step_flow`].
fn slab_planes(planes: usize, threads: usize) -> usize {
    planes.div_ceil(threads.max(1)).max(1)
}

/// Makes `rings` hold at least `slabs` slab rings.
pub fn reserve_rings<R: Real>(grid: &Grid, rings: &mut Vec<SlabRings<R>>, slabs: usize) -> Result<()> {
    while rings.len() < slabs {
        try_reserve(rings, 1, "the sweep's plane rings")?;
        rings.push(SlabRings::new(grid)?);
    }
    Ok(())
}

/// The real padded plane whose values plane `v` holds: `v` itself inside, its periodic
/// image on a periodic `z` axis, the nearest wall plane beyond a wall (the zero-gradient
/// halo of [`Field::fill_halo`]).
fn image(grid: &Grid, v: isize) -> usize {
    let n = grid.n[2] as isize;
    match grid.boundary[2] {
        Boundary::Periodic => ((v - 1).rem_euclid(n) + 1) as usize,
        Boundary::Wall => v.clamp(1, n) as usize,
    }
}

/// Whether ring plane `v` lies behind a wall of a walled `z` axis (below plane 1 or above
/// plane `n`).
fn behind_wall(grid: &Grid, v: isize) -> bool {
    grid.boundary[2] == Boundary::Wall && (v < 1 || v > grid.n[2] as isize)
}

/// Whether every real node of padded plane `z` is a wall node (a wall plane of a walled `z`).
fn all_wall(grid: &Grid, z: usize) -> bool {
    grid.boundary[2] == Boundary::Wall && (z == 1 || z == grid.n[2])
}

/// The flow step after φ: the strain rate `S_αβ` (Eq. 2.20 on `u`), the moments `(A, B, C)`
/// with `∂_β[μ S_αβ]` (Eq. 2.20 on `μS`), the body force and the node forces, turned into
/// the fifteen `g_i^c` of Eq. (2.19), and streaming as a gather, Eqs. (2.11), (2.13),
/// (2.14) — all one plane at a time through the rings of [`SlabRings`], which stay in
/// cache, so a step reads the flow from memory and writes the new flow, nothing else.
///
/// The `z` planes are cut into slabs, one per thread, each a rayon task that primes its
/// rings with the planes below its first; a plane near a slab edge is computed by both
/// slabs with the same operations, so the result does not depend on the slab count.
/// `plane_max[z]` receives each fluid plane's largest `|u|²` (NaN if any is NaN).
pub fn step_flow<R: Real, V: Viscosity<R>>(
    inputs: &StepInputs<'_, R, V>,
    rings: &mut Vec<SlabRings<R>>,
    out: &mut Field<R>,
    plane_max: &mut [f64],
) {
    let grid = inputs.grid;
    let planes = grid.np[2];
    let slab = slab_planes(planes, rayon::current_num_threads());
    let slabs = planes.div_ceil(slab);
    // A simulation reserves its rings when it is built; this allocates only for a fluid
    // stepped in a larger pool than it was built for.
    reserve_rings(grid, rings, slabs).unwrap_or_else(|e| panic!("{e}"));
    let kernel = FlowKernel { inputs };
    let stride = out.plane_stride();
    let fluid = grid.fluid_range(2);
    out.data
        .par_chunks_mut(slab * stride)
        .zip(plane_max.par_chunks_mut(slab))
        .zip(rings.par_iter_mut())
        .enumerate()
        .for_each(|(j, ((chunk, pmax), rings))| {
            let first = j * slab;
            let own = fluid.start.max(first)..fluid.end.min(first + pmax.len());
            if !own.is_empty() {
                kernel.slab(rings, own.start as isize..own.end as isize, |z, plane_out| {
                    let at = (z - first) * stride;
                    plane_out(&mut chunk[at..at + stride], &mut pmax[z - first]);
                });
            }
        });
}

/// The inputs of [`step_flow`], with the plane kernels' methods.
struct FlowKernel<'a, R, V> {
    inputs: &'a StepInputs<'a, R, V>,
}

impl<R: Real, V: Viscosity<R>> FlowKernel<'_, R, V> {
    /// Runs one slab: fluid planes `own`, each handed to `emit(z, write)` where `write`
    /// gathers plane `z` into the chunk `emit` gives it, and the plane's largest `|u|²` into
    /// the `f64` it gives. The slab computes `g_i^c` on planes `own.start − 1 ..= own.end` and
    /// the strain rate on `own.start − 2 ..= own.end + 1`, what they read: `v − 1 ..= v + 1`
    /// for `g_i^c` of plane `v`, and up to two planes inward on a wall plane (which only the
    /// first or last plane of `g_i^c` can be, and then the strain planes it needs are those
    /// inward of it). Before `g_i^c` of plane `v` is computed the strain ring holds the
    /// computed planes of `v − 2 ..= v + 2`.
    fn slab(
        &self,
        rings: &mut SlabRings<R>,
        own: std::ops::Range<isize>,
        mut emit: impl FnMut(usize, &mut dyn FnMut(&mut [R], &mut f64)),
    ) {
        let grid = self.inputs.grid;
        for v in own.start - 2..=own.start + 1 {
            self.fill_strain(rings, v);
        }
        self.fill_post(rings, own.start - 1);
        self.fill_strain(rings, own.start + 2);
        self.fill_post(rings, own.start);
        for z in own.clone() {
            // The last g_i^c plane, `own.end`, reads the strain rate up to `own.end + 1`.
            if z + 1 < own.end {
                self.fill_strain(rings, z + 3);
            }
            self.fill_post(rings, z + 1);
            let around = rings.post.around(z);
            emit(z as usize, &mut |plane_out, max| simd!(stream_plane::<R>(grid, around, plane_out, max)));
        }
    }

    /// Fills plane `v` of the strain ring: the bulk stencil, the wall nodes (by rows or by
    /// nodes, as in [`Self::walls`]), the halo.
    /// Behind a wall (`v` outside the real planes of a walled `z`) nothing reads the plane,
    /// so it is skipped; on a wall plane every node is a wall node, so the bulk is skipped.
    fn fill_strain(&self, rings: &mut SlabRings<R>, v: isize) {
        let c = self.inputs;
        if behind_wall(c.grid, v) {
            return;
        }
        let z = image(c.grid, v);
        let slot = rings.strain.plane_mut(v);
        if !all_wall(c.grid, z) {
            let rows = &mut rings.strain_rows;
            simd!(strain_plane(c.grid, c.flow, z, rows, slot));
        }
        for row in boundary::wall_rows(c.grid, z) {
            simd!(wall_row_strain(c.grid, row, c.flow, slot));
        }
        let plane = c.grid.plane();
        for &node in c.walls.plane(z).iter().filter(|_| !boundary::by_rows(c.grid)) {
            let s = boundary::wall_node_strain(c.grid, node, c.flow);
            let o = c.grid.in_plane(node[0], node[1]);
            for (k, v) in s.into_iter().enumerate() {
                slot[k * plane + o] = v;
            }
        }
        fill_plane_halo(c.grid, slot, strain::N);
    }

    /// Fills plane `v` of the `g_i^c` ring: the bulk kernel, then the wall nodes, then the
    /// node forces, then the plane's `x`–`y` halo.
    fn fill_post(&self, rings: &mut SlabRings<R>, v: isize) {
        let grid = self.inputs.grid;
        let z = image(grid, v);
        let strain_around = rings.strain.around(v);
        let slot = rings.post.plane_mut(v);
        if !all_wall(grid, z) {
            let rows = &mut rings.div_rows;
            if !V::UNIFORM && self.inputs.uniform_planes.get(z) == Some(&true) {
                let i = self.inputs;
                let mu = Uniform(i.mu_a);
                let inputs = StepInputs {
                    grid,
                    flow: i.flow,
                    mu: &mu,
                    body_force: i.body_force,
                    walls: i.walls,
                    forces: i.forces,
                    uniform_planes: &[],
                    mu_a: i.mu_a,
                };
                simd!(collide_plane(&FlowKernel { inputs: &inputs }, strain_around, z, rows, slot));
            } else {
                simd!(collide_plane(self, strain_around, z, rows, slot));
            }
        }
        self.walls(&rings.strain, v, z, slot);
        self.forces(z, slot);
        fill_plane_halo(grid, slot, Q);
    }

    /// `g_i^c` at the wall nodes of plane `z` (ring plane `v`): row by row
    /// ([`boundary::wall_row_moments`]) where `x` is periodic, else node by node
    /// ([`boundary::wall_node_moments`]), with the same bits.
    fn walls(&self, strain_ring: &PlaneRing<R>, v: isize, z: usize, slot: &mut [R]) {
        let c = self.inputs;
        let plane = c.grid.plane();
        // Ring planes v − 2 ..= v + 2, the reach of the one-sided differences.
        let near: [&[R]; 5] = std::array::from_fn(|d| strain_ring.plane(v + d as isize - 2));
        let near_plane = |dz: isize| near[(dz + 2) as usize];
        for row in boundary::wall_rows(c.grid, z) {
            simd!(wall_row_moments(c.grid, row, c.flow, &near_plane, c.mu, c.body_force, slot));
        }
        let strain_at = |n: [usize; 3], k: usize| near[n[2] + 2 - z][k * plane + c.grid.in_plane(n[0], n[1])];
        for &node in c.walls.plane(z).iter().filter(|_| !boundary::by_rows(c.grid)) {
            let m = boundary::wall_node_moments(c.grid, node, c.flow, strain_at, c.mu, c.body_force);
            let g = post_collision::<R, 1>(&m.map(|v| [v]));
            let o = c.grid.in_plane(node[0], node[1]);
            for (i, v) in g.into_iter().enumerate() {
                slot[i * plane + o] = v[0];
            }
        }
    }

    /// Adds each node force of plane `z` (the last term of Eq. 2.19, `3E_i c_i·F`); forces
    /// on wall nodes are dropped, as the wall holds its velocity.
    fn forces(&self, z: usize, slot: &mut [R]) {
        let grid = self.inputs.grid;
        let plane = grid.plane();
        for f in self.inputs.forces.plane(z) {
            if (0..3).any(|a| grid.is_wall(a, f.node[a])) {
                continue;
            }
            let o = grid.in_plane(f.node[0] + 1, f.node[1] + 1);
            for i in 0..Q {
                let cf: f64 = (0..3).map(|a| CF[i][a] * f.force[a]).sum();
                slot[i * plane + o] += R::lit(3.0 * E[i] * cf);
            }
        }
    }

    /// The reads of [`BulkReads::moments`] around padded plane `z`.
    fn bulk_reads(&self, strain_around: [&[R]; 3], z: usize) -> BulkReads<R> {
        let (grid, flow) = (self.inputs.grid, self.inputs.flow);
        let (plane, nx) = (grid.plane(), grid.np[0]);
        let mu = match self.inputs.mu.field() {
            Some(f) => Planes::around(grid, f, z),
            None => Planes::new([&[]; 3], 0, 0, nx),
        };
        BulkReads {
            strain: Planes::new(strain_around, 0, plane, nx),
            mu,
            flow: Planes::around(grid, flow, z),
            body_force: self.inputs.body_force,
        }
    }
}

/// What [`BulkReads::moments`] reads around one plane.
struct BulkReads<R> {
    /// The strain rate.
    strain: Planes<R, { strain::N }>,
    /// μ (read only when it varies).
    mu: Planes<R, 1>,
    /// Pressure and velocity (the middle plane only).
    flow: Planes<R, { flow::N }>,
    /// The uniform body force, a local copy (a store to the plane cannot change it).
    body_force: [R; 3],
}

impl<R: Real> BulkReads<R> {
    /// The moments at the `W` bulk nodes from in-plane offset `o`, with the viscous term
    /// `div` and the uniform body force.
    ///
    /// # Safety
    /// The `W` nodes are real nodes.
    #[inline(always)]
    unsafe fn moments<const W: usize>(&self, div: [[R; W]; 3], o: usize) -> [[R; W]; moment::N] {
        // SAFETY (all reads): real nodes.
        let p = unsafe { self.flow.at::<W>([0; 3], flow::P, o) };
        let u = std::array::from_fn(|a| unsafe { self.flow.at::<W>([0; 3], flow::U + a, o) });
        let s = std::array::from_fn(|k| unsafe { self.strain.at::<W>([0; 3], k, o) });
        let mut m = local_moments(p, u, s);
        for a in 0..3 {
            for l in 0..W {
                m[moment::B + a][l] += div[a][l] + self.body_force[a];
            }
        }
        m
    }
}

/// The strain rate over every real node of padded plane `z` into a ring plane (wall nodes
/// get garbage, overwritten by the wall treatment).
#[inline(always)]
fn strain_plane<R: Real>(grid: &Grid, flow: &Field<R>, z: usize, rows: &mut StrainRows<R>, slot: &mut [R]) {
    let stride = flow.plane_stride();
    let planes = std::array::from_fn(|d| &flow.data[(z + d - 1) * stride..(z + d) * stride]);
    rows.plane(grid, planes, flow::U, slot);
}

/// One plane of `g_i^c` over every real node of padded plane `z` (wall nodes get garbage,
/// overwritten by [`FlowKernel::walls`]). With one viscosity the viscous term comes from the
/// shared differences of [`DivergenceRows`], row by row; with μ(φ), from the per-node
/// stencil of [`viscous_lanes`].
#[inline(always)]
fn collide_plane<R: Real, V: Viscosity<R>>(
    kernel: &FlowKernel<'_, R, V>,
    strain_around: [&[R]; 3],
    z: usize,
    rows: &mut DivergenceRows<R>,
    slot: &mut [R],
) {
    let grid = kernel.inputs.grid;
    let plane = grid.plane();
    let reads = kernel.bulk_reads(strain_around, z);
    let scale = R::lit(GRAD_SCALE) * kernel.inputs.mu.at(0);
    if V::UNIFORM {
        rows.start(grid, strain_around);
    }
    let x0 = grid.real_range(0).start;
    for y in grid.real_range(1) {
        // The row's first offset, a local: a store through the plane chunk cannot change it.
        let row = grid.in_plane(0, y);
        let div_row: Option<[*const R; 3]> = if V::UNIFORM {
            Some(rows.row(grid, strain_around, y, scale).each_ref().map(|d| d.as_ptr()))
        } else {
            None
        };
        // SAFETY: every lane is a real node of plane z; the slot holds Q components; the
        // divergence rows hold the real nodes of the row.
        lanes_over!(R, grid.real_range(0), overlapping, |x, W| {
            let o = row + x;
            let div: [[R; W]; 3] = match div_row {
                Some(d) => std::array::from_fn(|a| std::array::from_fn(|l| unsafe { *d[a].add(x - x0 + l) })),
                None => unsafe { viscous_lanes::<R, V, W>(&reads.strain, &reads.mu, kernel.inputs.mu, o) },
            };
            let m = unsafe { reads.moments::<W>(div, o) };
            for (i, v) in post_collision(&m).into_iter().enumerate() {
                unsafe { store(slot, plane, i, o, v) };
            }
        });
    }
}

/// Streaming of one fluid plane as a gather, Eqs. (2.11), (2.13), (2.14):
/// `p = (1/3) Σ_i g_i^c(x − c_i)`, `u = Σ_i c_i g_i^c(x − c_i)`, with `around` the ring
/// slots of planes `z − 1`, `z`, `z + 1`, `P::W` nodes at a time ([`gather`]) and a row's
/// last `P::W` again for its tail (a node done twice is the same), node by node for a row
/// shorter than that; and the watchdog's reduction, the plane's largest `|u|²` into `max`,
/// or NaN if any is NaN ([`Speeds`]).
#[inline(always)]
fn stream_plane<R: Real, P: Pack<R>>(grid: &Grid, around: [&[R]; 3], out: &mut [R], max: &mut f64) {
    let plane = grid.plane();
    let planes: Planes<R, Q> = Planes::new(around, 0, plane, grid.np[0]);
    assert!(out.len() >= flow::N * plane && around.iter().all(|a| a.len() >= Q * plane), "planes of another grid");
    let dst = out.as_mut_ptr();
    // SAFETY: `simd!` runs this with the AVX2 pack only where the CPU has AVX2, and
    // any CPU runs an array's operations.
    let (mut packs, mut nodes) = unsafe { (Speeds::<P>::new(), Speeds::<[R; 1]>::new()) };
    let xs = grid.fluid_range(0);
    for y in grid.fluid_range(1) {
        // A local: a store through the plane chunk cannot change it, so it is not reloaded.
        let row = grid.in_plane(0, y);
        // SAFETY (every gather): x − c_i of a fluid node is a real or halo node of its plane,
        // and `out` holds the four components of the plane (checked above).
        let mut x = xs.start;
        while x + P::W <= xs.end {
            gather(&planes, dst, plane, row + x, &mut packs);
            x += P::W;
        }
        if x < xs.end && xs.len() >= P::W {
            gather(&planes, dst, plane, row + xs.end - P::W, &mut packs);
            x = xs.end;
        }
        for x in x..xs.end {
            gather(&planes, dst, plane, row + x, &mut nodes);
        }
    }
    *max = max_nan(packs.value(), nodes.value());
}

/// The gather of [`stream_plane`] at the `V::W` nodes from in-plane offset `o`, into the
/// four components of `out` (`plane` values apart), their `|u|²` into `speeds`.
#[inline(always)]
fn gather<R: Real, V: Pack<R>>(planes: &Planes<R, Q>, out: *mut R, plane: usize, o: usize, speeds: &mut Speeds<V>) {
    // SAFETY (splat, load): `speeds` holds packs of V, so the CPU runs V's instructions.
    let mut v = [unsafe { V::splat(R::zero()) }; Q];
    crate::each_direction!(all, I => {
        let c = crate::lattice::C[I];
        // SAFETY: see stream_plane.
        v[I] = unsafe { V::load(planes.ptr([-c[0], -c[1], -c[2]], I, o)) };
    });
    let m = moments_of(&v);
    for (c, lanes) in m.into_iter().enumerate() {
        // SAFETY: see stream_plane.
        unsafe { lanes.store(out.add(c * plane + o)) };
    }
    speeds.take(speed2(m[1], m[2], m[3]));
}

/// `|u|² = u_x² + u_y² + u_z²`, in this order: the value [`locate_speed`] looks for.
#[inline(always)]
fn speed2<R: Copy, V: Pack<R>>(ux: V, uy: V, uz: V) -> V {
    ux.mul(ux).add(uy.mul(uy)).add(uz.mul(uz))
}

/// `(1/3) Σ_i v_i` and `Σ_i c_i v_i` of fifteen values, one per direction, as sums and
/// differences of pairs: each pair of opposite axis directions once, and the eight corners
/// folded in `x`, then `y`, then `z` (18 operations for their four sums instead of 28).
#[inline(always)]
fn moments_of<R: Real, V: Pack<R>>(v: &[V; Q]) -> [V; 4] {
    // Axis pairs (1, 2), (3, 4), (5, 6): c = +e_a, −e_a.
    let axis_sum: [V; 3] = std::array::from_fn(|a| v[1 + 2 * a].add(v[2 + 2 * a]));
    let axis_diff: [V; 3] = std::array::from_fn(|a| v[1 + 2 * a].sub(v[2 + 2 * a]));
    // Corners 7..=14 run x fastest, then y, then z, each + before −.
    let sx: [V; 4] = std::array::from_fn(|k| v[7 + 2 * k].add(v[8 + 2 * k]));
    let dx: [V; 4] = std::array::from_fn(|k| v[7 + 2 * k].sub(v[8 + 2 * k]));
    let sy: [V; 2] = std::array::from_fn(|k| sx[2 * k].add(sx[2 * k + 1]));
    let dy: [V; 2] = std::array::from_fn(|k| sx[2 * k].sub(sx[2 * k + 1]));
    let corners = [sy[0].add(sy[1]), dx[0].add(dx[1]).add(dx[2].add(dx[3])), dy[0].add(dy[1]), sy[0].sub(sy[1])];
    let total = v[0].add(axis_sum[0].add(axis_sum[1]).add(axis_sum[2])).add(corners[0]);
    // SAFETY: `v` holds packs of V, so the CPU runs V's instructions.
    let third = unsafe { V::splat(R::lit(1.0 / 3.0)) };
    [third.mul(total), axis_diff[0].add(corners[1]), axis_diff[1].add(corners[2]), axis_diff[2].add(corners[3])]
}

/// The watchdog's reduction over packs of lanes: the largest `|u|²` of each lane, and each
/// lane's sum of `|u|²`, which is NaN exactly when one of its terms is (every term is ≥ 0,
/// +∞ or NaN). Maximum and NaN flag are exact, so the lane a node falls in, and a node
/// taken twice, cannot change the result.
struct Speeds<V> {
    best: V,
    sum: V,
}

impl<V> Speeds<V> {
    /// Zero lanes.
    ///
    /// # Safety
    /// The CPU runs V's instructions.
    unsafe fn new<R: Real>() -> Self
    where
        V: Pack<R>,
    {
        // SAFETY: the caller's.
        unsafe { Speeds { best: V::splat(R::zero()), sum: V::splat(R::zero()) } }
    }

    #[inline(always)]
    fn take<R: Copy>(&mut self, u2: V)
    where
        V: Pack<R>,
    {
        self.best = u2.max(self.best);
        self.sum = self.sum.add(u2);
    }

    /// The largest `|u|²` taken (in f64), or NaN if one was NaN.
    fn value<R: Real>(&self) -> f64
    where
        V: Pack<R>,
    {
        let mut lanes = [[R::zero(); 8]; 2];
        assert!(V::W <= 8, "a pack of more than 8 lanes");
        // SAFETY: W ≤ 8 values each.
        unsafe {
            self.best.store(lanes[0].as_mut_ptr());
            self.sum.store(lanes[1].as_mut_ptr());
        }
        if lanes[1][..V::W].iter().any(|s| s.is_nan()) {
            f64::NAN
        } else {
            lanes[0][..V::W].iter().fold(0.0, |m, b| m.max(b.wide()))
        }
    }
}

/// The larger of two reductions, NaN if either is.
fn max_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() { f64::NAN } else { a.max(b) }
}
