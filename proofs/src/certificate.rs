//! What a certificate says: the claim, the parameters, the domain, a three-valued verdict, the
//! certified margin, and the work done.

use inari::Interval;
use serde::Serialize;

/// Three-valued answer (never round an undecided to a yes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Proved with outward-rounded interval arithmetic.
    Holds,
    /// Refuted: a witness where the claim is certainly false.
    Fails,
    /// Neither within the budget (or the margin encloses zero).
    Undecided,
}

impl Verdict {
    /// Verdict of `margin >= 0` (strict: `> 0` when `strict`) for a certified margin enclosure.
    pub fn of_margin(m: Interval, strict: bool) -> Verdict {
        if m.is_empty() {
            return Verdict::Undecided;
        }
        let holds = if strict {
            m.inf() > 0.0
        } else {
            m.inf() >= 0.0
        };
        let fails = if strict {
            m.sup() <= 0.0
        } else {
            m.sup() < 0.0
        };
        if holds {
            Verdict::Holds
        } else if fails {
            Verdict::Fails
        } else {
            Verdict::Undecided
        }
    }
    pub fn and(self, o: Verdict) -> Verdict {
        match (self, o) {
            (Verdict::Fails, _) | (_, Verdict::Fails) => Verdict::Fails,
            (Verdict::Holds, Verdict::Holds) => Verdict::Holds,
            _ => Verdict::Undecided,
        }
    }
}

/// Work done by a branch-and-bound run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Work {
    pub boxes: u64,
    pub seconds: f64,
    pub boxes_per_second: f64,
}

impl Work {
    pub fn new(boxes: u64, seconds: f64) -> Self {
        Work {
            boxes,
            seconds,
            boxes_per_second: if seconds > 0.0 {
                boxes as f64 / seconds
            } else {
                0.0
            },
        }
    }
    pub fn plus(self, o: Work) -> Work {
        Work::new(self.boxes + o.boxes, self.seconds + o.seconds)
    }
}

/// [lo, hi] as a JSON pair.
pub fn pair(x: Interval) -> [f64; 2] {
    if x.is_empty() {
        [f64::NAN, f64::NAN]
    } else {
        [x.inf(), x.sup()]
    }
}

/// One certified condition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Certificate {
    pub id: String,
    /// Human-readable claim, with the parameters it is about.
    pub claim: String,
    pub verdict: Verdict,
    /// Certified enclosure of the margin (positive: by how much the claim holds).
    pub margin: [f64; 2],
    /// The domain the claim quantifies over ("-" for closed-form conditions).
    pub domain: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub agent: Option<usize>,
    /// A point where the claim is certainly false (for `fails` from branch and bound).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub witness: Option<Vec<f64>>,
    pub work: Work,
}

impl Certificate {
    pub fn closed_form(id: &str, claim: String, margin: Interval, strict: bool) -> Self {
        Certificate {
            id: id.into(),
            claim,
            verdict: Verdict::of_margin(margin, strict),
            margin: pair(margin),
            domain: "-".into(),
            agent: None,
            witness: None,
            work: Work::default(),
        }
    }
    pub fn for_agent(mut self, i: usize) -> Self {
        self.agent = Some(i);
        self
    }
}
