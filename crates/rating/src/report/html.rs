//! `report.html`: one self-contained page (inline CSS and SVG; text in the charts stays text).

use super::{ChannelResult, Evaluated, Evaluation, Picture, ReportMeta};
use base64::Engine as _;
use plot::{Band, Chart, Series, Style};
use std::fmt::Write as _;

/// Most points drawn per reference or model series, and per individual trace (the rating uses
/// the full grid).
const PLOT_POINTS: usize = 500;
const TRACE_POINTS: usize = 200;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A measured value (peaks) with four significant digits.
fn num(v: f64) -> String {
    plot::sig(v, 4)
}

fn opt(v: Option<f64>, scale: f64) -> String {
    v.map_or("-".into(), |v| num(v / scale))
}

fn score(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.3}"))
}

/// The chart of one channel; `model` names the model curve in the legend (e.g. `M50 model`).
fn chart(c: &Evaluated, model: &str) -> Option<Chart> {
    let ch = c.channel;
    let r = c.reference.as_ref()?;
    let stride = c.grid.n.div_ceil(PLOT_POINTS).max(1);
    let ks: Vec<usize> = (0..c.grid.n).step_by(stride).chain(std::iter::once(c.grid.n - 1)).collect();
    let xs = |ks: &[usize]| ks.iter().map(|&k| c.grid.x(k) / ch.x_to_si).collect::<Vec<f64>>();
    let ys = |v: &dyn Fn(usize) -> f64| ks.iter().map(|&k| v(k) / ch.y_to_si).collect::<Vec<f64>>();
    let title = match &c.rating {
        Ok(rt) => format!("{}: ISO {:.3} ({})", ch.name, rt.scores.rating, rt.scores.grade.name()),
        Err(_) => format!("{}: not rated", ch.name),
    };
    let mut chart = Chart::new(
        title,
        format!("{} [{}]", ch.x_label, ch.x_unit),
        format!("{} [{}]", ch.y_label, ch.y_unit),
    );
    let both: Vec<usize> =
        ks.iter().copied().filter(|&k| r.lower[k].is_some() && r.upper[k].is_some()).collect();
    if both.len() > 1 {
        chart.bands.push(Band {
            label: if r.traces.is_empty() { "test corridor".into() } else { "envelope of the traces".into() },
            x: xs(&both),
            lo: both.iter().map(|&k| r.lower[k].unwrap_or(f64::NAN) / ch.y_to_si).collect(),
            hi: both.iter().map(|&k| r.upper[k].unwrap_or(f64::NAN) / ch.y_to_si).collect(),
        });
    }
    chart.series.push(Series::line("test reference", xs(&ks), ys(&|k| r.mean[k])));
    if let Ok(rt) = &c.rating {
        chart.series.push(Series::line(model, xs(&ks), ys(&|k| rt.model[k])));
    }
    let tstride = c.grid.n.div_ceil(TRACE_POINTS).max(1);
    let tk: Vec<usize> = (0..c.grid.n).step_by(tstride).chain(std::iter::once(c.grid.n - 1)).collect();
    for (i, t) in r.traces.iter().enumerate() {
        let label = if i == 0 { "individual traces" } else { "" };
        let y = tk.iter().map(|&k| t[k].map_or(f64::NAN, |v| v / ch.y_to_si)).collect();
        chart.series.push(Series::line(label, xs(&tk), y).with_style(Style::Thin));
    }
    Some(chart)
}

fn svg(c: &Evaluated, model: &str) -> String {
    match chart(c, model).map(|ch| plot::svg_string(&ch)) {
        Some(Ok(s)) => s,
        Some(Err(e)) => format!("<p class=\"warn\">plot: {}</p>", esc(&e.to_string())),
        None => "<p class=\"warn\">no test reference on the interval</p>".into(),
    }
}

