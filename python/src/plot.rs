//! The plot kinds of `brdfkit plot`: each returns its data as a dict of NumPy arrays and,
//! given a path, also draws the figure to PNG or SVG (by extension) as the CLI does.

use crate::arrays::vec_to_array;
use crate::brdf::PyBrdf;
use crate::fitting::PyFit;
use crate::samples::PySampleSet;
use crate::{arg_error, OrRaise};
use brdfkit::plot::albedo::{albedo as albedo_data, AlbedoOptions};
use brdfkit::plot::cost::{cost_from_json, CostOptions};
use brdfkit::plot::fit::{fit_plot, FitPlotOptions};
use brdfkit::plot::lobe::{
    lobe as lobe_data, LobeOptions, LobePlot, Plane, Quantity, Radial, Source,
};
use brdfkit::plot::slice::{slice as slice_data, SliceOptions};
use brdfkit::plot::{render, Channel, Channels};
use brdfkit::Brdf;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

fn channel_name(c: Channel) -> &'static str {
    match c {
        Channel::Red => "r",
        Channel::Green => "g",
        Channel::Blue => "b",
        Channel::Luminance => "lum",
    }
}

fn radial(name: &str, decades: f64) -> PyResult<Radial> {
    match name {
        "linear" => Ok(Radial::Linear),
        "log" => Ok(Radial::Log { decades }),
        other => Err(arg_error(format!(
            "radial: got '{}', expected linear or log",
            brdfkit::error::excerpt(other)
        ))),
    }
}

/// One BRDF, one sample set, or a list of them, as plot sources (labels as the CLI's).
fn sources(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Source>> {
    let items: Vec<Bound<'_, PyAny>> = if let Ok(l) = obj.cast::<PyList>() {
        l.iter().collect()
    } else if let Ok(t) = obj.cast::<pyo3::types::PyTuple>() {
        t.iter().collect()
    } else {
        vec![obj.clone()]
    };
    if items.is_empty() {
        return Err(arg_error(
            "sources: expected at least one Brdf or SampleSet",
        ));
    }
    items
        .iter()
        .enumerate()
        .map(|(i, item)| {
            if let Ok(b) = item.cast::<PyBrdf>() {
                Ok(Source::model(b.get().inner.clone_box()))
            } else if let Ok(s) = item.cast::<PySampleSet>() {
                let set = s.get().set.clone();
                let label = match &set.provenance.file {
                    Some(f) => format!("measured: {}", f.display()),
                    None => format!("samples {}", i + 1),
                };
                Ok(Source::Samples { label, set })
            } else {
                Err(arg_error(format!(
                    "sources[{i}]: expected a Brdf (Model, Measured) or a SampleSet, got {}",
                    item.get_type().name()?
                )))
            }
        })
        .collect()
}

/// Computes a plot's data and, given a path, draws it there (PNG or SVG), all with the GIL
/// released: what every plot function does around its own data.
fn compute_and_draw<T, F>(
    py: Python<'_>,
    path: Option<PathBuf>,
    size: (u32, u32),
    compute: F,
) -> PyResult<T>
where
    T: brdfkit::plot::Figure + Send,
    F: FnOnce() -> brdfkit::Result<T> + Send,
{
    py.detach(|| {
        let plot = compute()?;
        if let Some(p) = &path {
            render(&plot, p, size)?;
        }
        Ok(plot)
    })
    .or_raise()
}

fn lobe_dict<'py>(py: Python<'py>, plot: &LobePlot) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("title", &plot.title)?;
    d.set_item("labels", &plot.labels)?;
    let panels = PyList::empty(py);
    for p in &plot.panels {
        let pd = PyDict::new(py);
        pd.set_item("theta_i_deg", p.theta_i_deg)?;
        let series = PyList::empty(py);
        for s in &p.series {
            let sd = PyDict::new(py);
            sd.set_item("source", s.source)?;
            sd.set_item("label", &s.label)?;
            sd.set_item(
                "plane",
                match s.plane {
                    Plane::Incidence => "incidence",
                    Plane::Perpendicular => "perpendicular",
                },
            )?;
            sd.set_item("channel", channel_name(s.channel))?;
            sd.set_item("measured", s.measured)?;
            sd.set_item("theta_o_deg", vec_to_array(py, s.theta_o_deg.clone()))?;
            sd.set_item("values", vec_to_array(py, s.values.clone()))?;
            series.append(sd)?;
        }
        pd.set_item("series", series)?;
        panels.append(pd)?;
    }
    d.set_item("panels", panels)?;
    Ok(d)
}

