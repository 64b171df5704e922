//! The largest payload on Korayem et al.'s task with rigid links (w = 1): the bisection brackets
//! it to its tolerance, every payload found feasible lies below every one found infeasible,
//! and at the limit the motors sit on their bounds most of the time (the limiting joint is the
//! one that does so the longest).

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use tandem_ocp::ocp::study::{ArmTask, PayloadSearch, RigidStart};

fn task() -> ArmTask {
    common::korayem_task(false, &[1.0], RigidStart::Fallback)
}

#[test]
fn the_largest_payload_is_bracketed_and_the_motors_saturate_there() {
    let search = PayloadSearch {
        weight: 1.0,
        upper: 16.0,
        tolerance: 0.5,
    };
    let limit = task().max_payload(&search).unwrap();
    eprintln!("{limit:?}");
    let above = limit.infeasible_from.expect("16 kg is beyond the motors");
    assert!(limit.max_payload >= 1.0 && limit.max_payload < above);
    assert!(above - limit.max_payload <= search.tolerance);
    let lowest_infeasible = limit
        .probes
        .iter()
        .filter(|p| !p.feasible)
        .map(|p| p.mass)
        .fold(f64::INFINITY, f64::min);
    let highest_feasible = limit
        .probes
        .iter()
        .filter(|p| p.feasible)
        .map(|p| p.mass)
        .fold(0.0, f64::max);
    assert_eq!(highest_feasible, limit.max_payload);
    assert_eq!(lowest_infeasible, above);
    let j = limit.limiting_joint - 1;
    assert!(limit.time_at_bound[j] > 0.5, "{:?}", limit.time_at_bound);
    assert!(
        limit
            .time_at_bound
            .iter()
            .all(|&f| f <= limit.time_at_bound[j])
    );
    let [from, to] = limit.limiting_interval;
    assert!(0.0 <= from && from < to && to <= 2.0);
}

#[test]
fn a_payload_search_needs_an_upper_end_above_the_payload() {
    let search = PayloadSearch {
        weight: 1.0,
        upper: 0.5,
        tolerance: 0.1,
    };
    let e = task().max_payload(&search).unwrap_err();
    assert!(e.to_string().contains("upper end 0.5 kg"), "{e}");
}
