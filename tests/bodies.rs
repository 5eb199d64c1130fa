//! Several bodies in one flow (the scene key `bodies`): the single-body scene as a one-entry
//! list, the entries' own keys and errors, contact's momentum balance, two capsules
//! passing over each other in shear, and each body's viscous interior.

use capsule_lbm::{Scene, SceneConfig, Simulation};

const SHEAR: &str =
    r#""scene":"shear","radius":4,"domain":[24,16,24],"G":0.1,"Re":0.1,"nu":0.1,"mesh_level":2,"threads":2"#;

fn scene(json: &str) -> capsule_lbm::Result<Scene> {
    Scene::resolve(SceneConfig::from_json(Some(json))?)
}

fn bits(s: &Simulation) -> Vec<u64> {
    let o = s.observables();
    let mut v: Vec<u64> = [o.d_xz, o.inclination, o.area, o.volume, o.max_velocity, o.volume_added]
        .into_iter()
        .chain(o.centroid)
        .map(f64::to_bits)
        .collect();
    v.extend(s.vertices().iter().flat_map(|r| [r.x, r.y, r.z]).map(f64::to_bits));
    v
}

#[test]
fn one_entry_of_bodies_is_the_single_body_scene_bit_for_bit() {
    let mut single = Simulation::from_json(Some(&format!("{{{SHEAR}}}"))).unwrap();
    let mut listed = Simulation::from_json(Some(&format!("{{{SHEAR},\"bodies\":[{{}}]}}"))).unwrap();
    assert_eq!(listed.body_count(), 1);
    assert!(listed.scene().contact.is_none(), "one body has no contact unless asked");
    single.run_steps(40).unwrap();
    listed.run_steps(40).unwrap();
    assert_eq!(bits(&single), bits(&listed));
    assert_eq!(single.body_observables(0), listed.body_observables(0));
    assert_eq!(listed.body_observables(1), None);
}

