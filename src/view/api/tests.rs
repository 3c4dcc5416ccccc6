use super::*;
use crate::data::format::{write_samples, Format};
use crate::data::synth::{synthesize, Pattern, SynthOptions};

fn ggx(params: Value) -> Value {
    json!({ "model": "ggx", "params": params })
}

fn app_in(dir: &Path, specs: &[String]) -> App {
    App::new(dir, specs).unwrap()
}

fn ok(app: &App, req: &Request) -> Value {
    let r = app.handle(req);
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    r.value()
}

/// The status and the one-line message of a refused request.
fn refused(app: &App, req: &Request) -> (u16, String) {
    let r = app.handle(req);
    assert_eq!(r.content_type, "application/json");
    let m = r.value()["error"].as_str().unwrap_or_default().to_string();
    assert!(!m.is_empty() && !m.contains('\n'), "{m:?}");
    (r.status, m)
}

/// A synthetic measurement of `ggx alpha=0.3` written as a sample file in `dir`.
fn samples_file(dir: &Path, name: &str) -> PathBuf {
    let model = parse_model_spec("ggx alpha=0.3 kd=0.1 ks=0.5").unwrap();
    let set = synthesize(
        model.as_ref(),
        &SynthOptions {
            pattern: Pattern::Uniform,
            count: Some(3000),
            ..SynthOptions::default()
        },
    )
    .unwrap();
    let path = dir.join(name);
    write_samples(&path, &set, Format::Json).unwrap();
    path
}

#[test]
fn the_page_and_its_assets_are_served() {
    let dir = tempfile::tempdir().unwrap();
    let app = app_in(dir.path(), &[]);
    for (url, kind) in [
        ("/", "text/html"),
        ("/app.js", "text/javascript"),
        ("/app.css", "text/css"),
    ] {
        let r = app.handle(&Request::get(url));
        assert_eq!(r.status, 200, "{url}");
        assert!(
            r.content_type.starts_with(kind),
            "{url}: {}",
            r.content_type
        );
    }
}

