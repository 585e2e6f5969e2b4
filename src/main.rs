//! The `inerterlab` binary: a thin shell over the library's CLI.

/// mimalloc, not glibc's malloc: an optimisation's 100,000 candidates each allocate and free
/// dozens of small blocks across threads, where glibc's free lists cost a fifth of a run
/// (tests/benches/README.md, "Why mimalloc").
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    // No transparent huge pages: the kernel zeroes each 2 MiB page in full on first touch,
    // and compacts memory to find one, which made a run's system time vary threefold.
    // SAFETY: prctl with these arguments only sets a flag of this process. Best effort.
    let _ = unsafe { libc::prctl(libc::PR_SET_THP_DISABLE, 1, 0, 0, 0) };
    std::process::exit(inerterlab::cli::main());
}
