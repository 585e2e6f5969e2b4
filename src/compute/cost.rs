//! What a task is estimated to cost, from its inputs alone: the model the budget holds a run
//! to (`budget`) and each computation's [`super::Computation::cost`] is written in.
//!
//! Each task's memory is estimated from its shape (samples or speeds times the bytes each
//! one costs while it is computed, stored and read back, measured with `/usr/bin/time -v` on
//! the release build and rounded up), and so is its work (solver steps and samples, at
//! measured nanoseconds each).

use crate::model::describing::DescribingSweep;
use crate::model::quarter_car::{Simulation, CHUNK_ROWS};

/// A time series of this many rows or more is a long one: stored and read back a chunk at a
/// time, only a plot subsample held for the reports.
pub const LONG_SERIES_ROWS: usize = CHUNK_ROWS + 1;
/// A long series' plot subsample (`results::plot_rows`): its first rows whole (the step's
/// transient, drawn close up), then the lowest and highest row of each signal in each of
/// this many buckets, and the last row.
pub const PLOT_HEAD_ROWS: usize = 8192;
pub const PLOT_BUCKETS: usize = 2048;

/// Bytes a simulated sample costs at the peak of its task: six f64 columns held as the
/// model's vectors, the frame, the Parquet bytes, the page buffers and the frame read back
/// (about four copies: a whole run of one 2e6-sample configuration peaked at 198 B a
/// sample, kept frame and report included).
pub const SIMULATION_BYTES_PER_SAMPLE: u64 = 240;
/// Bytes a simulated sample costs once its frame is kept for the reports: the read-back
/// frame, and the curves the figures are drawn from.
pub const HELD_BYTES_PER_SAMPLE: u64 = 6 * 8 * 2;
/// Bytes one speed of an inertance sweep costs at its peak: four f64 columns as states,
/// frame, Parquet and read-back, the plan's copies of the grid, and the speed's text in the
/// sidecar's JSON (a whole run of one 2e6-speed sweep peaked at 400 B a speed).
pub const SWEEP_BYTES_PER_VALUE: u64 = 480;
/// Bytes one speed costs while held: the frame, the task's copy of the grid, its curves.
pub const HELD_BYTES_PER_VALUE: u64 = 4 * 8 + 16 + 2 * 16;
/// Bytes one frequency of a frequency response costs while held: its seven columns read back,
/// and the gain and H2 figures' curves drawn from them. Measured: 188 B a frequency (20 and
/// 39 runs of 1e5 frequencies peaked at 453 and 811 MB, `/usr/bin/time -v`, release; with
/// [`HELD_BYTES_PER_VALUE`] the estimate was 1.9 times low); rounded up.
pub const FREQUENCY_HELD_BYTES_PER_VALUE: u64 = 224;
/// Fixed cost of any task (solver state, small frames, sidecar).
pub const TASK_OVERHEAD_BYTES: u64 = 64 * 1024;
/// Bytes a streamed simulation costs at its peak, whatever its length: the chunk of samples
/// being filled, its frame, the Parquet row group being encoded, and on reading back a chunk
/// decoded and its columns, plus its share of the process (a run of two 1e8-sample
/// configurations peaked at 99.7 MiB, `/usr/bin/time -v`, release; rounded up to 60 MiB each).
pub const STREAMED_PEAK_BYTES: u64 = 20 * CHUNK_BYTES;
/// Bytes of one chunk of a simulation's six f64 columns.
const CHUNK_BYTES: u64 = (CHUNK_ROWS * 6 * 8) as u64;
/// Bytes a long series keeps for the reports: its plot subsample (`results::plot_rows`), at
/// most the head rows, the lowest and highest row of five columns a bucket, and the last.
pub const PLOT_BYTES: u64 = ((PLOT_HEAD_ROWS + 10 * PLOT_BUCKETS + 1) * 6 * 8 * 2) as u64;
/// Bytes a stored sample of a series takes on disk: six uncompressed f64 values (the Parquet
/// pages' headers and the footer add well under 1 %).
pub const DISK_BYTES_PER_SAMPLE: u64 = 6 * 8;
/// Nanoseconds one solver step and one output sample cost (release build, one core).
pub const NS_PER_STEP: f64 = 150.0;
pub const NS_PER_SAMPLE: f64 = 60.0;
/// Solver steps a simulation takes at least per simulated second without a `max_step`
/// (the adaptive steps of the paper's step response).
const STEPS_PER_SECOND: f64 = 200.0;

/// What one task is estimated to cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cost {
    /// Bytes at its peak while computed, stored and read back.
    pub peak: u64,
    /// Bytes of its result kept until the reports are written.
    pub held: u64,
    /// Solver steps (0 for an inertance sweep) and output rows.
    pub steps: f64,
    pub rows: u64,
    /// Bytes its result takes in the cache.
    pub disk: u64,
    /// Nanoseconds an output row costs beside the steps ([`NS_PER_SAMPLE`] but where a kind
    /// measured its own).
    pub ns_per_row: f64,
}

impl Cost {
    /// Estimated seconds on one core.
    pub fn seconds(&self) -> f64 {
        (self.steps * NS_PER_STEP + self.rows as f64 * self.ns_per_row) * 1e-9
    }
}