#[test]
fn models_list_every_variant_with_its_parameter_specs() {
    let dir = tempfile::tempdir().unwrap();
    let v = ok(&app_in(dir.path(), &[]), &Request::get("/api/models"));
    let models = v["models"].as_array().unwrap();
    assert_eq!(models.len(), registry::names().len());
    let ggx = models.iter().find(|m| m["model"] == "ggx").unwrap();
    let iso = ggx["variants"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["isotropic"] == true)
        .unwrap();
    let names: Vec<&str> = iso["params"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    let want: Vec<&str> = registry::build_default("ggx", iso["name"].as_str())
        .unwrap()
        .param_specs()
        .iter()
        .map(|s| s.name)
        .collect();
    assert_eq!(names, want);
    assert!(ggx["variants"][0]["params"]
        .as_array()
        .unwrap()
        .iter()
        .any(|p| p["scale"] == "log"));
}

#[test]
fn polar_curves_are_the_model_at_the_directions_they_list() {
    let dir = tempfile::tempdir().unwrap();
    let app = app_in(dir.path(), &[]);
    // docs/models.md point P1: GGX α = 0.3 at the mirror pair of θi = 30°.
    let v = ok(
        &app,
        &Request::post(
            "/api/polar",
            &json!({ "brdf": ggx(json!({"alpha": 0.3})), "theta_i": 30.0 }),
        ),
    );
    let t = v["theta_o"].as_array().unwrap();
    let k = t.iter().position(|x| x.as_f64() == Some(30.0)).unwrap();
    let f = v["planes"]["incidence"]["rgb"][k][0].as_f64().unwrap();
    assert!((f - 1.16163).abs() < 1e-5, "{f}");
    // Anisotropic, at an azimuth: every value is eval(wi, wo) of the listed wo, in both planes.
    let params = json!({"alpha_x": 0.5, "alpha_y": 0.1, "kd": [0.2, 0.1, 0.05]});
    let model = build_descriptor(&ggx(params.clone())).unwrap();
    for q in ["fr", "fr-cos"] {
        let v = ok(
            &app,
            &Request::post(
                "/api/polar",
                &json!({ "brdf": ggx(params.clone()), "theta_i": 40.0, "phi_i": 37.0, "quantity": q }),
            ),
        );
        let wi = spherical_direction(40f64.to_radians(), 37f64.to_radians());
        for plane in ["incidence", "perpendicular"] {
            let p = &v["planes"][plane];
            let wo = p["wo"].as_array().unwrap();
            assert_eq!(wo.len(), v["theta_o"].as_array().unwrap().len());
            for (o, rgb) in wo.iter().zip(p["rgb"].as_array().unwrap()) {
                let o = DVec3::new(
                    o[0].as_f64().unwrap(),
                    o[1].as_f64().unwrap(),
                    o[2].as_f64().unwrap(),
                );
                let mut want = model.eval(wi, o);
                if q == "fr-cos" {
                    want *= o.z.max(0.0);
                }
                for c in 0..3 {
                    assert!(
                        (rgb[c].as_f64().unwrap() - want[c]).abs()
                            <= 1e-12 * want[c].abs().max(1.0)
                    );
                }
            }
        }
        // The perpendicular plane is at right angles to the incidence plane through the normal.
        let a = &v["planes"]["incidence"]["wo"][0];
        let b = &v["planes"]["perpendicular"]["wo"][0];
        let dot: f64 = (0..3)
            .map(|c| a[c].as_f64().unwrap() * b[c].as_f64().unwrap())
            .sum();
        assert!(dot.abs() < 1e-12);
    }
}

#[test]
fn slice_and_albedo_of_lambert_are_its_constants() {
    let dir = tempfile::tempdir().unwrap();
    let app = app_in(dir.path(), &[]);
    let lambert = json!({ "model": "lambert", "params": { "kd": 0.5 } });
    let v = ok(
        &app,
        &Request::post("/api/slice", &json!({ "brdf": lambert, "resolution": 16 })),
    );
    let values = v["values"].as_array().unwrap();
    assert_eq!(values.len(), 256);
    let below = v["below_horizon"].as_array().unwrap();
    for (x, b) in values.iter().zip(below) {
        if b == false {
            assert!((x.as_f64().unwrap() - 0.5 / std::f64::consts::PI).abs() < 1e-12);
        }
    }
    let v = ok(
        &app,
        &Request::post("/api/albedo", &json!({ "brdf": lambert, "samples": 256 })),
    );
    for a in v["lum"].as_array().unwrap() {
        assert!((a.as_f64().unwrap() - 0.5).abs() < 1e-9, "{a}");
    }
}

#[test]
fn bad_requests_get_one_line_4xx_errors() {
    let dir = tempfile::tempdir().unwrap();
    let app = app_in(dir.path(), &[]);
    let raw = |method: &str, url: &str, body: &[u8]| Request {
        method: method.into(),
        url: url.into(),
        body: body.to_vec(),
    };
    let cases: Vec<(Request, u16, &str)> = vec![
        (raw("POST", "/api/polar", b"{not json"), 400, "not JSON"),
        (raw("POST", "/api/polar", b"[1]"), 400, "JSON object"),
        (Request::post("/api/polar", &json!({})), 400, "brdf"),
        (
            Request::post("/api/polar", &json!({"brdf": {"model": "nope"}})),
            400,
            "nope",
        ),
        (
            Request::post("/api/polar", &json!({"brdf": ggx(json!({"alpha": -1.0}))})),
            400,
            "alpha",
        ),
        (
            Request::post("/api/polar", &json!({"brdf": ggx(json!({"beta": 1.0}))})),
            400,
            "beta",
        ),
        (
            Request::post("/api/polar", &json!({"brdf": ggx(json!({"alpha": "x"}))})),
            400,
            "brdf.params.alpha",
        ),
        (
            Request::post(
                "/api/polar",
                &json!({"brdf": ggx(json!({})), "theta_i": 95.0}),
            ),
            400,
            "theta_i",
        ),
        (
            Request::post("/api/polar", &json!({"brdf": ggx(json!({})), "steps": 1})),
            400,
            "steps",
        ),
        (
            Request::post(
                "/api/polar",
                &json!({"brdf": ggx(json!({})), "quantity": "x"}),
            ),
            400,
            "quantity",
        ),
        (
            Request::post(
                "/api/slice",
                &json!({"brdf": ggx(json!({})), "resolution": 100000}),
            ),
            400,
            "resolution",
        ),
        (
            Request::post(
                "/api/export",
                &json!({"brdf": ggx(json!({})), "format": "obj"}),
            ),
            400,
            "format",
        ),
        (
            Request::post(
                "/api/export",
                &json!({"brdf": ggx(json!({})), "format": "fit"}),
            ),
            400,
            "fitted",
        ),
        (
            raw("POST", "/api/polar", &vec![b' '; MAX_BODY + 1]),
            413,
            "limit",
        ),
        (Request::get("/api/polar"), 405, "method"),
        (Request::get("/api/nothing"), 405, "method"),
        (Request::post("/api/nothing", &json!({})), 404, "route"),
        (Request::get("/etc/passwd"), 404, "no such page"),
        (Request::get("/api/fit?job=99"), 404, "job 99"),
        (Request::get("/api/fit"), 400, "job"),
        (Request::post("/api/shader", &json!({})), 400, "brdf"),
        (
            Request::post(
                "/api/shader",
                &json!({"brdf": ggx(json!({"alpha_x": 7.0}))}),
            ),
            400,
            "alpha_x",
        ),
        (
            Request::get("/api/dfg?model=gaussian"),
            400,
            "ggx or beckmann",
        ),
        (Request::get("/api/dfg?size=1000"), 400, "size"),
        (Request::get("/api/dfg?size=x"), 400, "size"),
        (
            Request::get("/api/dfg?colour=red"),
            400,
            "unknown query field",
        ),
        (Request::post("/api/dfg", &json!({})), 404, "route"),
        (Request::get("/api/shader"), 405, "method"),
    ];
    for (req, status, word) in cases {
        let (s, m) = refused(&app, &req);
        assert_eq!(
            (s, m.contains(word)),
            (status, true),
            "{} {}: {m}",
            req.method,
            req.url
        );
    }
    // The app still answers after all of them.
    ok(&app, &Request::get("/api/models"));
}

#[test]
fn files_outside_the_working_directory_are_refused() {
    let base = tempfile::tempdir().unwrap();
    let work = base.path().join("work");
    std::fs::create_dir(&work).unwrap();
    let outside = samples_file(base.path(), "outside.json");
    samples_file(&work, "inside.json");
    let app = app_in(&work, &[]);
    for path in ["../outside.json".to_string(), outside.display().to_string()] {
        for req in [
            Request::post("/api/load", &json!({ "path": path })),
            Request::post("/api/points", &json!({ "file": path, "theta_i": 30.0 })),
            Request::post("/api/polar", &json!({ "brdf": { "file": path } })),
            Request::post("/api/fit", &json!({ "file": path, "model": "ggx" })),
        ] {
            assert_eq!(refused(&app, &req).0, 403, "{path}");
        }
    }
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(&outside, work.join("link.json")).unwrap();
        assert_eq!(
            refused(
                &app,
                &Request::post("/api/load", &json!({ "path": "link.json" }))
            )
            .0,
            403
        );
    }
    assert_eq!(
        refused(
            &app,
            &Request::post("/api/load", &json!({ "path": "missing.json" }))
        )
        .0,
        404
    );
    let v = ok(
        &app,
        &Request::post("/api/load", &json!({ "path": "inside.json" })),
    );
    assert_eq!(
        (v["kind"].as_str(), v["samples"].as_u64()),
        (Some("measured"), Some(3000))
    );
    // Named on the command line, the outside file is read.
    let named = app_in(&work, &[outside.display().to_string()]);
    let init = ok(&named, &Request::get("/api/initial"));
    let file = init["brdfs"][0]["file"].as_str().unwrap().to_string();
    ok(
        &named,
        &Request::post("/api/load", &json!({ "path": file })),
    );
}

