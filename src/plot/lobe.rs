//! The polar lobe: `f_r` (or `f_r · cos θo`) for a fixed `θi` as `θo` sweeps from −90° to
//! 90° in the plane of incidence, optionally also in the perpendicular plane, for several
//! models, fit results and measured sample sets overlaid, one panel per `θi`.
//!
//! Geometry (local frame, ARCHITECTURE.md): the light lies at `φi = 0`, `wi = (sin θi, 0,
//! cos θi)`. In the plane of incidence a signed `θo` means `wo = (−sin θo, 0, cos θo)`:
//! positive angles lie on the mirror side (`φo = 180°`), drawn to the right; the incident
//! direction is drawn at `−θi` (left) and the mirror direction at `+θi`. The perpendicular
//! plane is the plane through the normal at right angles to the plane of incidence:
//! `wo = (0, sin θo, cos θo)` (`φo = ±90°`).
//!
//! A measured [`SampleSet`] contributes the samples whose `θi` lies within `tolerance_deg` of
//! the panel's and whose `wo` lies within `tolerance_deg` of the plane, after rotating each
//! pair so that `φi = 0` (right for isotropic data, which is what the measured formats hold).

use super::draw::{self, Dash, LegendEntry, Look, Polar, RadialAxis, INK};
use super::{describe, Channel, Channels, Figure, OrDraw};
use crate::data::SampleSet;
use crate::error::{excerpt, Error, Result};
use crate::geometry::spherical_direction;
use crate::Brdf;
use glam::DVec3;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};
use std::path::Path;

/// What the radius shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// `f_r` in 1/sr.
    Fr,
    /// `f_r · cos θo`: the reflected radiance per unit irradiance seen from `wo`, which
    /// removes the grazing growth of the lobes.
    FrCos,
}

impl Quantity {
    /// Parses `fr` or `fr-cos` (`frcos`, `cos`).
    pub fn parse(text: &str) -> Result<Self> {
        match text.trim().to_ascii_lowercase().as_str() {
            "fr" | "f" => Ok(Quantity::Fr),
            "fr-cos" | "frcos" | "cos" | "fr*cos" => Ok(Quantity::FrCos),
            _ => Err(Error::argument(
                "quantity",
                format!("got '{}', expected fr or fr-cos", excerpt(text)),
            )),
        }
    }

    /// The axis title.
    #[must_use]
    pub fn title(self) -> &'static str {
        match self {
            Quantity::Fr => "f_r (1/sr)",
            Quantity::FrCos => "f_r · cos θo (1/sr)",
        }
    }
}

/// How the radius maps values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Radial {
    Linear,
    /// Logarithmic over this many decades below the panel's largest value.
    Log {
        decades: f64,
    },
}

/// Which plane a series lies in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Plane {
    Incidence,
    Perpendicular,
}

impl Plane {
    /// `wo` at a signed angle in this plane (see the module docs).
    #[inline]
    #[must_use]
    pub fn wo(self, theta_o_deg: f64) -> DVec3 {
        let (s, c) = theta_o_deg.to_radians().sin_cos();
        match self {
            Plane::Incidence => DVec3::new(-s, 0.0, c),
            Plane::Perpendicular => DVec3::new(0.0, s, c),
        }
    }
}

/// The light direction at `θi` (degrees), `φi = 0`.
#[inline]
#[must_use]
pub fn wi_at(theta_i_deg: f64) -> DVec3 {
    spherical_direction(theta_i_deg.to_radians(), 0.0)
}

/// One thing to draw: a model (analytic, fitted or a measured table with a lookup) as
/// curves, or measured samples as points.
// A plot holds a few sources, so the inline sample set's size does not matter.
#[allow(clippy::large_enum_variant)]
pub enum Source {
    Model { label: String, brdf: Box<dyn Brdf> },
    Samples { label: String, set: SampleSet },
}

impl Source {
    /// A model labelled with its name and parameters.
    #[must_use]
    pub fn model(brdf: Box<dyn Brdf>) -> Self {
        Source::Model {
            label: describe(brdf.as_ref()),
            brdf,
        }
    }

    /// The legend label.
    #[must_use]
    pub fn label(&self) -> &str {
        match self {
            Source::Model { label, .. } | Source::Samples { label, .. } => label,
        }
    }
}

