//! The `pathcuts` command line: see `pathcuts --help`.

/// mimalloc, not the system's allocator: the splat frees a few hundred
/// thousand sub-triangles (their corners shared between threads) while
/// the camera's passes run, and glibc's arenas made those passes three
/// to five times slower for as long as the freeing took.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    std::process::exit(pathcuts::cli::main());
}