fn ratings_table(h: &mut String, ev: &Evaluation) {
    h.push_str(
        "<table><tr><th>case</th><th>channel</th><th>ISO 18571</th><th>grade</th><th>corridor</th><th>phase</th>\
         <th>magnitude</th><th>slope</th><th>peak model</th><th>peak test</th><th>test peak range</th><th>unit</th>\
         <th>peak inside</th><th>shift</th></tr>",
    );
    for (c, r) in ev.channels.iter().zip(&ev.summary.cases) {
        let ch = c.channel;
        let s = ch.y_to_si;
        let range = r.peak_corridor.map_or("-".into(), |[a, b]| format!("{} .. {}", num(a / s), num(b / s)));
        let inside = match (r.inside_corridor, r.peak_in_corridor, r.peak_within_15pct) {
            (Some(true), Some(true), _) => "yes",
            (Some(true), _, _) => "yes (15 %)",
            (Some(false), ..) => "<span class=\"bad\">no</span>",
            _ => "-",
        };
        let shift = r.shift.map_or("-".into(), |v| format!("{} {}", num(v / ch.x_to_si), ch.x_unit));
        let name =
            if ch.primary { esc(&ch.name) } else { format!("{} <small>(suppl.)</small>", esc(&ch.name)) };
        let _ = write!(
            h,
            "<tr><td class=\"l\">{}</td><td class=\"l\"><a href=\"#{}-{}\">{name}</a></td><td><b>{}</b></td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{range}</td><td>{}</td><td>{inside}</td><td>{shift}</td></tr>",
            esc(&r.case),
            esc(&r.case),
            esc(&r.channel),
            score(r.iso18571),
            r.grade.map_or("-", |g| g.name()),
            score(r.corridor),
            score(r.phase),
            score(r.magnitude),
            score(r.slope),
            opt(r.peak_model, s),
            opt(r.peak_test, s),
            esc(&ch.y_unit),
        );
        if let Some(e) = &r.error {
            let e = if e.starts_with("not run") { e.clone() } else { format!("not rated: {e}") };
            let _ = write!(h, "<tr><td></td><td colspan=\"13\" class=\"l warn\">{}</td></tr>", esc(&e));
        }
    }
    h.push_str("</table>");
}

fn kinematics(h: &mut String, meta: &ReportMeta) {
    h.push_str("<h2 id=\"kinematics\">Kinematics</h2>");
    match &meta.kinematics {
        Some(Picture::Svg { caption, svg }) => {
            let _ = write!(h, "<figure class=\"plot\">{svg}<figcaption>{}</figcaption></figure>", esc(caption));
        }
        Some(Picture::Png { caption, png }) => {
            let b64 = base64::engine::general_purpose::STANDARD.encode(png);
            let _ = write!(
                h,
                "<figure><img alt=\"{0}\" src=\"data:image/png;base64,{b64}\"><figcaption>{0}</figcaption></figure>",
                esc(caption)
            );
        }
        None => h.push_str(
            "<p class=\"slot\">No kinematics picture was given (slot for the side view of the sled case at 0, 40, 80 \
             and 120 ms).</p>",
        ),
    }
}

