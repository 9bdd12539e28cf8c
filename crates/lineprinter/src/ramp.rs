//! The overstrike tone ramp: which characters, struck on top of each other
//! in one cell, print each tone.
//!
//! Every character of the PN chain ([`crate::charset::PN_CHAIN`]) and every
//! combination of up to [`MAX_STRIKES`] of them is measured with the glyph
//! and ink model ([`crate::glyph`]) at [`MEASURE_DPI`] on a 10 cpi x 6 lpi
//! cell: coverage = inked fraction of the cell, the ink of overstrikes being
//! the union of their masks. For `T` tones, tone 0 is the blank, tone
//! `T - 1` (shadow) the densest combination, and tone `k` in between the
//! combination closest to the evenly spaced target `k / (T - 1)` of the
//! densest coverage, among those strictly darker than tone `k - 1` (a
//! combination costs [`STRIKE_PENALTY`] of coverage error per strike beyond
//! the first, so that a single character wins over a pile of strikes of
//! nearly the same darkness). Ties go to fewer strikes, then to the
//! lexicographically first characters, so the ramp is deterministic.
//!
//! The 20-tone ramp of the paper is committed as a table (the unit tests
//! recompute it and check equality); other tone counts are selected on first
//! use. Coverage scales by one factor for another line spacing (the ink is
//! the same, the cell taller or shorter), so the choice holds at 8 lpi too.

use crate::charset::{printable_ascii, PN_CHAIN};
use crate::glyph::{GlyphModel, InkMask};
use std::fmt;
use std::sync::OnceLock;

/// The device resolution at which coverages are measured, dots per inch.
pub const MEASURE_DPI: f64 = 300.0;
/// The most characters struck in one cell.
pub const MAX_STRIKES: usize = 3;
/// Coverage error charged per strike beyond the first when choosing a step.
pub const STRIKE_PENALTY: f64 = 0.002;
/// The fewest tones a ramp can have.
pub const MIN_TONES: u32 = 2;
/// The most tones a ramp can have.
pub const MAX_TONES: u32 = 64;

/// The characters struck in one cell: up to [`MAX_STRIKES`] distinct ASCII
/// graphics, in ascending byte order. Empty = blank paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Strikes {
    len: u8,
    chars: [u8; MAX_STRIKES],
}

impl Strikes {
    /// No strike: blank paper.
    pub const BLANK: Strikes = Strikes {
        len: 0,
        chars: [b' '; MAX_STRIKES],
    };

    /// The strikes of `chars` (any order, repeats and blanks ignored), or
    /// `None` when a byte is not an ASCII graphic or more than
    /// [`MAX_STRIKES`] distinct characters remain.
    pub fn new(chars: &[u8]) -> Option<Strikes> {
        // Insertion into a sorted array of at most MAX_STRIKES: no
        // allocation (the committed ramp is built on every print).
        let mut s = Strikes::BLANK;
        let mut too_many = false;
        for &c in chars {
            if c == b' ' {
                continue;
            }
            if !c.is_ascii_graphic() {
                return None;
            }
            let n = s.len as usize;
            let at = s.chars[..n].partition_point(|&x| x < c);
            if at < n && s.chars[at] == c {
                continue;
            }
            if n == MAX_STRIKES {
                too_many = true;
                continue;
            }
            s.chars.copy_within(at..n, at + 1);
            s.chars[at] = c;
            s.len += 1;
        }
        (!too_many).then_some(s)
    }

    /// The characters, ascending.
    pub fn as_bytes(&self) -> &[u8] {
        &self.chars[..self.len as usize]
    }

    /// The number of strikes.
    pub fn len(&self) -> usize {
        self.len as usize
    }

    /// Whether this is the blank.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The union of the ink of the strikes under `model`.
    pub fn ink(&self, model: &GlyphModel) -> InkMask {
        let (w, h) = model.mask_size();
        let mut m = InkMask::blank(w, h);
        for &c in self.as_bytes() {
            m.union_with(&model.render(c));
        }
        m
    }
}

impl fmt::Display for Strikes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // ASCII graphics only, by construction.
        f.write_str(&String::from_utf8_lossy(self.as_bytes()))
    }
}

