//! Closed triangulated membrane surfaces (§2.1 of the seed paper, Fig. 2).
//!
//! A [`Mesh`] is a list of vertex positions (the Lagrangian particles `P_j`), the
//! triangles `e` that tile the surface and the unique edges `m` that carry the springs
//! of Eq. (2.1). Triangles are oriented counter-clockwise seen from outside, so
//! `(b − a) × (c − a)` is the outward normal.
//!
//! Two shapes are provided, [`Mesh::sphere`] and the Evans–Fung red-cell disk
//! [`Mesh::biconcave`], each mapped from a unit-sphere triangulation of a [`MeshKind`]:
//! the paper's octahedron refined by midpoint subdivision and radial projection
//! (Ramanujan & Pozrikidis 1998; Sui et al. 2008), or a geodesic icosahedron, whose
//! triangles are closer to equal.
//!
//! # Example
//! ```
//! use capsule_lbm::membrane::mesh::Mesh;
//! use nalgebra::Vector3;
//! let m = Mesh::sphere(3, 12.0, Vector3::zeros());
//! assert_eq!((m.positions.len(), m.triangles.len(), m.edges.len()), (258, 512, 768));
//! ```

use std::collections::HashMap;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Evans–Fung coefficients `[C0, C1, C2]` of the biconcave red-cell profile,
/// `h(ρ) = ±(R/2)·sqrt(1 − (ρ/R)²)·(C0 + C1 (ρ/R)² + C2 (ρ/R)⁴)`.
///
/// Source: Evans & Fung, Microvasc. Res. 4 (1972) 335–347, as used for the mapping by
/// Sui, Chew, Roy, Cheng & Low, Phys. Rev. E 77 (2008) 016310 (ref. 16 of the seed
/// paper, whose parameters the seed paper adopts).
pub const EVANS_FUNG: [f64; 3] = [0.2072, 2.0026, -1.1228];

/// Target mean edge length in lattice units used by [`default_level`].
pub const TARGET_MEAN_EDGE: f64 = 1.5;

/// Highest subdivision level [`default_level`] will return (65 538 vertices).
pub const MAX_LEVEL: u32 = 7;

/// The unit-sphere triangulation a mesh is built from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MeshKind {
    /// Octahedron refined `n` times by midpoint subdivision: `V = 4·4ⁿ + 2`, `T = 8·4ⁿ`,
    /// `E = 12·4ⁿ` (the paper's).
    #[default]
    Octahedral,
    /// Icosahedron with each edge cut into `k` = [`icosahedral_frequency`]`(n)` parts, the
    /// face grid projected radially: `V = 10k² + 2`, `T = 20k²`, `E = 30k²`, the vertex count
    /// nearest the octahedral mesh's at the same level.
    Icosahedral,
}

impl MeshKind {
    /// `(vertices, triangles, edges)` of the mesh at `level`.
    pub fn counts(self, level: u32) -> (u64, u64, u64) {
        let (v, t) = match self {
            MeshKind::Octahedral => (4u64 << (2 * level.min(30)), 8u64 << (2 * level.min(30))),
            MeshKind::Icosahedral => {
                let k = u64::from(icosahedral_frequency(level));
                (10 * k * k, 20 * k * k)
            }
        };
        (v + 2, t, 3 * t / 2)
    }

    /// The unit sphere of this kind at `level`, centred at the origin.
    pub fn unit_sphere(self, level: u32) -> Mesh {
        match self {
            MeshKind::Octahedral => (0..level).fold(octahedron(), |m, _| subdivide(&m)),
            MeshKind::Icosahedral => geodesic(icosahedral_frequency(level)),
        }
    }
}

/// Edge frequency `k` of the icosahedral mesh at `level`: `round(2ⁿ·√0.4)`, at least 1, so
/// that `10k² + 2` is near the octahedral `4·4ⁿ + 2` (level 3: k = 5, 252 vertices against 258).
pub fn icosahedral_frequency(level: u32) -> u32 {
    ((f64::from(1u32 << level.min(20)) * 0.4f64.sqrt()).round() as u32).max(1)
}

/// A closed, outward-oriented triangle mesh.
///
/// Invariants: every index is `< positions.len()`; triangles are counter-clockwise seen
/// from outside; `edges` holds each undirected edge once as `[lo, hi]` with `lo < hi`,
/// sorted, as produced by [`Mesh::from_triangles`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mesh {
    /// Vertex positions `r_j` (lattice units).
    pub positions: Vec<Vector3<f64>>,
    /// Triangles `e` as vertex indices, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Unique edges (springs `m` of Eq. 2.1) as `[lo, hi]` vertex indices.
    pub edges: Vec<[u32; 2]>,
}

