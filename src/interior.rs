//! The inner fluid marked from the membrane: which lattice nodes hold fluid B (the body's
//! contents, of viscosity η μ_A) is read from the closed triangulated membrane at each step,
//! as immersed-boundary capsule codes do, instead of being carried by an order parameter
//! that can drift off it (`docs/results.md` §12e: the phase field's drop of radius 6 Δx
//! dissolves in about 8000 steps).
//!
//! Each lattice row along `x` through the body's box is cut by the membrane at the points
//! where the row pierces a triangle; between the 1st and 2nd, the 3rd and 4th, … the row is
//! inside (parity). A node's raw fraction is the length of its cell `[x − ½, x + ½]` inside,
//! so it moves continuously with the membrane; the fractions are then smoothed once by the
//! separable filter `[¼, ½, ¼]` along each axis, which keeps their sum (the inner volume) and
//! spreads the jump over about three nodes, as the phase field's interface is spread.
//!
//! Whether a row `(y, z)` pierces a triangle is decided on the triangle's projection onto
//! the `yz` plane with edge functions evaluated once per edge in a fixed vertex order and
//! the point displaced by an infinitesimal `(ε_y, ε_z)`, `ε_z ≪ ε_y` (simulation of
//! simplicity). Two triangles sharing an edge therefore agree on which side of it the row
//! lies, and a row through a vertex or along an edge is counted once, so a closed mesh cuts
//! every row an even number of times. A row cut an odd number of times (a degenerate,
//! edge-on triangle at the row) is left outside.
//!
//! The work is linear in the triangles and the box's nodes, and the buffers are kept from one
//! step to the next.

use crate::fluid::InteriorBlock;
use crate::grid::Grid;
use crate::membrane::Mesh;
use nalgebra::Vector3;

/// Nodes added on each side of the mesh's bounding box: half a cell of the raw fraction and
/// one node of the filter fit inside it.
const MARGIN: i64 = 2;

/// A body's fluid-B marker and its scratch.
#[derive(Clone, Debug, Default)]
pub struct Interior {
    /// `(row, x)` of every point where a row pierces the membrane.
    crossings: Vec<(u32, f64)>,
    /// Scratch of the filter, the block's size.
    scratch: Vec<f64>,
    /// The fractions, as the fluid paints them.
    pub block: InteriorBlock,
    /// Rows of the last [`Interior::mark`] cut an odd number of times (left outside).
    pub odd_rows: usize,
}

impl Interior {
    /// Marks the inside of `mesh` into [`Interior::block`]. Leaves the block empty (no fluid
    /// B for this body) when a position is not finite, which the watchdog stops the run for,
    /// or when the box is wider than the domain plus its margins on an axis, a body longer
    /// than its periodic domain, which is not marked.
    pub fn mark(&mut self, grid: &Grid, mesh: &Mesh) {
        self.block.size = [0; 3];
        self.block.fraction.clear();
        self.odd_rows = 0;
        let Some((origin, size)) = bounding_box(grid, &mesh.positions) else { return };
        let nodes = size[0] * size[1] * size[2];
        self.block.origin = origin;
        self.block.size = size;
        self.block.fraction.resize(nodes, 0.0);
        self.crossings.clear();
        for t in &mesh.triangles {
            pierce(&mesh.positions, *t, origin, size, &mut self.crossings);
        }
        self.crossings.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
        self.fill_rows();
        self.scratch.resize(nodes, 0.0);
        smooth(&mut self.block.fraction, &mut self.scratch, size);
    }

    /// The raw fractions from the sorted crossings: each node's cell length inside.
    fn fill_rows(&mut self) {
        let ox = self.block.origin[0] as f64;
        let nx = self.block.size[0];
        let fraction = &mut self.block.fraction;
        self.odd_rows = 0;
        for row in self.crossings.chunk_by(|a, b| a.0 == b.0) {
            if row.len() % 2 != 0 {
                self.odd_rows += 1;
                continue;
            }
            let base = row[0].0 as usize * nx;
            for pair in row.chunks_exact(2) {
                let (a, b) = (pair[0].1 - ox, pair[1].1 - ox);
                let first = (a + 0.5).floor().max(0.0) as usize;
                let last = ((b + 0.5).floor().max(0.0) as usize).min(nx - 1);
                if first > last {
                    continue;
                }
                for (i, s) in fraction[base + first..=base + last].iter_mut().enumerate() {
                    let c = (first + i) as f64;
                    *s += ((c + 0.5).min(b) - (c - 0.5).max(a)).max(0.0);
                }
            }
        }
        for s in fraction.iter_mut() {
            *s = s.min(1.0);
        }
    }
}

/// The box of nodes around `positions` with [`MARGIN`] on each side, as (unwrapped origin,
/// size), or `None` when a position is not finite or the box exceeds the domain by more
/// than its margins.
fn bounding_box(grid: &Grid, positions: &[Vector3<f64>]) -> Option<([i64; 3], [usize; 3])> {
    let first = positions.first()?;
    let (mut lo, mut hi) = (*first, *first);
    for p in positions {
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return None;
        }
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let mut origin = [0i64; 3];
    let mut size = [0usize; 3];
    for a in 0..3 {
        let (l, h) = (lo[a].floor() as i64 - MARGIN, hi[a].ceil() as i64 + MARGIN);
        let n = h - l + 1;
        if n > grid.n[a] as i64 + 2 * MARGIN + 2 {
            return None;
        }
        origin[a] = l;
        size[a] = n as usize;
    }
    Some((origin, size))
}

