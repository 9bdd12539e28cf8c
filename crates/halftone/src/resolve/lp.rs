//! A small linear program solver: Seidel's randomised incremental
//! algorithm, for the few variables (four) the interpenetration test needs.
//!
//! Maximise `c . x` subject to `a_i . x <= b_i` and a bounding box
//! `lo <= x <= hi`. Constraints are taken in a shuffled order (a fixed-seed
//! generator, so results are reproducible); when the current optimum
//! violates a constraint, the new optimum lies on its hyperplane, and the
//! problem is solved there one dimension lower, by eliminating the variable
//! with the largest coefficient. Expected time is `O(d! m)`.

/// Floating-point slack for "satisfied", in the units of the (normalised)
/// problem.
const EPS: f64 = 1e-12;

/// A deterministic shuffle (SplitMix64), so the same input always takes the
/// same path.
fn shuffle(m: usize, seed: u64) -> Vec<usize> {
    let mut s = seed;
    let mut next = move || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    let mut order: Vec<usize> = (0..m).collect();
    for i in (1..m).rev() {
        let j = (next() % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    order
}

/// Maximises `c . x` over `lo <= x <= hi` and `rows`, each row
/// `[a_0, .., a_{d-1}, b]` meaning `a . x <= b`. `None` when infeasible.
pub fn maximize(
    c: &[f64],
    rows: &[Vec<f64>],
    lo: &[f64],
    hi: &[f64],
    seed: u64,
) -> Option<Vec<f64>> {
    let d = c.len();
    let w = d + 1;
    let order = shuffle(rows.len(), seed);
    let mut flat = Vec::with_capacity(rows.len() * w);
    for &i in &order {
        flat.extend_from_slice(&rows[i][..w]);
    }
    solve(d, c, &flat, lo, hi)
}

fn solve(d: usize, c: &[f64], cons: &[f64], lo: &[f64], hi: &[f64]) -> Option<Vec<f64>> {
    let w = d + 1;
    let m = cons.len() / w;
    if lo.iter().zip(hi).any(|(l, h)| l > h) {
        return None;
    }
    if d == 1 {
        let (mut l, mut h) = (lo[0], hi[0]);
        for i in 0..m {
            let (a, b) = (cons[i * w], cons[i * w + 1]);
            if a > 0.0 {
                h = h.min(b / a);
            } else if a < 0.0 {
                l = l.max(b / a);
            } else if b < -EPS {
                return None;
            }
        }
        if l > h {
            if l - h > EPS * (1.0 + l.abs().max(h.abs())) {
                return None;
            }
            let mid = (l + h) / 2.0;
            return Some(vec![mid]);
        }
        return Some(vec![if c[0] >= 0.0 { h } else { l }]);
    }
    let mut x: Vec<f64> = (0..d)
        .map(|j| if c[j] >= 0.0 { hi[j] } else { lo[j] })
        .collect();
    for i in 0..m {
        let a = &cons[i * w..i * w + d];
        let b = cons[i * w + d];
        let ax: f64 = a.iter().zip(&x).map(|(p, q)| p * q).sum();
        let scale = 1.0 + b.abs() + a.iter().zip(&x).map(|(p, q)| (p * q).abs()).sum::<f64>();
        if ax <= b + EPS * scale {
            continue;
        }
        // The optimum moves onto a . x = b: eliminate x_j.
        let (j, aj) = a
            .iter()
            .copied()
            .enumerate()
            .fold((0, 0.0f64), |(bj, bv), (k, v)| {
                if v.abs() > bv.abs() {
                    (k, v)
                } else {
                    (bj, bv)
                }
            });
        if aj == 0.0 {
            return None; // 0 <= b < 0
        }
        // x_j = b / aj - sum_{k != j} (a_k / aj) x_k
        let r: Vec<f64> = (0..d).filter(|&k| k != j).map(|k| a[k] / aj).collect();
        let bj = b / aj;
        let dw = d; // width of reduced rows: (d - 1) coefficients + rhs
        let mut sub = Vec::with_capacity((i + 2) * dw);
        // The eliminated variable's box: x_j <= hi_j and x_j >= lo_j.
        sub.extend(r.iter().map(|&v| -v));
        sub.push(hi[j] - bj);
        sub.extend(r.iter().copied());
        sub.push(bj - lo[j]);
        for p in 0..i {
            let row = &cons[p * w..p * w + w];
            let pj = row[j];
            let mut n = 0;
            for (k, &v) in row[..d].iter().enumerate() {
                if k != j {
                    sub.push(v - pj * r[n]);
                    n += 1;
                }
            }
            sub.push(row[d] - pj * bj);
        }
        let c2: Vec<f64> = (0..d)
            .filter(|&k| k != j)
            .zip(&r)
            .map(|(k, &rv)| c[k] - c[j] * rv)
            .collect();
        let lo2: Vec<f64> = (0..d).filter(|&k| k != j).map(|k| lo[k]).collect();
        let hi2: Vec<f64> = (0..d).filter(|&k| k != j).map(|k| hi[k]).collect();
        let y = solve(d - 1, &c2, &sub, &lo2, &hi2)?;
        let xj = bj - y.iter().zip(&r).map(|(p, q)| p * q).sum::<f64>();
        let mut n = 0;
        for (k, slot) in x.iter_mut().enumerate() {
            if k == j {
                *slot = xj;
            } else {
                *slot = y[n];
                n += 1;
            }
        }
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simple_two_d() {
        // max x + y, x + 2y <= 4, 3x + y <= 6, box [0, 10]^2: optimum (1.6, 1.2).
        let rows = vec![vec![1.0, 2.0, 4.0], vec![3.0, 1.0, 6.0]];
        let x = maximize(&[1.0, 1.0], &rows, &[0.0, 0.0], &[10.0, 10.0], 1).unwrap();
        assert!(
            (x[0] - 1.6).abs() < 1e-12 && (x[1] - 1.2).abs() < 1e-12,
            "{x:?}"
        );
        // Infeasible: x <= -1 within x >= 0.
        let rows = vec![vec![1.0, 0.0, -1.0]];
        assert!(maximize(&[1.0, 1.0], &rows, &[0.0, 0.0], &[10.0, 10.0], 1).is_none());
    }

    #[test]
    fn chebyshev_depth_of_a_cube() {
        // max t with n . x + t <= d for the unit cube [0,1]^3: t = 0.5.
        let mut rows = Vec::new();
        for k in 0..3 {
            let mut r = vec![0.0; 5];
            r[k] = 1.0;
            r[3] = 1.0;
            r[4] = 1.0;
            rows.push(r.clone());
            r[k] = -1.0;
            r[4] = 0.0;
            rows.push(r);
        }
        for seed in 0..20 {
            let x = maximize(&[0.0, 0.0, 0.0, 1.0], &rows, &[-5.0; 4], &[5.0; 4], seed).unwrap();
            assert!((x[3] - 0.5).abs() < 1e-12, "{x:?}");
        }
    }

    #[test]
    fn agrees_with_brute_force_in_two_d() {
        // Random 2-D LPs against checking all vertices of the arrangement.
        let mut s = 12345u64;
        let mut rnd = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for _ in 0..200 {
            let rows: Vec<Vec<f64>> = (0..8).map(|_| vec![rnd(), rnd(), rnd() + 0.3]).collect();
            let c = [rnd(), rnd()];
            let (lo, hi) = ([-2.0, -2.0], [2.0, 2.0]);
            let got = maximize(&c, &rows, &lo, &hi, 7);
            let mut all = rows.clone();
            all.push(vec![1.0, 0.0, 2.0]);
            all.push(vec![-1.0, 0.0, 2.0]);
            all.push(vec![0.0, 1.0, 2.0]);
            all.push(vec![0.0, -1.0, 2.0]);
            let mut best: Option<f64> = None;
            for i in 0..all.len() {
                for j in i + 1..all.len() {
                    let (a, b) = (&all[i], &all[j]);
                    let det = a[0] * b[1] - a[1] * b[0];
                    if det.abs() < 1e-12 {
                        continue;
                    }
                    let x = (a[2] * b[1] - a[1] * b[2]) / det;
                    let y = (a[0] * b[2] - a[2] * b[0]) / det;
                    if all.iter().all(|r| r[0] * x + r[1] * y <= r[2] + 1e-9) {
                        let v = c[0] * x + c[1] * y;
                        best = Some(best.map_or(v, |b: f64| b.max(v)));
                    }
                }
            }
            match (got, best) {
                (Some(x), Some(b)) => assert!((c[0] * x[0] + c[1] * x[1] - b).abs() < 1e-9),
                (None, None) => {}
                (g, b) => panic!("{g:?} vs {b:?}"),
            }
        }
    }
}
