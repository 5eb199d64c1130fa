//! The VTK files of `capsule_lbm::vtk` (ParaView output): read back with `vtkio`, their
//! structure (extents, array names, sizes, triangles) and values equal the in-memory fields
//! bit for bit; the area strain equals one computed here from the triangles; `run.pvd` lists
//! each frame once; bad directories and indices are errors naming them.

use capsule_lbm::vtk::{MAX_INDEX, write_frame};
use capsule_lbm::{ErrorKind, Simulation};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use vtkio::model::{Attribute, DataSet, Extent, IOBuffer, Piece, VertexNumbers, Vtk};

/// A small shear scene with the phase field on (viscosity ratio 2, φ marking fluid B), so φ is
/// written too.
const SCENE: &str = r#"{"scene":"shear","shape":"sphere","radius":3,"domain":[12,8,12],"G":0.2,"Re":0.05,
    "nu":0.1,"mesh_level":1,"viscosity_ratio":2.0,"interior_marker":"phase_field","equilibration_steps":0,"threads":1}"#;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("capsule-vtk-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn f64s(buf: &IOBuffer) -> Vec<f64> {
    match buf {
        IOBuffer::F64(v) => v.clone(),
        other => panic!("expected Float64 data, got {other:?}"),
    }
}

/// The point arrays of a file's single inline piece, by name.
fn point_arrays(data: &vtkio::model::Attributes) -> Vec<(String, u32, Vec<f64>)> {
    data.point
        .iter()
        .map(|a| match a {
            Attribute::DataArray(d) => (d.name.clone(), d.elem.num_comp(), f64s(&d.data)),
            other => panic!("unexpected attribute {other:?}"),
        })
        .collect()
}

/// x-fastest (VTK order) copy of a C-order (x, y, z, c) field of `c` components.
fn x_fastest(field: &[f64], n: [usize; 3], c: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(field.len());
    for z in 0..n[2] {
        for y in 0..n[1] {
            for x in 0..n[0] {
                let at = ((x * n[1] + y) * n[2] + z) * c;
                out.extend_from_slice(&field[at..at + c]);
            }
        }
    }
    out
}

fn check_fluid(sim: &Simulation, path: &Path) {
    let vtk = Vtk::import(path).unwrap();
    let DataSet::ImageData { extent, origin, spacing, pieces, .. } = vtk.data else { panic!("not ImageData") };
    let n = sim.field_shape();
    let whole = [0..=n[0] as i32 - 1, 0..=n[1] as i32 - 1, 0..=n[2] as i32 - 1];
    assert_eq!(extent, Extent::Ranges(whole));
    assert_eq!((origin, spacing), ([0.0; 3], [1.0; 3]));
    let Piece::Inline(piece) = &pieces[0] else { panic!("not inline") };
    let arrays = point_arrays(&piece.data);
    let names: Vec<&str> = arrays.iter().map(|a| a.0.as_str()).collect();
    assert_eq!(names, ["p", "u", "phi"]);
    assert_eq!(arrays[0].1, 1);
    assert_eq!(arrays[1].1, 3);
    assert_eq!(arrays[1].2, x_fastest(&sim.velocity_field().unwrap(), n, 3));
    assert_eq!(arrays[2].2, x_fastest(&sim.phi_field().unwrap().unwrap(), n, 1));
    let mut p = Vec::new();
    for z in 0..n[2] {
        for y in 0..n[1] {
            for x in 0..n[0] {
                p.push(sim.fluid().pressure([x, y, z]));
            }
        }
    }
    assert_eq!(arrays[0].2, p);
}

/// Vertex areas: a third of each incident triangle's area.
fn vertex_areas(points: &[Vector3<f64>], triangles: &[[u32; 3]]) -> Vec<f64> {
    let mut a = vec![0.0; points.len()];
    for t in triangles {
        let [p, q, r] = t.map(|i| points[i as usize]);
        let area = 0.5 * (q - p).cross(&(r - p)).norm();
        for i in t {
            a[*i as usize] += area / 3.0;
        }
    }
    a
}

fn check_membrane(sim: &Simulation, path: &Path, rest: &[f64]) {
    let vtk = Vtk::import(path).unwrap();
    let DataSet::PolyData { pieces, .. } = vtk.data else { panic!("not PolyData") };
    let Piece::Inline(piece) = &pieces[0] else { panic!("not inline") };
    let vertices = sim.vertices();
    let expected_points: Vec<f64> = vertices.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
    assert_eq!(f64s(&piece.points), expected_points);
    let triangles: Vec<u64> = sim.triangles().iter().flat_map(|t| t.map(u64::from)).collect();
    let (connectivity, offsets) = match piece.polys.clone().unwrap() {
        VertexNumbers::XML { connectivity, offsets } => (connectivity, offsets),
        VertexNumbers::Legacy { num_cells, vertices } => {
            assert!(vertices.chunks(4).all(|c| c[0] == 3));
            let conn = vertices.chunks(4).flat_map(|c| c[1..].iter().map(|v| u64::from(*v))).collect();
            (conn, (1..=u64::from(num_cells)).map(|k| 3 * k).collect())
        }
    };
    assert_eq!(connectivity, triangles);
    assert_eq!(offsets, (1..=sim.triangles().len() as u64).map(|k| 3 * k).collect::<Vec<_>>());
    let arrays = point_arrays(&piece.data);
    assert_eq!(arrays.iter().map(|a| a.0.as_str()).collect::<Vec<_>>(), ["area_strain", "force"]);
    let now = vertex_areas(vertices, sim.triangles());
    for ((s, a), a0) in arrays[0].2.iter().zip(&now).zip(rest) {
        assert!((s - (a / a0 - 1.0)).abs() < 1e-12, "area strain {s} vs {}", a / a0 - 1.0);
    }
    let forces: Vec<f64> = sim.body_forces(0).unwrap().iter().flat_map(|f| [f.x, f.y, f.z]).collect();
    assert_eq!(arrays[1].2, forces);
}

