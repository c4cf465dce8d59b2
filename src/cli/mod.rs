//! The subcommands of the `pathcuts` binary. The binary only calls [`main`];
//! every subcommand is a function here that returns an [`Error`] for bad
//! input, which `main` prints and turns into exit status 2.

/// `println!` that ends quietly when stdout is closed (`pathcuts compare
/// a b | head -1`) instead of panicking, as a Unix tool does.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

mod args;
mod commands;
pub mod limits;
mod render;
mod render_flags;
mod render_report;
mod tuples;

pub use args::{Cli, Command};

use crate::error::Error;

/// Parses the command line, runs the subcommand, and returns the process
/// exit status: 0 on success, 2 on bad input or a failed write.
pub fn main() -> i32 {
    let cli = match parse(std::env::args_os().collect()) {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    match run(cli) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

/// Parses `args` (the program's name first). `--help-all` is `--help`
/// with the study and tuning flags shown, which `--help` hides (`hide =
/// true` on their declarations) so that its first screen is a user's.
fn parse(mut args: Vec<std::ffi::OsString>) -> Result<Cli, clap::Error> {
    use clap::{CommandFactory, FromArgMatches};
    let all = args.iter().any(|a| a == "--help-all");
    let mut command = Cli::command();
    if all {
        for a in args.iter_mut().filter(|a| *a == "--help-all") {
            *a = "--help".into();
        }
        command = command
            .mut_args(|a| a.hide(false))
            .mut_subcommands(|c| c.mut_args(|a| a.hide(false)));
    }
    Cli::from_arg_matches(&command.try_get_matches_from(args)?)
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<(), Error> {
    commands::set_scene_options(crate::scene::mitsuba::MitsubaOptions {
        defines: cli.define.clone(),
        lenient: cli.lenient,
        area_light_points: cli
            .area_light_points
            .unwrap_or(crate::scene::mitsuba::DEFAULT_AREA_LIGHT_POINTS),
    });
    commands::set_area_light_points(cli.area_light_points);
    commands::set_max_memory(cli.max_memory);
    match cli.command {
        Command::Render(a) => render::render(a),
        Command::Info(a) => commands::info(a),
        Command::Generate(a) => commands::generate(a),
        Command::Reference(a) => commands::reference(a),
        Command::Compare(a) => commands::compare(a),
        Command::Solve(a) => commands::solve(a),
        Command::Tuples(a) => tuples::tuples(a),
        Command::Export(a) => commands::export(a),
        Command::Merge(a) => render::merge(a),
    }
}

/// Parses `WxH` (e.g. `512x512`).
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("size '{s}' is not WxH, e.g. 512x512"))?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| format!("size '{s}': bad width"))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| format!("size '{s}': bad height"))?;
    let max = crate::scene::camera::MAX_RESOLUTION;
    if w == 0 || h == 0 || w > max || h > max {
        return Err(format!("size '{s}' is outside 1..={max} per side"));
    }
    Ok((w, h))
}