fn case_section(h: &mut String, ev: &Evaluation, ci: usize, model: &str) {
    let name = &ev.summary.case_means[ci].case;
    let chans: Vec<(&Evaluated, &ChannelResult)> =
        ev.channels.iter().zip(&ev.summary.cases).filter(|(c, _)| &c.case.info.name == name).collect();
    let Some((first, _)) = chans.first() else { return };
    let info = &first.case.info;
    let m = &ev.summary.case_means[ci];
    let _ = write!(
        h,
        "<h2 id=\"{}\">{}</h2><p>{}</p><p class=\"small\">Reference: {}<br>Source: {}<br>Licence: {}</p>",
        esc(&info.name),
        esc(&info.title),
        esc(&info.test),
        esc(&info.reference),
        esc(&info.source),
        esc(&info.licence)
    );
    let _ = write!(
        h,
        "<p>Mean ISO 18571 rating over the {} primary channel(s): <b>{:.3}</b> ({} rated, {} with the model's peak \
         inside the corridor or within 15 %).</p>",
        m.primary_channels, m.mean_iso18571, m.rated, m.peaks_inside
    );
    for n in &info.notes {
        let _ = write!(h, "<p class=\"note\">{}</p>", esc(n));
    }
    h.push_str("<div class=\"charts\">");
    for (c, r) in chans {
        let ch = c.channel;
        let _ = write!(h, "<figure class=\"plot\" id=\"{}-{}\">{}<figcaption><b>{}</b>: {}. Sign: {}. Setup: {}. Reference: {}.", 
            esc(&r.case), esc(&ch.name), svg(c, model), esc(&ch.name), esc(&ch.description), esc(&ch.sign), esc(&ch.setup), esc(&r.reference));
        if let Ok(rt) = &c.rating {
            let s = &rt.scores;
            let _ = write!(
                h,
                " Corridor {:.3}, phase {:.3} (shift {} {}), magnitude {:.3} (error {:.3}), slope {:.3} (error {:.3}).",
                s.corridor,
                s.phase,
                num(rt.shift / ch.x_to_si),
                esc(&ch.x_unit),
                s.magnitude,
                s.magnitude_error,
                s.slope,
                s.slope_error
            );
        }
        if let Some(e) = &r.error {
            let e = if e.starts_with("not run") { e.clone() } else { format!("not rated: {e}") };
            let _ = write!(h, " <span class=\"warn\">{}.</span>", esc(&e));
        }
        for n in &ch.notes {
            let _ = write!(h, " <span class=\"note\">{}</span>", esc(n));
        }
        h.push_str("</figcaption></figure>");
    }
    h.push_str("</div>");
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #ccc;padding:3px 6px;text-align:right}\
th{background:#eee}td.l{text-align:left}.warn,.bad{color:#b30}.note{color:#555}.small{font-size:85%;color:#444}\
.slot{border:2px dashed #aaa;padding:2em;text-align:center;color:#666}\
.charts{display:grid;grid-template-columns:repeat(auto-fill,minmax(560px,1fr));gap:12px}\
figure{margin:0}.plot svg{max-width:100%;height:auto}figcaption{font-size:85%}img{max-width:100%}";

/// The legend of the model curves: the occupant model's name (`M50 model`), or `model`.
fn model_label(meta: &ReportMeta) -> String {
    if meta.occupant.is_empty() {
        "model".into()
    } else {
        format!("{} model", meta.occupant)
    }
}

/// The whole page.
pub(super) fn page(ev: &Evaluation, meta: &ReportMeta) -> String {
    let mut h = String::new();
    let title = if meta.title.is_empty() { "Human body model validation" } else { &meta.title };
    let _ = write!(h, "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head><body>", esc(title));
    let s = &ev.summary;
    let _ = write!(
        h,
        "<h1>{}</h1><p>Occupant model <b>{}</b>, model version <b>{}</b>, parameter hash <code>{}</code>.</p>",
        esc(title),
        esc(&meta.occupant),
        esc(&meta.model_version),
        esc(&meta.parameter_hash)
    );
    let _ = write!(
        h,
        "<p>Mean ISO/TS 18571 rating over all primary channels: <b>{:.3}</b>.</p>",
        s.mean_iso18571
    );
    h.push_str("<table><tr><th>case</th><th>mean ISO 18571</th><th>primary channels</th><th>rated</th><th>peaks inside</th></tr>");
    for m in &s.case_means {
        let _ = write!(
            h,
            "<tr><td class=\"l\"><a href=\"#{0}\">{0}</a></td><td><b>{1:.3}</b></td><td>{2}</td><td>{3}</td><td>{4}</td></tr>",
            esc(&m.case),
            m.mean_iso18571,
            m.primary_channels,
            m.rated,
            m.peaks_inside
        );
    }
    h.push_str("</table>");
    for n in &meta.notes {
        let _ = write!(h, "<p class=\"note\">{}</p>", esc(n));
    }
    h.push_str("<h2>Ratings</h2>");
    ratings_table(&mut h, ev);
    kinematics(&mut h, meta);
    for ci in 0..s.case_means.len() {
        case_section(&mut h, ev, ci, &model_label(meta));
    }
    let p = &s.params;
    let _ = write!(
        h,
        "<h2>Method</h2><p class=\"small\">ISO/TS 18571:2014 objective rating R = {} Z + {} E<sub>P</sub> + {} E<sub>M</sub> + \
         {} E<sub>S</sub>: corridor score Z (inner and outer corridors at {} and {} of the reference's absolute maximum, \
         exponent {}), phase score E<sub>P</sub> (shift by cross-correlation up to {} of the interval), magnitude score \
         E<sub>M</sub> (EEARTH error after dynamic time warping, limit {}), slope score E<sub>S</sub> (smoothed \
         derivatives, limit {}). Grades: excellent &gt; 0.94, good &gt; 0.80, fair &gt; 0.58, poor otherwise. Time \
         histories are resampled at 10 kHz on the interval of evaluation. The model's peak is inside when it lies in the \
         range of the test's peaks (individual traces or corridor bounds) or within 15 % of the reference's peak. \
         Unrated primary channels count 0 in the means. Supplementary channels are shown but not averaged.</p>",
        p.weights.corridor, p.weights.phase, p.weights.magnitude, p.weights.slope, p.a0, p.b0, p.kz, p.eps_p, p.eps_m, p.eps_s
    );
    if let Some(run) = &meta.run {
        h.push_str(&run.html());
    }
    h.push_str("</body></html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_curves_are_named_by_the_occupant_model() {
        let m = |occupant: &str| ReportMeta { occupant: occupant.into(), ..ReportMeta::default() };
        assert_eq!(model_label(&m("M50")), "M50 model");
        assert_eq!(model_label(&m("")), "model");
    }
}
