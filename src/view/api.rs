//! The viewer's request handling: [`App::handle`] maps a [`Request`] to a [`Response`] with
//! no socket in sight, so every route is unit-tested as a function call. The JSON API
//! (docs/view.md) evaluates the library; nothing it does writes a file.

use super::access::{Access, Refusal};
use crate::data::format::{detect, read_samples, ReadOptions};
use crate::data::{open_measured, MeasuredOptions, SampleSet};
use crate::error::{excerpt, Error, ErrorKind};
use crate::fit::source::FitSource;
use crate::fit::{fit_model, named_params, FitOptions, FitReport};
use crate::geometry::spherical_direction;
use crate::model::params::ParamKind;
use crate::plot::albedo::directional_albedo;
use crate::plot::lobe::{measured_points_of, Plane, Quantity};
use crate::plot::slice::{slice, SliceOptions};
use crate::plot::{describe, parse_model_spec, Channel};
use crate::{registry, Brdf, Rgb};
use glam::DVec3;
use rayon::prelude::*;
use serde_json::{json, Map, Value};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// The largest request body read (a BRDF descriptor is a few hundred bytes).
pub const MAX_BODY: usize = 64 * 1024;
/// The most requests one `POST /api/batch` carries (a redraw sends three per BRDF).
pub const MAX_BATCH: usize = 64;
/// The routes a batch may carry: the ones that only evaluate (no job, no file read that the
/// page has not loaded already).
const BATCH_ROUTES: [&str; 5] = [
    "/api/polar",
    "/api/slice",
    "/api/albedo",
    "/api/points",
    "/api/eval",
];
/// The most pairs one `POST /api/eval` lists (and the most vertices of its grid form).
pub const MAX_EVAL: usize = 65536;

/// An HTTP request as the handlers see it.
#[derive(Clone, Debug, Default)]
pub struct Request {
    pub method: String,
    /// The path with its query string (`/api/fit?job=1`).
    pub url: String,
    pub body: Vec<u8>,
}

impl Request {
    /// A request with a JSON body.
    #[must_use]
    pub fn post(url: &str, body: &Value) -> Self {
        Request {
            method: "POST".into(),
            url: url.into(),
            body: body.to_string().into_bytes(),
        }
    }

    /// A request with no body.
    #[must_use]
    pub fn get(url: &str) -> Self {
        Request {
            method: "GET".into(),
            url: url.into(),
            body: Vec::new(),
        }
    }
}

/// An HTTP response.
#[derive(Clone, Debug)]
pub struct Response {
    pub status: u16,
    pub content_type: &'static str,
    pub body: Vec<u8>,
}

impl Response {
    fn json(value: &Value) -> Self {
        Response {
            status: 200,
            content_type: "application/json",
            body: value.to_string().into_bytes(),
        }
    }

    fn text(content_type: &'static str, body: String) -> Self {
        Response {
            status: 200,
            content_type,
            body: body.into_bytes(),
        }
    }

    /// A JSON error `{"error": "..."}` with a one-line message.
    #[must_use]
    pub fn error(status: u16, message: &str) -> Self {
        let line = message.lines().map(str::trim).collect::<Vec<_>>().join(" ");
        Response {
            status,
            content_type: "application/json",
            body: json!({ "error": line }).to_string().into_bytes(),
        }
    }

    /// The body as JSON (tests).
    #[must_use]
    pub fn value(&self) -> Value {
        serde_json::from_slice(&self.body).unwrap_or(Value::Null)
    }
}

/// A failed request: its status and one line.
#[derive(Debug)]
struct Fail(u16, String);

impl From<Error> for Fail {
    fn from(e: Error) -> Self {
        let status = match e.kind() {
            ErrorKind::Argument | ErrorKind::Data | ErrorKind::Limit => 400,
            ErrorKind::Solver => 422,
            ErrorKind::Io => 404,
            ErrorKind::Encode => 500,
        };
        Fail(status, e.to_string())
    }
}

impl From<Refusal> for Fail {
    fn from(r: Refusal) -> Self {
        match r {
            Refusal::Forbidden(m) => Fail(403, m),
            Refusal::Missing(m) => Fail(404, m),
        }
    }
}

fn bad(message: impl Into<String>) -> Fail {
    Fail(400, message.into())
}

type Out = Result<Response, Fail>;

/// A measured file read once: as a `Brdf` (curves, slice, albedo) and as samples (points).
struct Measured {
    label: String,
    brdf: Option<Box<dyn Brdf>>,
    samples: SampleSet,
    /// The samples (pairs, values) sorted by θi, with their θi: a points query reads the
    /// range near its θi instead of scanning a MERL table's million samples.
    by_theta_i: (Vec<f64>, Vec<[DVec3; 2]>, Vec<Rgb>),
}

