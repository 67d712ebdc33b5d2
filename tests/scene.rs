//! Scenes: stage counts (only what a scene calls for), malformed scenes, the example scenes,
//! q24 against q8, pixel values against an independent f64 computation, and (in
//! `scene/degenerate.rs`) degenerate lights and weights.

use glint::datapath::{Config, Pipeline};
use glint::scene::{render, MaterialCounts, Render, Scene};
use std::path::Path;
use std::process::Command;

mod common;

fn scene(json: &str, cfg: Option<&str>) -> Scene {
    let ov = cfg.map(|c| Config::preset(c).unwrap());
    Scene::from_json(json, "test", Path::new("."), ov.as_ref()).unwrap()
}

fn run(json: &str) -> Render {
    render(&scene(json, None), &|_| {}).unwrap()
}

fn mat<'a>(r: &'a Render, name: &str) -> &'a MaterialCounts {
    r.materials.iter().find(|m| m.name == name).unwrap()
}

const CAMERA: &str = r#""camera": {"position": [0, 0, 8], "target": [0, 0, 0], "fov": 40,
    "width": 96, "height": 64}, "shadows": false,
  "lights": [{"type": "directional", "direction": [-0.3, -0.4, -1], "intensity": [1, 1, 1]},
             {"type": "point", "position": [2, 3, 6], "intensity": [20, 20, 20]}]"#;

/// A scene with the given extra materials and objects after a Phong sphere on the left.
fn with(materials: &str, objects: &str) -> String {
    format!(
        r#"{{{CAMERA},
  "materials": [{{"name": "p", "model": "phong", "n": 64, "ks": [1, 1, 1]}}{materials}],
  "objects": [{{"type": "sphere", "center": [-1.5, 0, 0], "radius": 1, "material": "p"}}{objects}]}}"#
    )
}

#[test]
fn phong_only_evaluates_no_h_and_no_nl_and_blinn_adds_exactly_its_h() {
    let a = run(&with("", ""));
    let ta = a.total();
    let p = mat(&a, "p");
    assert!(p.samples > 100, "{p:?}");
    assert_eq!((ta.h, ta.nl_input, ta.nl), (0, 0, 0), "{ta:?}");
    assert_eq!(ta.r, p.samples);
    assert!(!p.pipeline.iter().any(|s| s == "nl"), "{:?}", p.pipeline);
    // Every sample goes through sub/mul/clamp; the squarings only for the unclamped ones.
    assert_eq!(ta.sub, p.samples);
    assert!(ta.clamped > 0 && ta.sq1 + ta.clamped == ta.sub, "{ta:?}");

    let b = run(&with(
        r#", {"name": "b", "model": "blinn-phong", "n": 64, "ks": [1, 1, 1]}"#,
        r#", {"type": "sphere", "center": [1.5, 0, 0], "radius": 1, "material": "b"}"#,
    ));
    let tb = b.total();
    let bl = mat(&b, "b");
    assert!(bl.samples > 100, "{bl:?}");
    // The Phong material is untouched; the Blinn one adds exactly its samples' H and no R.
    assert_eq!(mat(&b, "p"), p);
    assert_eq!(tb.h - ta.h, bl.samples);
    assert_eq!(tb.r, ta.r);
    assert_eq!((tb.nl_input, tb.nl), (0, 0));

    let c = run(&with(
        r#", {"name": "m", "model": "phong-modified", "n": 64, "ks": [1, 1, 1]}"#,
        r#", {"type": "sphere", "center": [1.5, 0, 0], "radius": 1, "material": "m"}"#,
    ));
    let tc = c.total();
    let m = mat(&c, "m");
    assert!(m.pipeline.iter().any(|s| s == "nl"), "{:?}", m.pipeline);
    assert_eq!(tc.h, 0);
    assert_eq!(tc.r - ta.r, m.samples);
    // N·L is quantized and multiplied once for every sample that reaches the squarings.
    assert!(m.stages.sq4 > 0);
    assert_eq!(tc.nl_input, m.stages.sq4);
    assert_eq!(tc.nl, m.stages.sq4);
}

