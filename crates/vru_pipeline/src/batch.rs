//! Batch runner: builds the cases of a study and runs baseline and treatment on each, in
//! parallel with rayon. Every case draws its random numbers from its own generator seeded
//! from the study seed and the case's index (see [`crate::sim::Study::case_seed`]) and
//! results are collected in case order, so the output is identical whatever the number of
//! threads. Progress is reported through a callback (libraries do not print).

use crate::road::RoadCondition;
use crate::scenario::grid::{self, Footprints};
use crate::scenario::reconstructed::{self, ReconCase};
use crate::scenario::sync;
use crate::scenario::{Case, CaseParams, RoadUser};
use crate::sim::{Outcome, Study};
use crate::{lockstep, VruError};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The per-case result: identification, parameters, and both runs.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    pub case_id: String,
    pub use_case: String,
    pub road_user: RoadUser,
    pub params: CaseParams,
    pub weight: f64,
    /// The case's road (friction from its rain rate, [`crate::road`]).
    pub road: RoadCondition,
    pub baseline: Outcome,
    pub treatment: Outcome,
    /// The `[comparison]` variant's run, if the study has one.
    pub comparison: Option<Outcome>,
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
        grid::generate(&c.use_cases, &c.weather, &c.light, &c.connected, &c.geometry, &fps, &driver, c.seed)?;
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

/// Runs one case with both variants (with the STD model, the two runs in lockstep).
pub fn run_case(study: &Study, case: &Case, index: usize) -> Result<CaseResult, VruError> {
    let mut r = run_cases(study, std::slice::from_ref(case), index)?;
    Ok(r.remove(0))
}

/// Runs `cases` (numbered from `first`) with both variants, on one thread: with the STD
/// model, every run in lockstep over [`SLOTS`] slots ([`crate::lockstep`]), so that their
/// vehicle steps are integrated together; the results are those of separate runs, bit for
/// bit.
fn run_cases(study: &Study, cases: &[Case], first: usize) -> Result<Vec<CaseResult>, VruError> {
    let arms = study.arms();
    let na = arms.len();
    let outs: Vec<Result<Outcome, VruError>> = if study.batches_steps() {
        let slots = lockstep::slots(SLOTS);
        lockstep::run(&slots, na * cases.len(), |j, s| {
            Box::pin(study.run_with(&cases[j / na], first + j / na, arms[j % na], None, s))
        })
    } else {
        (0..na * cases.len())
            .map(|j| study.run_arm(&cases[j / na], first + j / na, arms[j % na], None))
            .collect()
    };
    let mut outs = outs.into_iter();
    let mut res = Vec::with_capacity(cases.len());
    for case in cases {
        // one outcome per arm and case, in job order
        let (Some(baseline), Some(treatment)) = (outs.next(), outs.next()) else { break };
        let comparison = if na == 3 { outs.next().transpose()? } else { None };
        res.push(CaseResult {
            case_id: case.id.clone(),
            use_case: case.use_case.clone(),
            road_user: case.road_user,
            params: case.params,
            weight: case.weight,
            road: study.cfg.road.condition(case.params.rain_mm_h, case.params.v_vut_kph),
            baseline: baseline?,
            treatment: treatment?,
            comparison,
        });
    }
    Ok(res)
}

/// Cases per parallel task of [`run`]: their runs share the task's lockstep slots, which
/// run short of jobs only at the task's end (on the default Demo 3 study, 32 cases per
/// task took 3.88 CPU-s on two threads against 4.12-4.17 with 16, same wall time).
const CHUNK: usize = 32;
/// Lockstep slots per task: four STD vehicles per batched step.
const SLOTS: usize = 4;

/// Runs every case (parallel, in tasks of `CHUNK` cases, see `run_cases`);
/// `progress(done, total)` is called after each task's cases.
pub fn run(
    study: &Study,
    cases: &[Case],
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<CaseResult>, VruError> {
    run_until(study, cases, progress, &AtomicBool::new(false))
}

/// [`run`], stopping once `stop` is set (e.g. by a signal handler): tasks not yet started
/// are skipped, so the result holds the cases of the finished tasks, in case order (fewer
/// than `cases` when stopped).
pub fn run_until(
    study: &Study,
    cases: &[Case],
    progress: &(dyn Fn(usize, usize) + Sync),
    stop: &AtomicBool,
) -> Result<Vec<CaseResult>, VruError> {
    let done = AtomicUsize::new(0);
    let n = cases.len();
    // the point mass has no batched step: one case per task balances best
    let chunk = if study.batches_steps() { CHUNK } else { 1 };
    let parts: Vec<Vec<CaseResult>> = cases
        .par_chunks(chunk)
        .enumerate()
        .map(|(ci, part)| {
            if stop.load(Ordering::Relaxed) {
                return Ok(Vec::new());
            }
            let r = run_cases(study, part, ci * chunk);
            progress(done.fetch_add(part.len(), Ordering::Relaxed) + part.len(), n);
            r
        })
        .collect::<Result<_, VruError>>()?;
    Ok(parts.into_iter().flatten().collect())
}
