//! The cells of a [`Grid`] for the sweep engine ([`crate::sweep`]): one cell is one `wall1d`
//! stability run judged by simulation ([`growth_stats`], [`judge`]) and by the spectral radius
//! ([`closed_loop_radius`]); cells run as SIMD lanes ([`crate::batch`]) where the
//! batched engine applies, each cell bit for bit its scalar run.

use crate::stability::{closed_loop_radius, growth_stats, judge, Cell, Grid};
use crate::sweep::{Cells, Feed};
use wtdr_core::Error;

impl Cells for Grid {
    type Cell = Cell;

    fn cell_count(&self) -> usize {
        self.len()
    }

    fn run_cell(&self, index: usize) -> Result<Cell, Error> {
        let (i, j) = self.coordinates(index);
        let (x, y) = (self.x.value(i), self.y.value(j));
        let p = self.params_at(x, y);
        let stats = growth_stats(&p, self.duration)?;
        let radius = closed_loop_radius(&p)?;
        Ok(Cell {
            x,
            y,
            sim_stable: judge(&stats),
            radius,
            stats,
        })
    }

    fn run_batch(
        &self,
        feed: &Feed<'_>,
        done: &mut dyn FnMut(usize, Cell),
    ) -> Option<Result<(), Error>> {
        crate::batch::run(self, feed, done)
    }
}
