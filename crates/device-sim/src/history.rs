//! A bounded history of a scene's rows for live plots: a ring buffer of fixed capacity, the
//! oldest row dropped when full, O(1) push and no allocation after construction.

use wtdr_core::{Error, Param};

/// The newest `capacity` rows of named `f64` columns with their times.
#[derive(Clone, Debug, PartialEq)]
pub struct History {
    names: Vec<String>,
    /// Row-major storage: slot `s` is `data[s * width..(s + 1) * width]`, time first.
    data: Vec<f64>,
    width: usize,
    capacity: usize,
    /// Slot of the oldest row.
    head: usize,
    len: usize,
}

impl History {
    /// An empty history of columns `names` (time is kept apart, not among them) holding at most
    /// `capacity` rows. A capacity of zero is refused.
    pub fn new<S: AsRef<str>>(names: &[S], capacity: usize) -> Result<Self, Error> {
        if capacity == 0 {
            return Err(Error::NonPositive(Param::HistoryCapacity));
        }
        let width = names.len() + 1;
        let size = width
            .checked_mul(capacity)
            .ok_or(Error::OutOfRange(Param::HistoryCapacity))?;
        Ok(Self {
            names: names.iter().map(|s| s.as_ref().to_string()).collect(),
            data: vec![0.0; size],
            width,
            capacity,
            head: 0,
            len: 0,
        })
    }

    /// Column names, in row order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Rows held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when no row is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Most rows held.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Drops every row (the storage stays).
    pub fn clear(&mut self) {
        self.head = 0;
        self.len = 0;
    }

    /// Appends row `values` at time `t` (s), dropping the oldest row when full. Missing trailing
    /// values are stored as NaN and surplus values are ignored, as [`crate::Table::push`] does.
    pub fn push(&mut self, t: f64, values: &[f64]) {
        let slot = if self.len < self.capacity {
            self.len += 1;
            (self.head + self.len - 1) % self.capacity
        } else {
            let s = self.head;
            self.head = (self.head + 1) % self.capacity;
            s
        };
        let row = &mut self.data[slot * self.width..(slot + 1) * self.width];
        row[0] = t;
        for (i, r) in row[1..].iter_mut().enumerate() {
            *r = values.get(i).copied().unwrap_or(f64::NAN);
        }
    }

    /// Row `i` (0 = oldest) without the bounds check: time first, then the values.
    fn slot_row(&self, i: usize) -> &[f64] {
        let slot = (self.head + i) % self.capacity;
        &self.data[slot * self.width..(slot + 1) * self.width]
    }

    /// Row `i` (0 = oldest): time first, then the values; `None` past the newest row.
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        (i < self.len).then(|| self.slot_row(i))
    }

    /// The newest row: its time and values.
    pub fn latest(&self) -> Option<(f64, &[f64])> {
        let r = self.slot_row(self.len.checked_sub(1)?);
        Some((r[0], &r[1..]))
    }

    /// Index of the first row with time `>= t` (the rows are in time order).
    pub fn first_at_or_after(&self, t: f64) -> usize {
        let (mut lo, mut hi) = (0, self.len);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.slot_row(mid)[0] < t {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// Points `[t, value of column index col]` from row `from` on, at most about `max_points`
    /// of them (every n-th row, always including the newest): what a live plot draws.
    pub fn points(&self, col: usize, from: usize, max_points: usize) -> Vec<[f64; 2]> {
        let n = self.len.saturating_sub(from);
        if n == 0 || col + 1 >= self.width {
            return Vec::new();
        }
        let stride = n.div_ceil(max_points.max(1)).max(1);
        let point = |i: usize| {
            let r = self.slot_row(i);
            [r[0], r[col + 1]]
        };
        let mut out: Vec<[f64; 2]> = (from..self.len).step_by(stride).map(point).collect();
        if (n - 1) % stride != 0 {
            out.push(point(self.len - 1));
        }
        out
    }

    /// Every row held, oldest first: time and values.
    pub fn rows(&self) -> impl ExactSizeIterator<Item = (f64, &[f64])> + '_ {
        (0..self.len).map(|i| {
            let r = self.slot_row(i);
            (r[0], &r[1..])
        })
    }

    /// Column `name` as `(t, value)`, oldest first; `None` when there is no such column.
    pub fn column(&self, name: &str) -> Option<impl ExactSizeIterator<Item = (f64, f64)> + '_> {
        let c = self.names.iter().position(|n| n == name)? + 1;
        Some((0..self.len).map(move |i| {
            let r = self.slot_row(i);
            (r[0], r[c])
        }))
    }
}