/// One tone of a ramp: what is struck and how much of the cell it inks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    pub strikes: Strikes,
    /// Inked fraction of a 10 cpi x 6 lpi cell, measured at [`MEASURE_DPI`].
    pub coverage: f64,
}

/// A tone ramp: `steps[t]` prints tone `t`.
///
/// # Guarantees
///
/// At least [`MIN_TONES`] and at most [`MAX_TONES`] steps; step 0 is the
/// blank with coverage 0; coverages never decrease (an overstrike ramp's
/// strictly increase).
#[derive(Clone, Debug, PartialEq)]
pub struct Ramp {
    steps: Vec<Step>,
}

/// The committed 20-tone overstrike ramp: characters and coverage (rounded
/// to 1e-4). Recomputed and compared by the unit tests.
const OVERSTRIKE_20: [(&str, f64); 20] = [
    ("", 0.0),
    (".", 0.0547),
    (",", 0.0812),
    ("-", 0.0830),
    (";", 0.1358),
    ("._", 0.1551),
    (")", 0.1850),
    ("?", 0.2185),
    (">|", 0.2479),
    (",7", 0.2783),
    ("%-", 0.3099),
    ("4", 0.3391),
    ("K", 0.3726),
    ("@", 0.4024),
    ("7G", 0.4333),
    ("VZ", 0.4643),
    ("(M", 0.4953),
    ("RT_", 0.5261),
    (":M_", 0.5569),
    ("IM_", 0.5881),
];

impl Ramp {
    /// The overstrike ramp of `tones` steps (clamped to
    /// [`MIN_TONES`]..=[`MAX_TONES`]) from the PN chain.
    pub fn overstrike(tones: u32) -> Ramp {
        let tones = tones.clamp(MIN_TONES, MAX_TONES);
        if tones == 20 {
            return Ramp::committed_20();
        }
        Ramp {
            steps: select(overstrike_candidates(), tones, true),
        }
    }

    /// A ramp of single printable ASCII characters (one strike per cell),
    /// for terminals, of `tones` steps (clamped). Coverages never decrease;
    /// a character may repeat when the tones outnumber distinct darknesses.
    pub fn ascii(tones: u32) -> Ramp {
        let tones = tones.clamp(MIN_TONES, MAX_TONES);
        Ramp {
            steps: select(ascii_candidates(), tones, false),
        }
    }

    fn committed_20() -> Ramp {
        let steps = OVERSTRIKE_20
            .iter()
            .map(|&(s, coverage)| Step {
                strikes: Strikes::new(s.as_bytes()).unwrap_or(Strikes::BLANK),
                coverage,
            })
            .collect();
        Ramp { steps }
    }

    /// The number of tones.
    pub fn tones(&self) -> u32 {
        self.steps.len() as u32
    }

    /// All steps, tone 0 first.
    pub fn steps(&self) -> &[Step] {
        &self.steps
    }

    /// The step of tone `t` (clamped to the darkest).
    pub fn step(&self, t: u32) -> &Step {
        &self.steps[(t as usize).min(self.steps.len() - 1)]
    }

    /// The most strikes any tone needs.
    pub fn max_strikes(&self) -> usize {
        self.steps
            .iter()
            .map(|s| s.strikes.len())
            .max()
            .unwrap_or(0)
    }

    /// The tone whose coverage is nearest to `coverage` (the lighter on a
    /// tie), using `coverages` (one per tone, e.g. from [`Ramp::measure`]).
    pub fn nearest(coverages: &[f64], coverage: f64) -> u32 {
        let mut best = 0;
        for (t, c) in coverages.iter().enumerate() {
            if (c - coverage).abs() < (coverages[best] - coverage).abs() {
                best = t;
            }
        }
        best as u32
    }

    /// The coverage of every tone under another glyph model (another
    /// resolution, pitch or line spacing): what an emulated page at that
    /// model shows per cell.
    pub fn measure(&self, model: &GlyphModel) -> Vec<f64> {
        self.steps
            .iter()
            .map(|s| s.strikes.ink(model).ink() / model.cell_area())
            .collect()
    }
}

/// Every single PN-chain character and every combination of up to
/// [`MAX_STRIKES`] of them, measured, in ascending coverage (ties: fewer
/// strikes, then characters). Computed once per process.
pub fn overstrike_candidates() -> &'static [Step] {
    static CELL: OnceLock<Vec<Step>> = OnceLock::new();
    CELL.get_or_init(|| measure_combinations(PN_CHAIN, MAX_STRIKES))
}

