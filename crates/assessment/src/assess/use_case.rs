//! One use case of the assessment (section 6.1): the avoidance model fitted to its
//! simulated crashes and updated with its tests, the collision-speed stage, and the
//! killed and KSI reductions of eqs. (11)-(12) per posterior draw.

use super::columns::{column, outside_range, test_column, user_name};
use super::speed_stage::speed_stage;
use super::{AssessConfig, Benefit, Case, SpeedSource, TestRun, TestSetting, UseCaseResult};
use crate::avoidance::{self, AvoidanceData, AvoidanceModel};
use crate::benefit::{baseline_frequency, expected_casualties, new_frequency, reduction, CrashInput};
use crate::speed::SpeedModel;
use crate::stats::{summarize, Summary};
use crate::AssessError;
use injury::vru::RoadUser;
use std::collections::BTreeMap;

pub(super) fn benefit_of(kb: f64, sb: f64, draws: &[(f64, f64)], sim: (f64, f64), level: f64) -> Benefit {
    let k: Vec<f64> = draws.iter().map(|d| d.0).collect();
    let s: Vec<f64> = draws.iter().map(|d| d.1).collect();
    let kr: Vec<f64> = k.iter().map(|v| reduction(kb, *v)).collect();
    let sr: Vec<f64> = s.iter().map(|v| reduction(sb, *v)).collect();
    Benefit {
        killed_base: kb,
        ksi_base: sb,
        killed_new: summarize(&k, level),
        ksi_new: summarize(&s, level),
        kill_reduction: summarize(&kr, level),
        ksi_reduction: summarize(&sr, level),
        killed_avoided: summarize(&k.iter().map(|v| kb - v).collect::<Vec<_>>(), level),
        ksi_avoided: summarize(&s.iter().map(|v| sb - v).collect::<Vec<_>>(), level),
        sim_kill_reduction: reduction(kb, sim.0),
        sim_ksi_reduction: reduction(sb, sim.1),
    }
}

/// The result of a use case without baseline crashes: nothing to reduce.
fn no_crashes(
    uc: &str,
    all: &[&Case],
    tests: &[&TestRun],
    mut warnings: Vec<String>,
    level: f64,
) -> UseCaseResult {
    let zero = summarize(&[0.0], level);
    warnings.push(format!(
        "{uc}: none of its {} simulated cases has a baseline collision: 0 crashes to reduce (reported with zero benefit; its models are not estimable)",
        all.len()
    ));
    if !tests.is_empty() {
        warnings
            .push(format!("{uc}: its {} test(s) update nothing (no simulated crash to model)", tests.len()));
    }
    let road_user = all.first().map_or("pedestrian", |c| user_name(c.road_user)).to_string();
    UseCaseResult {
        use_case: uc.to_string(),
        road_user,
        n_cases: all.len(),
        n_crashes: 0,
        weighted_crashes: 0.0,
        status: "no baseline collision: 0 crashes to reduce".to_string(),
        p_avoid: zero,
        avoidance: None,
        speed: None,
        speed_source: SpeedSource::None,
        tests_outside_range: Vec::new(),
        benefit: benefit_of(0.0, 0.0, &[(0.0, 0.0)], (0.0, 0.0), level),
        f_base: Vec::new(),
        f_new: Vec::new(),
        test_settings: Vec::new(),
        warnings,
        draws_new: Vec::new(),
    }
}

