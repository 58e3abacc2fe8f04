//! The certified side: the furthest value at which `certify` holds, by a scan and a bisection
//! on certify verdicts.

use super::apply::Base;
use super::scan::{close_enough, midpoint, scan_value};
use super::{Certified, CertifyProbe, Direction, Hypothesis};
use cavoid_proofs::theorem::Variant;

/// The certify verdict at a value.
fn certify_at(base: &Base, v: f64, variant: Variant) -> CertifyProbe {
    match base.apply(v) {
        Err(e) => CertifyProbe {
            value: v,
            holds: false,
            not_holding: vec![format!("invalid: {e}")],
        },
        Ok(case) => match case.system() {
            None => CertifyProbe {
                value: v,
                holds: false,
                not_holding: vec!["invalid".into()],
            },
            Some(sys) => {
                let rep = crate::certify::certify(&sys, variant);
                CertifyProbe {
                    value: v,
                    holds: rep.all_hold,
                    not_holding: rep.not_holding,
                }
            }
        },
    }
}

/// Relative width of the certified side's bisection.
pub const CERTIFY_TOLERANCE: f64 = 1e-6;
/// Scan steps of the certified side at most.
const CERTIFY_SCAN: u32 = 40;

pub(super) fn certified_side(
    base: &Base,
    nominal: f64,
    first_step: f64,
    variant: Variant,
    progress: &dyn Fn(&str),
) -> Certified {
    let (h, p) = (base.h, &base.p);
    let mut probes = Vec::new();
    let verdict = |v: f64, probes: &mut Vec<CertifyProbe>| {
        progress(&format!("certify {} = {v}", h.name()));
        let c = certify_at(base, v, variant);
        probes.push(c.clone());
        c
    };
    let at = verdict(nominal, &mut probes);
    if !at.holds {
        return Certified {
            value: None,
            first_not: Some(at),
            probes,
            note: Some("the file's own design is not certified: no certified side".into()),
        };
    }
    if h == Hypothesis::Period {
        // The theorem is continuous-time; no sampled-data condition is certified.
        let first = verdict(first_step, &mut probes);
        return Certified {
            value: Some(0.0),
            first_not: (!first.holds).then_some(first),
            probes,
            note: Some(
                "continuous loop only: no sampled-data condition T <= T* is certified (proofs/SAMPLED_DATA.md)"
                    .into(),
            ),
        };
    }
    // Scan until a value is not certified, then bisect.
    let (mut good, mut bad) = (nominal, None);
    for k in 1..=CERTIFY_SCAN {
        let v = scan_value(p, base.limit(), nominal, first_step, k);
        if p.harsh == Direction::Down && v == base.limit() && !p.limit_reachable {
            break;
        }
        let c = verdict(v, &mut probes);
        if c.holds {
            good = v;
        } else {
            bad = Some(c);
            break;
        }
    }
    let mut note = None;
    match &mut bad {
        None => {
            note = Some(format!(
                "certified at every value scanned, up to {good} (the scan stops there)"
            ))
        }
        Some(b) => {
            for _ in 0..64 {
                if close_enough(p, good, b.value, CERTIFY_TOLERANCE) {
                    break;
                }
                let m = midpoint(p, good, b.value);
                if m == good || m == b.value {
                    break;
                }
                let c = verdict(m, &mut probes);
                if c.holds {
                    good = m;
                } else {
                    *b = c;
                }
            }
        }
    }
    Certified {
        value: Some(good),
        first_not: bad,
        probes,
        note,
    }
}