#[test]
fn zero_ks_evaluates_nothing_and_zero_channels_are_skipped() {
    let r = run(&with(
        r#", {"name": "dull", "model": "blinn-phong", "n": 64, "ks": [0, 0, 0], "kd": [1, 1, 1]},
            {"name": "rb", "model": "phong", "n": 64, "ks": [1, 0, 0.5]}"#,
        r#", {"type": "sphere", "center": [1.5, 1, 0], "radius": 0.8, "material": "dull"},
            {"type": "sphere", "center": [1.5, -1.2, 0], "radius": 0.8, "material": "rb"}"#,
    ));
    let d = mat(&r, "dull");
    assert!(d.pixels > 0);
    assert_eq!(d.samples, 0);
    assert_eq!(d.stages, Default::default());
    let rb = mat(&r, "rb");
    assert!(rb.stages.sq4 > 0);
    assert_eq!(rb.stages.ks, 2 * rb.stages.sq4);
    let p = mat(&r, "p");
    assert_eq!(r.total().ks, 3 * p.stages.sq4 + 2 * rb.stages.sq4);
}

/// Exit status and stderr of the binary.
fn glint(args: &[&str]) -> (i32, String) {
    let (code, _, err) = common::glint(args);
    (code, err)
}

#[test]
fn malformed_scenes_give_one_line_with_position_and_write_nothing() {
    let good = with("", "");
    let cases = [
        (
            good.replace("\"radius\": 1,", "\"radius\": 1, \"colour\": 3,"),
            "unknown field",
        ),
        (good.replace("\"n\": 64", "\"n\": 2000"), "n = 2000"),
        (good.replace("\"fov\": 40", "\"fov\": 180"), "fov"),
        (
            good.replace("\"width\": 96", "\"width\": 0"),
            "resolution 0",
        ),
        (
            good.replace("\"ks\": [1, 1, 1]", "\"ks\": [1, -0.5, 1]"),
            "colour",
        ),
        // Found after parsing: still with the position of the offending text.
        (
            good.replace("\"material\": \"p\"", "\"material\": \"nope\""),
            "unknown material 'nope'",
        ),
        (
            with(
                r#", {"name": "p", "model": "blinn-phong", "n": 64, "ks": [1, 1, 1]}"#,
                "",
            ),
            "defined twice",
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    for (i, (text, want)) in cases.iter().enumerate() {
        assert_ne!(text, &good, "case {i} did not change the scene");
        let path = dir.path().join(format!("bad{i}.json"));
        std::fs::write(&path, text).unwrap();
        let (code, err) = glint(&[
            "render",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "case {i}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "case {i}: {err}");
        assert!(err.contains(want), "case {i}: {err}");
        assert!(
            err.contains(" line ") && err.contains(" column "),
            "case {i}: {err}"
        );
        assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0, "case {i}");
    }
    // An out dir that does not exist is not created either.
    let path = dir.path().join("bad0.json");
    let fresh = dir.path().join("fresh");
    let (code, _) = glint(&[
        "render",
        path.to_str().unwrap(),
        "--out",
        fresh.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(!fresh.exists());
}

fn decode(path: &Path) -> (u32, u32) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    (info.width, info.height)
}

#[test]
fn every_example_scene_renders_four_pngs_and_stats() {
    let dir = tempfile::tempdir().unwrap();
    let mut seen = 0;
    for e in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenes")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "json") {
            continue;
        }
        seen += 1;
        let out = dir.path().join(p.file_stem().unwrap());
        let (code, err) = glint(&[
            "render",
            p.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(code, 0, "{}: {err}", p.display());
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("stats.json")).unwrap())
                .unwrap();
        let (w, h) = (
            s["width"].as_u64().unwrap() as u32,
            s["height"].as_u64().unwrap() as u32,
        );
        for name in ["reference.png", "cs16.png", "fixed.png"] {
            assert_eq!(decode(&out.join(name)), (w, h), "{}", p.display());
        }
        let (ew, eh) = decode(&out.join("error.png"));
        assert!(ew == w && eh > h, "error.png has its colour bar below");
        assert!(!s["materials"].as_array().unwrap().is_empty());
        assert!(s["fixed_vs_cs16"]["R"]["max"].is_number());
        assert!(std::fs::read_dir(&out).unwrap().all(|f| !f
            .unwrap()
            .path()
            .to_string_lossy()
            .ends_with(".tmp")));
    }
    assert!(seen >= 3, "only {seen} example scenes");
}

fn err_vs_cs16(r: &Render) -> (f64, f64) {
    let (mut max, mut sum) = (0.0f64, 0.0);
    for (a, b) in r.fixed.iter().zip(&r.cs16) {
        for c in 0..3 {
            let e = (a[c] - b[c]).abs();
            max = max.max(e);
            sum += e;
        }
    }
    (max, sum / r.fixed.len() as f64)
}

#[test]
fn q24_is_closer_to_cs16_than_q8() {
    let json = with(
        r#", {"name": "b", "model": "blinn-phong-modified", "n": 400, "ks": [1, 0.5, 0.25]}"#,
        r#", {"type": "sphere", "center": [1.5, 0, 0], "radius": 1, "material": "b"}"#,
    );
    let e8 = err_vs_cs16(&render(&scene(&json, Some("q8")), &|_| {}).unwrap());
    let e24 = err_vs_cs16(&render(&scene(&json, Some("q24")), &|_| {}).unwrap());
    assert!(e8.0 > 0.0);
    assert!(e24.0 < e8.0 / 100.0, "max: q24 {} q8 {}", e24.0, e8.0);
    assert!(e24.1 < e8.1 / 100.0, "mean: q24 {} q8 {}", e24.1, e8.1);
}

/// A plane z = 0 facing a camera on the +z axis, lit head-on: for the ray through pixel
/// (i, j), V is minus the ray direction, N = L = +z, so R·V = V_z and N·H = cos(θ/2) with θ
/// the angle between V and L. Computed here from the camera definition (vertical fov, rays
/// through pixel centres, row 0 at the top).
#[test]
fn pixel_values_match_an_independent_f64_computation() {
    let (w, h, fov, n) = (9usize, 7usize, 30.0f64, 256.0f64);
    let (ks, e) = ([1.0, 0.5, 0.25], [2.0, 2.0, 4.0]);
    let json = format!(
        r#"{{"camera": {{"position": [0, 0, 3], "target": [0, 0, 0], "fov": {fov},
            "width": {w}, "height": {h}}},
          "config": "q24",
          "lights": [{{"type": "directional", "direction": [0, 0, -1], "intensity": {e:?}}}],
          "materials": [{{"name": "p", "model": "phong", "n": {n}, "ks": {ks:?}}},
                        {{"name": "b", "model": "blinn-phong", "n": {n}, "ks": {ks:?}}}],
          "objects": [{{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "material": "MAT"}}]}}"#
    );
    let pi = std::f64::consts::PI;
    for (m, blinn) in [("p", false), ("b", true)] {
        let r = run(&json.replace("MAT", m));
        // The paper's coefficients: 1.063n/(2π) for Phong, (1.068n + 0.96)/(8π) for Blinn-Phong.
        let coef = if blinn {
            (1.068 * n + 0.96) / (8.0 * pi)
        } else {
            1.063 * n / (2.0 * pi)
        };
        let t = (fov.to_radians() / 2.0).tan();
        for j in 0..h {
            for i in 0..w {
                let u = ((i as f64 + 0.5) / w as f64 * 2.0 - 1.0) * t * (w as f64 / h as f64);
                let v = (1.0 - (j as f64 + 0.5) / h as f64 * 2.0) * t;
                let vz = 1.0 / (1.0 + u * u + v * v).sqrt();
                let x = if blinn { ((1.0 + vz) / 2.0).sqrt() } else { vz };
                let base = (1.0 - n / 16.0 * (1.0 - x)).max(0.0);
                let k = j * w + i;
                for c in 0..3 {
                    let s = ks[c] * e[c] * coef;
                    let want_ref = s * x.powf(n);
                    let want_cs = s * base.powi(16);
                    let got = (r.reference[k][c], r.cs16[k][c], r.fixed[k][c]);
                    assert!(
                        (got.0 - want_ref).abs() <= 1e-9 * s,
                        "{m} ({i},{j}) {c}: {got:?}"
                    );
                    assert!(
                        (got.1 - want_cs).abs() <= 1e-9 * s,
                        "{m} ({i},{j}) {c}: {got:?}"
                    );
                    // q24 (trunc) loses at most a few units in the 2^-20 place of the lobe.
                    assert!(
                        (got.2 - want_cs).abs() <= 1e-5 * s,
                        "{m} ({i},{j}) {c}: {got:?}"
                    );
                }
            }
        }
        // The centre pixel looks straight down the axis: x = 1, the lobe is exactly 1.0 and
        // the output is the datapath's coefficient product, weighted per channel as documented
        // (w quantized to 24 fraction bits, product rounded half-even back to 24 bits).
        let mut cfg = Config::preset("q24").unwrap();
        cfg.model = if blinn {
            glint::reference::Model::BlinnPhong
        } else {
            glint::reference::Model::Phong
        };
        let p = Pipeline::new(&cfg).unwrap();
        let out = p.eval(1 << 24, n as u16, None).unwrap().out;
        let centre = (h / 2) * w + w / 2;
        for c in 0..3 {
            let wq = (ks[c] * e[c] * (1u64 << 24) as f64).round() as u128;
            let prod = out * wq;
            let half = 1u128 << 23;
            let (q, rem) = (prod >> 24, prod & ((1 << 24) - 1));
            let y = q + u128::from(rem > half || (rem == half && q & 1 == 1));
            assert_eq!(
                r.fixed[centre][c],
                y as f64 / (1u64 << 24) as f64,
                "{m} {c}"
            );
        }
    }
}

