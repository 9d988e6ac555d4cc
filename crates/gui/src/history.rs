//! A bounded ring buffer of a run's rows (time plus the scene's columns), which the plots read
//! each frame. Pushing never allocates: the storage is sized once, and the oldest row goes when
//! it is full.

/// The most recent rows of one run, oldest first.
#[derive(Clone, Debug)]
pub struct History {
    width: usize,
    capacity: usize,
    /// Row-major storage, `capacity * width` values; row `r` starts at `r * width`.
    data: Vec<f64>,
    /// Index of the oldest row.
    start: usize,
    len: usize,
}

impl History {
    /// A history of up to `capacity` rows (at least 1) of `columns` values each, plus the time.
    pub fn new(columns: usize, capacity: usize) -> Self {
        let width = columns + 1;
        let capacity = capacity.max(1);
        Self {
            width,
            capacity,
            data: vec![0.0; width * capacity],
            start: 0,
            len: 0,
        }
    }

    /// Rows held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when no row is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Most rows held at once.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Forgets every row.
    pub fn clear(&mut self) {
        self.start = 0;
        self.len = 0;
    }

    /// Appends the row at time `t` (s); `values` has one value per column. The oldest row is
    /// dropped when the buffer is full.
    pub fn push(&mut self, t: f64, values: &[f64]) {
        let slot = if self.len < self.capacity {
            let s = (self.start + self.len) % self.capacity;
            self.len += 1;
            s
        } else {
            let s = self.start;
            self.start = (self.start + 1) % self.capacity;
            s
        };
        let row = &mut self.data[slot * self.width..(slot + 1) * self.width];
        row[0] = t;
        for (r, v) in row[1..].iter_mut().zip(values) {
            *r = *v;
        }
    }

    /// Row `i` (0 = oldest): time first, then the columns.
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        if i >= self.len {
            return None;
        }
        let slot = (self.start + i) % self.capacity;
        Some(&self.data[slot * self.width..(slot + 1) * self.width])
    }

    /// The newest row.
    pub fn last(&self) -> Option<&[f64]> {
        self.len.checked_sub(1).and_then(|i| self.row(i))
    }

    /// Index of the first row with time `>= t`.
    pub fn first_at_or_after(&self, t: f64) -> usize {
        let (mut lo, mut hi) = (0, self.len);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.row(mid).is_some_and(|r| r[0] < t) {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// Points `[t, value of column col]` from row `from` on, at most about `max_points` of them
    /// (every n-th row, always including the last).
    pub fn points(&self, col: usize, from: usize, max_points: usize) -> Vec<[f64; 2]> {
        let n = self.len.saturating_sub(from);
        if n == 0 || col + 1 >= self.width {
            return Vec::new();
        }
        let stride = n.div_ceil(max_points.max(1)).max(1);
        let mut out = Vec::with_capacity(n / stride + 2);
        let mut i = from;
        while i < self.len {
            if let Some(r) = self.row(i) {
                out.push([r[0], r[col + 1]]);
            }
            i += stride;
        }
        if (self.len - 1 - from) % stride != 0 {
            if let Some(r) = self.last() {
                out.push([r[0], r[col + 1]]);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_buffer_keeps_the_newest_rows_in_order() {
        let mut h = History::new(1, 3);
        for k in 0..5 {
            h.push(k as f64, &[10.0 * k as f64]);
        }
        assert_eq!(h.len(), 3);
        let times: Vec<f64> = (0..3).map(|i| h.row(i).unwrap()[0]).collect();
        assert_eq!(times, [2.0, 3.0, 4.0]);
        assert_eq!(h.last().unwrap(), &[4.0, 40.0]);
        assert_eq!(h.first_at_or_after(3.0), 1);
    }

    #[test]
    fn decimated_points_end_at_the_newest_row() {
        let mut h = History::new(1, 100);
        for k in 0..100 {
            h.push(k as f64, &[k as f64]);
        }
        let p = h.points(0, 0, 7);
        assert!(p.len() <= 9);
        assert_eq!(*p.last().unwrap(), [99.0, 99.0]);
        assert_eq!(p[0], [0.0, 0.0]);
    }
}
