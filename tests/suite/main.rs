//! The integration tests, one crate: each module was a test file of its own, and every one of
//! them linked the whole library (polars included) into a binary of its own. As modules of one
//! crate they link once. `cargo test --test suite MODULE::` runs one module's tests.

mod support;
mod cli;
mod comfort;
mod describing;
mod figure_keys;
mod frequency_response;
mod fuzz_replay;
mod harden2_budget;
mod harden2_cache;
mod harden2_concurrency;
mod harden2_specs;
mod harden2_writes;
mod harden3_memory;
mod harden3_stream;
mod harden4_after_work;
mod harden4_budgets;
mod harden4_low;
mod harden4_reads;
mod harden4a_files;
mod harden4a_numbers;
mod harden_faults;
mod harden_specs;
mod inerter_models;
mod keys;
mod networks;
mod optimisation_study;
mod optimise;
mod optimise_global;
mod pack;
mod parallel;
mod physics;
mod physics_metrics;
mod pipeline;
mod pipeline_invalid;
mod pipeline_reference;
mod project;
mod report;
mod report_layout;
mod report_simulates_nothing;
mod roads;
mod roads_spec;
mod sensitivity;
mod shard;
mod studies;