/// [`Measured::by_theta_i`] of a sample set.
fn sorted_by_theta_i(set: &SampleSet) -> (Vec<f64>, Vec<[DVec3; 2]>, Vec<Rgb>) {
    let theta: Vec<f64> = set
        .pairs
        .iter()
        .map(|[wi, _]| crate::geometry::spherical_angles(*wi).0)
        .collect();
    let mut order: Vec<usize> = (0..theta.len()).collect();
    order.sort_by(|&a, &b| theta[a].total_cmp(&theta[b]));
    (
        order.iter().map(|&k| theta[k]).collect(),
        order.iter().map(|&k| set.pairs[k]).collect(),
        order.iter().map(|&k| set.values[k]).collect(),
    )
}

/// The state of a fit started by `POST /api/fit`.
struct FitJob {
    done: AtomicUsize,
    total: AtomicUsize,
    outcome: Mutex<Option<Result<Value, String>>>,
}

/// What the page may start from: a model spec, a measured file or a fit file.
#[derive(Clone, Debug)]
enum Initial {
    Model(Value),
    File(PathBuf),
}

/// The viewer: what it may read, what it has read, and the fits it runs.
pub struct App {
    access: Access,
    initial: Vec<Initial>,
    measured: Mutex<HashMap<PathBuf, Arc<Measured>>>,
    fits: Mutex<HashMap<u64, Arc<FitJob>>>,
    next_job: AtomicU64,
}

impl App {
    /// An app serving `root` (the working directory) and the command line's `specs`: each a
    /// model spec (`ggx alpha=0.3`, [`parse_model_spec`]) or an existing file (measured data,
    /// or a fit file when it ends in `.json` and parses as one). A bad spec is an error.
    pub fn new(root: &Path, specs: &[String]) -> crate::Result<Self> {
        let mut files = Vec::new();
        let mut initial = Vec::new();
        for s in specs {
            let p = root.join(s);
            if p.is_file() {
                files.push(p.clone());
                initial.push(Initial::File(p));
            } else {
                let model = parse_model_spec(s)?;
                initial.push(Initial::Model(descriptor(model.as_ref(), None)?));
            }
        }
        let to_err = |r: Refusal| match r {
            Refusal::Forbidden(m) | Refusal::Missing(m) => Error::argument("path", m),
        };
        let access = Access::new(root, &files).map_err(to_err)?;
        // The files as their canonical paths, the form the page sends back.
        let mut canon = access.named().iter();
        let initial = initial
            .into_iter()
            .map(|i| match i {
                Initial::File(_) => Initial::File(canon.next().cloned().unwrap_or_default()),
                m => m,
            })
            .collect();
        let app = App {
            access,
            initial,
            measured: Mutex::new(HashMap::new()),
            fits: Mutex::new(HashMap::new()),
            next_job: AtomicU64::new(1),
        };
        // A file that does not open fails now, not when the page asks for it.
        for i in &app.initial {
            if let Initial::File(p) = i {
                app.load_path(p)
                    .map_err(|Fail(_, m)| Error::argument("path", m))?;
            }
        }
        Ok(app)
    }

    /// Answers one request. Never panics on input; every failure is a 4xx/5xx JSON error.
    #[must_use]
    pub fn handle(&self, req: &Request) -> Response {
        if req.body.len() > MAX_BODY {
            return Response::error(
                413,
                &format!(
                    "request body: {} bytes is over the limit of {MAX_BODY}",
                    req.body.len()
                ),
            );
        }
        let (path, query) = req.url.split_once('?').unwrap_or((&req.url, ""));
        let out = match (req.method.as_str(), path) {
            ("GET", "/") | ("GET", "/index.html") => {
                Ok(asset("text/html; charset=utf-8", super::INDEX_HTML))
            }
            ("GET", "/app.js") => Ok(asset("text/javascript; charset=utf-8", super::APP_JS)),
            ("GET", "/app.css") => Ok(asset("text/css; charset=utf-8", super::APP_CSS)),
            ("GET", "/api/models") => models(),
            ("GET", "/api/initial") => self.initial(),
            ("GET", "/api/fit") => self.fit_status(query),
            ("GET", "/api/dfg") => dfg(query),
            ("POST", route) => match serde_json::from_slice::<Value>(&req.body) {
                Err(e) => Err(bad(format!("request body: not JSON: {e}"))),
                Ok(body) if !body.is_object() => Err(bad("request body: expected a JSON object")),
                Ok(body) => match route {
                    "/api/batch" => self.batch(&body),
                    "/api/polar" => self.polar(&body),
                    "/api/eval" => self.eval(&body),
                    "/api/slice" => self.slice(&body),
                    "/api/albedo" => self.albedo(&body),
                    "/api/load" => self.load(&body),
                    "/api/points" => self.points(&body),
                    "/api/fit" => self.start_fit(&body),
                    "/api/export" => self.export(&body),
                    "/api/shader" => self.shader(&body),
                    _ => Err(Fail(404, format!("{}: no such route", excerpt(route)))),
                },
            },
            (_, route)
                if route == "/" || route.starts_with("/api/") || route.starts_with("/app.") =>
            {
                Err(Fail(
                    405,
                    format!(
                        "{} {}: method not allowed",
                        excerpt(&req.method),
                        excerpt(route)
                    ),
                ))
            }
            (_, route) => Err(Fail(404, format!("{}: no such page", excerpt(route)))),
        };
        out.unwrap_or_else(|Fail(status, m)| Response::error(status, &m))
    }

