//! Which set-ups of the shipped validation cases the body models can run, and why the others
//! cannot yet: every channel ends up either with a model curve or with a "not run" reason.

use rating::report::NotRun;
use rating::validation::Case;

/// A set-up that runs on the current body models.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Job {
    /// Kent 2004 hub loading: the hub of `hbm::impact` driven at constant speed against the
    /// thorax, the thoracic spine held (the table).
    KentHub,
    /// Shaw 2009 sled: the seated, belted body on the Shaw sled pulse (`hbm::case`).
    ShawSled,
    /// Kindig 2009: one rib (its level) of the rib cage in the isolated-rib fixture.
    KindigRib(u32),
}

impl Job {
    pub fn name(self) -> String {
        match self {
            Job::KentHub => "kent2004/hub".into(),
            Job::ShawSled => "shaw2009/sled".into(),
            Job::KindigRib(level) => format!("kindig2009/rib{level}"),
        }
    }
    pub fn case(self) -> &'static str {
        match self {
            Job::KentHub => "kent2004",
            Job::ShawSled => "shaw2009",
            Job::KindigRib(_) => "kindig2009",
        }
    }
}

/// Why a set-up (case, set-up name) cannot run yet; `None` when a [`Job`] runs it.
fn blocked(case: &str, setup: &str) -> Option<&'static str> {
    match (case, setup) {
        ("kent2004", "hub") | ("shaw2009", "sled") | ("kindig2009", "rib_bending") => None,
        ("kent2004", "diagonal_belt" | "x_belt") => Some(
            "hbm has no table-top belt set-up yet (a belt laid over the thorax and pulled towards the table by a moving frame); \
             the belt models exist only as vehicle belt routes",
        ),
        ("demetropoulos1998", _) => Some(
            "hbm has no lumbar segment press yet (one lumbar motion segment potted at both ends, the lower pot driven \
             in each of the eight load directions)",
        ),
        _ => Some("no set-up of this case is implemented for the body models"),
    }
}

/// Channels of a set-up that runs but for which the model has no measuring point.
fn missing_channel(case: &str, channel: &str) -> Option<&'static str> {
    match (case, channel) {
        ("shaw2009", "upper_left_chest" | "upper_right_chest" | "lower_left_chest" | "lower_right_chest") => {
            Some("the body model has no chest-band points at the four chest locations (only sternum relative to T8)")
        }
        _ => None,
    }
}

/// The jobs that run `cases` and the channels that cannot be run, with their reasons.
pub fn plan(cases: &[Case]) -> (Vec<Job>, Vec<NotRun>) {
    let mut jobs = Vec::new();
    let mut not_run = Vec::new();
    for case in cases {
        let name = case.info.name.as_str();
        for ch in &case.channels {
            let reason = blocked(name, &ch.setup).or_else(|| missing_channel(name, &ch.name));
            if let Some(r) = reason {
                not_run.push(NotRun { case: name.into(), channel: Some(ch.name.clone()), reason: r.into() });
                continue;
            }
            let job = match (name, ch.setup.as_str()) {
                ("kent2004", "hub") => Job::KentHub,
                ("kindig2009", _) => match ch.name.strip_prefix("rib").and_then(|l| l.parse().ok()) {
                    Some(level) => Job::KindigRib(level),
                    None => {
                        let reason = "a kindig2009 channel must be named rib<level>".to_string();
                        not_run.push(NotRun { case: name.into(), channel: Some(ch.name.clone()), reason });
                        continue;
                    }
                },
                _ => Job::ShawSled,
            };
            if !jobs.contains(&job) {
                jobs.push(job);
            }
        }
    }
    (jobs, not_run)
}
