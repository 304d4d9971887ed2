//! Validation results of a model against the cases: per channel the ISO/TS 18571 rating and its
//! four parts, the peaks of model and test and whether the model's peak is inside the corridor;
//! written as `validation.json`, one CSV of model and test curves per channel and a
//! self-contained `report.html` ([`write_report`]).
//!
//! The caller (`crashkit validate`) runs the set-ups and hands over one [`ModelCurve`] per
//! channel, in SI units, on the channel's abscissa and in its sign convention (see the
//! channel's `sign` in its `case.toml`).

mod html;
mod synthetic;
mod write;

pub use synthetic::synthetic_models;
pub use write::{write_report, ReportError};

use crate::curve::Grid;
use crate::reference::SampledReference;
use crate::validation::{Case, Channel};
use crate::{rate, Curve, Grade, Params, RateOptions, Rating};
use serde::{Deserialize, Serialize};

/// A model's curve for one channel of one case (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelCurve {
    pub case: String,
    pub channel: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

/// A picture for the report's kinematics slot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Picture {
    /// SVG text, embedded as it is.
    Svg { caption: String, svg: String },
    /// PNG bytes, embedded as a data URL.
    Png { caption: String, png: Vec<u8> },
}

/// What the report says about the model.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ReportMeta {
    pub title: String,
    /// Body model (M50, F50).
    pub occupant: String,
    /// Version of the model (and of crashkit).
    pub model_version: String,
    /// Hash of the model's parameter set.
    pub parameter_hash: String,
    /// Free notes (calibration, set-up simplifications).
    pub notes: Vec<String>,
    /// Side-view kinematics of the sled case (e.g. at 0, 40, 80 and 120 ms).
    pub kinematics: Option<Picture>,
    /// Set-ups the caller could not run, and why (their channels are reported "not run").
    pub not_run: Vec<NotRun>,
    /// Where the report came from (inputs, crashkit version and commit, date, command
    /// line): the page's metadata block, when given.
    #[serde(default)]
    pub run: Option<plot::RunInfo>,
}

/// A case, or one channel of it, that the caller did not run, with the reason.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NotRun {
    pub case: String,
    /// The channel; `None` for every channel of the case without a model curve.
    pub channel: Option<String>,
    pub reason: String,
}

impl ReportMeta {
    /// Why the model has no curve for `channel` of `case`, if the caller said.
    pub fn not_run_reason(&self, case: &str, channel: &str) -> Option<&str> {
        let hit = |n: &&NotRun, exact: bool| {
            n.case == case && if exact { n.channel.as_deref() == Some(channel) } else { n.channel.is_none() }
        };
        let pick = self
            .not_run
            .iter()
            .find(|n| hit(n, true))
            .or_else(|| self.not_run.iter().find(|n| hit(n, false)));
        pick.map(|n| n.reason.as_str())
    }
}

/// One row of the results: a channel of a case. Values in SI units (`unit`, `x_unit`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelResult {
    pub case: String,
    pub channel: String,
    /// Overall ISO/TS 18571 rating (None when the channel could not be rated).
    pub iso18571: Option<f64>,
    pub corridor: Option<f64>,
    pub phase: Option<f64>,
    pub magnitude: Option<f64>,
    pub slope: Option<f64>,
    pub peak_model: Option<f64>,
    pub peak_test: Option<f64>,
    /// The model's peak is inside the test's peak corridor or within 15 % of the test's peak.
    pub inside_corridor: Option<bool>,
    pub grade: Option<Grade>,
    /// Whether the channel counts in the means.
    pub primary: bool,
    /// SI unit of the peaks.
    pub unit: String,
    /// SI unit of the abscissa.
    pub x_unit: String,
    pub peak_model_at: Option<f64>,
    pub peak_test_at: Option<f64>,
    /// Range of the test's peaks (individual traces' peaks or the corridor bounds' peaks).
    pub peak_corridor: Option<[f64; 2]>,
    pub peak_in_corridor: Option<bool>,
    pub peak_within_15pct: Option<bool>,
    /// Model shift found by the phase score (positive: the model lags).
    pub shift: Option<f64>,
    /// Interval of evaluation.
    pub interval: [f64; 2],
    pub samples: usize,
    /// How the reference was built from the test data.
    pub reference: String,
    /// Why the channel was not rated.
    pub error: Option<String>,
}

/// Mean rating of one case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseMean {
    pub case: String,
    /// Mean ISO rating over the case's primary channels (unrated ones count 0).
    pub mean_iso18571: f64,
    pub primary_channels: usize,
    pub rated: usize,
    /// Primary channels whose model peak is inside the corridor or within 15 %.
    pub peaks_inside: usize,
}

/// All results (the JSON of `validation.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValidationSummary {
    pub cases: Vec<ChannelResult>,
    /// Mean ISO rating over all primary channels of all cases (unrated ones count 0).
    pub mean_iso18571: f64,
    pub case_means: Vec<CaseMean>,
    pub occupant: String,
    pub model_version: String,
    pub parameter_hash: String,
    /// The metric's parameters.
    pub params: Params,
    /// What the caller did not run, and why.
    pub not_run: Vec<NotRun>,
}

/// One evaluated channel, with the sampled curves for plots and CSV files.
#[derive(Debug, Clone)]
pub struct Evaluated<'a> {
    pub case: &'a Case,
    pub channel: &'a Channel,
    pub grid: Grid,
    pub reference: Option<SampledReference>,
    pub rating: Result<Rating, String>,
}

/// Everything [`evaluate`] computes.
#[derive(Debug, Clone)]
pub struct Evaluation<'a> {
    pub summary: ValidationSummary,
    pub channels: Vec<Evaluated<'a>>,
}

