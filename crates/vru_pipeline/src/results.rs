//! Result files: `cases.csv` (one row per case), the same table as `cases.parquet`
//! ([`crate::columnar`]) and `summary.json` (counts, avoidance rate, mean collision
//! speeds, per use-case counts, the configuration and its seed).
//!
//! `cases.csv` starts with the 15 columns agreed with `crashkit vru assess`
//! ([`REQUIRED_COLUMNS`]) followed by extra columns ([`EXTRA_COLUMNS`]). Conventions:
//! `*_collision` 0/1; speeds in km/h, 0 without collision; `impact_point_pct` is the
//! treatment collision's impact point if there is one, else the baseline's, else -1
//! (0 = right edge, 100 = left edge of the front); `ttc_trigger_s` is the treatment
//! system's predicted TTC at its trigger, -1 when it never triggered; `min_distance_m` is
//! the treatment run's smallest footprint distance (0 with collision); parameters that do
//! not apply to a case (e.g. `p_vut_lat` of a reconstructed case) are `nan`.

use crate::batch::CaseResult;
use crate::sim::Outcome;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;

/// Columns read by `crashkit vru assess` (do not rename).
pub const REQUIRED_COLUMNS: [&str; 15] = [
    "case_id",
    "use_case",
    "road_user",
    "v_vut_kph",
    "v_vru_kph",
    "p_vut_lat",
    "p_vru_lat",
    "weight",
    "baseline_collision",
    "baseline_speed_kph",
    "treatment_collision",
    "treatment_speed_kph",
    "impact_point_pct",
    "ttc_trigger_s",
    "min_distance_m",
];

/// Further columns.
pub const EXTRA_COLUMNS: [&str; 19] = [
    "lane_width_m",
    "d_l_m",
    "d_x_m",
    "rain_mm_h",
    "fog_visibility_m",
    "connected",
    "baseline_rel_speed_kph",
    "treatment_rel_speed_kph",
    "baseline_t_coll_s",
    "treatment_t_coll_s",
    "baseline_impact_point_pct",
    "treatment_impact_point_pct",
    "baseline_min_distance_m",
    "impact_side",
    "first_detection_s",
    "trigger_s",
    "maneuver",
    "lane_exceedance_m",
    "baseline_ttc_trigger_s",
];

/// One cell of the per-case table; the kind of each column is fixed ([`COLUMN_KINDS`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    Text(String),
    Num(f64),
    /// CSV `0`/`1`, Parquet BOOLEAN.
    Flag(bool),
}

/// Kind of a column of the per-case table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Text,
    Num,
    Flag,
}

/// Kinds of [`REQUIRED_COLUMNS`] followed by [`EXTRA_COLUMNS`].
pub const COLUMN_KINDS: [Kind; 34] = {
    use Kind::{Flag as B, Num as N, Text as T};
    [
        T, T, T, N, N, N, N, N, B, N, B, N, N, N, N, // required
        N, N, N, N, N, B, N, N, N, N, N, N, N, T, N, N, T, N, N, // extra
    ]
};

/// All column names, in file order.
pub fn column_names() -> impl Iterator<Item = &'static str> {
    REQUIRED_COLUMNS.iter().chain(EXTRA_COLUMNS.iter()).copied()
}

/// The cells of one case, in the order of [`column_names`].
pub fn row(r: &CaseResult) -> [Cell; 34] {
    use Cell::{Flag, Num, Text};
    let (bs, ts) = (&r.baseline, &r.treatment);
    let impact = if ts.collision {
        ts.impact_point_pct
    } else if bs.collision {
        bs.impact_point_pct
    } else {
        -1.0
    };
    let side = if ts.collision { ts.impact_side } else { bs.impact_side };
    let p = &r.params;
    [
        Text(r.case_id.clone()),
        Text(r.use_case.clone()),
        Text(r.road_user.as_str().to_string()),
        Num(p.v_vut_kph),
        Num(p.v_vru_kph),
        Num(p.p_vut_lat),
        Num(p.p_vru_lat),
        Num(r.weight),
        Flag(bs.collision),
        Num(bs.speed_kph),
        Flag(ts.collision),
        Num(ts.speed_kph),
        Num(impact),
        Num(ts.ttc_trigger_s),
        Num(ts.min_distance_m),
        Num(p.lane_width_m),
        Num(p.d_l_m),
        Num(p.d_x_m),
        Num(p.rain_mm_h),
        Num(p.fog_visibility_m),
        Flag(p.connected),
        Num(bs.rel_speed_kph),
        Num(ts.rel_speed_kph),
        Num(bs.t_coll_s),
        Num(ts.t_coll_s),
        Num(bs.impact_point_pct),
        Num(ts.impact_point_pct),
        Num(bs.min_distance_m),
        Text(side.as_str().to_string()),
        Num(ts.first_detection_s),
        Num(ts.trigger_s),
        Text(ts.maneuver.as_str().to_string()),
        Num(ts.lane_exceedance_m),
        Num(bs.ttc_trigger_s),
    ]
}