impl Mesh {
    /// Builds a mesh from positions and oriented triangles; the edge list is derived.
    pub fn from_triangles(positions: Vec<Vector3<f64>>, triangles: Vec<[u32; 3]>) -> Mesh {
        let edges = unique_edges(&triangles);
        Mesh { positions, triangles, edges }
    }

    /// Sphere of `radius` about `center`: each octahedron face split into `4^level`
    /// triangles. `V = 4·4^n + 2`, `T = 8·4^n`, `E = 12·4^n` (level 3: 258, 512, 768).
    pub fn sphere(level: u32, radius: f64, center: Vector3<f64>) -> Mesh {
        Mesh::sphere_of(MeshKind::Octahedral, level, radius, center)
    }

    /// Sphere of `radius` about `center` from the unit sphere of `kind` at `level`.
    pub fn sphere_of(kind: MeshKind, level: u32, radius: f64, center: Vector3<f64>) -> Mesh {
        let mut mesh = kind.unit_sphere(level);
        for p in &mut mesh.positions {
            *p = center + *p * radius;
        }
        mesh
    }

    /// Biconcave disk of half-diameter `radius` (R) about `center`, symmetric about the
    /// coordinate axis `axis` (0 = x, 1 = y, 2 = z).
    ///
    /// Each unit-sphere vertex `s` maps to in-plane position `R·s_⊥` and axial
    /// coordinate `h = s_axis·(R/2)·(C0 + C1 (ρ/R)² + C2 (ρ/R)⁴)` with `ρ = R·|s_⊥|`
    /// ([`EVANS_FUNG`]). Since `s_axis = ±sqrt(1 − |s_⊥|²)` this is the Evans–Fung
    /// profile. The map keeps the outward orientation (its Jacobian is positive).
    ///
    /// # Panics
    /// If `axis > 2`.
    pub fn biconcave(level: u32, radius: f64, center: Vector3<f64>, axis: usize) -> Mesh {
        Mesh::biconcave_of(MeshKind::Octahedral, level, radius, center, axis)
    }

    /// [`Mesh::biconcave`] mapped from the unit sphere of `kind`.
    ///
    /// # Panics
    /// If `axis > 2`.
    pub fn biconcave_of(kind: MeshKind, level: u32, radius: f64, center: Vector3<f64>, axis: usize) -> Mesh {
        assert!(axis < 3, "axis must be 0, 1 or 2, got {axis}");
        let mut mesh = kind.unit_sphere(level);
        for p in &mut mesh.positions {
            *p = center + evans_fung_map(*p, radius, axis);
        }
        mesh
    }

    /// The three corner positions of triangle `e`.
    #[inline]
    pub fn corners(&self, e: usize) -> [Vector3<f64>; 3] {
        let [a, b, c] = self.triangles[e];
        [self.positions[a as usize], self.positions[b as usize], self.positions[c as usize]]
    }

    /// Twice-area outward normal `(b − a) × (c − a)` of triangle `e`.
    #[inline]
    pub fn normal(&self, e: usize) -> Vector3<f64> {
        let [a, b, c] = self.corners(e);
        (b - a).cross(&(c - a))
    }

    /// Area `A_e` of triangle `e` (Eq. 2.2).
    #[inline]
    pub fn triangle_area(&self, e: usize) -> f64 {
        0.5 * self.normal(e).norm()
    }

    /// Length `l_m` of edge `m` (Eq. 2.1).
    #[inline]
    pub fn edge_length(&self, m: usize) -> f64 {
        let [a, b] = self.edges[m];
        (self.positions[a as usize] - self.positions[b as usize]).norm()
    }

