//! Lockstep execution of independent simulations, so that their vehicle-model steps can
//! be integrated together ([`crate::vehicle::StepsInFlight`]: up to four STD vehicles, one
//! SIMD lane each, advanced one substep at a time).
//!
//! A simulation is written as ordinary sequential code, as an `async` function that
//! advances its vehicle with [`Stepper::step`]. With [`Stepper::Direct`] the step is made
//! at once (the future never waits: [`block_on`] runs it to the end in one poll). With a
//! [`Slot`] of [`run`] (one simulation at a time per slot), the step is left in the slot's
//! mailbox and the future waits; the executor starts the step in the slot's SIMD lane of
//! a [`StepsInFlight`] and makes one substep of all the steps in flight at a time. When a
//! slot's step ends (its vehicle needs fewer substeps than the others, e.g. at a higher
//! speed) the executor hands the vehicle back and polls that simulation again, which
//! posts its next step, while the other slots go on with theirs; a finished simulation's
//! slot takes the next job. So the four lanes stay full until the queue runs dry.
//!
//! The futures hold no waker (nothing outside this executor wakes them: the only thing
//! they wait for is the step the executor makes), and every step gives the vehicle the
//! same state as a direct step would, bit for bit, so the simulations' results do not
//! depend on which jobs share a batch, nor on the slot count.

use crate::vehicle::{Demand, StepsInFlight, Vehicle};
use std::cell::{Cell, RefCell};
use std::future::Future;
use std::pin::Pin;
use std::task::{Context, Poll, Waker};

/// A step request or its result, exchanged between one simulation and the executor.
#[derive(Default)]
enum Mailbox {
    #[default]
    Idle,
    Request(Vehicle, Demand, f64),
    Done(Vehicle),
}

/// One vehicle slot of the executor: the mailbox its simulation's step requests go
/// through (slot `w` uses SIMD lane `w` of [`StepsInFlight`]; slots beyond the fourth
/// take their steps at once).
#[derive(Default)]
pub struct Slot {
    mailbox: RefCell<Mailbox>,
    /// A vehicle left in the simulation's place while its own is in the mailbox (so that
    /// [`Stepper::step`] can borrow the vehicle instead of taking it by value, which keeps
    /// the direct steps free of copies).
    spare: Cell<Option<Vehicle>>,
}

/// How a simulation advances its vehicles.
#[derive(Clone, Copy)]
pub enum Stepper<'a> {
    /// Each step is made at once ([`Vehicle::step`]).
    Direct,
    /// Steps are batched with those of the other slots of [`run`].
    Slot(&'a Slot),
}

impl Stepper<'_> {
    /// One [`Vehicle::step`] of `dt` \[s\] under `demand`.
    pub async fn step(self, vehicle: &mut Vehicle, demand: &Demand, dt: f64) {
        match self {
            Stepper::Direct => vehicle.step(demand, dt),
            Stepper::Slot(slot) => {
                let spare = slot.spare.take().unwrap_or_else(|| vehicle.clone());
                let v = std::mem::replace(vehicle, spare);
                let stepped = SlotStep { slot, request: Some((v, *demand, dt)) }.await;
                slot.spare.set(Some(std::mem::replace(vehicle, stepped)));
            }
        }
    }
}

/// The future of a batched step: posts the request on its first poll, then is ready as
/// soon as the executor has put the stepped vehicle back.
struct SlotStep<'a> {
    slot: &'a Slot,
    request: Option<(Vehicle, Demand, f64)>,
}

impl Future for SlotStep<'_> {
    type Output = Vehicle;

    fn poll(mut self: Pin<&mut Self>, _: &mut Context<'_>) -> Poll<Vehicle> {
        if let Some((v, d, dt)) = self.request.take() {
            *self.slot.mailbox.borrow_mut() = Mailbox::Request(v, d, dt);
            return Poll::Pending;
        }
        match std::mem::take(&mut *self.slot.mailbox.borrow_mut()) {
            Mailbox::Done(v) => Poll::Ready(v),
            // polled again before the executor made the step: keep waiting
            other => {
                *self.slot.mailbox.borrow_mut() = other;
                Poll::Pending
            }
        }
    }
}

/// Runs a future that never waits (one made with [`Stepper::Direct`] only) to its end.
///
/// # Panics
/// If the future waits, which is a programming error (a slot step outside [`run`]).
pub fn block_on<T>(fut: impl Future<Output = T>) -> T {
    let mut fut = std::pin::pin!(fut);
    match fut.as_mut().poll(&mut Context::from_waker(Waker::noop())) {
        Poll::Ready(t) => t,
        Poll::Pending => panic!("lockstep::block_on: the future waited on a slot step"),
    }
}

