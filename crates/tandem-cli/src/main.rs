//! `tandem`: time-optimal trajectories for robot systems, from the command line. The program
//! is `tandem_cli::run` (src/lib.rs documents the commands and exit codes).

fn main() {
    // A panic is a bug, never the user's fault: say so plainly and use exit code 3.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("tandem: internal error (this is a bug, please report it): {info}");
    }));
    let exit = tandem_cli::run(
        std::env::args_os(),
        &mut std::io::stdout(),
        &mut std::io::stderr(),
    );
    std::process::exit(exit.code());
}