    /// The three triangles that share an edge with each triangle (closed meshes), in the
    /// order of the triangle's edges `ab`, `bc`, `ca`.
    pub fn triangle_neighbours(&self) -> Vec<[u32; 3]> {
        let mut by_edge = std::collections::HashMap::new();
        for (e, t) in self.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                by_edge.entry((a.min(b), a.max(b))).or_insert_with(Vec::new).push(e as u32);
            }
        }
        self.triangles
            .iter()
            .enumerate()
            .map(|(e, t)| {
                std::array::from_fn(|k| {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    let pair = &by_edge[&(a.min(b), a.max(b))];
                    pair.iter().copied().find(|&f| f != e as u32).unwrap_or(e as u32)
                })
            })
            .collect()
    }

    /// Mean edge length.
    pub fn mean_edge_length(&self) -> f64 {
        let sum: f64 = (0..self.edges.len()).map(|m| self.edge_length(m)).sum();
        sum / self.edges.len() as f64
    }

    /// Total surface area `A = Σ A_e` (Eq. 2.2).
    pub fn area(&self) -> f64 {
        (0..self.triangles.len()).map(|e| self.triangle_area(e)).sum()
    }

    /// Mean of the vertex positions; the reference point for signed tetrahedra.
    pub fn vertex_mean(&self) -> Vector3<f64> {
        let sum = self.positions.iter().fold(Vector3::zeros(), |s, p| s + p);
        sum / self.positions.len() as f64
    }

    /// Enclosed volume `V` (Eq. 2.3): sum of signed tetrahedra from [`Mesh::vertex_mean`].
    pub fn volume(&self) -> f64 {
        let p = self.vertex_mean();
        (0..self.triangles.len())
            .map(|e| {
                let [a, b, c] = self.corners(e);
                signed_tet_volume(a - p, b - p, c - p)
            })
            .sum()
    }
}

/// Signed volume of the tetrahedron (0, a, b, c): `a·(b × c)/6`.
#[inline]
pub fn signed_tet_volume(a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>) -> f64 {
    a.dot(&b.cross(&c)) / 6.0
}

/// Adds one third of `value(e)` of every triangle `e` to each of its corners in `out`
/// (not cleared first): the one-third-of-incident-triangles vertex share.
pub(crate) fn add_thirds(mesh: &Mesh, value: impl Fn(usize) -> f64, out: &mut [f64]) {
    for (e, t) in mesh.triangles.iter().enumerate() {
        let third = value(e) / 3.0;
        for &i in t {
            out[i as usize] += third;
        }
    }
}

/// Smallest subdivision level whose sphere of `radius` has mean edge
/// ≤ [`TARGET_MEAN_EDGE`] (1.5 lattice units), so that springs are resolved by the
/// lattice; saturates at [`MAX_LEVEL`]. Example: R = 12 → 4 (mean edge ≈ 1.41).
pub fn default_level(radius: f64) -> u32 {
    let mut mesh = octahedron();
    for level in 0..MAX_LEVEL {
        if radius * mesh.mean_edge_length() <= TARGET_MEAN_EDGE {
            return level;
        }
        mesh = subdivide(&mesh);
    }
    MAX_LEVEL
}

/// Regular octahedron with vertices on the unit axes, faces oriented outward.
fn octahedron() -> Mesh {
    let positions: Vec<Vector3<f64>> =
        vec![Vector3::x(), -Vector3::x(), Vector3::y(), -Vector3::y(), Vector3::z(), -Vector3::z()];
    let mut triangles = Vec::with_capacity(8);
    for x in [0u32, 1] {
        for y in [2u32, 3] {
            for z in [4u32, 5] {
                triangles.push(outward([x, y, z], &positions));
            }
        }
    }
    Mesh::from_triangles(positions, triangles)
}

/// Regular icosahedron with unit-length vertices, faces oriented outward.
fn icosahedron() -> Mesh {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let mut positions = Vec::with_capacity(12);
    for (a, b) in [(-1.0, phi), (1.0, phi), (-1.0, -phi), (1.0, -phi)] {
        positions.push(Vector3::new(a, b, 0.0).normalize());
    }
    for (a, b) in [(-1.0, phi), (1.0, phi), (-1.0, -phi), (1.0, -phi)] {
        positions.push(Vector3::new(0.0, a, b).normalize());
    }
    for (a, b) in [(-1.0, phi), (1.0, phi), (-1.0, -phi), (1.0, -phi)] {
        positions.push(Vector3::new(b, 0.0, a).normalize());
    }
    // The faces are the vertex triples at mutual distance 2 (the edge length of (±1, ±φ, 0)).
    let edge = 2.0 / (1.0 + phi * phi).sqrt();
    let near = |i: usize, j: usize| ((positions[i] - positions[j]).norm() - edge).abs() < 1e-9;
    let mut triangles = Vec::with_capacity(20);
    for i in 0..12 {
        for j in i + 1..12 {
            for k in j + 1..12 {
                if near(i, j) && near(j, k) && near(i, k) {
                    triangles.push(outward([i as u32, j as u32, k as u32], &positions));
                }
            }
        }
    }
    Mesh::from_triangles(positions, triangles)
}

