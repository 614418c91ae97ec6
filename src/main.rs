//! The `chordplan` command: parse the CLI, call the library, print errors.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