fn csv_text(c: Cell) -> String {
    match c {
        Cell::Text(s) => s,
        Cell::Num(x) if x.is_nan() => "nan".into(),
        // shortest representation that round-trips
        Cell::Num(x) => format!("{x}"),
        Cell::Flag(b) => (b as u8).to_string(),
    }
}

/// Writes `cases.csv`.
pub fn write_cases_csv<W: Write>(w: W, results: &[CaseResult]) -> std::io::Result<()> {
    let mut wr = csv::Writer::from_writer(w);
    wr.write_record(column_names())?;
    for r in results {
        wr.write_record(row(r).map(csv_text))?;
    }
    wr.flush()
}

/// Mean collision speeds [km/h] over the colliding cases (0 when none collide).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpeedPair {
    pub baseline: f64,
    pub treatment: f64,
}

/// Counts of one group of cases.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Counts {
    pub cases: usize,
    pub baseline_collisions: usize,
    pub treatment_collisions: usize,
    /// Baseline collisions that the treatment avoids.
    pub avoided: usize,
    /// Treatment collisions in cases without a baseline collision.
    pub new_collisions: usize,
    /// `avoided / baseline_collisions` (null without baseline collisions).
    pub avoidance_rate: Option<f64>,
    pub mean_collision_speed_kph: SpeedPair,
    /// Weighted sums (the `weight` column).
    pub weighted_baseline_collisions: f64,
    pub weighted_treatment_collisions: f64,
}

fn counts<'a>(it: impl Iterator<Item = &'a CaseResult>) -> Counts {
    let mut c = Counts {
        cases: 0,
        baseline_collisions: 0,
        treatment_collisions: 0,
        avoided: 0,
        new_collisions: 0,
        avoidance_rate: None,
        mean_collision_speed_kph: SpeedPair { baseline: 0.0, treatment: 0.0 },
        weighted_baseline_collisions: 0.0,
        weighted_treatment_collisions: 0.0,
    };
    let (mut sb, mut st) = (0.0, 0.0);
    let add = |o: &Outcome, n: &mut usize, s: &mut f64, w: &mut f64, weight: f64| {
        if o.collision {
            *n += 1;
            *s += o.speed_kph;
            *w += weight;
        }
    };
    for r in it {
        c.cases += 1;
        add(&r.baseline, &mut c.baseline_collisions, &mut sb, &mut c.weighted_baseline_collisions, r.weight);
        add(
            &r.treatment,
            &mut c.treatment_collisions,
            &mut st,
            &mut c.weighted_treatment_collisions,
            r.weight,
        );
        if r.baseline.collision && !r.treatment.collision {
            c.avoided += 1;
        }
        if !r.baseline.collision && r.treatment.collision {
            c.new_collisions += 1;
        }
    }
    if c.baseline_collisions > 0 {
        c.avoidance_rate = Some(c.avoided as f64 / c.baseline_collisions as f64);
        c.mean_collision_speed_kph.baseline = sb / c.baseline_collisions as f64;
    }
    if c.treatment_collisions > 0 {
        c.mean_collision_speed_kph.treatment = st / c.treatment_collisions as f64;
    }
    c
}

/// Contents of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub cases: usize,
    pub baseline_collisions: usize,
    pub treatment_collisions: usize,
    pub avoided: usize,
    pub new_collisions: usize,
    pub avoidance_rate: Option<f64>,
    pub mean_collision_speed_kph: SpeedPair,
    pub weighted_baseline_collisions: f64,
    pub weighted_treatment_collisions: f64,
    pub per_use_case: BTreeMap<String, Counts>,
    pub demo: Option<u8>,
    pub seed: u64,
    pub config: serde_json::Value,
}

/// Summarises the results; `config` is stored as given (with its seed).
pub fn summarize(results: &[CaseResult], demo: Option<u8>, seed: u64, config: serde_json::Value) -> Summary {
    let all = counts(results.iter());
    let mut groups: BTreeMap<String, Vec<&CaseResult>> = BTreeMap::new();
    for r in results {
        groups.entry(r.use_case.clone()).or_default().push(r);
    }
    let per_use_case = groups.into_iter().map(|(k, v)| (k, counts(v.into_iter()))).collect();
    Summary {
        cases: all.cases,
        baseline_collisions: all.baseline_collisions,
        treatment_collisions: all.treatment_collisions,
        avoided: all.avoided,
        new_collisions: all.new_collisions,
        avoidance_rate: all.avoidance_rate,
        mean_collision_speed_kph: all.mean_collision_speed_kph,
        weighted_baseline_collisions: all.weighted_baseline_collisions,
        weighted_treatment_collisions: all.weighted_treatment_collisions,
        per_use_case,
        demo,
        seed,
        config,
    }
}