    /// `{requests: [{route, body}, ...]}` → `{responses: [{status, body}, ...]}` in order: the
    /// evaluating routes of one redraw in one round trip, run in parallel. A request's own
    /// error is its entry's status and body; the batch fails only when it is malformed.
    fn batch(&self, body: &Value) -> Out {
        let list = body
            .get("requests")
            .and_then(Value::as_array)
            .ok_or_else(|| bad("requests: expected an array of {route, body}"))?;
        if list.len() > MAX_BATCH {
            return Err(bad(format!(
                "requests: {} is over the limit of {MAX_BATCH}",
                list.len()
            )));
        }
        let mut calls = Vec::with_capacity(list.len());
        for (k, r) in list.iter().enumerate() {
            let route = r.get("route").and_then(Value::as_str).ok_or_else(|| {
                bad(format!(
                    "requests[{k}].route: expected one of {BATCH_ROUTES:?}"
                ))
            })?;
            if !BATCH_ROUTES.contains(&route) {
                return Err(bad(format!(
                    "requests[{k}].route: {} is not one of {BATCH_ROUTES:?}",
                    excerpt(route)
                )));
            }
            match r.get("body") {
                Some(b @ Value::Object(_)) => calls.push((route, b)),
                _ => return Err(bad(format!("requests[{k}].body: expected a JSON object"))),
            }
        }
        let answers: Vec<Response> = calls
            .par_iter()
            .map(|&(route, b)| {
                let out = match route {
                    "/api/polar" => self.polar(b),
                    "/api/slice" => self.slice(b),
                    "/api/albedo" => self.albedo(b),
                    "/api/eval" => self.eval(b),
                    _ => self.points(b),
                };
                out.unwrap_or_else(|Fail(status, m)| Response::error(status, &m))
            })
            .collect();
        // Each answer is already JSON text: spliced in, not parsed and printed again.
        let mut text = b"{\"responses\":[".to_vec();
        for (k, a) in answers.iter().enumerate() {
            if k > 0 {
                text.push(b',');
            }
            text.extend_from_slice(format!("{{\"status\":{},\"body\":", a.status).as_bytes());
            text.extend_from_slice(&a.body);
            text.push(b'}');
        }
        text.extend_from_slice(b"]}");
        Ok(Response {
            status: 200,
            content_type: "application/json",
            body: text,
        })
    }

    fn initial(&self) -> Out {
        let mut list = Vec::new();
        for i in &self.initial {
            list.push(match i {
                Initial::Model(v) => v.clone(),
                Initial::File(p) => self.load_path(p)?,
            });
        }
        Ok(Response::json(&json!({ "brdfs": list })))
    }

    /// The model a descriptor names: `{"model", "variant", "params", "choices"}` through the
    /// registry, or `{"file"}` for a measured file read before.
    fn brdf(&self, body: &Value) -> Result<BrdfRef, Fail> {
        let d = body.get("brdf").ok_or_else(|| {
            bad("brdf: missing; expected {\"model\": NAME, ...} or {\"file\": PATH}")
        })?;
        if let Some(file) = d.get("file") {
            let text = file
                .as_str()
                .ok_or_else(|| bad("brdf.file: expected a path string"))?;
            let m = self.measured(&self.access.resolve(text)?)?;
            return Ok(BrdfRef::Measured(m));
        }
        Ok(BrdfRef::Model(build_descriptor(d)?))
    }

    fn polar(&self, body: &Value) -> Out {
        let brdf = self.brdf(body)?;
        let theta_i = angle(body, "theta_i", 0.0, 89.9)?;
        let phi_i = angle(body, "phi_i", -360.0, 360.0)?;
        let steps = count(body, "steps", 181, 3, 2001)?;
        let quantity = match body.get("quantity") {
            None => Quantity::Fr,
            Some(Value::String(s)) => Quantity::parse(s)?,
            Some(_) => return Err(bad("quantity: expected \"fr\" or \"fr-cos\"")),
        };
        let b = brdf.get()?;
        let (t, p) = (theta_i.to_radians(), phi_i.to_radians());
        let wi = spherical_direction(t, p);
        let mut grid: Vec<f64> = (0..steps)
            .map(|k| -90.0 + 180.0 * k as f64 / (steps - 1) as f64)
            .collect();
        grid.push(theta_i);
        grid.sort_by(f64::total_cmp);
        grid.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        let (sp, cp) = p.sin_cos();
        let rotate = |w: DVec3| DVec3::new(w.x * cp - w.y * sp, w.x * sp + w.y * cp, w.z);
        let mut planes = Map::new();
        for (name, plane) in [
            ("incidence", Plane::Incidence),
            ("perpendicular", Plane::Perpendicular),
        ] {
            let wo: Vec<DVec3> = grid.iter().map(|&g| rotate(plane.wo(g))).collect();
            let pairs: Vec<[DVec3; 2]> = wo.iter().map(|&o| [wi, o]).collect();
            let mut f = vec![Rgb::ZERO; pairs.len()];
            b.eval_batch(&pairs, &mut f);
            if let Some(q) = f.iter().find(|v| !v.is_finite()) {
                return Err(bad(format!(
                    "{}: f_r is not finite ({q}) in the {name} plane",
                    describe(b)
                )));
            }
            let shown: Vec<Rgb> = f
                .iter()
                .zip(&wo)
                .map(|(v, o)| match quantity {
                    Quantity::Fr => *v,
                    Quantity::FrCos => *v * o.z.max(0.0),
                })
                .collect();
            planes.insert(
                name.into(),
                json!({
                    "wo": wo.iter().map(|o| o.to_array()).collect::<Vec<_>>(),
                    "rgb": shown.iter().map(|v| v.to_array()).collect::<Vec<_>>(),
                    "lum": shown.iter().map(|v| Channel::Luminance.of(*v)).collect::<Vec<_>>(),
                }),
            );
        }
        Ok(Response::json(&json!({
            "label": brdf.label(),
            "theta_i": theta_i,
            "phi_i": phi_i,
            "wi": wi.to_array(),
            "quantity": if quantity == Quantity::Fr { "fr" } else { "fr-cos" },
            "theta_o": grid,
            "planes": planes,
        })))
    }