/// Settings of a lobe plot.
#[derive(Clone, Debug, PartialEq)]
pub struct LobeOptions {
    /// One panel per incident angle, degrees in `[0, 90)`.
    pub theta_i_deg: Vec<f64>,
    /// Also draw the perpendicular plane (dashed).
    pub perpendicular: bool,
    pub quantity: Quantity,
    pub radial: Radial,
    pub channels: Channels,
    /// Number of θo values from −90° to 90° (the mirror angle is always added).
    pub steps: usize,
    /// How far (degrees) a measured sample may lie from the panel's θi and from the plane.
    pub tolerance_deg: f64,
    /// Replaces the automatic title.
    pub title: Option<String>,
}

impl Default for LobeOptions {
    fn default() -> Self {
        LobeOptions {
            theta_i_deg: vec![30.0],
            perpendicular: false,
            quantity: Quantity::Fr,
            radial: Radial::Linear,
            channels: Channels::One(Channel::Luminance),
            steps: 361,
            tolerance_deg: 2.0,
            title: None,
        }
    }
}

/// One plotted curve or point set.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Index into the sources (fixes the colour).
    pub source: usize,
    pub label: String,
    pub plane: Plane,
    pub channel: Channel,
    /// True for measured points, false for a curve.
    pub measured: bool,
    /// Signed θo in degrees (see the module docs), increasing.
    pub theta_o_deg: Vec<f64>,
    /// The plotted quantity at each θo.
    pub values: Vec<f64>,
}

/// The series of one incident angle.
#[derive(Clone, Debug, PartialEq)]
pub struct LobePanel {
    pub theta_i_deg: f64,
    pub series: Vec<Series>,
}

/// A computed lobe plot: the data, and [`Figure`] to draw it.
#[derive(Clone, Debug, PartialEq)]
pub struct LobePlot {
    pub title: String,
    pub quantity: Quantity,
    pub radial: Radial,
    pub channels: Channels,
    /// The source labels, in colour order.
    pub labels: Vec<String>,
    pub panels: Vec<LobePanel>,
}

fn check_theta_i(values: &[f64]) -> Result<()> {
    if values.is_empty() {
        return Err(Error::argument(
            "theta_i",
            "expected at least one incident angle",
        ));
    }
    for &t in values {
        if !(t.is_finite() && (0.0..90.0).contains(&t)) {
            return Err(Error::argument(
                "theta_i",
                format!("θi = {t}° is outside [0°, 90°)"),
            ));
        }
    }
    Ok(())
}

/// The θo grid: `steps` values from −90° to 90° plus the mirror angle, sorted.
fn theta_grid(steps: usize, mirror_deg: f64) -> Vec<f64> {
    let n = steps.max(3);
    let mut g: Vec<f64> = (0..n)
        .map(|k| -90.0 + 180.0 * k as f64 / (n - 1) as f64)
        .collect();
    g.push(mirror_deg);
    g.sort_by(f64::total_cmp);
    g.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    g
}

/// Evaluates the lobe curves of one model at one incident angle.
#[must_use]
pub fn model_curve(
    brdf: &dyn Brdf,
    theta_i_deg: f64,
    plane: Plane,
    quantity: Quantity,
    channel: Channel,
    theta_o_deg: &[f64],
) -> Vec<f64> {
    let wi = wi_at(theta_i_deg);
    theta_o_deg
        .iter()
        .map(|&t| {
            let wo = plane.wo(t);
            let f = channel.of(brdf.eval(wi, wo));
            match quantity {
                Quantity::Fr => f,
                Quantity::FrCos => f * wo.z.max(0.0),
            }
        })
        .collect()
}

/// The measured samples near one incident angle and plane, as (signed θo, value).
#[must_use]
pub fn measured_points(
    set: &SampleSet,
    theta_i_deg: f64,
    plane: Plane,
    quantity: Quantity,
    channel: Channel,
    tolerance_deg: f64,
) -> (Vec<f64>, Vec<f64>) {
    measured_points_of(
        &set.pairs,
        &set.values,
        theta_i_deg,
        plane,
        quantity,
        channel,
        tolerance_deg,
    )
}