/// Every printable ASCII character, measured, in ascending coverage.
pub fn ascii_candidates() -> &'static [Step] {
    static CELL: OnceLock<Vec<Step>> = OnceLock::new();
    CELL.get_or_init(|| measure_combinations(&printable_ascii().collect::<Vec<_>>(), 1))
}

/// The glyph model of the measurements: 10 cpi x 6 lpi at [`MEASURE_DPI`].
pub fn measure_model() -> GlyphModel {
    GlyphModel::new(MEASURE_DPI, 10.0, 6.0)
}

/// Measures every combination of 1..=`max` distinct characters of `set`.
pub fn measure_combinations(set: &[u8], max: usize) -> Vec<Step> {
    let model = measure_model();
    let area = model.cell_area();
    let mut set = set.to_vec();
    set.sort_unstable();
    set.dedup();
    let masks: Vec<InkMask> = set.iter().map(|&c| model.render(c)).collect();
    let mut out = Vec::new();
    let step = |chars: &[u8], m: &InkMask| Step {
        strikes: Strikes::new(chars).unwrap_or(Strikes::BLANK),
        coverage: m.ink() / area,
    };
    for i in 0..set.len() {
        out.push(step(&[set[i]], &masks[i]));
        if max < 2 {
            continue;
        }
        for j in i + 1..set.len() {
            let mut ij = masks[i].clone();
            ij.union_with(&masks[j]);
            out.push(step(&[set[i], set[j]], &ij));
            if max < 3 {
                continue;
            }
            let mut ijk = ij.clone();
            for k in j + 1..set.len() {
                ijk.data.copy_from_slice(&ij.data);
                ijk.union_with(&masks[k]);
                out.push(step(&[set[i], set[j], set[k]], &ijk));
            }
        }
    }
    out.sort_by(|a, b| {
        a.coverage.total_cmp(&b.coverage).then_with(|| {
            (a.strikes.len(), a.strikes.as_bytes()).cmp(&(b.strikes.len(), b.strikes.as_bytes()))
        })
    });
    out
}

/// Chooses a ramp of `tones` steps from `candidates` (ascending coverage):
/// the blank, then one candidate per tone in ascending coverage (strictly
/// ascending when `strict`, else repeats allowed), and the densest
/// candidate last. The middle tones minimise, by dynamic programming, the
/// sum over tones of `(|coverage - target| + penalty)^2`, where `target`
/// is the evenly spaced `k / (T - 1)` of the densest coverage and
/// `penalty` is [`STRIKE_PENALTY`] per strike beyond the first.
pub fn select(candidates: &[Step], tones: u32, strict: bool) -> Vec<Step> {
    let n = tones.max(MIN_TONES) as usize - 1;
    let blank = Step {
        strikes: Strikes::BLANK,
        coverage: 0.0,
    };
    let Some(max_cov) = candidates.iter().map(|c| c.coverage).reduce(f64::max) else {
        return vec![blank; n + 1];
    };
    // Densest, with the fewest strikes (candidates are sorted that way).
    let darkest = *candidates
        .iter()
        .find(|c| c.coverage == max_cov)
        .unwrap_or(&blank);
    let middle = if strict {
        dp_middle(candidates, n, max_cov, true).or_else(|| dp_middle(candidates, n, max_cov, false))
    } else {
        dp_middle(candidates, n, max_cov, false)
    };
    let mut steps = vec![blank];
    steps.extend(middle.unwrap_or_else(|| vec![darkest; n - 1]));
    steps.push(darkest);
    steps
}