    /// f_r at listed pairs (`pairs: [[wi, wo], ...]`, directions as `[x, y, z]`, normalized
    /// here, the normal +z) or over a hemisphere grid of `wo` for one `wi` (`grid: {theta_i,
    /// phi_i, theta_steps, phi_steps}`: θo = 90° i / theta_steps, φo = 360° j / phi_steps,
    /// i and j from 0 to their steps, row-major by θo). Per pair `rgb` and `lum`.
    fn eval(&self, body: &Value) -> Out {
        let brdf = self.brdf(body)?;
        let b = brdf.get()?;
        let mut answer = Map::new();
        let pairs: Vec<[DVec3; 2]> = match (body.get("pairs"), body.get("grid")) {
            (Some(list), None) => {
                let list = list
                    .as_array()
                    .ok_or_else(|| bad("pairs: expected an array of [wi, wo]"))?;
                if list.is_empty() || list.len() > MAX_EVAL {
                    return Err(bad(format!(
                        "pairs: expected 1 to {MAX_EVAL} pairs, got {}",
                        list.len()
                    )));
                }
                let mut pairs = Vec::with_capacity(list.len());
                for (k, p) in list.iter().enumerate() {
                    let dir = |w: Option<&Value>, which: &str| {
                        let xyz: Option<Vec<f64>> = w
                            .and_then(Value::as_array)
                            .filter(|a| a.len() == 3)
                            .and_then(|a| a.iter().map(Value::as_f64).collect());
                        xyz.map(|v| DVec3::new(v[0], v[1], v[2]))
                            .and_then(DVec3::try_normalize)
                            .ok_or_else(|| {
                                bad(format!(
                                    "pairs[{k}].{which}: expected a nonzero direction [x, y, z]"
                                ))
                            })
                    };
                    let pair = p.as_array().filter(|a| a.len() == 2).ok_or_else(|| {
                        bad(format!("pairs[{k}]: expected [wi, wo], two directions"))
                    })?;
                    pairs.push([dir(pair.first(), "wi")?, dir(pair.get(1), "wo")?]);
                }
                pairs
            }
            (None, Some(grid)) if grid.is_object() => {
                let theta_i = angle(grid, "theta_i", 0.0, 89.9)?;
                let phi_i = angle(grid, "phi_i", -360.0, 360.0)?;
                let nt = count(grid, "theta_steps", 36, 1, 180)?;
                let np = count(grid, "phi_steps", 72, 1, 360)?;
                let wi = spherical_direction(theta_i.to_radians(), phi_i.to_radians());
                let theta_o: Vec<f64> = (0..=nt).map(|i| 90.0 * i as f64 / nt as f64).collect();
                let phi_o: Vec<f64> = (0..=np).map(|j| 360.0 * j as f64 / np as f64).collect();
                answer.insert("wi".into(), json!(wi.to_array()));
                answer.insert("theta_o".into(), json!(theta_o));
                answer.insert("phi_o".into(), json!(phi_o));
                theta_o
                    .iter()
                    .flat_map(|t| {
                        phi_o.iter().map(move |p| {
                            [wi, spherical_direction(t.to_radians(), p.to_radians())]
                        })
                    })
                    .collect()
            }
            (None, Some(_)) => {
                return Err(bad(
                    "grid: expected {theta_i, phi_i, theta_steps, phi_steps}",
                ))
            }
            _ => {
                return Err(bad(
                    "expected one of pairs: [[wi, wo], ...] or grid: {theta_i, phi_i, theta_steps, phi_steps}",
                ))
            }
        };
        let mut f = vec![Rgb::ZERO; pairs.len()];
        b.eval_batch(&pairs, &mut f);
        if let Some(q) = f.iter().find(|v| !v.is_finite()) {
            return Err(bad(format!("{}: f_r is not finite ({q})", describe(b))));
        }
        answer.insert("label".into(), json!(brdf.label()));
        answer.insert(
            "rgb".into(),
            json!(f.iter().map(|v| v.to_array()).collect::<Vec<_>>()),
        );
        answer.insert(
            "lum".into(),
            json!(f
                .iter()
                .map(|v| Channel::Luminance.of(*v))
                .collect::<Vec<_>>()),
        );
        Ok(Response::json(&Value::Object(answer)))
    }