/// [`measured_points`] of parallel `pairs` and `values` (any subset of a set holding every
/// sample near `theta_i_deg` gives the same points: a caller with the samples sorted by θi
/// passes the range it needs). Points at the same angle are ordered by value, so the order
/// of the input does not show.
pub fn measured_points_of(
    pairs: &[[DVec3; 2]],
    values: &[crate::Rgb],
    theta_i_deg: f64,
    plane: Plane,
    quantity: Quantity,
    channel: Channel,
    tolerance_deg: f64,
) -> (Vec<f64>, Vec<f64>) {
    let tol = tolerance_deg.to_radians();
    let t_i = theta_i_deg.to_radians();
    let mut pts: Vec<(f64, f64)> = Vec::new();
    for ([wi, wo], v) in pairs.iter().zip(values) {
        if wi.z <= 0.0 || wo.z <= 0.0 || !v.is_finite() {
            continue;
        }
        let (th_i, phi_i) = crate::geometry::spherical_angles(*wi);
        if (th_i - t_i).abs() > tol {
            continue;
        }
        // Rotate the pair about z so that φi = 0.
        let (s, c) = (-phi_i).sin_cos();
        let w = DVec3::new(wo.x * c - wo.y * s, wo.x * s + wo.y * c, wo.z);
        let (off_plane, signed) = match plane {
            Plane::Incidence => (w.y.abs().min(1.0).asin(), (-w.x).atan2(w.z)),
            Plane::Perpendicular => (w.x.abs().min(1.0).asin(), w.y.atan2(w.z)),
        };
        if off_plane > tol {
            continue;
        }
        let f = channel.of(*v);
        let value = match quantity {
            Quantity::Fr => f,
            Quantity::FrCos => f * wo.z,
        };
        pts.push((signed.to_degrees(), value));
    }
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    pts.into_iter().unzip()
}

/// Computes every panel of a lobe plot.
pub fn lobe(sources: &[Source], opts: &LobeOptions) -> Result<LobePlot> {
    check_theta_i(&opts.theta_i_deg)?;
    if sources.is_empty() {
        return Err(Error::argument(
            "sources",
            "nothing to plot: give at least one model, fit file or data file",
        ));
    }
    if !(opts.tolerance_deg.is_finite() && opts.tolerance_deg > 0.0) {
        return Err(Error::argument(
            "tolerance",
            format!(
                "expected a positive angle in degrees, got {}",
                opts.tolerance_deg
            ),
        ));
    }
    if let Radial::Log { decades } = opts.radial {
        if !(decades.is_finite() && (1.0..=30.0).contains(&decades)) {
            return Err(Error::argument(
                "decades",
                format!("expected 1 to 30 decades, got {decades}"),
            ));
        }
    }
    for s in sources {
        if let Source::Samples { label, set } = s {
            if set.is_empty() {
                return Err(Error::data(label.clone(), "the sample set is empty"));
            }
            set.validate()?;
        }
    }
    let planes: Vec<Plane> = if opts.perpendicular {
        vec![Plane::Incidence, Plane::Perpendicular]
    } else {
        vec![Plane::Incidence]
    };
    let channels = opts.channels.list();
    let mut panels = Vec::new();
    let mut measured_found = vec![false; sources.len()];
    for &theta_i in &opts.theta_i_deg {
        let grid = theta_grid(opts.steps, theta_i);
        let mut series = Vec::new();
        for (k, src) in sources.iter().enumerate() {
            for &plane in &planes {
                for &channel in &channels {
                    let (theta_o_deg, values, measured) = match src {
                        Source::Model { brdf, .. } => {
                            let v = model_curve(
                                brdf.as_ref(),
                                theta_i,
                                plane,
                                opts.quantity,
                                channel,
                                &grid,
                            );
                            (grid.clone(), v, false)
                        }
                        Source::Samples { set, .. } => {
                            let (t, v) = measured_points(
                                set,
                                theta_i,
                                plane,
                                opts.quantity,
                                channel,
                                opts.tolerance_deg,
                            );
                            measured_found[k] |= !t.is_empty();
                            (t, v, true)
                        }
                    };
                    series.push(Series {
                        source: k,
                        label: src.label().to_string(),
                        plane,
                        channel,
                        measured,
                        theta_o_deg,
                        values,
                    });
                }
            }
        }
        panels.push(LobePanel {
            theta_i_deg: theta_i,
            series,
        });
    }
    for (k, src) in sources.iter().enumerate() {
        if let Source::Samples { label, set } = src {
            if !measured_found[k] {
                let info = crate::data::FileInfo::from_samples(Default::default(), set);
                let cover = info
                    .theta_i_deg
                    .map(|[a, b]| format!("; its θi covers {a:.1}° to {b:.1}°"))
                    .unwrap_or_default();
                return Err(Error::data(
                    label.clone(),
                    format!(
                        "no sample lies within {}° of the requested θi and plane{cover}",
                        opts.tolerance_deg
                    ),
                ));
            }
        }
    }
    let title = opts.title.clone().unwrap_or_else(|| {
        let what = match opts.quantity {
            Quantity::Fr => "f_r",
            Quantity::FrCos => "f_r · cos θo",
        };
        let plane = if opts.perpendicular {
            "plane of incidence (solid) and perpendicular plane (dashed)"
        } else {
            "plane of incidence"
        };
        if sources.len() == 1 {
            format!("{what} of {} in the {plane}", sources[0].label())
        } else {
            format!("{what} in the {plane}")
        }
    });
    Ok(LobePlot {
        title,
        quantity: opts.quantity,
        radial: opts.radial,
        channels: opts.channels,
        labels: sources.iter().map(|s| s.label().to_string()).collect(),
        panels,
    })
}