/// The optimal tones 1..n-1 (see [`select`]), or `None` when the
/// candidates cannot fill them.
fn dp_middle(candidates: &[Step], n: usize, max_cov: f64, strict: bool) -> Option<Vec<Step>> {
    if n < 2 {
        return Some(Vec::new());
    }
    let pool: Vec<&Step> = candidates
        .iter()
        .filter(|c| c.coverage > 0.0 && (!strict || c.coverage < max_cov))
        .collect();
    let m = pool.len();
    let cost = |k: usize, i: usize| {
        let target = max_cov * k as f64 / n as f64;
        let c = pool[i];
        let e =
            (c.coverage - target).abs() + STRIKE_PENALTY * c.strikes.len().saturating_sub(1) as f64;
        e * e
    };
    let mut prev: Vec<f64> = (0..m).map(|i| cost(1, i)).collect();
    let mut back: Vec<Vec<u32>> = Vec::with_capacity(n.saturating_sub(2));
    for k in 2..n {
        let mut cur = vec![f64::INFINITY; m];
        let mut bk = vec![0u32; m];
        let (mut run_min, mut run_arg) = (f64::INFINITY, 0usize);
        let mut i = 0;
        while i < m {
            let mut g = i;
            while g < m && pool[g].coverage == pool[i].coverage {
                g += 1;
            }
            let absorb = |run_min: &mut f64, run_arg: &mut usize| {
                for (j, &p) in prev.iter().enumerate().take(g).skip(i) {
                    if p < *run_min {
                        *run_min = p;
                        *run_arg = j;
                    }
                }
            };
            if !strict {
                absorb(&mut run_min, &mut run_arg);
            }
            if run_min.is_finite() {
                for j in i..g {
                    cur[j] = cost(k, j) + run_min;
                    bk[j] = run_arg as u32;
                }
            }
            if strict {
                absorb(&mut run_min, &mut run_arg);
            }
            i = g;
        }
        back.push(bk);
        prev = cur;
    }
    let mut best = None::<usize>;
    for (i, &p) in prev.iter().enumerate() {
        if p.is_finite() && best.is_none_or(|b| p < prev[b]) {
            best = Some(i);
        }
    }
    let mut i = best?;
    let mut out = vec![*pool[i]];
    for bk in back.iter().rev() {
        i = bk[i] as usize;
        out.push(*pool[i]);
    }
    out.reverse();
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

    #[test]
    fn committed_20_tone_ramp_equals_the_measurement() {
        let measured = select(overstrike_candidates(), 20, true);
        let committed = Ramp::committed_20();
        for (t, (m, c)) in measured.iter().zip(committed.steps()).enumerate() {
            assert_eq!(
                m.strikes, c.strikes,
                "tone {t}: measured {} committed {}",
                m.strikes, c.strikes
            );
            assert!(
                (m.coverage - c.coverage).abs() < 5e-5,
                "tone {t}: {} vs {}",
                m.coverage,
                c.coverage
            );
        }
        assert_eq!(measured.len(), 20);
    }

    /// Prints the tables for the docs and the committed constant:
    /// `cargo test -p lineprinter print_ramp_tables -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn print_ramp_tables() {
        for s in select(overstrike_candidates(), 20, true) {
            println!("    ({:?}, {:.4}),", s.strikes.to_string(), s.coverage);
        }
        for (t, s) in select(overstrike_candidates(), 20, true).iter().enumerate() {
            println!("| {t} | `{}` | {:.4} |", s.strikes, s.coverage);
        }
        let a = Ramp::ascii(20);
        for (t, s) in a.steps().iter().enumerate() {
            println!("ascii | {t} | `{}` | {:.4} |", s.strikes, s.coverage);
        }
        for s in ascii_candidates() {
            println!("single {} {:.4}", s.strikes, s.coverage);
        }
        println!("candidates: {}", overstrike_candidates().len());
        for t in 2..=64 {
            let r = Ramp::overstrike(t);
            let top = r.step(t - 1).coverage;
            let errs: Vec<f64> = r
                .steps()
                .iter()
                .enumerate()
                .map(|(k, s)| (s.coverage - top * k as f64 / (t - 1) as f64).abs())
                .collect();
            let gap = r
                .steps()
                .windows(2)
                .map(|w| w[1].coverage - w[0].coverage)
                .fold(1.0, f64::min);
            let mean = errs.iter().sum::<f64>() / errs.len() as f64;
            let max = errs.iter().copied().fold(0.0, f64::max);
            println!("T={t} mean err {mean:.4} max err {max:.4} min gap {gap:.4}");
        }
    }

    #[test]
    fn darkest_tone_is_the_densest_combination() {
        let r = Ramp::overstrike(20);
        let densest = overstrike_candidates()
            .iter()
            .map(|c| c.coverage)
            .fold(0.0, f64::max);
        assert!((r.step(19).coverage - densest).abs() < 5e-5);
        assert_eq!(r.step(0).strikes, Strikes::BLANK);
        assert!(r.max_strikes() <= MAX_STRIKES);
        // All 58 singles, C(58,2) pairs and C(58,3) triples.
        assert_eq!(overstrike_candidates().len(), 58 + 1653 + 30856);
    }

    #[test]
    fn strikes_are_normalised() {
        assert_eq!(Strikes::new(b"W#M").unwrap().as_bytes(), b"#MW");
        assert_eq!(Strikes::new(b"MM ").unwrap().as_bytes(), b"M");
        assert_eq!(Strikes::new(b""), Some(Strikes::BLANK));
        assert_eq!(Strikes::new(b"ABCD"), None);
        assert_eq!(Strikes::new(b"\xe9"), None);
    }

    /// `Strikes::new` against the plain definition (filter, sort, dedup).
    #[test]
    fn strikes_new_equals_sort_and_dedup() {
        let mut runner = TestRunner::new_with_rng(
            Config {
                cases: 2000,
                ..Config::default()
            },
            TestRng::from_seed(RngAlgorithm::ChaCha, &[5; 32]),
        );
        let byte = prop_oneof![Just(b' '), Just(b'M'), Just(b'_'), 30u8..130];
        runner
            .run(&prop::collection::vec(byte, 0..7), |chars| {
                let mut v: Vec<u8> = chars.iter().copied().filter(|&c| c != b' ').collect();
                v.sort_unstable();
                v.dedup();
                let expect = (chars.iter().all(|&c| c == b' ' || c.is_ascii_graphic())
                    && v.len() <= MAX_STRIKES)
                    .then(|| {
                        let mut s = Strikes::BLANK;
                        s.chars[..v.len()].copy_from_slice(&v);
                        s.len = v.len() as u8;
                        s
                    });
                // The whole value: unused characters stay blank (they take
                // part in Eq, Ord and Hash).
                prop_assert_eq!(Strikes::new(&chars), expect);
                Ok(())
            })
            .unwrap();
    }

    #[test]
    fn nearest_tone_picks_the_closest_coverage() {
        let c = [0.0, 0.1, 0.3];
        assert_eq!(Ramp::nearest(&c, 0.04), 0);
        assert_eq!(Ramp::nearest(&c, 0.16), 1);
        assert_eq!(Ramp::nearest(&c, 0.9), 2);
    }

    #[test]
    fn ascii_ramp_is_single_characters_and_non_decreasing() {
        for t in [2, 10, 20, 64] {
            let r = Ramp::ascii(t);
            assert_eq!(r.tones(), t);
            assert!(r.steps().iter().all(|s| s.strikes.len() <= 1));
            assert!(r.steps().windows(2).all(|w| w[0].coverage <= w[1].coverage));
            assert!(r.step(t - 1).coverage > 0.3);
        }
    }

    #[test]
    fn overstrike_ramp_is_strictly_monotonic_for_every_tone_count() {
        let mut runner = TestRunner::new_with_rng(
            Config {
                cases: 64,
                ..Config::default()
            },
            TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]),
        );
        runner
            .run(&(2u32..=40), |t| {
                let r = Ramp::overstrike(t);
                prop_assert_eq!(r.tones(), t);
                prop_assert_eq!(r.step(0).coverage, 0.0);
                for w in r.steps().windows(2) {
                    prop_assert!(w[0].coverage < w[1].coverage, "T={}: {:?}", t, r.steps());
                }
                // Tones lie near their evenly spaced targets (the light end
                // is bounded by the lightest marks, `.` and `'`).
                let top = r.step(t - 1).coverage;
                let errs: Vec<f64> = (0..t)
                    .map(|k| (r.step(k).coverage - top * k as f64 / (t - 1) as f64).abs())
                    .collect();
                let mean = errs.iter().sum::<f64>() / t as f64;
                prop_assert!(mean < 0.01, "T={}: mean error {}", t, mean);
                prop_assert!(errs.iter().all(|&e| e < 0.06), "T={}: {:?}", t, errs);
                Ok(())
            })
            .unwrap();
        let r = Ramp::overstrike(64);
        assert!(r.steps().windows(2).all(|w| w[0].coverage < w[1].coverage));
    }
}