#[test]
fn measured_points_lie_near_the_incident_angle() {
    let dir = tempfile::tempdir().unwrap();
    samples_file(dir.path(), "s.json");
    let app = app_in(dir.path(), &[]);
    let v = ok(
        &app,
        &Request::post(
            "/api/points",
            &json!({ "file": "s.json", "theta_i": 30.0, "tolerance": 10.0 }),
        ),
    );
    let inc = &v["planes"]["incidence"];
    assert!(!inc["theta_o"].as_array().unwrap().is_empty());
    // A sample list has no interpolant: curves are refused with a reason, not made up.
    let (s, m) = refused(
        &app,
        &Request::post("/api/polar", &json!({ "brdf": { "file": "s.json" } })),
    );
    assert_eq!(s, 400);
    assert!(m.contains("interpolant"), "{m}");
}

#[test]
fn a_fit_runs_reports_progress_and_comes_back_as_a_brdf() {
    let dir = tempfile::tempdir().unwrap();
    samples_file(dir.path(), "s.json");
    let app = app_in(dir.path(), &[]);
    let job = ok(
        &app,
        &Request::post(
            "/api/fit",
            &json!({ "file": "s.json", "model": "ggx", "starts": 2 }),
        ),
    )["job"]
        .as_u64()
        .unwrap();
    let url = format!("/api/fit?job={job}");
    let done = loop {
        let v = ok(&app, &Request::get(&url));
        match v["state"].as_str() {
            Some("running") => std::thread::sleep(std::time::Duration::from_millis(20)),
            Some("done") => break v,
            other => panic!("{other:?}: {v}"),
        }
    };
    let brdf = &done["brdf"];
    assert_eq!(brdf["kind"], "fit");
    let alpha = brdf["params"]["alpha_x"]
        .as_f64()
        .or_else(|| brdf["params"]["alpha"].as_f64())
        .unwrap();
    assert!((alpha - 0.3).abs() < 1e-3, "{alpha}");
    // Its exports parse.
    let fit = app.handle(&Request::post(
        "/api/export",
        &json!({ "brdf": brdf, "format": "fit" }),
    ));
    assert_eq!(fit.status, 200);
    let back =
        FitReport::parse(std::str::from_utf8(&fit.body).unwrap(), Path::new("export")).unwrap();
    assert_eq!(back.model, "ggx");
    let xml = app.handle(&Request::post(
        "/api/export",
        &json!({ "brdf": brdf, "format": "mitsuba" }),
    ));
    assert!(
        String::from_utf8_lossy(&xml.body).contains("<bsdf"),
        "{}",
        String::from_utf8_lossy(&xml.body)
    );
    let b = app.handle(&Request::post(
        "/api/export",
        &json!({ "brdf": brdf, "format": "brdf" }),
    ));
    crate::export::brdf::parse_brdf_file("export", std::str::from_utf8(&b.body).unwrap()).unwrap();
    // A fit of a model that does not exist is refused before it starts.
    assert_eq!(
        refused(
            &app,
            &Request::post("/api/fit", &json!({ "file": "s.json", "model": "nope" }))
        )
        .0,
        400
    );
    // Nothing was written into the folder.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("s.json")]);
}