#[test]
fn config_files_are_relative_to_the_scene_and_their_errors_name_them() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("scenes");
    std::fs::create_dir(&sub).unwrap();
    let cfg = r#"{"name": "f10", "model": "phong", "input": {"frac": 10}, "mul": {"frac": 10},
        "square": [{"frac": 10}, {"frac": 10}, {"frac": 10}, {"frac": 10}]}"#;
    std::fs::write(sub.join("c.json"), cfg).unwrap();
    let text = with("", "").replacen("\"camera\"", "\"config\": \"c.json\", \"camera\"", 1);
    let scene = sub.join("s.json");
    std::fs::write(&scene, &text).unwrap();
    let out = dir.path().join("out");
    // Run from another folder: the path must resolve against the scene's folder.
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .current_dir(dir.path())
        .args(["render", "scenes/s.json", "--out", "out", "--quiet"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("stats.json")).unwrap()).unwrap();
    // No coef_mul in that config: the pipeline ends at sq4.
    let stages = s["materials"][0]["pipeline"].as_array().unwrap();
    assert_eq!(stages.last().unwrap(), "sq4");
    std::fs::write(
        sub.join("c.json"),
        cfg.replace("\"frac\": 10}, \"mul\"", "\"frac\": 99}, \"mul\""),
    )
    .unwrap();
    let out2 = dir.path().join("out2");
    let (code, err) = glint(&[
        "render",
        scene.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("c.json") && err.contains("line 1"), "{err}");
    assert!(!out2.exists());
}