#[test]
fn fluid_and_membrane_files_hold_the_fields_and_the_collection_lists_each_frame_once() {
    let dir = temp_dir("frames");
    let mut sim = Simulation::from_json(Some(SCENE)).unwrap();
    let rest = vertex_areas(sim.vertices(), sim.triangles());
    let f0 = write_frame(&sim, &dir, 0).unwrap();
    assert_eq!(f0.fluid, dir.join("fluid_000000.vti"));
    assert_eq!(f0.membranes, [dir.join("membrane_000000.vtp")]);
    check_fluid(&sim, &f0.fluid);
    check_membrane(&sim, &f0.membranes[0], &rest);
    // Stretched along x by 10 %: the strain is 0.1 on faces parallel to x, more where
    // the stretch is in plane; the force pulls back.
    sim.deform_membrane(|r| Vector3::new(6.0 + 1.1 * (r.x - 6.0), r.y, r.z));
    sim.advance(0.02).unwrap();
    let f1 = write_frame(&sim, &dir, 1).unwrap();
    check_fluid(&sim, &f1.fluid);
    check_membrane(&sim, &f1.membranes[0], &rest);
    // Rewriting frame 1 replaces its lines.
    write_frame(&sim, &dir, 1).unwrap();
    let pvd = std::fs::read_to_string(dir.join("run.pvd")).unwrap();
    let t1 = sim.observables().time;
    let expected = [
        "<DataSet timestep=\"0.0\" part=\"0\" file=\"fluid_000000.vti\"/>".to_string(),
        "<DataSet timestep=\"0.0\" part=\"1\" file=\"membrane_000000.vtp\"/>".to_string(),
        format!("<DataSet timestep=\"{t1:?}\" part=\"0\" file=\"fluid_000001.vti\"/>"),
        format!("<DataSet timestep=\"{t1:?}\" part=\"1\" file=\"membrane_000001.vtp\"/>"),
    ];
    let lines: Vec<&str> = pvd.lines().filter(|l| l.starts_with("<DataSet")).collect();
    assert_eq!(lines, expected);
    assert!(pvd.starts_with("<?xml") && pvd.contains("type=\"Collection\"") && pvd.ends_with("</VTKFile>\n"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_fluid_only_scene_writes_no_membrane_and_no_phi() {
    let dir = temp_dir("fluid");
    let sim = Simulation::from_json(Some(
        r#"{"scene":"shear","shape":"none","domain":[8,4,16],"wall_velocity":0.01,"nu":0.1,"threads":1}"#,
    ))
    .unwrap();
    let f = write_frame(&sim, &dir, 7).unwrap();
    assert!(f.membranes.is_empty());
    let vtk = Vtk::import(&f.fluid).unwrap();
    let DataSet::ImageData { pieces, .. } = vtk.data else { panic!("not ImageData") };
    let Piece::Inline(piece) = &pieces[0] else { panic!("not inline") };
    let names: Vec<String> = point_arrays(&piece.data).into_iter().map(|a| a.0).collect();
    assert_eq!(names, ["p", "u"]);
    let pvd = std::fs::read_to_string(dir.join("run.pvd")).unwrap();
    assert_eq!(pvd.lines().filter(|l| l.starts_with("<DataSet")).count(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_directories_and_indices_are_errors_naming_them() {
    let sim = Simulation::from_json(Some(SCENE)).unwrap();
    let e = write_frame(&sim, Path::new("/dev/null/vtk"), 0).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Io);
    assert!(e.message().contains("/dev/null/vtk"), "{}", e.message());
    let e = write_frame(&sim, &temp_dir("index"), MAX_INDEX + 1).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidInput);
    assert!(e.message().contains("`index` = 1000000"), "{}", e.message());
    // A run.pvd that is not ours is not overwritten.
    let dir = temp_dir("foreign");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("run.pvd"), "<VTKFile/>").unwrap();
    let e = write_frame(&sim, &dir, 0).unwrap_err();
    assert!(e.message().contains("run.pvd") && e.message().contains("not a collection"), "{}", e.message());
    assert_eq!(std::fs::read_to_string(dir.join("run.pvd")).unwrap(), "<VTKFile/>");
    std::fs::remove_dir_all(&dir).unwrap();
}