    fn slice(&self, body: &Value) -> Out {
        let brdf = self.brdf(body)?;
        let opts = SliceOptions {
            resolution: count(body, "resolution", 64, 4, 256)?,
            phi_d_deg: angle_or(body, "phi_d", 90.0, -360.0, 360.0)?,
            ..SliceOptions::default()
        };
        let s = slice(brdf.get()?, &brdf.label(), &opts)?;
        Ok(Response::json(&json!({
            "label": brdf.label(),
            "resolution": opts.resolution,
            "phi_d": opts.phi_d_deg,
            "theta_h": s.theta_h_deg,
            "theta_d": s.theta_d_deg,
            "values": s.values,
            "below_horizon": s.below_horizon,
            "range": s.range,
            "log": s.log,
        })))
    }

    fn albedo(&self, body: &Value) -> Out {
        let brdf = self.brdf(body)?;
        let samples = count(body, "samples", 1024, 16, 65536)?;
        let steps = count(body, "steps", 23, 2, 181)?;
        let b = brdf.get()?;
        let theta_o: Vec<f64> = (0..steps)
            .map(|k| 88.0 * k as f64 / (steps - 1) as f64)
            .collect();
        // One angle per task: the albedo is the costliest curve of a redraw, and each angle's
        // estimate has its own seed, so the split changes no value.
        let (rgb, err): (Vec<[f64; 3]>, Vec<[f64; 3]>) = theta_o
            .par_iter()
            .map(|&t| {
                let (mean, se) =
                    directional_albedo(b, spherical_direction(t.to_radians(), 0.0), samples, 7);
                (mean.to_array(), se.to_array())
            })
            .unzip();
        let lum: Vec<f64> = rgb
            .iter()
            .map(|v| Channel::Luminance.of(Rgb::from_array(*v)))
            .collect();
        Ok(Response::json(&json!({
            "label": brdf.label(), "theta_o": theta_o, "rgb": rgb, "std_error": err, "lum": lum, "samples": samples,
        })))
    }

    fn load(&self, body: &Value) -> Out {
        let path = str_field(body, "path")?;
        let canon = self.access.resolve(path)?;
        Ok(Response::json(&self.load_path(&canon)?))
    }

    /// A file as the page's BRDF entry: a fit file (`.json` that parses as one) becomes a
    /// model descriptor with the report; anything else is read as measured data.
    fn load_path(&self, canon: &Path) -> Result<Value, Fail> {
        let is_json = canon
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        if is_json {
            let text = std::fs::read_to_string(canon).map_err(|e| Error::io(canon, e))?;
            let looks_like_fit = serde_json::from_str::<Value>(&text)
                .ok()
                .is_some_and(|v| v.get("model").is_some() && v.get("params").is_some());
            if looks_like_fit {
                let report = FitReport::parse(&text, canon)?;
                let model = report.build_model()?;
                let name = canon
                    .file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
                let mut d = descriptor(model.as_ref(), Some(&report))?;
                d["label"] = json!(format!("fit: {} ({name})", describe(model.as_ref())));
                return Ok(d);
            }
        }
        let m = self.measured(canon)?;
        Ok(json!({
            "kind": "measured",
            "file": canon.display().to_string(),
            "label": m.label,
            "samples": m.samples.len(),
            "evaluable": m.brdf.is_some(),
        }))
    }

    fn measured(&self, canon: &Path) -> Result<Arc<Measured>, Fail> {
        if let Some(m) = self.measured.lock().map_err(poisoned)?.get(canon) {
            return Ok(m.clone());
        }
        let format = detect(canon)?;
        let samples = read_samples(
            canon,
            &ReadOptions {
                format: Some(format),
                ..ReadOptions::default()
            },
        )?;
        // Sample lists (CSV, JSON) have no interpolant: points only.
        let brdf = open_measured(
            canon,
            &MeasuredOptions {
                format: Some(format),
                ..MeasuredOptions::default()
            },
        )
        .ok();
        let name = canon
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let by_theta_i = sorted_by_theta_i(&samples);
        let m = Arc::new(Measured {
            label: format!("{name} ({})", format.name()),
            brdf,
            samples,
            by_theta_i,
        });
        self.measured
            .lock()
            .map_err(poisoned)?
            .insert(canon.to_path_buf(), m.clone());
        Ok(m)
    }

