//! Simplified human body models (female F50 and male M50; upright, reclined and
//! forward-leaning postures of SAFE-UP D5.8 Tables 7-8) in the generic vehicle interior,
//! built as `solver` models, with their injury outputs.
//!
//! Data flow: an occupant data file ([`data::Anthropometry`], `data/hbm/*.toml`) and a
//! [`posture::Posture`] -> [`skeleton::Skeleton`] (segment poses, landmarks) -> a
//! `solver::Model` (rigid segments with contact ellipsoids, joints, a beam rib cage, hexahedral
//! lumbar vertebrae) -> run -> injury criteria.

pub mod belt_fit;
pub mod build;
pub mod case;
pub mod channels;
pub mod data;
pub mod error;
pub mod impact;
pub mod interior;
pub mod mass;
pub mod outcome;
pub mod picture;
pub mod positioning;
pub mod posture;
pub mod rib_fixture;
pub mod run;
pub mod skeleton;
pub mod spec;
pub mod submarining;
mod validate;

pub use data::{Anthropometry, Sex};
pub use error::{HbmError, Result};
pub use posture::Posture;