/// Polar lobes in the plane of incidence (and the perpendicular plane with
/// `perpendicular`), one panel per `theta_i` (degrees): curves for BRDFs, points for sample
/// sets within `tolerance` degrees. `quantity` "fr" or "fr-cos", `radial` "linear" or
/// "log" (`decades` below the peak), `channels` "lum", "r", "g", "b" or "rgb".
#[pyfunction]
#[pyo3(signature = (sources, theta_i = vec![30.0], perpendicular = false, quantity = "fr",
    radial = "linear", decades = 3.0, channels = "lum", steps = 361, tolerance = 2.0,
    title = None, path = None, size = (1200, 900)))]
#[allow(clippy::too_many_arguments)]
fn plot_lobe<'py>(
    py: Python<'py>,
    sources: &Bound<'py, PyAny>,
    theta_i: Vec<f64>,
    perpendicular: bool,
    quantity: &str,
    radial: &str,
    decades: f64,
    channels: &str,
    steps: usize,
    tolerance: f64,
    title: Option<String>,
    path: Option<PathBuf>,
    size: (u32, u32),
) -> PyResult<Bound<'py, PyDict>> {
    let src = self::sources(sources)?;
    let opts = LobeOptions {
        theta_i_deg: theta_i,
        perpendicular,
        quantity: Quantity::parse(quantity).or_raise()?,
        radial: self::radial(radial, decades)?,
        channels: Channels::parse(channels).or_raise()?,
        steps,
        tolerance_deg: tolerance,
        title,
    };
    let plot = compute_and_draw(py, path, size, || lobe_data(&src, &opts))?;
    lobe_dict(py, &plot)
}

/// The (θh, θd) slice of a BRDF at `phi_d` degrees as a heat map: `values` (n, n) indexed
/// `[θd, θh]`, 0 below the horizon; `channel` "lum", "r", "g" or "b"; log colour scale
/// over `decades` unless `log=False`.
#[pyfunction]
#[pyo3(signature = (brdf, resolution = 90, phi_d = 90.0, channel = "lum", log = true,
    decades = 5.0, title = None, path = None, size = (1200, 900)))]
#[allow(clippy::too_many_arguments)]
fn plot_slice<'py>(
    py: Python<'py>,
    brdf: &Bound<'py, PyBrdf>,
    resolution: usize,
    phi_d: f64,
    channel: &str,
    log: bool,
    decades: f64,
    title: Option<String>,
    path: Option<PathBuf>,
    size: (u32, u32),
) -> PyResult<Bound<'py, PyDict>> {
    let channel = match Channels::parse(channel).or_raise()? {
        Channels::One(c) => c,
        Channels::Rgb => {
            return Err(arg_error(
                "channel: a slice shows one channel: lum, r, g or b",
            ))
        }
    };
    let opts = SliceOptions {
        resolution,
        phi_d_deg: phi_d,
        channel,
        log,
        decades,
        title,
    };
    let b: &dyn Brdf = brdf.get().inner.as_ref();
    let label = brdfkit::plot::describe(b);
    let plot = compute_and_draw(py, path, size, || slice_data(b, &label, &opts))?;
    let n = plot.theta_h_deg.len();
    let d = PyDict::new(py);
    d.set_item("title", &plot.title)?;
    d.set_item("theta_h_deg", vec_to_array(py, plot.theta_h_deg.clone()))?;
    d.set_item("theta_d_deg", vec_to_array(py, plot.theta_d_deg.clone()))?;
    d.set_item(
        "values",
        vec_to_array(py, plot.values.clone()).reshape([plot.theta_d_deg.len(), n])?,
    )?;
    let below: Vec<f64> = plot
        .below_horizon
        .iter()
        .map(|b| f64::from(u8::from(*b)))
        .collect();
    let below = vec_to_array(py, below)
        .reshape([plot.theta_d_deg.len(), n])?
        .call_method1("astype", ("bool",))?;
    d.set_item("below_horizon", below)?;
    d.set_item("range", plot.range.to_vec())?;
    d.set_item("log", plot.log)?;
    d.set_item("channel", channel_name(plot.channel))?;
    Ok(d)
}