#[test]
fn fit_files_load_with_their_values_and_specs_start_the_page() {
    let dir = tempfile::tempdir().unwrap();
    let set_path = samples_file(dir.path(), "s.json");
    let set = read_samples(&set_path, &ReadOptions::default()).unwrap();
    let report = fit_model(
        "beckmann",
        None,
        &[],
        &set,
        &FitOptions {
            starts: 1,
            uncertainty: false,
            ..FitOptions::default()
        },
        None,
    )
    .unwrap();
    std::fs::write(
        dir.path().join("fit.json"),
        serde_json::to_string(&report).unwrap(),
    )
    .unwrap();
    let app = app_in(dir.path(), &["fit.json".into(), "ggx alpha=0.2".into()]);
    let init = ok(&app, &Request::get("/api/initial"));
    let list = init["brdfs"].as_array().unwrap();
    assert_eq!(list[0]["kind"], "fit");
    assert_eq!(list[0]["model"], "beckmann");
    assert!(!report.params.is_empty());
    for (k, v) in &report.params {
        assert_eq!(&list[0]["params"][k], v, "{k}");
    }
    assert_eq!(
        (
            list[1]["kind"].as_str(),
            list[1]["params"]["alpha_x"].as_f64()
        ),
        (Some("model"), Some(0.2))
    );
    // A bad spec or a missing file stops the start with a one-line error.
    for bad in ["ggx alpha=9", "nothing.json"] {
        let e = App::new(dir.path(), &[bad.to_string()])
            .err()
            .unwrap()
            .to_string();
        assert!(!e.contains('\n'), "{e}");
    }
}