#[allow(clippy::too_many_arguments)]
pub(super) fn assess_use_case(
    uc: &str,
    all: &[&Case],
    tests: &[&TestRun],
    pool: &[&Case],
    pool_user: &str,
    cfg: &AssessConfig,
    seed: u64,
) -> Result<UseCaseResult, AssessError> {
    let mut warnings = Vec::new();
    let crashes: Vec<&Case> = all.iter().copied().filter(|c| c.baseline_collision).collect();
    let induced = all.iter().filter(|c| !c.baseline_collision && c.treatment_collision).count();
    if induced > 0 {
        warnings.push(format!(
            "{uc}: {induced} case(s) collide only with the system (no baseline collision); the crash frequency with the system is built from the baseline crashes only, so they are not counted"
        ));
    }
    if crashes.is_empty() {
        return Ok(no_crashes(uc, all, tests, warnings, cfg.ci_level));
    }
    for c in &crashes {
        if !(c.weight.is_finite() && c.weight >= 0.0) {
            return Err(AssessError::Input(format!(
                "case '{}': weight must be finite and >= 0, got {}",
                c.case_id, c.weight
            )));
        }
    }
    // Avoidance model (6.1.1).
    let avoid = fit_avoidance(uc, &crashes, tests, cfg, seed)?;
    warnings.extend(avoid.warnings.iter().cloned());
    let n_draws = avoid.draws.len();
    let settings = test_settings(&avoid, tests, cfg.ci_level);
    // Collision-speed model (6.1.2).
    let collided: Vec<&Case> = crashes.iter().copied().filter(|c| c.treatment_collision).collect();
    let cov_all: Vec<Vec<f64>> =
        cfg.speed_covariates.iter().map(|n| column(&crashes, n, uc)).collect::<Result<_, _>>()?;
    let (speed_model, speed_source) =
        speed_stage(uc, &collided, pool, pool_user, tests, cfg, n_draws, seed, &mut warnings)?;
    // every candidate predictor and covariate (also those the models dropped: a test at a
    // setting never simulated is flagged either way)
    let mut fields: Vec<String> = cfg.predictors.clone();
    fields.extend(cfg.speed_covariates.iter().filter(|c| !cfg.predictors.contains(c)).cloned());
    let tests_outside_range = outside_range(uc, &crashes, tests, &fields);
    for o in &tests_outside_range {
        warnings.push(format!(
            "{}: {} = {} is outside the range [{}, {}] of use case {uc}'s simulated crashes; the models extrapolate there",
            o.origin, o.field, o.value, o.min, o.max
        ));
    }
    // Benefit (6.1.5).
    let inputs: Vec<CrashInput> = crashes
        .iter()
        .map(|c| CrashInput {
            road_user: c.road_user,
            weight: c.weight,
            baseline_speed_kph: c.baseline_speed_kph,
        })
        .collect();
    let f_base = baseline_frequency(&inputs);
    let (kb, sb) = expected_casualties(&f_base);
    let mut f_sim = [Vec::new(), Vec::new()];
    for c in &crashes {
        if c.treatment_collision {
            crate::benefit::add_to(&mut f_sim, c.road_user, c.treatment_speed_kph, c.weight);
        }
    }
    let sim = expected_casualties(&f_sim);
    let speed = (&speed_model, &speed_source);
    let parts = draw_benefits(uc, &crashes, &inputs, &avoid, speed, &cov_all)?;
    let mut draws_new = Vec::with_capacity(n_draws);
    let mut p_draws = Vec::with_capacity(n_draws);
    let mut hist: Vec<Vec<f64>> = Vec::with_capacity(n_draws);
    for (e, pm, h) in parts.into_iter().flatten() {
        draws_new.push(e);
        p_draws.push(pm);
        hist.push(h);
    }
    let (f_base_all, f_new) = histograms(&f_base, &hist, cfg.ci_level);
    let users: Vec<RoadUser> = crashes.iter().map(|c| c.road_user).collect();
    let road_user = if users.iter().all(|u| *u == users[0]) {
        user_name(users[0]).to_string()
    } else {
        "mixed".to_string()
    };
    if draws_new.iter().any(|d| !d.0.is_finite() || !d.1.is_finite()) {
        return Err(AssessError::Numerical(format!("{uc}: a posterior draw of E(N) is not finite")));
    }
    let wsum: f64 = inputs.iter().map(|c| c.weight).sum();
    Ok(UseCaseResult {
        use_case: uc.to_string(),
        road_user,
        n_cases: all.len(),
        n_crashes: crashes.len(),
        weighted_crashes: wsum,
        status: "estimated".to_string(),
        p_avoid: summarize(&p_draws, cfg.ci_level),
        benefit: benefit_of(kb, sb, &draws_new, sim, cfg.ci_level),
        avoidance: Some(avoid),
        speed: speed_model,
        speed_source,
        tests_outside_range,
        f_base: f_base_all,
        f_new,
        test_settings: settings,
        warnings,
        draws_new,
    })
}