/// The files of an output folder, stats.json without its `seconds` line.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let name = e.file_name().into_string().unwrap();
            let mut bytes = std::fs::read(e.path()).unwrap();
            if name == "stats.json" {
                let t = String::from_utf8(bytes).unwrap();
                let kept: Vec<&str> = t.lines().filter(|l| !l.contains("\"seconds\"")).collect();
                bytes = kept.join("\n").into_bytes();
            }
            (name, bytes)
        })
        .collect();
    v.sort();
    v
}

#[test]
fn streamed_render_writes_the_bytes_of_the_whole_image_outputs() {
    use glint::scene::{outputs_scaled, render_to, ErrorScale, BAND_PIXELS};
    let base = with(
        r#", {"name": "b", "model": "blinn-phong", "n": 300, "ks": [0.2, 1, 0.5], "kd": [0.1, 0.2, 0.3]}"#,
        r#", {"type": "sphere", "center": [1.5, 0, 0], "radius": 1, "material": "b"}"#,
    );
    let dir = tempfile::tempdir().unwrap();
    // sizes: 1×1, tiny, bands of several rows with a short last band (700 wide: 374 rows a
    // band; 8192 wide: 32 rows)
    let wide = 8192;
    assert_eq!(BAND_PIXELS / wide, 32);
    let cases = [
        (1, 1, "auto", None),
        (5, 3, "auto", Some(2.0)),
        (700, 801, "auto", None),
        (700, 801, "linear", None),
        (333, 1000, "log", Some(0.5)),
        (wide, 33, "auto", None),
    ];
    for (k, &(w, h, scale, exposure)) in cases.iter().enumerate() {
        let mut json = base.replace(
            "\"width\": 96, \"height\": 64",
            &format!("\"width\": {w}, \"height\": {h}"),
        );
        if let Some(e) = exposure {
            json = json.replacen("\"camera\"", &format!("\"exposure\": {e}, \"camera\""), 1);
        }
        let s = scene(&json, None);
        let es = ErrorScale::parse(scale).unwrap();
        let whole = dir.path().join(format!("whole{k}"));
        let r = render(&s, &|_| {}).unwrap();
        outputs_scaled(&r, s.file.exposure, "t", 0.0, es)
            .write(&whole)
            .unwrap();
        let streamed = dir.path().join(format!("streamed{k}"));
        let rows = std::sync::atomic::AtomicU64::new(0);
        let st = render_to(&s, &streamed, "t", es, &|n| {
            rows.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
        })
        .unwrap();
        assert_eq!(rows.into_inner(), 2 * h as u64, "two passes");
        assert_eq!(st.materials, r.materials);
        let (a, b) = (files(&whole), files(&streamed));
        assert_eq!(
            a.len(),
            6,
            "{:?}",
            a.iter().map(|f| &f.0).collect::<Vec<_>>()
        );
        for (fa, fb) in a.iter().zip(&b) {
            assert_eq!(fa.0, fb.0);
            assert!(fa.1 == fb.1, "{w}x{h} {scale}: {} differs", fa.0);
        }
        assert_eq!(a.len(), b.len());
    }
}