#[test]
fn the_shader_route_gives_the_es_form_of_the_brdfs_body() {
    let dir = tempfile::tempdir().unwrap();
    let app = app_in(dir.path(), &[]);
    let v = ok(
        &app,
        &Request::post(
            "/api/shader",
            &json!({"brdf": ggx(json!({"alpha_x": 0.2}))}),
        ),
    );
    assert_eq!(v["available"], true);
    assert_eq!(v["model"], "ggx");
    let source = v["source"].as_str().unwrap();
    // The body of brdfs/ggx.brdf, verbatim, after the uniforms of its parameters.
    let body = crate::export::brdf::shader_glsl("ggx").unwrap();
    assert!(source.ends_with(&body), "{source}");
    for u in [
        "uniform vec3 kd;",
        "uniform vec3 ks;",
        "uniform float alpha_x;",
        "uniform float alpha_y;",
    ] {
        assert!(source.contains(u), "{u}");
    }
    let names: Vec<&str> = v["uniforms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|u| u["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["kd", "ks", "alpha_x", "alpha_y"]);
    // Phong's body needs double on the desktop; its ES form has none.
    let phong = json!({"model": "phong", "variant": "default"});
    let v = ok(
        &app,
        &Request::post("/api/shader", &json!({ "brdf": phong })),
    );
    let source = v["source"].as_str().unwrap();
    let code: Vec<&str> = source
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect();
    assert!(
        !code.iter().any(|l| l.contains("double")) && source.contains("bk_two_sum"),
        "{source}"
    );
    // What has no shader says why, with 200: another variant, another choice, a measured file.
    for d in [
        json!({"model": "ggx", "variant": "isotropic"}),
        json!({"model": "ggx", "variant": "default", "choices": {"fresnel": "schlick"}}),
    ] {
        let v = ok(&app, &Request::post("/api/shader", &json!({ "brdf": d })));
        assert_eq!(v["available"], false, "{d}");
        assert!(v["reason"].as_str().unwrap().contains("only"), "{v}");
    }
    let file = samples_file(dir.path(), "m.json");
    let app = app_in(dir.path(), &[file.display().to_string()]);
    let v = ok(
        &app,
        &Request::post(
            "/api/shader",
            &json!({"brdf": {"file": file.display().to_string()}}),
        ),
    );
    assert_eq!(v["available"], false);
}