    fn points(&self, body: &Value) -> Out {
        let path = str_field(body, "file")?;
        let m = self.measured(&self.access.resolve(path)?)?;
        let theta_i = angle(body, "theta_i", 0.0, 89.9)?;
        let tol = match body.get("tolerance") {
            None => 2.0,
            Some(v) => v
                .as_f64()
                .filter(|t| (0.1..=10.0).contains(t))
                .ok_or_else(|| bad("tolerance: expected degrees in [0.1, 10]"))?,
        };
        let quantity = match body.get("quantity").and_then(Value::as_str) {
            Some(s) => Quantity::parse(s)?,
            None => Quantity::Fr,
        };
        // The samples within the tolerance of θi (and a margin of rounding) are one range of
        // the sorted order; measured_points_of applies the exact test to them.
        let (theta, pairs, values) = &m.by_theta_i;
        let margin = 1e-9;
        let lo = theta.partition_point(|&t| t < (theta_i - tol).to_radians() - margin);
        let hi = theta.partition_point(|&t| t <= (theta_i + tol).to_radians() + margin);
        let mut planes = Map::new();
        for (name, plane) in [
            ("incidence", Plane::Incidence),
            ("perpendicular", Plane::Perpendicular),
        ] {
            let (t, v) = measured_points_of(
                &pairs[lo..hi],
                &values[lo..hi],
                theta_i,
                plane,
                quantity,
                Channel::Luminance,
                tol,
            );
            planes.insert(name.into(), json!({ "theta_o": t, "lum": v }));
        }
        Ok(Response::json(
            &json!({ "label": m.label, "theta_i": theta_i, "tolerance": tol, "planes": planes }),
        ))
    }

    fn start_fit(&self, body: &Value) -> Out {
        let path = str_field(body, "file")?;
        let canon = self.access.resolve(path)?;
        let model = str_field(body, "model")?.to_string();
        registry::entry(&model)?;
        let variant = match body.get("variant") {
            None => None,
            Some(Value::String(v)) if v == "default" || v.is_empty() => None,
            Some(Value::String(v)) => Some(v.clone()),
            Some(_) => return Err(bad("variant: expected a string")),
        };
        let opts = FitOptions {
            starts: count(body, "starts", 4, 1, 64)?,
            ..FitOptions::default()
        };
        {
            let fits = self.fits.lock().map_err(poisoned)?;
            if fits
                .values()
                .any(|j| j.outcome.lock().map(|o| o.is_none()).unwrap_or(false))
            {
                return Err(Fail(
                    409,
                    "a fit is already running; poll it until it ends".into(),
                ));
            }
        }
        let m = self.measured(&canon)?;
        let job = Arc::new(FitJob {
            done: AtomicUsize::new(0),
            total: AtomicUsize::new(opts.starts + 1),
            outcome: Mutex::new(None),
        });
        let id = self.next_job.fetch_add(1, Ordering::Relaxed);
        self.fits.lock().map_err(poisoned)?.insert(id, job.clone());
        std::thread::spawn(move || {
            let progress = |done: usize, total: usize| {
                job.done.store(done, Ordering::Relaxed);
                job.total.store(total, Ordering::Relaxed);
            };
            let result = fit_model(
                &model,
                variant.as_deref(),
                &[],
                &m.samples,
                &opts,
                Some(&progress),
            )
            .and_then(|mut report| {
                if let Ok(format) = detect(&canon) {
                    report.source = Some(FitSource::new(
                        &canon,
                        format,
                        &ReadOptions::default(),
                        &opts,
                    ));
                }
                let fitted = report.build_model()?;
                let mut d = descriptor(fitted.as_ref(), Some(&report))?;
                d["label"] = json!(format!("fit: {} ({})", describe(fitted.as_ref()), m.label));
                Ok(d)
            })
            .map_err(|e| e.to_string());
            if let Ok(mut o) = job.outcome.lock() {
                *o = Some(result);
            }
        });
        Ok(Response::json(&json!({ "job": id })))
    }

    fn fit_status(&self, query: &str) -> Out {
        let id: u64 = query
            .split('&')
            .find_map(|kv| kv.strip_prefix("job="))
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| bad("job: expected ?job=N, the number POST /api/fit returned"))?;
        let job = self
            .fits
            .lock()
            .map_err(poisoned)?
            .get(&id)
            .cloned()
            .ok_or_else(|| Fail(404, format!("job {id}: no such fit")))?;
        let done = job.done.load(Ordering::Relaxed);
        let total = job.total.load(Ordering::Relaxed);
        let outcome = job.outcome.lock().map_err(poisoned)?.clone();
        Ok(Response::json(&match outcome {
            None => json!({ "state": "running", "done": done, "total": total }),
            Some(Ok(brdf)) => {
                json!({ "state": "done", "done": total, "total": total, "brdf": brdf })
            }
            Some(Err(e)) => json!({ "state": "failed", "done": done, "total": total, "error": e }),
        }))
    }

    fn export(&self, body: &Value) -> Out {
        let format = str_field(body, "format")?;
        let d = body.get("brdf").ok_or_else(|| bad("brdf: missing"))?;
        if d.get("file").is_some() {
            return Err(bad(
                "brdf: a measured file has no analytic form to export; fit a model to it first",
            ));
        }
        let model = build_descriptor(d)?;
        let report = match d.get("report") {
            Some(r) => {
                let mut rep = FitReport::parse(&r.to_string(), Path::new("brdf.report"))?;
                // The sliders may have moved the fitted values.
                rep.params = named_params(model.as_ref(), &model.params());
                Some(rep)
            }
            None => None,
        };
        match format {
            "brdf" => {
                let origin = match &report {
                    Some(r) => {
                        format!("fit of {} ({}), values from the viewer", r.model, r.variant)
                    }
                    None => "values from the viewer".to_string(),
                };
                Ok(Response::text(
                    "text/plain; charset=utf-8",
                    crate::export::brdf::brdf_file(model.as_ref(), &origin)?,
                ))
            }
            "mitsuba" => {
                let r = report.unwrap_or_else(|| FitReport::describing(model.as_ref()));
                Ok(Response::text(
                    "application/xml",
                    crate::export::mitsuba_xml(&r)?,
                ))
            }
            "fit" => {
                let r = report.ok_or_else(|| bad("format fit: a fit file needs a fitted BRDF (a loaded fit file or a finished fit)"))?;
                let text =
                    serde_json::to_string_pretty(&r).map_err(|e| Fail(500, e.to_string()))? + "\n";
                Ok(Response::text("application/json", text))
            }
            other => Err(bad(format!(
                "format: got '{}', expected brdf, mitsuba or fit",
                excerpt(other)
            ))),
        }
    }
}