#[test]
fn stats_and_index_html_name_each_objects_material_where_it_is_seen() {
    // p: a sphere on the left, b: one on the right (camera at z = 8, 96×64, fov 40)
    let json = with(
        r#", {"name": "b", "model": "blinn-phong", "n": 64, "ks": [1, 1, 1]}"#,
        r#", {"type": "sphere", "center": [1.5, 0, 0], "radius": 1, "material": "b"}"#,
    );
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.json");
    std::fs::write(&scene, &json).unwrap();
    let out = dir.path().join("out");
    let (code, err) = glint(&[
        "render",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let st: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("stats.json")).unwrap()).unwrap();
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    // the pixel column of a centre at (cx, 0, 0): the camera's projection, computed here
    let th = 20f64.to_radians().tan();
    let column = |cx: f64| ((cx / 8.0) / (th * 1.5) + 1.0) * 48.0 - 0.5;
    for (i, (name, cx)) in [("p", -1.5), ("b", 1.5)].into_iter().enumerate() {
        let o = &st["objects"][i];
        assert_eq!(o["material"], name);
        assert_eq!(o["type"], "sphere");
        let b: Vec<f64> = o["bbox"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let c = column(cx);
        assert!(
            b[0] < c && c < b[2] && b[1] < 31.5 && 31.5 < b[3],
            "{name}: {b:?} vs column {c}"
        );
        // left sphere entirely in the left half, right one in the right half
        assert!(if i == 0 { b[2] < 48.0 } else { b[0] > 48.0 }, "{b:?}");
        // the material's pixels are its object's, as counted by the renderer
        assert_eq!(o["pixels"], st["materials"][i]["pixels"]);
        assert_eq!(st["material_errors"][i]["material"], name);
        assert_eq!(st["material_errors"][i]["pixels"], o["pixels"]);
        // drawn over the maps: the box and the label
        let rect = format!(
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"",
            b[0],
            b[1],
            b[2] - b[0] + 1.0,
            b[3] - b[1] + 1.0
        );
        assert_eq!(
            html.matches(&rect).count(),
            2,
            "{rect} on fixed.png and error.png"
        );
        assert_eq!(
            html.matches(&format!(">{name} (objects[{i}])</text>"))
                .count(),
            2
        );
    }
    // the largest per-material error is the map's scale
    let m = (0..2)
        .map(|i| st["material_errors"][i]["error_max"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert_eq!(m, st["error_scale"].as_f64().unwrap());
    assert!(html.contains("src=\"error.png\"") && html.contains("src=\"fixed.png\""));
}

#[path = "scene/degenerate.rs"]
mod degenerate;