/// Computes a lobe plot and draws it to `path` (PNG or SVG by extension); returns the data.
pub fn plot_lobe(
    sources: &[Source],
    opts: &LobeOptions,
    path: &Path,
    size: (u32, u32),
) -> Result<LobePlot> {
    let plot = lobe(sources, opts)?;
    super::render(&plot, path, size)?;
    Ok(plot)
}

/// How one series is drawn: colour per source (per channel when one source shows RGB),
/// dashed in the perpendicular plane, points for measured data.
#[derive(Clone, Copy, Debug)]
struct SeriesLook {
    colour: RGBColor,
    dash: Dash,
    hollow: bool,
}

impl LobePlot {
    fn series_look(&self, s: &Series) -> SeriesLook {
        let rgb = self.channels == Channels::Rgb;
        let single_rgb = rgb && self.labels.len() == 1;
        let colour = if single_rgb {
            match s.channel {
                Channel::Red => RGBColor(214, 39, 40),
                Channel::Green => RGBColor(44, 160, 44),
                Channel::Blue => RGBColor(31, 119, 180),
                Channel::Luminance => INK,
            }
        } else {
            super::colour(s.source)
        };
        let dash = match (s.plane, rgb && !single_rgb, s.channel) {
            (Plane::Perpendicular, _, _) => Some((12.0, 7.0)),
            (_, true, Channel::Green) => Some((6.0, 5.0)),
            (_, true, Channel::Blue) => Some((2.0, 5.0)),
            _ => None,
        };
        SeriesLook {
            colour,
            dash,
            hollow: s.plane == Plane::Perpendicular,
        }
    }

    fn legend_entries(&self) -> Vec<LegendEntry> {
        let mut out: Vec<LegendEntry> = Vec::new();
        let Some(first) = self.panels.first() else {
            return out;
        };
        let rgb = self.channels == Channels::Rgb;
        for s in &first.series {
            let look = self.series_look(s);
            let mut label = s.label.clone();
            if rgb {
                label = if self.labels.len() == 1 {
                    s.channel.short().to_string()
                } else {
                    format!("{label} {}", s.channel.short())
                };
            }
            if s.plane == Plane::Perpendicular {
                // One grey entry below explains the dashes for every source.
                continue;
            }
            if out.iter().any(|e| e.label == label) {
                continue;
            }
            out.push(LegendEntry {
                label,
                colour: look.colour,
                dash: look.dash,
                marker: s.measured,
                hollow: look.hollow,
            });
        }
        if first.series.iter().any(|s| s.plane == Plane::Perpendicular) {
            out.push(LegendEntry {
                label: "perpendicular plane".to_string(),
                colour: draw::MUTED,
                dash: Some((12.0, 7.0)),
                marker: false,
                hollow: false,
            });
        }
        out.push(LegendEntry {
            label: "light (incident)".to_string(),
            colour: draw::LIGHT,
            dash: None,
            marker: false,
            hollow: false,
        });
        out.push(LegendEntry {
            label: "mirror direction".to_string(),
            colour: draw::MUTED,
            dash: Some((10.0, 6.0)),
            marker: false,
            hollow: false,
        });
        out
    }