impl App {
    /// The GLSL ES 3.00 shader of an analytic model (the `brdfs/` body, parameters as
    /// uniforms). A measured file, a non-default variant or choice has none: the answer says
    /// why (`available: false`), a bad descriptor is a 400.
    fn shader(&self, body: &Value) -> Out {
        let d = body.get("brdf").ok_or_else(|| bad("brdf: missing"))?;
        if d.get("file").is_some() {
            return Ok(Response::json(&json!({
                "available": false,
                "reason": "a measured file is not drawn on the GPU (no shader)",
            })));
        }
        let model = build_descriptor(d)?;
        Ok(Response::json(
            &match crate::export::brdf::shader_glsl_es(model.as_ref()) {
                Ok(sh) => json!({
                    "available": true,
                    "model": sh.model,
                    "source": sh.source,
                    "uniforms": sh.uniforms.iter().map(|(n, t)| json!({"name": n, "type": t})).collect::<Vec<_>>(),
                }),
                Err(e) => json!({ "available": false, "reason": e.to_string() }),
            },
        ))
    }
}

/// The split-sum DFG table for the page's environment lighting: `?model=ggx|beckmann&size=N`
/// (N in [4, 64], 256 Hammersley samples per texel), texels row-major, row 0 the smoothest.
fn dfg(query: &str) -> Out {
    let mut model = "ggx";
    let mut size = 32usize;
    for kv in query.split('&').filter(|kv| !kv.is_empty()) {
        match kv.split_once('=') {
            Some(("model", v)) => model = v,
            Some(("size", v)) => {
                size = v
                    .parse()
                    .ok()
                    .filter(|n| (4..=64).contains(n))
                    .ok_or_else(|| {
                        bad(format!(
                            "size: expected a whole number in [4, 64], got '{}'",
                            excerpt(v)
                        ))
                    })?;
            }
            _ => {
                return Err(bad(format!(
                    "{}: unknown query field; expected model=ggx|beckmann and size=N",
                    excerpt(kv)
                )))
            }
        }
    }
    let ndf = match crate::microfacet::Ndf::from_name(model) {
        Some(n @ (crate::microfacet::Ndf::Ggx | crate::microfacet::Ndf::Beckmann)) => n,
        _ => {
            return Err(bad(format!(
                "model: got '{}', expected ggx or beckmann",
                excerpt(model)
            )))
        }
    };
    let settings = crate::lut::dfg::DfgSettings {
        ndf,
        width: size,
        height: size,
        samples: 256,
        multiscatter: false,
    };
    let lut = crate::lut::dfg::bake_dfg_lut(&settings, &crate::lut::no_progress)?;
    Ok(Response::json(&json!({
        "model": ndf.name(), "width": lut.width, "height": lut.height, "channels": lut.channels,
        "samples": settings.samples, "data": lut.data,
    })))
}

/// A model built for one request, or a measured file read before.
enum BrdfRef {
    Model(Box<dyn Brdf>),
    Measured(Arc<Measured>),
}

impl BrdfRef {
    fn get(&self) -> Result<&dyn Brdf, Fail> {
        match self {
            BrdfRef::Model(b) => Ok(b.as_ref()),
            BrdfRef::Measured(m) => m.brdf.as_deref().ok_or_else(|| {
                bad(format!(
                    "{}: a sample list has no interpolant to evaluate; its points are shown",
                    m.label
                ))
            }),
        }
    }

    fn label(&self) -> String {
        match self {
            BrdfRef::Model(b) => describe(b.as_ref()),
            BrdfRef::Measured(m) => m.label.clone(),
        }
    }
}

fn poisoned<T>(_: T) -> Fail {
    Fail(500, "internal state poisoned by an earlier failure".into())
}

fn asset(content_type: &'static str, text: &'static str) -> Response {
    Response::text(content_type, text.to_string())
}