/// Icosahedron whose faces are each cut into `k²` triangles on the barycentric grid of
/// spacing `1/k`, every grid point projected onto the unit sphere. A point on an edge is
/// made once, from the edge's endpoints in index order, so that faces share it exactly.
fn geodesic(k: u32) -> Mesh {
    let base = icosahedron();
    let mut positions = base.positions.clone();
    let mut edge_points: HashMap<(u32, u32, u32), u32> = HashMap::new();
    let mut triangles = Vec::with_capacity(20 * (k * k) as usize);
    for &[a, b, c] in &base.triangles {
        // grid[i][j]: the point with weights (k − i − j, i, j) on (a, b, c).
        let mut grid: Vec<Vec<u32>> = Vec::with_capacity(k as usize + 1);
        for i in 0..=k {
            let row = (0..=k - i)
                .map(|j| {
                    let weights = [(a, k - i - j), (b, i), (c, j)];
                    grid_point(&base.positions, &mut positions, &mut edge_points, weights)
                })
                .collect();
            grid.push(row);
        }
        for i in 0..k as usize {
            for j in 0..k as usize - i {
                triangles.push([grid[i][j], grid[i + 1][j], grid[i][j + 1]]);
                if i + j + 1 < k as usize {
                    triangles.push([grid[i + 1][j], grid[i + 1][j + 1], grid[i][j + 1]]);
                }
            }
        }
    }
    Mesh::from_triangles(positions, triangles)
}

/// The index of the grid point with integer `weights` (summing to the frequency) on a face's corners:
/// a corner itself, a shared edge point (made once), or a new interior point.
fn grid_point(
    corners: &[Vector3<f64>],
    positions: &mut Vec<Vector3<f64>>,
    edge_points: &mut HashMap<(u32, u32, u32), u32>,
    weights: [(u32, u32); 3],
) -> u32 {
    let mut on: Vec<(u32, u32)> = weights.into_iter().filter(|&(_, w)| w > 0).collect();
    on.sort_unstable();
    let mut push = |on: &[(u32, u32)]| {
        let p: Vector3<f64> = on.iter().map(|&(v, w)| corners[v as usize] * f64::from(w)).sum();
        positions.push(p.normalize());
        (positions.len() - 1) as u32
    };
    match on.as_slice() {
        [(v, _)] => *v,
        [(lo, _), (hi, w)] => *edge_points.entry((*lo, *hi, *w)).or_insert_with(|| push(&on)),
        _ => push(&on),
    }
}

/// Reorders `t` so that its normal points away from the origin.
fn outward(t: [u32; 3], positions: &[Vector3<f64>]) -> [u32; 3] {
    let [a, b, c] = t.map(|i| positions[i as usize]);
    if (b - a).cross(&(c - a)).dot(&(a + b + c)) < 0.0 { [t[0], t[2], t[1]] } else { t }
}

/// One midpoint subdivision: each triangle becomes four; each edge midpoint is created
/// once (deduplicated) and projected onto the unit sphere. Orientation is kept.
fn subdivide(mesh: &Mesh) -> Mesh {
    let mut positions = mesh.positions.clone();
    let mut midpoints: HashMap<[u32; 2], u32> = HashMap::with_capacity(mesh.edges.len());
    let mut mid = |i: u32, j: u32| -> u32 {
        let key = if i < j { [i, j] } else { [j, i] };
        *midpoints.entry(key).or_insert_with(|| {
            let p = (positions[i as usize] + positions[j as usize]).normalize();
            positions.push(p);
            (positions.len() - 1) as u32
        })
    };
    let mut triangles = Vec::with_capacity(4 * mesh.triangles.len());
    for &[a, b, c] in &mesh.triangles {
        let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
        triangles.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    Mesh::from_triangles(positions, triangles)
}

/// Sorted unique undirected edges `[lo, hi]` of a triangle list.
fn unique_edges(triangles: &[[u32; 3]]) -> Vec<[u32; 2]> {
    let mut edges: Vec<[u32; 2]> = triangles
        .iter()
        .flat_map(|&[a, b, c]| [[a, b], [b, c], [c, a]])
        .map(|[i, j]| if i < j { [i, j] } else { [j, i] })
        .collect();
    edges.sort_unstable();
    edges.dedup();
    edges
}

/// Evans–Fung map of a unit-sphere point `s` (see [`Mesh::biconcave`]).
fn evans_fung_map(s: Vector3<f64>, radius: f64, axis: usize) -> Vector3<f64> {
    let mut perp = s;
    perp[axis] = 0.0;
    let r2 = perp.norm_squared().min(1.0); // (ρ/R)²
    let [c0, c1, c2] = EVANS_FUNG;
    let mut out = perp * radius;
    out[axis] = s[axis] * 0.5 * radius * (c0 + c1 * r2 + c2 * r2 * r2);
    out
}