/// The avoidance model of a use case (section 6.1.1): fitted to its crashes (avoided =
/// no treatment collision) and updated with its tests (only the predictors the model
/// keeps must be present in them).
fn fit_avoidance(
    uc: &str,
    crashes: &[&Case],
    tests: &[&TestRun],
    cfg: &AssessConfig,
    seed: u64,
) -> Result<AvoidanceModel, AssessError> {
    let sim_x: Vec<Vec<f64>> =
        cfg.predictors.iter().map(|n| column(crashes, n, uc)).collect::<Result<_, _>>()?;
    let sim_y: Vec<f64> = crashes.iter().map(|c| if c.treatment_collision { 0.0 } else { 1.0 }).collect();
    let mut settings = cfg.avoidance.clone();
    settings.nuts.seed = seed;
    // Only the predictors kept by the model must be present in the tests; find them first.
    let kept: Vec<usize> = (0..cfg.predictors.len())
        .filter(|&j| crate::stats::mean_sd(&sim_x[j]).is_some_and(|(m, d)| d > 1e-9 * (1.0 + m.abs())))
        .collect();
    let mut test_x = vec![Vec::new(); cfg.predictors.len()];
    if !tests.is_empty() {
        for &j in &kept {
            test_x[j] = test_column(tests, &cfg.predictors[j], uc)?;
        }
    }
    let test_y: Vec<f64> = tests.iter().map(|t| if t.collision { 0.0 } else { 1.0 }).collect();
    avoidance::fit(
        &AvoidanceData {
            label: uc,
            names: &cfg.predictors,
            sim_x: &sim_x,
            sim_y: &sim_y,
            test_x: &test_x,
            test_y: &test_y,
        },
        &settings,
    )
}

/// The test settings (tests with the same predictor values) with the posterior
/// P(avoided) there.
fn test_settings(avoid: &AvoidanceModel, tests: &[&TestRun], level: f64) -> Vec<TestSetting> {
    let n_draws = avoid.draws.len();
    let mut settings: Vec<TestSetting> = Vec::new();
    for t in tests {
        let values: BTreeMap<String, f64> = avoid
            .predictors
            .iter()
            .map(|n| (n.clone(), t.values.get(n).copied().unwrap_or(f64::NAN)))
            .collect();
        match settings.iter_mut().find(|s| s.values == values) {
            Some(s) => {
                s.n += 1;
                s.avoided += (!t.collision) as usize;
            }
            None => {
                let raw: Vec<f64> = avoid.predictors.iter().map(|n| values[n]).collect();
                let row = avoid.scaler.row(&raw);
                let p: Vec<f64> = (0..n_draws).map(|s| avoid.p_avoid(&raw, s)).collect();
                settings.push(TestSetting {
                    p_avoid_simulations: crate::stats::sigmoid(crate::linalg::dot(
                        &row,
                        &avoid.sim_posterior.coef,
                    )),
                    p_avoid: summarize(&p, level),
                    values,
                    n: 1,
                    avoided: (!t.collision) as usize,
                });
            }
        }
    }
    settings
}

/// Per posterior draw: (E_new killed, E_new KSI), mean P(avoid), f_new(v) histogram.
type DrawOut = ((f64, f64), f64, Vec<f64>);

