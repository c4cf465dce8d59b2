//! The `pathcuts` command line: see `pathcuts --help`.

fn main() {
    std::process::exit(pathcuts::cli::main());
}
