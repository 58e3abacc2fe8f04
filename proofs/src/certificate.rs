//! What a certificate says: the claim, the parameters, the domain, a three-valued verdict, the
//! certified margin, the work done, and where the claim comes from in the paper.
//!
//! Every entry of a [`crate::theorem::CertifyReport`] is one [`Certificate`]. Its [`Role`] says
//! whether the verdict is part of "Theorem 5.1 (or Corollary 5.1) applies" (a hypothesis the
//! proof uses) or a reported check of one of the paper's intermediate derivation steps; its
//! [`Scope`] says whether it is about the design parameters or about this scenario file (initial
//! state, sensing model, loop).

use inari::Interval;
use serde::{Serialize, Serializer};

/// Three-valued answer (never round an undecided to a yes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Proved with outward-rounded interval arithmetic.
    Holds,
    /// Refuted: a witness where the claim is certainly false.
    Fails,
    /// Neither within the budget (or the margin encloses zero, or a formula is undefined).
    Undecided,
}

impl Verdict {
    /// Verdict of `margin >= 0` (strict: `> 0` when `strict`) for a certified margin enclosure:
    /// holds only if every point of the enclosure satisfies the claim (inf m >= 0, resp. > 0),
    /// fails only if no point does (sup m < 0, resp. <= 0), undecided otherwise. An empty
    /// enclosure (a formula undefined somewhere) is undecided.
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
    /// Verdict of `x <= y` for enclosures: holds iff sup x <= inf y, fails iff inf x > sup y.
    pub fn le(x: Interval, y: Interval) -> Verdict {
        if x.is_empty() || y.is_empty() {
            return Verdict::Undecided;
        }
        if x.sup() <= y.inf() {
            Verdict::Holds
        } else if x.inf() > y.sup() {
            Verdict::Fails
        } else {
            Verdict::Undecided
        }
    }
    /// Verdict of `x < y` for enclosures: holds iff sup x < inf y, fails iff inf x >= sup y.
    pub fn lt(x: Interval, y: Interval) -> Verdict {
        if x.is_empty() || y.is_empty() {
            return Verdict::Undecided;
        }
        if x.sup() < y.inf() {
            Verdict::Holds
        } else if x.inf() >= y.sup() {
            Verdict::Fails
        } else {
            Verdict::Undecided
        }
    }
    /// Conjunction: fails if either fails, holds if both hold, undecided otherwise.
    pub fn and(self, o: Verdict) -> Verdict {
        match (self, o) {
            (Verdict::Fails, _) | (_, Verdict::Fails) => Verdict::Fails,
            (Verdict::Holds, Verdict::Holds) => Verdict::Holds,
            _ => Verdict::Undecided,
        }
    }
}

/// Conjunction of several verdicts (holds for none).
pub fn and_all(cs: &[Verdict]) -> Verdict {
    cs.iter().copied().fold(Verdict::Holds, Verdict::and)
}

/// Is the entry one of the hypotheses the proof uses, or a reported derivation step?
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// A relation the proof of Theorem 5.1 / Corollary 5.1 uses: `all_hold` needs it to hold.
    Hypothesis,
    /// One of the paper's intermediate claims (e.g. Lemma 4.1's 1-norm steps), reported; the
    /// theorem's conclusion does not depend on it once the hypotheses are certified directly.
    DerivationStep,
}

/// What the entry is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scope {
    /// The design parameters (R, Delta, r, h, eps, L_bar, gains, objectives, model).
    Design,
    /// This scenario file beyond the design: initial state, sensing model, closed loop.
    Scenario,
}

/// Which proof route of Theorem 5.1 an entry belongs to (none: shared by both).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Route {
    /// The printed Lipschitz constant (7) and the printed conditions (i)-(ii).
    Paper,
    /// The certified tight Lipschitz constant and its closed-form conditions.
    Tight,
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

/// [lo, hi] of an enclosure; the empty set as [NaN, NaN] (serialized as "undefined").
pub fn pair(x: Interval) -> [f64; 2] {
    if x.is_empty() {
        [f64::NAN, f64::NAN]
    } else {
        [x.inf(), x.sup()]
    }
}

