//! Batch runner: builds the cases of a study and runs baseline and treatment on each, in
//! parallel with rayon. Every case draws its random numbers from its own generator seeded
//! from the study seed and the case's index (see [`crate::sim::Study::case_seed`]) and
//! results are collected in case order, so the output is identical whatever the number of
//! threads. Progress is reported through a callback (libraries do not print).

use crate::scenario::grid::{self, Footprints};
use crate::scenario::reconstructed::{self, ReconCase};
use crate::scenario::sync;
use crate::scenario::{Case, CaseParams, RoadUser};
use crate::sim::{Outcome, Study};
use crate::VruError;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The per-case result: identification, parameters, and both runs.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    pub case_id: String,
    pub use_case: String,
    pub road_user: RoadUser,
    pub params: CaseParams,
    pub weight: f64,
    pub baseline: Outcome,
    pub treatment: Outcome,
}

/// All cases of the study: the generated grid (approach C2) followed by the reconstructed
/// cases (approach B).
pub fn build_cases(study: &Study, recon: &[ReconCase]) -> Result<Vec<Case>, VruError> {
    let c = &study.cfg;
    let fps = Footprints {
        vehicle: c.vehicle.clone(),
        pedestrian: c.pedestrian.clone(),
        cyclist: c.cyclist.clone(),
    };
    let driver = sync::Driver::of(c);
    let mut cases =
        grid::generate(&c.use_cases, &c.weather, &c.connected, &c.geometry, &fps, &driver, c.seed)?;
    for rc in recon {
        let fp = match rc.road_user {
            RoadUser::Pedestrian => &c.pedestrian,
            RoadUser::Cyclist => &c.cyclist,
        };
        if cases.iter().any(|x| x.id == rc.case_id) {
            return Err(VruError::case(&rc.case_id, "case_id", "used twice"));
        }
        cases.push(reconstructed::to_case(rc, &c.vehicle, fp, c.geometry.horizon_after_s)?);
    }
    Ok(cases)
}

/// Runs one case with both variants.
pub fn run_case(study: &Study, case: &Case, index: usize) -> Result<CaseResult, VruError> {
    Ok(CaseResult {
        case_id: case.id.clone(),
        use_case: case.use_case.clone(),
        road_user: case.road_user,
        params: case.params,
        weight: case.weight,
        baseline: study.run(case, index, false, None)?,
        treatment: study.run(case, index, true, None)?,
    })
}

/// Runs every case (parallel); `progress(done, total)` is called after each case.
pub fn run(
    study: &Study,
    cases: &[Case],
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<CaseResult>, VruError> {
    let done = AtomicUsize::new(0);
    let n = cases.len();
    cases
        .par_iter()
        .enumerate()
        .map(|(i, c)| {
            let r = run_case(study, c, i);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, n);
            r
        })
        .collect()
}