/// The vehicle of a mailbox holding a request (the mailbox is left idle).
fn take_vehicle(mailbox: &mut Mailbox) -> Vehicle {
    match std::mem::take(mailbox) {
        Mailbox::Request(v, ..) | Mailbox::Done(v) => v,
        Mailbox::Idle => unreachable!("lockstep: a step in flight has its vehicle in the mailbox"),
    }
}

/// A boxed simulation future borrowing its slot for `'a`.
pub type Job<'a, T> = Pin<Box<dyn Future<Output = T> + 'a>>;

/// `width` empty slots for [`run`].
pub fn slots(width: usize) -> Vec<Slot> {
    (0..width.max(1)).map(|_| Slot::default()).collect()
}

/// Runs jobs `0..n` in lockstep on `slots` (at most one job per slot at a time) and returns
/// their results in job order. `make(j, stepper)` creates job `j`'s future, which makes its
/// vehicle steps through `stepper`.
pub fn run<'a, T>(slots: &'a [Slot], n: usize, make: impl Fn(usize, Stepper<'a>) -> Job<'a, T>) -> Vec<T> {
    let width = slots.len();
    let mut live: Vec<Option<(usize, Job<'a, T>)>> = (0..width).map(|_| None).collect();
    let mut results: Vec<Option<T>> = (0..n).map(|_| None).collect();
    let mut next = 0usize;
    let mut cx = Context::from_waker(Waker::noop());
    let mut steps = StepsInFlight::new();
    // slots whose job is to be polled: a new slot, or the job's step is done
    let mut ready = vec![true; width];
    loop {
        for (w, job) in live.iter_mut().enumerate() {
            if !std::mem::take(&mut ready[w]) {
                continue;
            }
            loop {
                if job.is_none() {
                    if next == n {
                        break;
                    }
                    *job = Some((next, make(next, Stepper::Slot(&slots[w]))));
                    next += 1;
                }
                let Some((j, fut)) = job.as_mut() else { break };
                match fut.as_mut().poll(&mut cx) {
                    Poll::Ready(t) => {
                        results[*j] = Some(t);
                        *job = None;
                    }
                    Poll::Pending => break,
                }
            }
            // the step the job waits on goes in flight, or is made at once
            let mut mailbox = slots[w].mailbox.borrow_mut();
            if let Mailbox::Request(v, d, dt) = &mut *mailbox {
                if !steps.start(w, v, d, *dt) {
                    *mailbox = Mailbox::Done(take_vehicle(&mut mailbox));
                    ready[w] = true;
                }
            }
        }
        if ready.iter().any(|&r| r) {
            continue;
        }
        if !steps.is_busy() {
            // no step in flight and no job to poll: every job has ended
            break;
        }
        let done = steps.substep();
        for (w, slot) in slots.iter().enumerate().take(4) {
            if done[w] {
                let mut mailbox = slot.mailbox.borrow_mut();
                let mut v = take_vehicle(&mut mailbox);
                steps.finish(w, &mut v);
                *mailbox = Mailbox::Done(v);
                ready[w] = true;
            }
        }
    }
    // a job that waits has a step in flight, so the loop above only stops when no job is
    // live and the queue is empty
    results.into_iter().map(|r| r.expect("lockstep: every job runs to its end")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::VehicleModel;

    /// A job that drives `n` steps of `dt` under a demand depending on the job number.
    async fn drive(j: usize, n: usize, s: Stepper<'_>) -> [f64; 9] {
        let mut v = Vehicle::new(&VehicleModel::single_track(2), 0.0, 0.0, 0.0, 5.0 + j as f64).unwrap();
        for k in 0..n {
            let d = Demand { accel_m_s2: if k > 20 { -6.0 } else { 1.0 }, steer_angle_rad: 0.01 * j as f64 };
            s.step(&mut v, &d, 0.01).await;
        }
        v.std_state().unwrap()
    }

    #[test]
    fn lockstep_results_equal_direct_runs_in_job_order() {
        let lens = [50usize, 10, 120, 0, 75, 30, 90];
        let direct: Vec<_> =
            lens.iter().enumerate().map(|(j, &n)| block_on(drive(j, n, Stepper::Direct))).collect();
        for width in [1, 2, 4, 5, 16] {
            let slots = slots(width);
            let got = run(&slots, lens.len(), |j, s| Box::pin(drive(j, lens[j], s)));
            assert_eq!(got, direct, "width {width}");
        }
        assert!(run(&slots(4), 0, |j, s| Box::pin(drive(j, 1, s))).is_empty());
    }
}
