//! `illume`: command-line front end of the library.

mod cli;

fn main() {
    if let Err(e) = cli::run() {
        eprintln!("illume: error: {e}");
        std::process::exit(1);
    }
}
