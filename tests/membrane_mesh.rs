//! Mesh construction: counts, topology, orientation, and convergence of area and
//! volume to the exact sphere; the biconcave disk against the Evans–Fung profile.

use std::collections::HashMap;
use std::f64::consts::PI;

use capsule_lbm::membrane::mesh::{EVANS_FUNG, Mesh, MeshKind, default_level, icosahedral_frequency};
use nalgebra::Vector3;

fn center() -> Vector3<f64> {
    Vector3::new(1.5, -2.0, 0.25)
}

#[test]
fn sphere_counts_follow_octahedron_subdivision() {
    for level in 0..=4u32 {
        let m = Mesh::sphere(level, 3.0, center());
        let q = 4usize.pow(level);
        assert_eq!(m.positions.len(), 4 * q + 2, "V at level {level}");
        assert_eq!(m.triangles.len(), 8 * q, "T at level {level}");
        assert_eq!(m.edges.len(), 12 * q, "E at level {level}");
    }
    let m = Mesh::sphere(3, 12.0, Vector3::zeros());
    assert_eq!((m.positions.len(), m.triangles.len()), (258, 512));
}

/// The icosahedral mesh at level n: k = round(2ⁿ·√0.4), V = 10k² + 2, T = 20k², E = 30k²,
/// so V − E + T = 2 (a closed surface of genus 0), and V is within 10 % of the octahedral
/// mesh's from level 3 on.
#[test]
fn icosahedral_counts_and_euler_characteristic() {
    for (level, k) in [(1, 1), (2, 3), (3, 5), (4, 10), (5, 20)] {
        assert_eq!(icosahedral_frequency(level), k, "k at level {level}");
        let m = Mesh::sphere_of(MeshKind::Icosahedral, level, 3.0, center());
        let (v, t, e) = (m.positions.len(), m.triangles.len(), m.edges.len());
        let k = k as usize;
        assert_eq!((v, t, e), (10 * k * k + 2, 20 * k * k, 30 * k * k), "level {level}");
        assert_eq!(MeshKind::Icosahedral.counts(level), (v as u64, t as u64, e as u64));
        assert_eq!(v as i64 - e as i64 + t as i64, 2, "Euler characteristic at level {level}");
        let octahedral = Mesh::sphere(level, 3.0, center()).positions.len();
        println!("level {level}: icosahedral V = {v}, octahedral V = {octahedral}");
        if level >= 3 {
            assert!((v as f64 / octahedral as f64 - 1.0).abs() < 0.1, "level {level}");
        }
    }
    for level in 0..=5 {
        let m = Mesh::sphere(level, 1.0, center());
        let counts = (m.positions.len() as u64, m.triangles.len() as u64, m.edges.len() as u64);
        assert_eq!(MeshKind::Octahedral.counts(level), counts);
    }
}

/// `(max/min, std/mean)` of the edge lengths.
fn edge_spread(m: &Mesh) -> (f64, f64) {
    let l: Vec<f64> = (0..m.edges.len()).map(|e| m.edge_length(e)).collect();
    let mean = l.iter().sum::<f64>() / l.len() as f64;
    let var = l.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / l.len() as f64;
    let (lo, hi) = l.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    (hi / lo, var.sqrt() / mean)
}

/// The icosahedral mesh's edge lengths spread half as much as the octahedral mesh's
/// (coefficient of variation 0.069–0.071 against 0.149–0.150) and their max/min is smaller;
/// the measured spreads (`cargo test --test membrane_mesh -- --nocapture`) are asserted to
/// ±1 % of their value.
#[test]
fn icosahedral_edges_are_more_even_than_octahedral() {
    let measured = [(3, [1.5381, 0.1493, 1.3202, 0.0688]), (4, [1.5540, 0.1500, 1.3982, 0.0713])];
    for (level, expected) in measured {
        let oct = edge_spread(&Mesh::sphere(level, 6.0, center()));
        let ico = edge_spread(&Mesh::sphere_of(MeshKind::Icosahedral, level, 6.0, center()));
        println!(
            "level {level}: octahedral max/min {:.4}, cv {:.4}; icosahedral max/min {:.4}, cv {:.4}",
            oct.0, oct.1, ico.0, ico.1
        );
        for (got, want) in [oct.0, oct.1, ico.0, ico.1].into_iter().zip(expected) {
            assert!((got / want - 1.0).abs() < 0.01, "level {level}: spread {got:.4}, measured {want}");
        }
        assert!(ico.1 < 0.5 * oct.1 && ico.0 < oct.0, "level {level}");
    }
}

#[test]
fn every_edge_is_shared_by_two_oppositely_directed_triangles() {
    let ico = MeshKind::Icosahedral;
    for m in [
        Mesh::sphere(3, 2.0, center()),
        Mesh::biconcave(3, 4.0, center(), 2),
        Mesh::sphere_of(ico, 3, 2.0, center()),
        Mesh::biconcave_of(ico, 4, 4.0, center(), 0),
    ] {
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for &[a, b, c] in &m.triangles {
            for (i, j) in [(a, b), (b, c), (c, a)] {
                *directed.entry((i, j)).or_default() += 1;
            }
        }
        assert!(directed.values().all(|&n| n == 1), "a directed edge is used twice");
        for &[i, j] in &m.edges {
            assert!(i < j);
            assert!(directed.contains_key(&(i, j)) && directed.contains_key(&(j, i)));
        }
        assert_eq!(directed.len(), 2 * m.edges.len());
    }
}