use numpy::PyArrayMethods;

/// Directional albedo against θo (degrees) for one or more BRDFs, by importance sampling
/// (`samples` per angle, seeded): per curve `albedo` and `std_error` arrays.
#[pyfunction]
#[pyo3(signature = (brdfs, theta_o = None, phi_o = 0.0, samples = 16384, channels = "lum",
    seed = 1, title = None, path = None, size = (1200, 900)))]
#[allow(clippy::too_many_arguments)]
fn plot_albedo<'py>(
    py: Python<'py>,
    brdfs: &Bound<'py, PyAny>,
    theta_o: Option<Vec<f64>>,
    phi_o: f64,
    samples: usize,
    channels: &str,
    seed: u64,
    title: Option<String>,
    path: Option<PathBuf>,
    size: (u32, u32),
) -> PyResult<Bound<'py, PyDict>> {
    let models: Vec<(String, Box<dyn Brdf>)> = sources(brdfs)?
        .into_iter()
        .enumerate()
        .map(|(i, s)| match s {
            Source::Model { label, brdf } => Ok((label, brdf)),
            Source::Samples { .. } => Err(arg_error(format!(
                "brdfs[{i}]: albedo needs a Brdf, not a SampleSet"
            ))),
        })
        .collect::<PyResult<_>>()?;
    let mut opts = AlbedoOptions {
        phi_o_deg: phi_o,
        samples,
        channels: Channels::parse(channels).or_raise()?,
        seed,
        title,
        ..AlbedoOptions::default()
    };
    if let Some(t) = theta_o {
        opts.theta_o_deg = t;
    }
    let plot = compute_and_draw(py, path, size, || albedo_data(&models, &opts))?;
    let d = PyDict::new(py);
    d.set_item("title", &plot.title)?;
    d.set_item("samples", plot.samples)?;
    let curves = PyList::empty(py);
    for c in &plot.curves {
        let cd = PyDict::new(py);
        cd.set_item("source", c.source)?;
        cd.set_item("label", &c.label)?;
        cd.set_item("channel", channel_name(c.channel))?;
        cd.set_item("theta_o_deg", vec_to_array(py, c.theta_o_deg.clone()))?;
        cd.set_item("albedo", vec_to_array(py, c.albedo.clone()))?;
        cd.set_item("std_error", vec_to_array(py, c.std_error.clone()))?;
        curves.append(cd)?;
    }
    d.set_item("curves", curves)?;
    Ok(d)
}

/// A fit against its data: lobe panels (measured points, fitted curves) and the histogram of
/// log10(f_fit / f_measured). `fit` is a `Fit` (or a `Model`), `samples` a `SampleSet`.
#[pyfunction]
#[pyo3(signature = (fit, samples, theta_i = None, channel = "lum", bins = 41, tolerance = 2.0,
    title = None, path = None, size = (1200, 900)))]