#[test]
fn entries_take_their_own_keys_and_errors_name_the_entry() {
    let two = format!(
        r#"{{{SHEAR},"bodies":[{{"center":[6,8,12]}},{{"center":[18,8,12],"radius":3,"G":0.2,"mesh":"icosahedral"}}]}}"#
    );
    let s = scene(&two).unwrap();
    let (a, b) = (&s.bodies[0], &s.bodies[1]);
    assert_eq!((a.center, a.radius), ([6.0, 8.0, 12.0], 4.0));
    assert_eq!((b.center, b.radius, b.mesh), ([18.0, 8.0, 12.0], 3.0, capsule_lbm::membrane::MeshKind::Icosahedral));
    // K1 = mu Gamma R / G for each body's own R and G.
    let scale = s.nu * s.drive_scale;
    assert!((a.k1 - scale * 4.0 / 0.1).abs() <= 1e-15 * a.k1 && (b.k1 - scale * 3.0 / 0.2).abs() <= 1e-15 * b.k1);
    assert!(s.contact.is_some(), "two bodies have contact");
    // The explicit scene resolves to the same bodies and contact.
    let again = Scene::resolve(s.explicit_config()).unwrap();
    assert_eq!((again.bodies, again.contact), (s.bodies.clone(), s.contact));

    let err = |json: String| scene(&json).err().map(|e| e.message().to_string()).unwrap_or_default();
    let overlap = err(format!(r#"{{{SHEAR},"bodies":[{{"center":[8,8,12]}},{{"center":[14,8,12]}}]}}"#));
    assert!(overlap.contains("bodies[0]") && overlap.contains("bodies[1]") && overlap.contains("overlap"), "{overlap}");
    let radius = err(format!(r#"{{{SHEAR},"bodies":[{{"center":[6,8,12]}},{{"radius":0.5}}]}}"#));
    assert!(radius.starts_with("bodies[1]: parameter `radius` = 0.5 is out of range"), "{radius}");
    let center = err(format!(r#"{{{SHEAR},"bodies":[{{"center":[6,8,30]}}]}}"#));
    assert!(center.starts_with("bodies[0]: parameter `center[2]` = 30 is out of range: allowed [0, 24]"), "{center}");
    let wall = err(format!(r#"{{{SHEAR},"bodies":[{{"center":[6,8,5]}}]}}"#));
    assert!(wall.starts_with("bodies[0]: the body") && wall.contains("does not clear the walls"), "{wall}");
    let unknown = err(format!(r#"{{{SHEAR},"bodies":[{{"centre":[6,8,5]}}]}}"#));
    assert!(
        unknown.starts_with("scene JSON, key `bodies[0]`: unknown field `centre` (did you mean `center`?"),
        "{unknown}"
    );
    let empty = err(format!(r#"{{{SHEAR},"bodies":[]}}"#));
    assert!(empty.contains("`bodies`") && empty.contains("1 to 1024"), "{empty}");
    let strong =
        err(format!(r#"{{{SHEAR},"contact_strength":1,"bodies":[{{"center":[6,8,12]}},{{"center":[18,8,12]}}]}}"#));
    assert!(strong.starts_with("parameter `contact_strength` = 1 is out of range: allowed [0, "), "{strong}");
    let range = err(format!(r#"{{{SHEAR},"contact_range":2}}"#));
    assert!(range.contains("`contact_range` applies when contact is on"), "{range}");
}

/// Two spheres 1 Δx apart (inside the contact range) in a periodic box, squeezed: the
/// membrane and contact forces of all bodies sum to zero, so the fluid's momentum stays zero.
#[test]
fn several_bodies_conserve_momentum() {
    let json = r#"{"scene":"periodic","domain":[32,16,16],"K1":1e-3,"nu":0.2,"radius":4,"mesh_level":2,"threads":2,
        "bodies":[{"center":[11.5,8,8]},{"center":[20,8,8],"radius":3.5}]}"#;
    let mut s = Simulation::from_json(Some(json)).unwrap();
    s.deform_membrane(|r| nalgebra::Vector3::new(16.0 + 0.98 * (r.x - 16.0), r.y, 8.0 + 0.97 * (r.z - 8.0)));
    let contact = s.scene().contact.unwrap();
    let (mut total, mut scale, mut contact_force) = (nalgebra::Vector3::zeros(), 0.0, 0.0);
    for b in 0..2 {
        let mut membrane = s.body_membrane(b).unwrap().clone();
        let mut own = vec![nalgebra::Vector3::zeros(); membrane.mesh.positions.len()];
        membrane.forces(&mut own);
        for (f, m) in s.body_forces(b).unwrap().iter().zip(&own) {
            total += f;
            scale += f.norm();
            contact_force += (f - m).norm();
        }
    }
    // The nearest pair, about 0.98 apart, alone pushes each side with ε(1 − 0.98/1.5) ≈ 0.35ε.
    assert!(contact_force > 0.6 * contact.strength, "contact acts: {contact_force:e} against ε = {}", contact.strength);
    assert!(total.norm() <= 1e-14 * scale, "net force {total} against {scale:e}");
    s.run_steps(100).unwrap();
    let u = s.velocity_field().unwrap();
    let momentum: [f64; 3] = std::array::from_fn(|a| u.iter().skip(a).step_by(3).sum());
    let peak = u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak > 1e-6, "the squeezed membranes drive a flow: {peak:e}");
    for m in momentum {
        assert!(m.abs() <= 1e-12 * peak * (u.len() / 3) as f64, "momentum {momentum:?}, peak {peak:e}");
    }
}

/// Two capsules on either side of the centre plane, one behind the other, pass over each
/// other in shear: contact keeps the membranes apart (a crossing stops the run), they swap
/// places in x, and they leave further apart across the stream than they came: the
/// irreversible drift of Lac, Morel & Barthès-Biesel (2007, J. Fluid Mech. 573). In this
/// periodic box the separation is read when the capsules are half a period apart again,
/// the farthest from both images: 5.73 from 5.00 (+0.73) at this resolution.
#[test]
fn two_capsules_pass_over_each_other_in_shear() {
    let json = r#"{"scene":"shear","domain":[48,16,32],"wall_velocity":0.0667,"nu":0.1,"G":0.1,"radius":4,"mesh_level":2,
        "threads":2,"bodies":[{"center":[36,8,13.5]},{"center":[12,8,18.5]}]}"#;
    let mut s = Simulation::from_json(Some(json)).unwrap();
    let coordinate =
        |s: &Simulation, b: usize, a: usize| [48.0, 16.0, 32.0][a] * s.body_observables(b).unwrap().centroid[a];
    let dz = |s: &Simulation| coordinate(s, 1, 2) - coordinate(s, 0, 2);
    let dx = |s: &Simulation| coordinate(s, 1, 0) - coordinate(s, 0, 0);
    let (dz0, mut after) = (dz(&s), None);
    for _ in 0..40 {
        s.run_steps(100).unwrap();
        if dx(&s) >= 24.0 {
            after = Some(dz(&s));
            break;
        }
    }
    let dz1 = after.expect("the lower capsule moves -x, the upper +x: they pass and part");
    assert!(dz1 - dz0 > 0.4 && dz1 - dz0 < 1.1, "cross-stream separation {dz0:.3} -> {dz1:.3}");
}

/// A train of three capsules a third of the period apart on the axis of the square pipe, with
/// contact on: the scene is invariant under a shift by that third, so every capsule moves and
/// deforms alike (to round-off), downstream at about the flow's speed, and the run is stable.
#[test]
fn a_train_of_capsules_in_the_pipe_moves_as_one() {
    let json = r#"{"scene":"pipe","domain":[48,16,16],"radius":4,"mesh_level":2,"threads":2,
        "bodies":[{"center":[8,8,8]},{"center":[24,8,8]},{"center":[40,8,8]}]}"#;
    let mut s = Simulation::from_json(Some(json)).unwrap();
    assert!(s.scene().contact.is_some());
    let x0: Vec<f64> = (0..3).map(|b| 48.0 * s.body_observables(b).unwrap().centroid[0]).collect();
    s.advance(1.0).unwrap();
    let b: Vec<_> = (0..3).map(|b| s.body_observables(b).unwrap()).collect();
    let moved: Vec<f64> = (0..3).map(|k| 48.0 * b[k].centroid[0] - x0[k]).collect();
    // t* = 1 is one diameter of travel at the mean speed; the axis runs about twice as fast.
    assert!(moved[0] > 8.0 && moved[0] < 24.0, "moved {moved:?}");
    for k in 1..3 {
        assert!((moved[k] - moved[0]).abs() <= 1e-9, "moved {moved:?}");
        assert!((b[k].d_xz - b[0].d_xz).abs() <= 1e-9 && (b[k].volume - b[0].volume).abs() <= 1e-12, "{b:?}");
    }
}

/// Every bit of a run with several bodies: each body's vertices and forces, its observables,
/// and the velocity field.
fn all_bits(s: &Simulation) -> Vec<u64> {
    let mut v = bits(s);
    for b in 0..s.body_count() {
        let o = s.body_observables(b).unwrap();
        v.extend(
            [o.d_xz, o.inclination, o.area, o.volume, o.volume_added].into_iter().chain(o.centroid).map(f64::to_bits),
        );
        let m = s.body_membrane(b).unwrap();
        let forces = s.body_forces(b).unwrap();
        v.extend(m.mesh.positions.iter().chain(forces).flat_map(|r| [r.x, r.y, r.z]).map(f64::to_bits));
    }
    v.extend(s.velocity_field().unwrap().into_iter().map(f64::to_bits));
    v
}

/// Four bodies of different sizes and meshes in shear, two of them starting inside the
/// contact range, run on a pool of 1 and of 2 threads (the bodies' membrane forces,
/// interpolation, spreading and measurements run body by body on the pool): every bit of
/// the state is the same, with the defaults and with Peskin's 4-point kernel and no volume
/// correction.
#[test]
fn several_bodies_are_bit_identical_on_one_and_two_threads() {
    let bodies = r#""bodies":[{"center":[8,8,12]},{"center":[17,8,12]},{"center":[30,8,20],"radius":3,"mesh_level":3},
        {"center":[40,8,11],"radius":3.5,"bending":0.01}]"#;
    for extra in ["", r#","ib_kernel":"peskin4","volume_correction":false"#] {
        let run = |threads: usize| {
            let json = format!(
                r#"{{"scene":"shear","domain":[48,16,32],"wall_velocity":0.05,"nu":0.1,"G":0.1,"radius":4,
                "mesh_level":2,"threads":{threads}{extra},{bodies}}}"#
            );
            let mut s = Simulation::from_json(Some(&json)).unwrap();
            s.run_steps(60).unwrap();
            s
        };
        let (one, two) = (run(1), run(2));
        assert_eq!(one.body_count(), 4);
        let contact = one.scene().contact.unwrap();
        let first = |b: usize| one.body_membrane(b).unwrap().mesh.positions.clone();
        let gap = first(0)
            .iter()
            .flat_map(|r| first(1).into_iter().map(move |q| (q - r).norm()))
            .fold(f64::INFINITY, f64::min);
        assert!(gap < contact.range, "bodies 0 and 1 are in contact: gap {gap} against r_c = {}", contact.range);
        assert!(one.observables().max_velocity > 0.01, "the shear flows");
        assert_eq!(all_bits(&one), all_bits(&two), "scene extras {extra:?}");
        // The stage parts are timed, and each lies within its stage.
        let c = two.counters();
        assert_eq!(c.steps, 60);
        let parts = [c.interpolation, c.contact, c.membrane, c.spreading];
        assert!(parts.iter().all(|d| !d.is_zero()), "{c:?}");
        assert!(c.interpolation <= c.moving && c.contact + c.membrane + c.spreading <= c.forces, "{c:?}");
    }
}

/// With η ≠ 1 the membrane marker gives every body its fluid B: μ_B = η ν at each body's
/// centre after the bodies have moved, μ_A midway between them and at the walls.
#[test]
fn every_body_keeps_its_viscous_interior() {
    let json = format!(
        r#"{{{SHEAR},"viscosity_ratio":3,"bodies":[{{"center":[6,8,12]}},{{"center":[18,8,12],"radius":3}}]}}"#
    );
    let mut s = Simulation::from_json(Some(&json)).unwrap();
    s.run_steps(200).unwrap();
    let mu = |p: [f64; 3]| s.fluid().viscosity(p.map(|v| v.round() as usize));
    for b in 0..2 {
        let v = &s.body_membrane(b).unwrap().mesh.positions;
        let c = v.iter().sum::<nalgebra::Vector3<f64>>() / v.len() as f64;
        assert_eq!(mu(c.into()), 0.1 * 3.0, "body {b} at {c:?}");
    }
    assert_eq!(mu([12.0, 8.0, 12.0]), 0.1, "midway");
    assert_eq!(mu([12.0, 8.0, 1.0]), 0.1, "next to the wall");
}