#[test]
fn vertices_lie_on_the_sphere_and_normals_point_outward() {
    for kind in [MeshKind::Octahedral, MeshKind::Icosahedral] {
        for level in [1, 3, 4] {
            sphere_is_round_and_outward(Mesh::sphere_of(kind, level, 7.0, center()), 7.0);
        }
    }
}

fn sphere_is_round_and_outward(m: Mesh, r: f64) {
    let c = center();
    for p in &m.positions {
        assert!(((p - c).norm() - r).abs() < 1e-12 * r);
    }
    for e in 0..m.triangles.len() {
        let [a, b, cc] = m.corners(e);
        let outward = (a + b + cc) / 3.0 - c;
        assert!(m.normal(e).dot(&outward) > 0.0, "triangle {e} points inward");
    }
    assert!(m.volume() > 0.0);
}

/// Relative errors of area and volume against 4πR² and 4πR³/3 fall ~4× per level.
#[test]
fn sphere_area_and_volume_converge_at_second_order() {
    let r = 5.0;
    let errors: Vec<(f64, f64)> = (1..=6)
        .map(|n| {
            let m = Mesh::sphere(n, r, center());
            (1.0 - m.area() / (4.0 * PI * r * r), 1.0 - m.volume() / (4.0 / 3.0 * PI * r.powi(3)))
        })
        .collect();
    for (n, (ea, ev)) in errors.iter().enumerate() {
        println!("level {}: area err {ea:.3e}, volume err {ev:.3e}", n + 1);
        assert!(*ea > 0.0 && *ev > 0.0, "an inscribed polyhedron is smaller");
    }
    for w in errors.windows(2).skip(1) {
        let (ra, rv) = (w[0].0 / w[1].0, w[0].1 / w[1].1);
        assert!((3.5..4.5).contains(&ra), "area error ratio {ra}");
        assert!((3.5..4.5).contains(&rv), "volume error ratio {rv}");
    }
    assert!(errors[5].0 < 2e-3 && errors[5].1 < 2e-3);
}

#[test]
fn default_level_resolves_edges_to_one_and_a_half_lattice_units() {
    assert_eq!(default_level(12.0), 4);
    for r in [2.0, 5.0, 12.0, 20.0, 40.0] {
        let n = default_level(r);
        assert!(Mesh::sphere(n, r, Vector3::zeros()).mean_edge_length() <= 1.5, "R = {r}");
        if n > 0 {
            assert!(Mesh::sphere(n - 1, r, Vector3::zeros()).mean_edge_length() > 1.5);
        }
    }
}

/// Evans–Fung half-thickness `h(ρ)` of a disk with R = 1.
fn evans_fung(rho: f64) -> f64 {
    let [c0, c1, c2] = EVANS_FUNG;
    let r2 = (rho * rho).min(1.0);
    0.5 * (1.0 - r2).sqrt() * (c0 + c1 * r2 + c2 * r2 * r2)
}

#[test]
fn biconcave_vertices_lie_on_the_evans_fung_surface() {
    let (r, c) = (4.0, center());
    for axis in 0..3 {
        let m = Mesh::biconcave(3, r, c, axis);
        for p in &m.positions {
            let mut d = (p - c) / r;
            let h = d[axis].abs();
            d[axis] = 0.0;
            // Compare squares: sqrt(1 − ρ²) is ill-conditioned at the rim ρ → 1.
            let err = (h * h - evans_fung(d.norm()).powi(2)).abs();
            assert!(err < 1e-13, "axis {axis}: {p} off by {err:.3e}");
        }
        let half_width = m.positions.iter().map(|p| (p - c)[(axis + 1) % 3].abs());
        assert!((half_width.fold(0.0, f64::max) - r).abs() < 1e-12);
        assert!((0..m.triangles.len()).all(|e| m.triangle_area(e) > 0.0), "degenerate");
    }
}

/// Volume of the fine disk mesh against `V = 4π ∫ ρ h(ρ) dρ` by Simpson's rule.
#[test]
fn biconcave_volume_matches_the_evans_fung_integral() {
    let r: f64 = 4.0;
    let n = 20_000;
    let dx = 1.0 / n as f64;
    let simpson: f64 = (0..=n)
        .map(|i| {
            let x = i as f64 * dx;
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * x * evans_fung(x)
        })
        .sum::<f64>()
        * dx
        / 3.0;
    let exact = 4.0 * PI * simpson * r.powi(3);
    let v = Mesh::biconcave(6, r, center(), 2).volume();
    println!("biconcave volume {v:.6}, Evans-Fung {exact:.6}, rel {:.2e}", 1.0 - v / exact);
    assert!((1.0 - v / exact).abs() < 2e-3);
}