/// Serializes an enclosure [lo, hi] with finite ends as numbers and non-finite ends as the
/// strings "-inf" / "inf" ("undefined" for NaN), so that JSON never says `null` for a bound.
pub fn ser_pair<S: Serializer>(p: &[f64; 2], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(2))?;
    for x in p {
        if x.is_finite() {
            seq.serialize_element(x)?;
        } else if x.is_nan() {
            seq.serialize_element("undefined")?;
        } else if *x > 0.0 {
            seq.serialize_element("inf")?;
        } else {
            seq.serialize_element("-inf")?;
        }
    }
    seq.end()
}

/// A single number with the same convention as [`ser_pair`].
pub fn ser_f64<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    if x.is_finite() {
        s.serialize_f64(*x)
    } else if x.is_nan() {
        s.serialize_str("undefined")
    } else if *x > 0.0 {
        s.serialize_str("inf")
    } else {
        s.serialize_str("-inf")
    }
}

/// A list of [lo, hi] pairs serialized with [`ser_pair`].
pub fn ser_pairs<S: Serializer>(ps: &[[f64; 2]], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    struct P<'a>(&'a [f64; 2]);
    impl Serialize for P<'_> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            ser_pair(self.0, s)
        }
    }
    let mut seq = s.serialize_seq(Some(ps.len()))?;
    for p in ps {
        seq.serialize_element(&P(p))?;
    }
    seq.end()
}

/// Optional pair.
pub fn ser_opt_pair<S: Serializer>(p: &Option<[f64; 2]>, s: S) -> Result<S::Ok, S::Error> {
    match p {
        Some(p) => ser_pair(p, s),
        None => s.serialize_none(),
    }
}

/// One certified condition: an entry of the hypothesis ledger.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Certificate {
    pub id: String,
    /// Where the relation comes from in the paper (equation, lemma, step of a proof).
    pub paper_ref: String,
    pub role: Role,
    pub scope: Scope,
    /// The proof route the entry belongs to; absent for entries both routes use.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub route: Option<Route>,
    /// Human-readable claim, with the parameters it is about.
    pub claim: String,
    pub verdict: Verdict,
    /// Certified enclosure of the margin (positive: by how much the claim holds).
    #[serde(serialize_with = "ser_pair")]
    pub margin: [f64; 2],
    /// The domain the claim quantifies over ("-" for closed-form conditions).
    pub domain: String,
    /// 0-based agent index (the text output prints it 1-based).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub agent: Option<usize>,
    /// A point where the claim is certainly false (for `fails` from branch and bound).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub witness: Option<Vec<f64>>,
    pub work: Work,
}

impl Certificate {
    /// A closed-form condition `margin >= 0` (`> 0` when strict), a design hypothesis until
    /// [`Certificate::paper`], [`Certificate::step`] or [`Certificate::scenario`] say otherwise.
    pub fn closed_form(id: &str, claim: String, margin: Interval, strict: bool) -> Self {
        Self::with_verdict(id, claim, margin, Verdict::of_margin(margin, strict))
    }
    /// A closed-form condition with a verdict decided by the caller (conjunctions).
    pub fn with_verdict(id: &str, claim: String, margin: Interval, verdict: Verdict) -> Self {
        Certificate {
            id: id.into(),
            paper_ref: String::new(),
            role: Role::Hypothesis,
            scope: Scope::Design,
            route: None,
            claim,
            verdict,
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
    /// Set the paper reference.
    pub fn paper(mut self, r: &str) -> Self {
        self.paper_ref = r.into();
        self
    }
    /// Mark as a reported derivation step (not part of `all_hold`).
    pub fn step(mut self) -> Self {
        self.role = Role::DerivationStep;
        self
    }
    /// Mark as belonging to one proof route.
    pub fn route(mut self, r: Route) -> Self {
        self.route = Some(r);
        self
    }
    /// Mark as a hypothesis about the scenario file (not the design).
    pub fn scenario(mut self) -> Self {
        self.scope = Scope::Scenario;
        self
    }
}