/// What a simulation-based computation makes of its samples, which sets what it holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reduction {
    /// The samples themselves, stored (streamed to the cache when long).
    Series,
    /// A suspension point's row, from the samples streamed in one pass.
    Point,
    /// Every summary metric: a short run held whole for the second pass, a long one simulated
    /// twice (`simulation::streamed_summary`).
    Summary,
}

/// The estimate of a task that simulates `sim` and reduces its samples so.
pub fn simulation_cost(sim: &Simulation, reduction: Reduction) -> Cost {
    let n = sim.sample_count() as u64;
    let max_step = sim.tolerances.max_step;
    let steps = if max_step > 0.0 { sim.duration / max_step } else { 0.0 };
    let steps = steps.max(sim.duration * STEPS_PER_SECOND);
    let streamed = TASK_OVERHEAD_BYTES + STREAMED_PEAK_BYTES;
    match reduction {
        Reduction::Point => {
            Cost { peak: streamed, held: 0, steps, rows: n, disk: 0, ns_per_row: NS_PER_SAMPLE }
        }
        Reduction::Summary => {
            let (kept, passes) = if n <= REPLAY_ROWS { (n, 1.0) } else { (0, 2.0) };
            let peak = streamed + kept * DISK_BYTES_PER_SAMPLE;
            Cost { peak, held: 0, steps: steps * passes, rows: n, disk: 0, ns_per_row: NS_PER_SAMPLE }
        }
        Reduction::Series if n >= LONG_SERIES_ROWS as u64 => Cost {
            peak: streamed,
            held: PLOT_BYTES,
            steps,
            rows: n,
            disk: n * DISK_BYTES_PER_SAMPLE,
            ns_per_row: NS_PER_SAMPLE,
        },
        Reduction::Series => Cost {
            peak: TASK_OVERHEAD_BYTES + n * SIMULATION_BYTES_PER_SAMPLE,
            held: n * HELD_BYTES_PER_SAMPLE,
            steps,
            rows: n,
            disk: n * DISK_BYTES_PER_SAMPLE,
            ns_per_row: NS_PER_SAMPLE,
        },
    }
}

/// The cost of `rows` rows of values computed without a solver: `held` and `disk` bytes a row.
pub fn rows_cost(rows: u64, peak_per_row: u64, held_per_row: u64, disk_per_row: u64) -> Cost {
    Cost {
        peak: TASK_OVERHEAD_BYTES + rows * peak_per_row,
        held: rows * held_per_row,
        steps: 0.0,
        rows,
        disk: rows * disk_per_row,
        ns_per_row: NS_PER_SAMPLE,
    }
}

/// The estimate of a describing-function sweep: a simulation a frequency, kept one at a time,
/// and a row of seven numbers each (the `response` command's budget too).
pub fn describing_cost(sweep: &DescribingSweep) -> Cost {
    let n = sweep.frequency.len() as u64;
    // An unstable frozen car is refused when the task runs; cost it as a minute a point.
    let durations = sweep.durations().unwrap_or_else(|_| vec![60.0; sweep.frequency.len()]);
    let per_period = crate::model::describing::SAMPLES_PER_PERIOD as f64;
    let longest = sweep.frequency.iter().zip(&durations).map(|(f, d)| d * f).fold(0.0, f64::max);
    let samples = (longest * per_period) as u64;
    // Every point's samples are the work, not one row each (counted by rows, it was 13 times
    // low). The solver takes 0.2 to 0.7 steps a sample here (its dense output reads the
    // samples between steps; the describing test checks the count against its counters),
    // and a sample costs about 1.5 us, steps included.
    let simulated: f64 = sweep.frequency.iter().zip(&durations).map(|(f, d)| d * f * per_period).sum();
    Cost {
        peak: TASK_OVERHEAD_BYTES + samples * SIMULATION_BYTES_PER_SAMPLE,
        held: n * HELD_BYTES_PER_VALUE,
        steps: simulated * DESCRIBING_STEPS_PER_SAMPLE,
        rows: simulated as u64,
        disk: n * 7 * 8,
        ns_per_row: NS_PER_DESCRIBING_SAMPLE - DESCRIBING_STEPS_PER_SAMPLE * NS_PER_STEP,
    }
}

/// Solver steps a describing function's simulation takes a sample: 0.22 on a strut holding
/// the variable inerter, 0.64 on the variable inerter beside the spring and damper (at 1 and
/// 10 mm, 0.1 to 20 Hz, the default tolerances).
const DESCRIBING_STEPS_PER_SAMPLE: f64 = 0.4;
/// Nanoseconds a describing function's sample costs, its share of the steps included: 1.0 us
/// (the variable inerter) to 1.46 us (a strut holding it) measured on the release build, one
/// core, 200 frequencies from 0.05 to 30 Hz at 1 and 10 mm; rounded up (plan had said 1 s for
/// 13.5 s of work when a sample was costed as a quarter car's).
const NS_PER_DESCRIBING_SAMPLE: f64 = 1500.0;

/// Rows an evaluation keeps for its second pass (`simulation::streamed_summary`).
pub const REPLAY_ROWS: u64 = 16 * CHUNK_ROWS as u64;