/// Eqs. (11)-(12) per posterior draw; draws are independent, so they are split over
/// threads in contiguous blocks and returned in order (same result for any thread count).
fn draw_benefits(
    uc: &str,
    crashes: &[&Case],
    inputs: &[CrashInput],
    avoid: &AvoidanceModel,
    (speed_model, speed_source): (&Option<SpeedModel>, &SpeedSource),
    cov_all: &[Vec<f64>],
) -> Result<Vec<Vec<DrawOut>>, AssessError> {
    let n_draws = avoid.draws.len();
    // Standardised avoidance rows and candidate covariates per crash, computed once.
    let std_x: Vec<Vec<f64>> = crashes
        .iter()
        .map(|c| {
            avoid.scaler.row(&avoid.predictors.iter().map(|n| c.value(n).unwrap_or(0.0)).collect::<Vec<_>>())
        })
        .collect();
    let cand: Vec<Vec<f64>> =
        (0..crashes.len()).map(|i| cov_all.iter().map(|col| col[i]).collect()).collect();
    let wsum: f64 = inputs.iter().map(|c| c.weight).sum();
    let eval = |range: std::ops::Range<usize>| -> Vec<DrawOut> {
        let mut p = vec![0.0; crashes.len()];
        let mut v = vec![0.0; crashes.len()];
        range
            .map(|s| {
                let beta = &avoid.draws[s];
                for i in 0..crashes.len() {
                    p[i] = crate::stats::sigmoid(crate::linalg::dot(&std_x[i], beta));
                    // bounded by physics: between standstill and the initial speed
                    let top = crashes[i].v_vut_kph.max(0.0);
                    v[i] = match (speed_model, speed_source) {
                        (Some(m), _) => m.predict(&cand[i], s).clamp(0.0, top),
                        (None, SpeedSource::Constant { speed_kph, .. }) => speed_kph.clamp(0.0, top),
                        (None, _) => crashes[i].baseline_speed_kph.max(0.0),
                    };
                }
                let f_new = new_frequency(inputs, &p, &v);
                let pm = if wsum > 0.0 {
                    inputs.iter().zip(&p).map(|(c, p)| c.weight * p).sum::<f64>() / wsum
                } else {
                    0.0
                };
                let len = f_new[0].len().max(f_new[1].len());
                let h = (0..len)
                    .map(|b| f_new[0].get(b).unwrap_or(&0.0) + f_new[1].get(b).unwrap_or(&0.0))
                    .collect();
                (expected_casualties(&f_new), pm, h)
            })
            .collect()
    };
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).clamp(1, 8);
    let chunk = n_draws.div_ceil(threads).max(1);
    std::thread::scope(|sc| {
        let handles: Vec<_> = (0..n_draws)
            .step_by(chunk)
            .map(|start| {
                let eval = &eval;
                sc.spawn(move || eval(start..(start + chunk).min(n_draws)))
            })
            .collect();
        handles.into_iter().map(|h| h.join()).collect::<Result<Vec<_>, _>>()
    })
    .map_err(|_| AssessError::Numerical(format!("{uc}: a benefit worker thread panicked")))
}

/// The baseline histogram f(v) over both road users and the posterior of f_new(v), on
/// bins up to the longest of them.
fn histograms(f_base: &[Vec<f64>; 2], hist: &[Vec<f64>], level: f64) -> (Vec<f64>, Vec<Summary>) {
    let len = f_base[0].len().max(f_base[1].len()).max(hist.iter().map(|h| h.len()).max().unwrap_or(0));
    let f_base_all: Vec<f64> =
        (0..len).map(|b| f_base[0].get(b).unwrap_or(&0.0) + f_base[1].get(b).unwrap_or(&0.0)).collect();
    let f_new: Vec<Summary> = (0..len)
        .map(|b| summarize(&hist.iter().map(|h| *h.get(b).unwrap_or(&0.0)).collect::<Vec<_>>(), level))
        .collect();
    (f_base_all, f_new)
}
