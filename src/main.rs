//! The `inerterlab` binary: a thin shell over the library's CLI.

fn main() {
    std::process::exit(inerterlab::cli::main());
}