fn str_field<'a>(body: &'a Value, name: &str) -> Result<&'a str, Fail> {
    body.get(name)
        .and_then(Value::as_str)
        .ok_or_else(|| bad(format!("{name}: missing or not a string")))
}

/// A number field in degrees within `[lo, hi]` (0 when absent).
fn angle(body: &Value, name: &str, lo: f64, hi: f64) -> Result<f64, Fail> {
    angle_or(body, name, 0.0, lo, hi)
}

/// A number field in degrees within `[lo, hi]`, `default` when absent.
fn angle_or(body: &Value, name: &str, default: f64, lo: f64, hi: f64) -> Result<f64, Fail> {
    match body.get(name) {
        None => Ok(default),
        Some(v) => v
            .as_f64()
            .filter(|x| x.is_finite() && (lo..=hi).contains(x))
            .ok_or_else(|| {
                bad(format!(
                    "{name}: expected degrees in [{lo}, {hi}], got {}",
                    excerpt(&v.to_string())
                ))
            }),
    }
}

fn count(body: &Value, name: &str, default: usize, lo: usize, hi: usize) -> Result<usize, Fail> {
    match body.get(name) {
        None => Ok(default),
        Some(v) => v
            .as_u64()
            .and_then(|n| usize::try_from(n).ok())
            .filter(|n| (lo..=hi).contains(n))
            .ok_or_else(|| {
                bad(format!(
                    "{name}: expected a whole number in [{lo}, {hi}], got {}",
                    excerpt(&v.to_string())
                ))
            }),
    }
}

/// Every model with the parameter specs and claims of each variant (a variant can have other
/// parameters than the default: ggx's isotropic form has one `alpha`).
fn models() -> Out {
    let mut out = Vec::new();
    for item in registry::catalog()? {
        let mut variants = Vec::new();
        for v in &item.variants {
            let b = registry::build_default(item.model, Some(&v.name))?;
            variants.push(json!({
                "name": v.name, "claims": v.claims, "isotropic": v.isotropic, "params": b.param_specs(),
            }));
        }
        out.push(json!({
            "model": item.model, "summary": item.summary, "variants": variants, "choices": item.choices,
        }));
    }
    Ok(Response::json(&json!({ "models": out })))
}

/// A model as the page holds it: name, variant, parameter values by name, choices, label;
/// with a fit's report when it came from one.
fn descriptor(model: &dyn Brdf, report: Option<&FitReport>) -> crate::Result<Value> {
    let info = model.info();
    let specs = model.param_specs();
    let values = crate::model::params::unpack(info.name, &specs, &model.params())?;
    let mut params = Map::new();
    for (s, v) in specs.iter().zip(&values) {
        params.insert(
            s.name.into(),
            match s.kind {
                ParamKind::Scalar => json!(v.x),
                ParamKind::Rgb => json!([v.x, v.y, v.z]),
            },
        );
    }
    let choices: Map<String, Value> = model
        .choices()
        .into_iter()
        .map(|(k, v)| (k.to_string(), json!(v)))
        .collect();
    let mut d = json!({
        "kind": if report.is_some() { "fit" } else { "model" },
        "model": info.name,
        "variant": info.variant.unwrap_or("default"),
        "params": params,
        "choices": choices,
        "label": describe(model),
    });
    if let Some(r) = report {
        d["report"] =
            serde_json::to_value(r).map_err(|e| Error::encode("fit report", "json", e))?;
    }
    Ok(d)
}

/// Builds the model of a descriptor through the registry (every value checked there).
fn build_descriptor(d: &Value) -> Result<Box<dyn Brdf>, Fail> {
    let name = d
        .get("model")
        .and_then(Value::as_str)
        .ok_or_else(|| bad("brdf.model: missing or not a string"))?;
    let variant = match d.get("variant") {
        None => None,
        Some(Value::String(v)) => Some(v.as_str()),
        Some(_) => return Err(bad("brdf.variant: expected a string")),
    };
    let mut kv = Vec::new();
    if let Some(c) = d.get("choices") {
        let c = c
            .as_object()
            .ok_or_else(|| bad("brdf.choices: expected an object"))?;
        for (k, v) in c {
            let v = v
                .as_str()
                .ok_or_else(|| bad(format!("brdf.choices.{}: expected a string", excerpt(k))))?;
            kv.push((k.clone(), v.to_string()));
        }
    }
    if let Some(p) = d.get("params") {
        let p = p
            .as_object()
            .ok_or_else(|| bad("brdf.params: expected an object"))?;
        for (k, v) in p {
            let number = |x: &Value| x.as_f64().map(|f| format!("{f:?}"));
            let text = match v {
                Value::Array(a) if a.len() == 3 => a
                    .iter()
                    .map(number)
                    .collect::<Option<Vec<_>>>()
                    .map(|t| t.join(",")),
                other => number(other),
            };
            let text = text.ok_or_else(|| {
                bad(format!(
                    "brdf.params.{}: expected a number or [r, g, b]",
                    excerpt(k)
                ))
            })?;
            kv.push((k.clone(), text));
        }
    }
    Ok(registry::build(name, variant, &kv)?)
}

#[cfg(test)]
mod tests;