    /// Draws the panels into `area` (no title, no legend): the fit plot reuses this.
    pub(crate) fn draw_panels<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        look: Look,
    ) -> Result<(), String> {
        let n = self.panels.len().max(1);
        let (w, h) = area.dim_in_pixel();
        let (w, h) = (f64::from(w), f64::from(h));
        // The column count that gives the largest half-discs (each needs about 2r × 1.3r).
        let cols = (1..=n)
            .max_by(|&a, &b| {
                let r = |c: usize| {
                    let rows = n.div_ceil(c) as f64;
                    (w / c as f64 / 2.2).min(h / rows / 1.45)
                };
                r(a).total_cmp(&r(b))
            })
            .unwrap_or(1);
        let rows = n.div_ceil(cols);
        let cells = area.split_evenly((rows, cols));
        for (panel, cell) in self.panels.iter().zip(cells.iter()) {
            self.draw_panel(cell, panel, look)?;
        }
        Ok(())
    }

    fn draw_panel<DB: DrawingBackend>(
        &self,
        cell: &DrawingArea<DB, Shift>,
        panel: &LobePanel,
        look: Look,
    ) -> Result<(), String> {
        let max = panel
            .series
            .iter()
            .flat_map(|s| s.values.iter().copied())
            .filter(|v| v.is_finite())
            .fold(0.0_f64, f64::max);
        let axis = match self.radial {
            Radial::Linear => RadialAxis::linear(max),
            Radial::Log { decades } => RadialAxis::log(max, decades),
        };
        let (w, h) = cell.dim_in_pixel();
        let caption_h = look.label() * 1.6;
        let polar = Polar::fit(f64::from(w), f64::from(h), caption_h, look, axis);
        // Say so when a measured source has nothing near this panel's angle.
        let missing = panel
            .series
            .iter()
            .any(|s| s.measured && s.plane == Plane::Incidence && s.values.is_empty());
        let caption = if missing {
            format!(
                "θi = {}° (no measured sample within the tolerance)",
                super::fmt_num(panel.theta_i_deg)
            )
        } else {
            format!("θi = {}°", super::fmt_num(panel.theta_i_deg))
        };
        draw::text(
            cell,
            &caption,
            ((f64::from(w) / 2.0) as i32, (caption_h * 0.55) as i32),
            look.label(),
            &INK,
            (HPos::Center, VPos::Center),
        )?;
        let radial_title = match self.radial {
            Radial::Linear => self.quantity.title().to_string(),
            Radial::Log { .. } => format!("{}, log", self.quantity.title()),
        };
        polar.draw_grid(cell, look, &radial_title)?;
        polar.draw_directions(cell, look, panel.theta_i_deg)?;
        // Measured points first, so the curves stay visible on top of dense data.
        let (points, curves): (Vec<&Series>, Vec<&Series>) =
            panel.series.iter().partition(|s| s.measured);
        for s in points.into_iter().chain(curves) {
            let sl = self.series_look(s);
            if s.measured {
                let style = if sl.hollow {
                    ShapeStyle::from(&sl.colour).stroke_width(1)
                } else {
                    ShapeStyle::from(&sl.colour.mix(0.75)).filled()
                };
                let r = look.px(3.5);
                for (t, v) in s.theta_o_deg.iter().zip(&s.values) {
                    if let Some((x, y)) = polar.at(*t, *v) {
                        cell.draw(&Circle::new((x.round() as i32, y.round() as i32), r, style))
                            .or_draw()?;
                    }
                }
            } else {
                let pts: Vec<Option<(f64, f64)>> = s
                    .theta_o_deg
                    .iter()
                    .zip(&s.values)
                    .map(|(t, v)| polar.at(*t, *v))
                    .collect();
                // The perpendicular plane is thinner as well as dashed, so it stays apart from
                // the G/B dashes of an RGB plot of several sources.
                let width = if s.plane == Plane::Perpendicular {
                    (look.line() * 2).div_ceil(3)
                } else {
                    look.line()
                };
                let style = ShapeStyle::from(&sl.colour).stroke_width(width);
                draw::path(cell, &pts, style, sl.dash, look)?;
            }
        }
        Ok(())
    }
}

