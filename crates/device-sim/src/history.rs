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

    fn row(&self, i: usize) -> &[f64] {
        let slot = (self.head + i) % self.capacity;
        &self.data[slot * self.width..(slot + 1) * self.width]
    }

    /// The newest row: its time and values.
    pub fn latest(&self) -> Option<(f64, &[f64])> {
        let r = self.row(self.len.checked_sub(1)?);
        Some((r[0], &r[1..]))
    }

    /// Every row held, oldest first: time and values.
    pub fn rows(&self) -> impl ExactSizeIterator<Item = (f64, &[f64])> + '_ {
        (0..self.len).map(|i| {
            let r = self.row(i);
            (r[0], &r[1..])
        })
    }

    /// Column `name` as `(t, value)`, oldest first; `None` when there is no such column.
    pub fn column(&self, name: &str) -> Option<impl ExactSizeIterator<Item = (f64, f64)> + '_> {
        let c = self.names.iter().position(|n| n == name)? + 1;
        Some((0..self.len).map(move |i| {
            let r = self.row(i);
            (r[0], r[c])
        }))
    }
}
