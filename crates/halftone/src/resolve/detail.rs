//! Facet counts of curved primitives: `detail N [M]` and `detail auto`.

use super::primitives::Facets;
use std::f64::consts::PI;

/// Fewest facets around that `detail auto` chooses.
pub const AUTO_AROUND_MIN: u32 = 6;
/// Most facets around that `detail auto` chooses.
pub const AUTO_AROUND_MAX: u32 = 256;
/// Fewest sphere bands that `detail auto` chooses.
pub const AUTO_BANDS_MIN: u32 = 3;
/// Most sphere bands that `detail auto` chooses.
pub const AUTO_BANDS_MAX: u32 = 128;

/// The facet counts for `detail auto`: the fewest facets whose picture
/// cannot be told from the true curved shape at the device's resolution.
///
/// `projected_radius` is the primitive's radius as it appears on the frame,
/// in frame units of the finer axis: world radius x focal length (in those
/// units) / depth of the primitive's centre. `k` is the primitive's
/// reflection coefficient and `tones` the device's tone steps.
///
/// With n facets around:
///
/// 1. **Silhouette.** A facet's chord lies inside the circle by the
///    sagitta `R (1 - cos(pi / n))` (R projected). It must be under half a
///    frame unit: `n > pi / acos(1 - 0.5 / R)`.
/// 2. **Tone bands.** Across one facet the true surface's normal turns by
///    `2 pi / n`, so the true Lambert darkness `k cos` departs from the
///    facet's flat tone by up to about `k pi / n` (half the turn, at the
///    facet's edges). That must stay under one tone step, `1 / tones`, so
///    that every cell is within one tone of the true surface:
///    `n >= pi k tones`; but only while a facet is wider than one frame unit
///    on screen (chord `2 R sin(pi / n) > 1`): a band narrower than a cell
///    cannot show, so the criterion stops at `n >= pi / asin(1 / (2 R))`.
///    The speed/accuracy chart (`docs/speed-accuracy.md`) checks that this
///    lands at its knee.
///
/// `around` is the larger of the two, clamped to
/// [[`AUTO_AROUND_MIN`], [`AUTO_AROUND_MAX`]]. A sphere's bands span half
/// a turn (pole to pole) with the same angular step, so the same criteria
/// give `bands = ceil(around / 2)`, clamped to
/// [[`AUTO_BANDS_MIN`], [`AUTO_BANDS_MAX`]]. A primitive behind the eye, or
/// a non-finite size, gets the minimum.
pub fn auto_detail(projected_radius: f64, k: f64, tones: u32) -> Facets {
    let r = projected_radius;
    let min = Facets {
        around: AUTO_AROUND_MIN,
        bands: AUTO_BANDS_MIN,
    };
    if !(r.is_finite() && r > 0.0) {
        return min;
    }
    // 1. Sagitta under half a unit.
    let silhouette = if 0.5 / r >= 2.0 {
        0.0
    } else {
        PI / (1.0 - 0.5 / r).acos()
    };
    // 2. Tone step, only while facets are wider than a unit.
    let tone = (PI * k.clamp(0.0, 1.0) * tones as f64).ceil();
    let narrow = if 2.0 * r <= 1.0 {
        0.0
    } else {
        PI / (1.0 / (2.0 * r)).asin()
    };
    let n = silhouette.floor() + 1.0;
    let n = n.max(tone.min(narrow.ceil()));
    let around = n.clamp(AUTO_AROUND_MIN as f64, AUTO_AROUND_MAX as f64) as u32;
    let bands = (n / 2.0)
        .ceil()
        .clamp(AUTO_BANDS_MIN as f64, AUTO_BANDS_MAX as f64) as u32;
    Facets { around, bands }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sagitta of the chosen n is under half a unit.
    fn sagitta(r: f64, n: u32) -> f64 {
        r * (1.0 - (PI / n as f64).cos())
    }

    #[test]
    fn tiny_objects_get_the_minimum() {
        assert_eq!(
            auto_detail(0.3, 0.8, 20),
            Facets {
                around: 6,
                bands: 3
            }
        );
        assert_eq!(
            auto_detail(-1.0, 0.8, 20),
            Facets {
                around: 6,
                bands: 3
            }
        );
        assert_eq!(
            auto_detail(f64::NAN, 0.8, 20),
            Facets {
                around: 6,
                bands: 3
            }
        );
    }

    #[test]
    fn huge_objects_get_the_maximum() {
        assert_eq!(
            auto_detail(1e9, 0.8, 20),
            Facets {
                around: 256,
                bands: 128
            }
        );
    }

    #[test]
    fn criteria_hold_and_n_is_minimal() {
        for &r in &[1.0, 3.0, 10.0, 35.0, 80.0, 300.0] {
            for &(k, tones) in &[(0.8, 20), (0.5, 10), (0.0, 20), (1.0, 2)] {
                let f = auto_detail(r, k, tones);
                let n = f.around;
                if n < AUTO_AROUND_MAX {
                    assert!(sagitta(r, n) < 0.5, "r {r} n {n}");
                    let tone_ok = k * PI / n as f64 <= 1.0 / tones as f64 + 1e-12;
                    let narrow = 2.0 * r * (PI / n as f64).sin() <= 1.0 + 1e-12;
                    assert!(tone_ok || narrow, "r {r} k {k} n {n}");
                }
                if n > AUTO_AROUND_MIN {
                    // One facet fewer fails a criterion.
                    let m = n - 1;
                    let sag_fail = sagitta(r, m) >= 0.5;
                    let tone_fail = k * PI / m as f64 > 1.0 / tones as f64
                        && 2.0 * r * (PI / m as f64).sin() > 1.0;
                    assert!(
                        sag_fail || tone_fail,
                        "r {r} k {k} tones {tones}: {m} would do"
                    );
                }
                assert!(f.bands >= AUTO_BANDS_MIN && f.bands <= AUTO_BANDS_MAX);
            }
        }
    }

    #[test]
    fn grows_with_size() {
        let mut last = 0;
        for r in [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0] {
            let n = auto_detail(r, 0.8, 20).around;
            assert!(n >= last);
            last = n;
        }
        // A matt object (k = 0) needs only the silhouette criterion.
        assert!(auto_detail(50.0, 0.0, 20).around < auto_detail(50.0, 0.8, 20).around);
    }
}
