//! Degenerate lights and cameras: point lights on a surface are refused with their JSON
//! path, other extreme placements render finite values, and a weight too large for the
//! fixed-point image's product is refused with its material and pixel.

use super::*;
/// A 65×65 view of a unit sphere at the origin from (0, 0, 4) (the middle pixel's ray hits
/// (0, 0, 1) exactly) above the plane y = -1, lit by `lights`.
fn degenerate(lights: &str, camera: &str) -> String {
    format!(
        r#"{{"camera": {{"position": {camera}, "target": [0, 0, 0], "fov": 40, "width": 65, "height": 65}},
  "lights": [{{"type": "directional", "direction": [0, -1, -1], "intensity": [1, 1, 1]}}, {lights}],
  "materials": [{{"name": "m", "model": "phong", "n": 64, "ks": [1, 1, 1], "kd": [0.5, 0.5, 0.5]}}],
  "objects": [{{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}},
              {{"type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "m"}}]}}"#
    )
}

#[test]
fn point_lights_on_a_surface_are_refused_with_their_path() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("[0, 0, 1]", "objects[0] (a sphere; distance 0e0"), // on the sphere, seen exactly
        ("[0.6, 0.8, 0]", "objects[0] (a sphere"),           // on it, |p| = 1 exactly
        ("[0, 0, 1.0000000001]", "objects[0] (a sphere"),    // 1e-10 off it
        ("[5, -1, 3]", "objects[1] (a plane; distance 0e0"), // on the plane
        ("[5, -0.9999999999, 3]", "objects[1] (a plane"),    // 1e-10 above it
    ];
    for (k, (pos, what)) in cases.iter().enumerate() {
        let json = degenerate(
            &format!(r#"{{"type": "point", "position": {pos}, "intensity": [1, 1, 1]}}"#),
            "[0, 0, 4]",
        );
        let scene = dir.path().join(format!("s{k}.json"));
        std::fs::write(&scene, json).unwrap();
        let out = dir.path().join(format!("out{k}"));
        let (code, err) = glint(&[
            "render",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{pos}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(
            err.contains("lights[1].position") && err.contains(what) && err.contains(">= 1e-6"),
            "{pos}: {err}"
        );
        assert!(!out.exists());
    }
}

/// Every linear value of a render and every error statistic is finite.
fn assert_finite(r: &Render, what: &str) {
    for img in [&r.diffuse, &r.reference, &r.cs16, &r.fixed] {
        assert!(img.iter().flatten().all(|v| v.is_finite()), "{what}");
    }
    let st = glint::scene::outputs(r, None, what, 0.0).stats;
    assert!(
        st.exposure.is_finite() && st.error_scale.is_finite(),
        "{what}"
    );
    for c in [
        st.fixed_vs_cs16,
        st.fixed_vs_reference,
        st.cs16_vs_reference,
    ] {
        for ch in [c.r, c.g, c.b] {
            assert!(ch.max.is_finite() && ch.mean.is_finite(), "{what}: {ch:?}");
            assert!(ch.psnr.is_none_or(f64::is_finite), "{what}: {ch:?}");
        }
    }
}

#[test]
fn other_degenerate_placements_render_finite() {
    let point =
        |p: &str, i: &str| format!(r#"{{"type": "point", "position": {p}, "intensity": {i}}}"#);
    let cases = [
        // a point light at the eye (a headlight: L = V everywhere)
        (
            point("[0, 0, 4]", "[1, 1, 1]"),
            "[0, 0, 4]",
            "light at the camera",
        ),
        // just beyond the least distance from the sphere, as bright as allowed
        (
            point("[0, 0, 1.000002]", "[1e6, 1e6, 1e6]"),
            "[0, 0, 4]",
            "light 2e-6 off the sphere",
        ),
        // inside the sphere (every point of its surface faces away)
        (
            point("[0, 0, 0.5]", "[1, 1, 1]"),
            "[0, 0, 4]",
            "light inside the sphere",
        ),
        // the camera in the plane (seen edge-on)
        (
            point("[0, 2, 4]", "[1, 1, 1]"),
            "[0, -1, 4]",
            "camera in the plane",
        ),
    ];
    for (light, camera, what) in cases {
        let r = run(&degenerate(&light, camera));
        assert_finite(&r, what);
        assert!(r.materials[0].pixels > 0, "{what}");
    }
}

#[test]
fn a_weight_too_large_for_the_fixed_image_is_one_line_not_a_wrapped_product() {
    // 2e-6 off the sphere at the brightest intensity: w ≈ 1e6 / (2e-6)² = 2.5e17 ≈ 2^58, so
    // at 48 output bits the weight's code alone is ≈ 2^106 and its product with an output of
    // ≈ 2^48 or more cannot fit 128 bits; at 16 bits it fits (other_degenerate_placements…).
    let dir = tempfile::tempdir().unwrap();
    let json = degenerate(
        r#"{"type": "point", "position": [0, 0, 1.000002], "intensity": [1e6, 1e6, 1e6]}"#,
        "[0, 0, 4]",
    );
    let scene = dir.path().join("s.json");
    std::fs::write(&scene, json).unwrap();
    let out = dir.path().join("out");
    let (code, err) = glint(&[
        "render",
        scene.to_str().unwrap(),
        "--config",
        "q48",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("material 'm' at pixel (") && err.contains("128-bit") && err.contains("48"),
        "{err}"
    );
    assert!(!out.exists());
    // the checked weighting against a plain exact product where it fits
    for (o, w, f) in [(128u128, 0.25, 8u32), (3, 1.5, 1), ((1 << 50) - 1, 1e6, 40)] {
        let c = (w * f64::from(f).exp2()).round_ties_even() as u128;
        let p = o * c;
        let (q, r, h) = (p >> f, p & ((1 << f) - 1), 1u128 << (f - 1));
        let want = q + u128::from(r > h || (r == h && q & 1 == 1));
        assert_eq!(
            glint::scene::checked_weight_channel(o, w, f),
            Some(want),
            "{o} {w} {f}"
        );
    }
    assert_eq!(
        glint::scene::checked_weight_channel(1 << 60, 1e25, 48),
        None
    );
    assert_eq!(glint::scene::checked_weight_channel(1, 1e40, 48), None);
}
