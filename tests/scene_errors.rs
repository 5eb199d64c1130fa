//! Scene errors name the key with its JSON path, print numbers in short form and fit in
//! 256 bytes with their reason; text that is not one JSON object is refused.

use capsule_lbm::config::MAX_MESSAGE_BYTES;
use capsule_lbm::{ErrorKind, Scene, SceneConfig};

/// The error of `json`, from parsing or from resolving (nothing is allocated for the fluid).
fn error(json: &str) -> capsule_lbm::Error {
    match SceneConfig::from_json(Some(json)) {
        Err(e) => e,
        Ok(c) => Scene::resolve(c).err().unwrap_or_else(|| panic!("{json}: accepted")),
    }
}

/// Each bad scene with words its message must contain: the key as its JSON path and the reason.
const CASES: &[(&str, &[&str])] = &[
    (r#"{"radius":"4"}"#, &["scene JSON, key `radius`: ", "invalid type: string \"4\", expected a number"]),
    (r#"{"domain":[32,32,32,32]}"#, &["key `domain`: ", "too many elements, expected an array of length 3"]),
    (r#"{"domain":[32,32]}"#, &["key `domain`: ", "invalid length 2, expected an array of length 3"]),
    (r#"{"domain":[32,-1,32]}"#, &["key `domain[1]`: ", "expected a whole number >= 0"]),
    (r#"{"domain":[32,32.5,32]}"#, &["key `domain[1]`: ", "floating point `32.5`"]),
    (r#"{"mesh_level":2.5}"#, &["key `mesh_level`: ", "expected a whole number >= 0"]),
    (r#"{"scene":"periodic","initial_velocity":[0,"a",0]}"#, &["key `initial_velocity[1]`: ", "expected a number"]),
    (r#"{"equilibration_steps":1e18}"#, &["key `equilibration_steps`: ", "floating point `1e+18`"]),
    (r#"{"equilibration_steps":-1}"#, &["key `equilibration_steps`: ", "integer `-1`"]),
    (r#"{"threads":"2"}"#, &["key `threads`: ", "expected a whole number >= 0"]),
    (r#"{"volume_correction":1}"#, &["key `volume_correction`: ", "expected a boolean"]),
    (r#"{"scene":"tube"}"#, &["key `scene`: ", "unknown variant `tube`"]),
    (r#"{"precision":"f16"}"#, &["key `precision`: ", "f16"]),
    (r#"{"radiuss":4}"#, &["unknown field `radiuss`", "did you mean `radius`?", "docs/scenes.md"]),
    (r#"{"re":0.1}"#, &["unknown field `re`", "did you mean `Re`?"]),
    (r#"{"radius":4,"radius":5}"#, &["duplicate field `radius`"]),
    (r#"{"radius":4} {"radius":5}"#, &["scene JSON: trailing characters"]),
    (r#"{"scene":"shear","#, &["scene JSON", "EOF"]),
    ("[]", &["a scene is a JSON object", "not an array"]),
    ("[1,2,3]", &["a scene is a JSON object", "not an array"]),
    ("42", &["a scene is a JSON object", "not a number"]),
    (r#""shear""#, &["a scene is a JSON object", "not a string"]),
    ("null", &["a scene is a JSON object", "not null"]),
    ("true", &["a scene is a JSON object", "not a boolean"]),
    ("", &["a scene is a JSON object", "not empty text"]),
    (" \n\t ", &["a scene is a JSON object", "not empty text"]),
    // Resolution: the key, its value in short form and the range.
    (r#"{"nu":1e-300}"#, &["parameter `nu` = 1e-300", "use nu >= "]),
    (r#"{"nu":1e300}"#, &["parameter `nu` = 1e300 is out of range: allowed (0, 0.4]"]),
    (r#"{"radius":1e300}"#, &["parameter `radius` = 1e300 is out of range: allowed [1, 10000]"]),
    (r#"{"radius":-1e-300}"#, &["parameter `radius` = -1e-300"]),
    (r#"{"viscosity_ratio":1e300}"#, &["parameter `viscosity_ratio` = 1e300"]),
    (
        r#"{"viscosity_ratio":1e-300,"phase_field":"off","interior_marker":"phase_field"}"#,
        &["`phase_field`", "`viscosity_ratio` = 1e-300", "`interior_marker`"],
    ),
    // μ_B = ην = 5e-325 inside the default body (R = 6): far below what the scheme resolves.
    (
        r#"{"viscosity_ratio":5}"#,
        &[
            "parameter `viscosity_ratio` = 5 is out of range: mu_B = viscosity_ratio·nu = 0.5 exceeds 0.4",
            "allowed (0, 4] at nu = 0.1",
            "use nu <= 0.08 for this ratio",
        ],
    ),
    (
        r#"{"scene":"pipe","nu":0.2,"viscosity_ratio":7}"#,
        &["mu_B = viscosity_ratio·nu = 1.4 exceeds 0.3", "at nu = 0.2", "use nu <= 0.0428 for this ratio"],
    ),
    (r#"{"viscosity_ratio":5e-324}"#, &["parameter `viscosity_ratio` = 5e-324", "mu_B", "use viscosity_ratio >= "]),
    (r#"{"K1":1e300}"#, &["parameter `K1` = 1e300"]),
    (r#"{"G":1e-300}"#, &["too stiff", "`G`"]),
    (r#"{"G":1e300}"#, &["parameter `G` = 1e300"]),
    (r#"{"Re":1e300}"#, &["parameter `Re` = 1e300"]),
    (r#"{"wall_velocity":1e300}"#, &["parameter `wall_velocity` = 1e300"]),
    (r#"{"scene":"pipe","pressure_drop":1e300}"#, &["parameter `pressure_drop` = 1e300"]),
    (r#"{"scene":"pipe","offset_z":1e300}"#, &["parameter `offset_z` = 1e300"]),
    (r#"{"scene":"periodic","initial_velocity":[1e300,0,0]}"#, &["parameter `initial_velocity[0]` = 1e300"]),
    (r#"{"threads":100000}"#, &["parameter `threads` = 100000"]),
    (r#"{"mesh_level":4000000000}"#, &["parameter `mesh_level` = 4000000000 is out of range: allowed [1, 7]"]),
    (r#"{"membrane_law":"neo_hookean","G":0.1,"Ca":0.1}"#, &["keys `G` and `Ca` both fix the same quantity"]),
    (r#"{"membrane_law":"neo_hookean","K1":0.01}"#, &["`K1` sets the paper law's springs", "takes `Ca`"]),
    (r#"{"Ca":0.1}"#, &["`Ca` applies to `membrane_law`", "the paper law takes `G` or `K1`"]),
    (r#"{"membrane_law":"neo_hookean","skalak_C":2}"#, &["`skalak_C` applies to `membrane_law` = \"skalak\""]),
    (r#"{"scene":"periodic","shape":"sphere","membrane_law":"skalak"}"#, &["`Ca`, which needs a drive"]),
    (r#"{"membrane_law":"skalak","Ca":0}"#, &["parameter `Ca` = 0 is out of range: allowed (0, 1000000]"]),
    (r#"{"membrane_law":"skalak","skalak_C":-1}"#, &["parameter `skalak_C` = -1 is out of range"]),
    (r#"{"membrane_law":"neo_hookean","Ca":1e-6}"#, &["too stiff", "G_s = ", "raise `Ca`"]),
    (r#"{"membrane_law":"mooney_rivlin"}"#, &["key `membrane_law`: ", "unknown variant `mooney_rivlin`"]),
    (r#"{"mesh":"cube"}"#, &["key `mesh`: ", "unknown variant `cube`"]),
    (r#"{"bending":-0.1}"#, &["parameter `bending` = -0.1 is out of range: allowed [0, 1000]"]),
    (r#"{"bending":"stiff"}"#, &["key `bending`: ", "expected a number"]),
    (
        r#"{"bending":10}"#,
        &[
            "parameter `bending` = 10 is out of range: kappa_B = ",
            "explicit-coupling limit",
            "allowed [0, 3.074e0] here",
        ],
    ),
    (
        r#"{"domain":[18446744073709551615,8,8]}"#,
        &["parameter `domain[0]` = 18446744073709551615 is out of range: allowed [4, 4096]"],
    ),
];

#[test]
fn messages_name_the_key_and_the_reason() {
    for (json, words) in CASES {
        let e = error(json);
        assert_eq!(e.kind(), ErrorKind::InvalidInput, "{json}: {e}");
        for w in *words {
            assert!(e.message().contains(w), "{json}: message `{e}` lacks `{w}`");
        }
    }
}

/// The `nu` a refused `viscosity_ratio` suggests is accepted with that ratio, and is within
/// 1 % of the exact limit μ_B = ην = ν_max (three significant digits, rounded down).
#[test]
fn the_suggested_nu_for_a_viscosity_ratio_is_accepted() {
    for (scene, eta, nu_max) in [("shear", 5.0, 0.4), ("shear", 6.0, 0.4), ("pipe", 7.0, 0.3), ("shear", 10.0, 0.4)] {
        let json = format!(r#"{{"scene":"{scene}","viscosity_ratio":{eta}}}"#);
        let message = error(&json).to_string();
        let suggested: f64 = message
            .split("use nu <= ")
            .nth(1)
            .and_then(|t| t.split_whitespace().next())
            .and_then(|t| t.parse().ok())
            .unwrap_or_else(|| panic!("{json}: no suggested nu in {message}"));
        assert!(suggested * eta <= nu_max && suggested * eta > 0.99 * nu_max, "{json}: nu {suggested}");
        let ok = format!(r#"{{"scene":"{scene}","viscosity_ratio":{eta},"nu":{suggested}}}"#);
        let scene = Scene::resolve(SceneConfig::from_json(Some(&ok)).unwrap()).unwrap_or_else(|e| panic!("{ok}: {e}"));
        assert_eq!(scene.viscosity_ratio, eta);
    }
}

/// The largest `bending` a refusal names passes the pre-flight, and 1 % more does not.
#[test]
fn the_largest_bending_named_is_accepted() {
    let message = error(r#"{"bending":10}"#).to_string();
    let largest: f64 = message
        .split("allowed [0, ")
        .nth(1)
        .and_then(|t| t.split(']').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no largest bending in {message}"));
    let resolve = |b: f64| Scene::resolve(SceneConfig::from_json(Some(&format!(r#"{{"bending":{b}}}"#))).unwrap());
    let scene = resolve(0.999 * largest).unwrap_or_else(|e| panic!("{largest}: {e}"));
    assert!(scene.body().unwrap().bending_modulus > 0.0);
    let e = resolve(1.01 * largest).unwrap_err();
    assert!(e.message().contains("parameter `bending`"), "{e}");
}

#[test]
fn every_message_fits_in_256_bytes() {
    let long = "x".repeat(10_000);
    let mut scenes: Vec<String> = CASES.iter().map(|(j, _)| j.to_string()).collect();
    scenes.extend([
        format!(r#"{{"scene":"{long}"}}"#),
        format!(r#"{{"{long}":1}}"#),
        format!(r#"{{"radius":"{long}"}}"#),
        format!(r#"{{"precision":"{long}"}}"#),
        format!(r#"{{"radius":1{}}}"#, "0".repeat(400)),
        format!(r#"{{"nu":0.{}1}}"#, "0".repeat(400)),
        format!("[{long}]"),
        long.clone(),
    ]);
    for json in &scenes {
        let e = error(json);
        let head: String = json.chars().take(60).collect();
        assert!(e.message().len() <= MAX_MESSAGE_BYTES, "{head}: {} bytes: {e}", e.message().len());
        assert!(e.message().len() > 20, "{head}: {e}");
    }
    // The long key and the long value are clipped, not the reason.
    let e = error(&format!(r#"{{"{long}":1}}"#));
    assert!(e.message().contains("unknown field `xxxx") && e.message().contains("docs/scenes.md"), "{e}");
    let e = error(&format!(r#"{{"radius":"{long}"}}"#));
    assert!(e.message().contains("key `radius`") && e.message().contains("expected a number"), "{e}");
}

#[test]
fn no_text_is_the_embedded_default_and_an_empty_object_takes_every_default() {
    let default = Scene::resolve(SceneConfig::from_json(None).unwrap()).unwrap();
    let empty_object = Scene::resolve(SceneConfig::from_json(Some("{}")).unwrap()).unwrap();
    let embedded =
        Scene::resolve(SceneConfig::from_json(Some(capsule_lbm::config::EMBEDDED_DEFAULT)).unwrap()).unwrap();
    assert_eq!(default, embedded);
    assert_eq!(empty_object.config, SceneConfig::default());
    assert_eq!(SceneConfig::from_json(Some(" {\"radius\": 6}\n")).unwrap().radius, Some(6.0));
}

#[test]
fn input_messages_print_numbers_short_and_no_infinite_bound() {
    let shear = r#"{"scene":"shear","shape":"none","domain":[8,4,16],"wall_velocity":0.01,"nu":0.1,"threads":1}"#;
    let mut s = capsule_lbm::Simulation::from_json(Some(shear)).unwrap();
    let e = s.set_wall_velocity(1e300).unwrap_err();
    assert_eq!(e.message(), "parameter `wall_velocity` = 1e300 is out of range: finite, |ratio| ≤ 15 (|u_w| ≤ 0.15)");
    let e = s.set_pressure_drop(-1e300).unwrap_err();
    assert_eq!(e.message(), "parameter `pressure_drop` = -1e300 is out of range: finite, |ratio| ≤ 1000000");
    let e = s.advance(-1e-300).unwrap_err();
    assert_eq!(e.message(), "parameter `dt` = -1e-300 is out of range: finite and ≥ 0");
    let pipe = r#"{"scene":"pipe","shape":"none","domain":[8,8,8],"threads":1}"#;
    let mut p = capsule_lbm::Simulation::from_json(Some(pipe)).unwrap();
    let e = p.set_wall_velocity(f64::NAN).unwrap_err();
    assert_eq!(e.message(), "parameter `wall_velocity` = NaN is out of range: finite");
}

#[test]
fn a_radius_too_large_for_the_default_domain_is_named_not_the_domain() {
    let e = error(r#"{"radius": 4096}"#);
    assert_eq!(
        e.message(),
        "parameter `radius` = 4096 is out of range: the default domain 40960 × 20480 × 40960 (10R long) passes 4096 per axis: give `domain`, or `radius` ≤ 409"
    );
    let e = error(r#"{"scene": "pipe", "radius": 600}"#);
    assert!(e.message().starts_with("parameter `radius` = 600") && e.message().contains("`radius` ≤ 512"), "{e}");
    // With a domain given, the domain's own axes are checked by name.
    let e = error(r#"{"radius": 4096, "domain": [5000, 40, 40]}"#);
    assert!(e.message().starts_with("parameter `domain[0]` = 5000"), "{e}");
}