#[test]
fn the_dfg_route_is_the_baked_table() {
    let dir = tempfile::tempdir().unwrap();
    let app = app_in(dir.path(), &[]);
    let v = ok(&app, &Request::get("/api/dfg?model=ggx&size=8"));
    assert_eq!(
        (
            v["width"].as_u64(),
            v["height"].as_u64(),
            v["channels"].as_u64()
        ),
        (Some(8), Some(8), Some(2))
    );
    let data: Vec<f64> = v["data"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(data.len(), 8 * 8 * 2);
    // Texel (i, j) is (scale, bias) at mu = (i + 0.5)/8, r = (j + 0.5)/8 (row 0 the smoothest).
    for (i, j) in [(0, 0), (3, 5), (7, 7)] {
        let (a, b) = crate::lut::dfg::dfg_at(
            crate::microfacet::Ndf::Ggx,
            (i as f64 + 0.5) / 8.0,
            (j as f64 + 0.5) / 8.0,
            256,
        )
        .unwrap();
        let k = (j * 8 + i) * 2;
        assert!(
            (data[k] - a).abs() < 1e-6 && (data[k + 1] - b).abs() < 1e-6,
            "({i}, {j})"
        );
    }
    let beckmann = ok(&app, &Request::get("/api/dfg?model=beckmann&size=8"));
    assert_eq!(beckmann["model"], "beckmann");
    assert_ne!(beckmann["data"], v["data"]);
}

#[test]
fn a_batch_answers_each_request_as_its_own_route_would() {
    let dir = tempfile::tempdir().unwrap();
    let file = samples_file(dir.path(), "s.json");
    let app = app_in(dir.path(), &[]);
    let brdf = ggx(json!({ "alpha_x": 0.3, "alpha_y": 0.3 }));
    let polar = json!({ "brdf": brdf, "theta_i": 30.0, "phi_i": 10.0 });
    let albedo = json!({ "brdf": brdf, "steps": 5, "samples": 64 });
    let slice = json!({ "brdf": brdf, "resolution": 8 });
    let points = json!({ "file": file.file_name().unwrap().to_str().unwrap(), "theta_i": 30.0 });
    // One request that fails on its own: its entry says so, the others are answered.
    let broken = json!({ "brdf": ggx(json!({ "alpha_x": -1.0 })), "theta_i": 30.0 });
    let calls = [
        ("/api/polar", &polar),
        ("/api/albedo", &albedo),
        ("/api/slice", &slice),
        ("/api/points", &points),
        ("/api/polar", &broken),
    ];
    let requests: Vec<Value> = calls
        .iter()
        .map(|(route, body)| json!({ "route": route, "body": body }))
        .collect();
    let got = ok(
        &app,
        &Request::post("/api/batch", &json!({ "requests": requests })),
    );
    let answers = got["responses"].as_array().unwrap();
    assert_eq!(answers.len(), calls.len());
    for ((route, body), a) in calls.iter().zip(answers) {
        let alone = app.handle(&Request::post(route, body));
        assert_eq!(a["status"], u64::from(alone.status), "{route}");
        // The same answer, to the bit (the albedo's angles run in parallel, each with its seed).
        assert_eq!(a["body"], alone.value(), "{route}");
    }
    let status = answers[4]["status"].as_u64().unwrap();
    assert!((400..500).contains(&status), "{}", answers[4]);
    assert!(answers[4]["body"]["error"]
        .as_str()
        .unwrap()
        .contains("alpha_x"));
    // The batch is not a mix-up of routes: swapping two bodies changes the answers.
    let swapped = json!({ "requests": [
        { "route": "/api/albedo", "body": slice }, { "route": "/api/slice", "body": albedo },
    ] });
    let s = ok(&app, &Request::post("/api/batch", &swapped));
    assert_ne!(s["responses"][1]["body"], answers[2]["body"]);
}

#[test]
fn malformed_batches_are_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let app = app_in(dir.path(), &[]);
    let body = json!({ "brdf": ggx(json!({})) });
    let many: Vec<Value> = (0..=MAX_BATCH)
        .map(|_| json!({ "route": "/api/albedo", "body": body }))
        .collect();
    for (req, want) in [
        (json!({}), "requests: expected an array"),
        (json!({ "requests": 3 }), "requests: expected an array"),
        (
            json!({ "requests": [{ "body": body }] }),
            "requests[0].route",
        ),
        (
            json!({ "requests": [{ "route": "/api/fit", "body": body }] }),
            "requests[0].route: /api/fit is not one of",
        ),
        (
            json!({ "requests": [{ "route": "/api/batch", "body": {} }] }),
            "is not one of",
        ),
        (
            json!({ "requests": [{ "route": "/api/polar", "body": [1] }] }),
            "requests[0].body: expected a JSON object",
        ),
        (json!({ "requests": many }), "over the limit of 64"),
    ] {
        let (status, m) = refused(&app, &Request::post("/api/batch", &req));
        assert_eq!(status, 400, "{req}: {m}");
        assert!(m.contains(want), "{req}: {m}");
    }
}