/// Rates every channel of `cases` against the model curves. A model curve for a channel that
/// does not exist, or two curves for one channel, is an error; a channel without a model curve,
/// or one that cannot be rated, is reported with its reason and counts 0 in the means.
pub fn evaluate<'a>(
    cases: &'a [Case],
    models: &[ModelCurve],
    meta: &ReportMeta,
    params: &Params,
) -> Result<Evaluation<'a>, ReportError> {
    params.check().map_err(ReportError::Params)?;
    for (i, m) in models.iter().enumerate() {
        let known = cases.iter().any(|c| c.info.name == m.case && c.channel(&m.channel).is_some());
        if !known {
            return Err(ReportError::UnknownChannel { case: m.case.clone(), channel: m.channel.clone() });
        }
        if models[..i].iter().any(|o| o.case == m.case && o.channel == m.channel) {
            return Err(ReportError::Duplicate { case: m.case.clone(), channel: m.channel.clone() });
        }
    }
    let mut rows = Vec::new();
    let mut channels = Vec::new();
    for case in cases {
        for ch in &case.channels {
            let model = models.iter().find(|m| m.case == case.info.name && m.channel == ch.name);
            let ev = evaluate_channel(case, ch, model, meta, params);
            rows.push(row(&ev));
            channels.push(ev);
        }
    }
    let case_means = cases
        .iter()
        .map(|c| {
            let p: Vec<&ChannelResult> = rows.iter().filter(|r| r.case == c.info.name && r.primary).collect();
            CaseMean {
                case: c.info.name.clone(),
                mean_iso18571: mean(&p),
                primary_channels: p.len(),
                rated: p.iter().filter(|r| r.iso18571.is_some()).count(),
                peaks_inside: p.iter().filter(|r| r.inside_corridor == Some(true)).count(),
            }
        })
        .collect();
    let primary: Vec<&ChannelResult> = rows.iter().filter(|r| r.primary).collect();
    let summary = ValidationSummary {
        mean_iso18571: mean(&primary),
        cases: rows,
        case_means,
        occupant: meta.occupant.clone(),
        model_version: meta.model_version.clone(),
        parameter_hash: meta.parameter_hash.clone(),
        params: *params,
        not_run: meta.not_run.clone(),
    };
    Ok(Evaluation { summary, channels })
}

fn mean(rows: &[&ChannelResult]) -> f64 {
    if rows.is_empty() {
        return 0.0;
    }
    rows.iter().map(|r| r.iso18571.unwrap_or(0.0)).sum::<f64>() / rows.len() as f64
}

fn evaluate_channel<'a>(
    case: &'a Case,
    ch: &'a Channel,
    model: Option<&ModelCurve>,
    meta: &ReportMeta,
    params: &Params,
) -> Evaluated<'a> {
    // the case loader checked the grid and the reference's coverage
    let grid = ch.grid().unwrap_or(Grid { x0: ch.interval.0, step: ch.step, n: 0 });
    let reference = ch.source.on_grid(&grid).ok();
    let rating = match model {
        None => Err(match meta.not_run_reason(&case.info.name, &ch.name) {
            Some(r) => format!("not run: {r}"),
            None => "no model curve for this channel".to_string(),
        }),
        Some(m) => {
            Curve::new(m.x.clone(), m.y.clone()).map_err(|e| format!("model curve: {e}")).and_then(|c| {
                let opts = RateOptions {
                    interval: Some(ch.interval),
                    step: ch.step,
                    peak: ch.peak,
                    params: *params,
                };
                rate(&ch.source, &c, &opts).map_err(|e| e.to_string())
            })
        }
    };
    Evaluated { case, channel: ch, grid, reference, rating }
}

fn row(ev: &Evaluated) -> ChannelResult {
    let ch = ev.channel;
    let peak_test = ev.reference.as_ref().and_then(|r| ch.peak.peak(&r.mean));
    let mut out = ChannelResult {
        case: ev.case.info.name.clone(),
        channel: ch.name.clone(),
        iso18571: None,
        corridor: None,
        phase: None,
        magnitude: None,
        slope: None,
        peak_model: None,
        peak_test: peak_test.map(|p| p.1),
        inside_corridor: None,
        grade: None,
        primary: ch.primary,
        unit: ch.y_si.clone(),
        x_unit: ch.x_si.clone(),
        peak_model_at: None,
        peak_test_at: peak_test.map(|p| ev.grid.x(p.0)),
        peak_corridor: ev
            .reference
            .as_ref()
            .and_then(|r| ch.source.peak_corridor(r, ch.peak))
            .map(|(a, b)| [a, b]),
        peak_in_corridor: None,
        peak_within_15pct: None,
        shift: None,
        interval: [ch.interval.0, ch.interval.1],
        samples: ev.grid.n,
        reference: ch.source.kind().to_string(),
        error: None,
    };
    match &ev.rating {
        Ok(r) => {
            let s = &r.scores;
            out.iso18571 = Some(s.rating);
            out.corridor = Some(s.corridor);
            out.phase = Some(s.phase);
            out.magnitude = Some(s.magnitude);
            out.slope = Some(s.slope);
            out.grade = Some(s.grade);
            out.peak_model = Some(r.peak_model);
            out.peak_model_at = Some(r.peak_model_at);
            out.inside_corridor = Some(r.inside_corridor);
            out.peak_in_corridor = r.peak_in_corridor;
            out.peak_within_15pct = Some(r.peak_within_15pct);
            out.shift = Some(r.shift);
        }
        Err(e) => out.error = Some(e.clone()),
    }
    out
}