#[allow(clippy::too_many_arguments)]
fn plot_fit<'py>(
    py: Python<'py>,
    fit: &Bound<'py, PyAny>,
    samples: &Bound<'py, PySampleSet>,
    theta_i: Option<Vec<f64>>,
    channel: &str,
    bins: usize,
    tolerance: f64,
    title: Option<String>,
    path: Option<PathBuf>,
    size: (u32, u32),
) -> PyResult<Bound<'py, PyDict>> {
    let (model, report) = if let Ok(f) = fit.cast::<PyFit>() {
        let r = f.get().report.clone();
        (r.build_model().or_raise()?, Some(r))
    } else if let Ok(b) = fit.cast::<PyBrdf>() {
        (b.get().inner.clone_box(), None)
    } else {
        return Err(arg_error("fit: expected a Fit or a Model"));
    };
    let channel = match Channels::parse(channel).or_raise()? {
        Channels::One(c) => c,
        Channels::Rgb => {
            return Err(arg_error(
                "channel: a fit plot shows one channel: lum, r, g or b",
            ))
        }
    };
    let opts = FitPlotOptions {
        theta_i_deg: theta_i,
        tolerance_deg: tolerance,
        channel,
        bins,
        title,
        ..FitPlotOptions::default()
    };
    let set = &samples.get().set;
    let label = match &set.provenance.file {
        Some(f) => f.display().to_string(),
        None => "samples".to_string(),
    };
    let plot = compute_and_draw(py, path, size, || {
        fit_plot(model, report.as_ref(), set, &label, &opts)
    })?;
    let d = PyDict::new(py);
    d.set_item("title", &plot.title)?;
    d.set_item("lobes", lobe_dict(py, &plot.lobes)?)?;
    let r = &plot.residuals;
    let rd = PyDict::new(py);
    rd.set_item("edges", vec_to_array(py, r.edges.clone()))?;
    rd.set_item("counts", r.counts.clone())?;
    rd.set_item("median", r.median)?;
    rd.set_item("rms", r.rms)?;
    rd.set_item("used", r.used)?;
    rd.set_item("skipped", r.skipped)?;
    rd.set_item("clipped", r.clipped)?;
    d.set_item("residuals", rd)?;
    Ok(d)
}

/// Error against time from rows of JSON (a sweep, `brdfkit cost --json`, ...): `rows` a
/// list of dicts or a path of a JSON file; `x`, `y` the keys plotted on log axes.
#[pyfunction]
#[pyo3(signature = (rows, x = "cheap_ns_per_eval", y = "max_rel_error", group = Some("choice"),
    title = None, path = None, size = (1200, 900)))]
#[allow(clippy::too_many_arguments)]
fn plot_cost<'py>(
    py: Python<'py>,
    rows: &Bound<'py, PyAny>,
    x: &str,
    y: &str,
    group: Option<&str>,
    title: Option<String>,
    path: Option<PathBuf>,
    size: (u32, u32),
) -> PyResult<Bound<'py, PyDict>> {
    let (text, what) = match rows.extract::<PathBuf>() {
        Ok(p) if !rows.is_instance_of::<PyList>() => (
            std::fs::read_to_string(&p).map_err(|e| crate::err(brdfkit::Error::io(&p, e)))?,
            p.display().to_string(),
        ),
        _ => (crate::to_json_text(rows, "rows")?, "rows".to_string()),
    };
    let opts = CostOptions {
        x_key: x.to_string(),
        y_key: y.to_string(),
        group_key: group.map(str::to_string),
        title,
        ..CostOptions::default()
    };
    let plot = compute_and_draw(py, path, size, || cost_from_json(&text, &what, &opts))?;
    let d = PyDict::new(py);
    d.set_item("title", &plot.title)?;
    d.set_item(
        "x",
        vec_to_array(py, plot.points.iter().map(|p| p.x).collect()),
    )?;
    d.set_item(
        "y",
        vec_to_array(py, plot.points.iter().map(|p| p.y).collect()),
    )?;
    d.set_item(
        "labels",
        plot.points
            .iter()
            .map(|p| p.label.clone())
            .collect::<Vec<_>>(),
    )?;
    d.set_item(
        "group",
        plot.points.iter().map(|p| p.group).collect::<Vec<_>>(),
    )?;
    d.set_item("groups", plot.groups.clone())?;
    d.set_item("dropped", plot.dropped)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plot_lobe, m)?)?;
    m.add_function(wrap_pyfunction!(plot_slice, m)?)?;
    m.add_function(wrap_pyfunction!(plot_albedo, m)?)?;
    m.add_function(wrap_pyfunction!(plot_fit, m)?)?;
    m.add_function(wrap_pyfunction!(plot_cost, m)?)?;
    Ok(())
}
