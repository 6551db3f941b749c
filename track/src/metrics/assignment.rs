//! The minimum-cost assignment both metrics need, on real costs.

use pathfinding::kuhn_munkres::kuhn_munkres_min;
use pathfinding::matrix::Matrix;

/// Costs are rounded to this many units a unit (1e-9 m, or m² at p = 2): Kuhn–Munkres needs
/// an ordered, exact cost type, and this is far below a ranger's noise. With costs at most
/// 1e6 and at most [`super::MAX_OBJECTS`] pairs, every sum fits an `i64`.
const SCALE: f64 = 1e9;

/// The assignment of rows to columns that minimises the summed `cost(i, j)` (finite, in
/// [0, 1e6]) over `min(rows, cols)` pairs: for each row, its column or `None`.
pub(crate) fn assign(
    rows: usize,
    cols: usize,
    cost: impl Fn(usize, usize) -> f64,
) -> Vec<Option<usize>> {
    if rows == 0 || cols == 0 {
        return vec![None; rows];
    }
    let q = |c: f64| (c * SCALE).round() as i64;
    if rows <= cols {
        let m = Matrix::from_fn(rows, cols, |(i, j)| q(cost(i, j)));
        let (_, col_of) = kuhn_munkres_min(&m);
        col_of.into_iter().map(Some).collect()
    } else {
        // Kuhn–Munkres wants no more rows than columns: solve the transpose.
        let m = Matrix::from_fn(cols, rows, |(j, i)| q(cost(i, j)));
        let (_, row_of) = kuhn_munkres_min(&m);
        let mut out = vec![None; rows];
        for (j, i) in row_of.into_iter().enumerate() {
            out[i] = Some(j);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_assignment_is_the_cheapest_of_all() {
        // 3 rows, 4 columns: every injective map checked by hand-rolled enumeration.
        let c = [
            [4.0, 1.0, 3.0, 9.0],
            [2.0, 0.5, 5.0, 1.5],
            [3.0, 2.0, 2.0, 7.0],
        ];
        let a = assign(3, 4, |i, j| c[i][j]);
        let total: f64 = a.iter().enumerate().map(|(i, j)| c[i][j.unwrap()]).sum();
        let mut best = f64::INFINITY;
        for x in 0..4 {
            for y in (0..4).filter(|y| *y != x) {
                for z in (0..4).filter(|z| *z != x && *z != y) {
                    best = best.min(c[0][x] + c[1][y] + c[2][z]);
                }
            }
        }
        assert_eq!(total, best);
        assert_eq!(best, 1.0 + 1.5 + 2.0);
        // The transpose: 4 rows, 3 columns, one row left out.
        let t = assign(4, 3, |i, j| c[j][i]);
        assert_eq!(t.iter().filter(|x| x.is_none()).count(), 1);
        let total: f64 = t
            .iter()
            .enumerate()
            .filter_map(|(i, j)| j.map(|j| c[j][i]))
            .sum();
        assert_eq!(total, best);
        assert_eq!(assign(2, 0, |_, _| 0.0), vec![None, None]);
    }
}
