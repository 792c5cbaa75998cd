//! `meshseq`: the command-line tool over the meshseq library — inspect OBJ
//! mesh sequences, export the space-time Laplacian, and edit sequences with
//! space-time ARAP, writing OBJ, glTF and PNG pictures.
//!
//! Exit codes: 0 success, 1 runtime error (input data, edit, computation,
//! I/O), 2 usage error (the command line). Errors are one line on stderr,
//! `meshseq: error: ...`.

/// `println!` that ends the process quietly when stdout is closed early
/// (`meshseq info ... | head`) instead of panicking.
macro_rules! say {
    ($($arg:tt)*) => { $crate::write_stdout(format_args!("{}\n", format_args!($($arg)*))) };
}

/// `print!` with the same handling.
macro_rules! say_part {
    ($($arg:tt)*) => { $crate::write_stdout(format_args!($($arg)*)) };
}

mod arap_edit;
mod cli;
mod commands;
mod contact_sheet;
mod edit_file;
mod error;
mod glb;
mod matrix_market;
mod motion;
mod output;
mod progress;
mod render;
mod sequence_io;
mod weighting;

use std::io::Write;
use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let args = match cli::Cli::try_parse() {
        Ok(args) => args,
        Err(e) => {
            // Help and version go to stdout with code 0; real parse errors
            // keep clap's message (it names the bad argument).
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(error::EXIT_USAGE)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match commands::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("meshseq: error: {e}");
            ExitCode::from(e.code())
        }
    }
}

/// Writes to stdout. A closed pipe ends the process with success (the reader
/// has all it wanted; outputs are committed before anything is printed);
/// any other failure is a runtime error.
fn write_stdout(args: std::fmt::Arguments<'_>) {
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("meshseq: error: writing to stdout: {e}");
        std::process::exit(error::EXIT_RUNTIME.into());
    }
}