#[test]
fn eval_gives_f_r_at_the_pairs_and_over_the_grid() {
    let dir = tempfile::tempdir().unwrap();
    let app = app_in(dir.path(), &[]);
    let brdf = ggx(json!({ "alpha_x": 0.2, "alpha_y": 0.4 }));
    let model = parse_model_spec("ggx alpha_x=0.2 alpha_y=0.4").unwrap();
    let wi = spherical_direction(0.5, 0.3);
    let wo = spherical_direction(0.7, 2.9);
    // Directions are normalized: twice wo is wo.
    let got = ok(
        &app,
        &Request::post(
            "/api/eval",
            &json!({ "brdf": brdf, "pairs": [[wi.to_array(), (2.0 * wo).to_array()], [wo.to_array(), wi.to_array()]] }),
        ),
    );
    let want = [model.eval(wi, wo), model.eval(wo, wi)];
    for (g, w) in got["rgb"].as_array().unwrap().iter().zip(want) {
        let g: Vec<f64> = g
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        for (a, b) in g.iter().zip(w.to_array()) {
            assert!((a - b).abs() <= 1e-12 * b.abs(), "{g:?} vs {w}");
        }
        assert!(w.x > 0.0);
    }
    // The grid: (theta_steps + 1) × (phi_steps + 1) vertices, row-major by θo.
    let grid = json!({ "theta_i": 30.0, "phi_i": 0.0, "theta_steps": 6, "phi_steps": 8 });
    let got = ok(
        &app,
        &Request::post("/api/eval", &json!({ "brdf": brdf, "grid": grid })),
    );
    let lum = got["lum"].as_array().unwrap();
    assert_eq!(lum.len(), 7 * 9);
    assert_eq!(got["theta_o"].as_array().unwrap().len(), 7);
    let wi = spherical_direction(30f64.to_radians(), 0.0);
    for (i, t) in [0usize, 3, 5].into_iter().zip([0.0, 45.0, 75.0]) {
        for (j, p) in [0usize, 2, 7].into_iter().zip([0.0, 90.0, 315.0]) {
            let wo = spherical_direction(f64::to_radians(t), f64::to_radians(p));
            let want = Channel::Luminance.of(model.eval(wi, wo));
            let g = lum[i * 9 + j].as_f64().unwrap();
            assert!(
                (g - want).abs() <= 1e-12 * want.abs(),
                "({t}, {p}): {g} vs {want}"
            );
        }
    }
    for (body, msg) in [
        (json!({ "brdf": brdf }), "expected one of pairs"),
        (json!({ "brdf": brdf, "pairs": [] }), "pairs: expected 1 to"),
        (
            json!({ "brdf": brdf, "pairs": [[[0, 0, 1]]] }),
            "pairs[0]: expected [wi, wo]",
        ),
        (
            json!({ "brdf": brdf, "pairs": [[[0, 0, 1], [0, 0, 0]]] }),
            "pairs[0].wo: expected a nonzero direction",
        ),
        (
            json!({ "brdf": brdf, "pairs": [[[0, "a", 1], [0, 0, 1]]] }),
            "pairs[0].wi",
        ),
        (json!({ "brdf": brdf, "grid": 3 }), "grid: expected"),
        (
            json!({ "brdf": brdf, "grid": { "theta_steps": 0 } }),
            "theta_steps: expected a whole number in [1, 180]",
        ),
        (
            json!({ "brdf": brdf, "grid": { "theta_i": 95 } }),
            "theta_i: expected degrees",
        ),
    ] {
        let (status, m) = refused(&app, &Request::post("/api/eval", &body));
        assert_eq!(status, 400, "{body}: {m}");
        assert!(m.contains(msg), "{body}: {m}");
    }
}

#[test]
fn points_from_the_theta_i_index_are_those_of_a_full_scan() {
    let dir = tempfile::tempdir().unwrap();
    let path = samples_file(dir.path(), "s.json");
    let app = app_in(dir.path(), &[]);
    let set = read_samples(&path, &ReadOptions::default()).unwrap();
    let mut nonempty = 0;
    for (theta_i, tol) in [
        (0.0, 2.0),
        (12.5, 0.1),
        (30.0, 2.0),
        (45.0, 10.0),
        (89.9, 3.0),
    ] {
        let v = ok(
            &app,
            &Request::post(
                "/api/points",
                &json!({ "file": "s.json", "theta_i": theta_i, "tolerance": tol, "quantity": "fr-cos" }),
            ),
        );
        for (name, plane) in [
            ("incidence", Plane::Incidence),
            ("perpendicular", Plane::Perpendicular),
        ] {
            let (t, l) = crate::plot::lobe::measured_points(
                &set,
                theta_i,
                plane,
                Quantity::FrCos,
                Channel::Luminance,
                tol,
            );
            nonempty += usize::from(!t.is_empty());
            assert_eq!(
                v["planes"][name]["theta_o"],
                json!(t),
                "{theta_i} {tol} {name}"
            );
            assert_eq!(v["planes"][name]["lum"], json!(l), "{theta_i} {tol} {name}");
        }
    }
    assert!(nonempty >= 6, "{nonempty}");
}