impl LobePlot {
    /// The legend strip and the panels below it (everything but the title).
    pub(crate) fn draw_with_legend<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        look: Look,
    ) -> Result<(), String> {
        let entries = self.legend_entries();
        let lh = draw::legend_height(area, &entries, look)?;
        let (legend_area, panels) = area.split_vertically(lh + look.px(8.0));
        draw::legend(&legend_area, &entries, look)?;
        self.draw_panels(&panels, look)
    }
}

impl Figure for LobePlot {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let look = Look::of(root);
        let root = root.margin(look.px(12.0), look.px(12.0), look.px(16.0), look.px(16.0));
        let rest = draw::title(&root, &self.title, look)?;
        self.draw_with_legend(&rest, look)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::registry;

    #[test]
    fn grid_holds_the_ends_and_the_mirror_angle() {
        let g = theta_grid(361, 33.3);
        assert_eq!(g.first(), Some(&-90.0));
        assert_eq!(g.last(), Some(&90.0));
        assert!(g.contains(&33.3));
        assert_eq!(g.len(), 362);
        assert_eq!(theta_grid(361, 30.0).len(), 361);
    }

    #[test]
    fn planes_put_the_mirror_on_the_positive_side() {
        let wi = wi_at(40.0);
        let wo = Plane::Incidence.wo(40.0);
        assert!((wo - crate::geometry::mirror(wi)).length() < 1e-15);
        assert!((Plane::Incidence.wo(-40.0) - wi).length() < 1e-15);
        assert!(Plane::Perpendicular.wo(30.0).y > 0.0);
    }

    #[test]
    fn measured_points_select_the_plane_and_angle() {
        let mut set = SampleSet::default();
        let wi = wi_at(30.0);
        set.push(wi, Plane::Incidence.wo(30.0), crate::Rgb::splat(2.0));
        set.push(wi, Plane::Incidence.wo(-50.0), crate::Rgb::splat(1.0));
        set.push(wi, Plane::Perpendicular.wo(20.0), crate::Rgb::splat(3.0));
        set.push(
            wi_at(50.0),
            Plane::Incidence.wo(50.0),
            crate::Rgb::splat(4.0),
        );
        // The same geometry rotated by φ = 1 rad must be found too (isotropic data).
        let rot = |w: DVec3| {
            let (s, c) = 1.0_f64.sin_cos();
            DVec3::new(w.x * c - w.y * s, w.x * s + w.y * c, w.z)
        };
        set.push(
            rot(wi),
            rot(Plane::Incidence.wo(10.0)),
            crate::Rgb::splat(5.0),
        );
        let (t, v) = measured_points(
            &set,
            30.0,
            Plane::Incidence,
            Quantity::Fr,
            Channel::Red,
            1.0,
        );
        assert_eq!(v, vec![1.0, 5.0, 2.0]);
        assert!(
            (t[0] + 50.0).abs() < 1e-9 && (t[1] - 10.0).abs() < 1e-9 && (t[2] - 30.0).abs() < 1e-9
        );
        let (t, v) = measured_points(
            &set,
            30.0,
            Plane::Perpendicular,
            Quantity::Fr,
            Channel::Red,
            1.0,
        );
        assert_eq!(v, vec![3.0]);
        assert!((t[0] - 20.0).abs() < 1e-9);
    }

    #[test]
    fn bad_angles_are_refused_in_one_line() {
        let src = vec![Source::model(
            registry::build_default("lambert", None).unwrap(),
        )];
        for bad in [vec![90.0], vec![-1.0], vec![f64::NAN], vec![]] {
            let opts = LobeOptions {
                theta_i_deg: bad,
                ..LobeOptions::default()
            };
            let err = lobe(&src, &opts).unwrap_err();
            assert!(
                matches!(&err, Error::InvalidArgument { param, .. } if param == "theta_i"),
                "{err:?}"
            );
            let err = err.to_string();
            assert!(err.starts_with("theta_i: ") && !err.contains('\n'), "{err}");
        }
    }
}
