//! `identify hose|valve|friction FILE.csv [--out DIR] [...]`: see `identify --help`.

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match identify::command::parse_args(&args) {
        Ok(None) => {
            print!("{}", identify::command::HELP);
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("identify: error: {e}");
            ExitCode::from(2)
        }
        Ok(Some(parsed)) => match identify::command::run(&parsed) {
            Ok(outcome) => {
                print!("{}", outcome.report);
                ExitCode::SUCCESS
            }
            // Errors about a file name it (`FILE:LINE: column ...`, `OUT.png: ...`); the others
            // get the measurement file here.
            Err(e)
                if e.file().is_some()
                    || matches!(e, identify::Error::Io { .. } | identify::Error::Plot { .. }) =>
            {
                eprintln!("identify: error: {e}");
                ExitCode::from(1)
            }
            Err(e) => {
                eprintln!("identify: error: {}: {e}", parsed.file.display());
                ExitCode::from(1)
            }
        },
    }
}