/// The sign of the edge function of the edge `p → q` (vertex indices `p < q`) at the point
/// `(y, z) + (ε_y, ε_z)`: the sign of `(q − p) × (r − p)` in the `yz` plane, and where that is
/// exactly 0, the sign of its change under the displacement. Returns the unperturbed value too.
fn edge_sign(p: &Vector3<f64>, q: &Vector3<f64>, y: f64, z: f64) -> (f64, f64) {
    let (dy, dz) = (q.y - p.y, q.z - p.z);
    let e = dy * (z - p.z) - dz * (y - p.y);
    let sign = match e {
        e if e != 0.0 => e.signum(),
        _ if dz != 0.0 => -dz.signum(),
        _ if dy != 0.0 => dy.signum(),
        _ => 0.0,
    };
    (sign, e)
}

/// Appends `(row, x)` for every row of the box `origin`/`size` that pierces triangle `t`,
/// the row numbered `(z − z₀) n_y + (y − y₀)`.
fn pierce(pos: &[Vector3<f64>], t: [u32; 3], origin: [i64; 3], size: [usize; 3], out: &mut Vec<(u32, f64)>) {
    let v = t.map(|i| &pos[i as usize]);
    let (ymin, ymax) = (v[0].y.min(v[1].y).min(v[2].y), v[0].y.max(v[1].y).max(v[2].y));
    let (zmin, zmax) = (v[0].z.min(v[1].z).min(v[2].z), v[0].z.max(v[1].z).max(v[2].z));
    // Edge k runs from vertex k+1 to vertex k+2 (opposite vertex k), evaluated from its
    // lower-numbered end; `flip` turns it back to the triangle's direction.
    let ends = [(1, 2), (2, 0), (0, 1)].map(|(a, b)| match t[a] < t[b] {
        true => (a, b, 1.0),
        false => (b, a, -1.0),
    });
    for z in zmin.ceil() as i64..=zmax.floor() as i64 {
        for y in ymin.ceil() as i64..=ymax.floor() as i64 {
            let (yf, zf) = (y as f64, z as f64);
            let mut w = [0.0; 3];
            let mut signs = [0.0; 3];
            for (k, &(a, b, flip)) in ends.iter().enumerate() {
                let (s, e) = edge_sign(v[a], v[b], yf, zf);
                signs[k] = flip * s;
                w[k] = flip * e;
            }
            let total = w[0] + w[1] + w[2];
            if signs[0] == 0.0 || signs[0] != signs[1] || signs[1] != signs[2] || total == 0.0 {
                continue;
            }
            let x = (w[0] * v[0].x + w[1] * v[1].x + w[2] * v[2].x) / total;
            let row = (z - origin[2]) as usize * size[1] + (y - origin[1]) as usize;
            out.push((row as u32, x));
        }
    }
}

/// One pass of `[¼, ½, ¼]` along `x`, `y` and `z` over `f` (box `size`, `x` fastest), with
/// zeros beyond the box.
fn smooth(f: &mut [f64], tmp: &mut [f64], size: [usize; 3]) {
    let strides = [1, size[0], size[0] * size[1]];
    for a in 0..3 {
        let (stride, n) = (strides[a], size[a]);
        tmp.copy_from_slice(f);
        // Lines along axis `a`: blocks of `n` × `stride` values, `stride` lines interleaved.
        for (out, src) in f.chunks_exact_mut(n * stride).zip(tmp.chunks_exact(n * stride)) {
            for k in 0..n {
                for j in 0..stride {
                    let i = k * stride + j;
                    let left = if k > 0 { src[i - stride] } else { 0.0 };
                    let right = if k + 1 < n { src[i + stride] } else { 0.0 };
                    out[i] = 0.25 * left + 0.5 * src[i] + 0.25 * right;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Boundary;

    fn marked(mesh: &Mesh) -> Interior {
        let grid = Grid::new([40, 40, 40], [Boundary::Periodic, Boundary::Periodic, Boundary::Wall]);
        let mut m = Interior::default();
        m.mark(&grid, mesh);
        m
    }

    /// The fractions add up to the polyhedron's volume within the rows' unit-spacing
    /// quadrature error (measured −0.56 % and +0.83 %; the filter keeps the sum), inside is 1
    /// and far outside 0. Centred on a node, rows run through the octahedral mesh's vertices
    /// and along its edges, and still every row is cut an even number of times.
    #[test]
    fn fractions_sum_to_the_mesh_volume() {
        for centre in [[20.0, 20.0, 20.0], [20.3, 19.71, 20.45]] {
            let mesh = Mesh::sphere(3, 6.0, Vector3::from(centre));
            let m = marked(&mesh);
            let volume = crate::membrane::metrics::moments(&mesh).volume;
            let sum: f64 = m.block.fraction.iter().sum();
            assert!((sum / volume - 1.0).abs() < 0.01, "sum {sum} volume {volume}");
            let [nx, ny, _] = m.block.size;
            let at = |p: [i64; 3]| {
                let o = m.block.origin;
                m.block.fraction[((p[2] - o[2]) as usize * ny + (p[1] - o[1]) as usize) * nx + (p[0] - o[0]) as usize]
            };
            assert_eq!(m.odd_rows, 0);
            assert_eq!(at([20, 20, 20]), 1.0);
            assert_eq!(at([20, 20, 28]), 0.0);
        }
    }
}
